/// @file
/// Primal-dual interior-point solver for the Dubins collocation NLP of one start.
///
/// The NLP (normalized units: speed 1, turning radius 1, start at the origin):
///   min  f = N h  (path length)  or  sum_j |p_{j+1} - p_j|  (chord length)
///   s.t. c_j(w_j, w_{j+1}, h) = 0, j = 0..N-1        (midpoint defects, dubins_interval.h)
///        -1 <= u_j <= 1, j = 0..N                     (turn rate at every knot; u is linear
///                                                      in between, so bounded everywhere)
///        h >= h_min,  (x, y, theta) at knots 0 and N fixed to start and goal.
/// The method follows Waechter & Biegler's Ipopt (Math. Prog. 106, 2006): log barrier on
/// the bounds, primal-dual bound multipliers, Fiacco-McCormick barrier updates, fraction
/// to the boundary, exact Hessians. Globalization is an l1 merit function with a
/// backtracking Armijo search and a second-order correction (against the Maratos effect).
/// Instead of inertia from a symmetric indefinite factorization, the Hessian
/// regularization is driven by the inertia-free curvature test of Chiang & Zavala
/// (Comput. Optim. Appl. 2016): d^T (W + Sigma + delta I) d >= kappa d^T d.
///
/// The KKT matrix is ordered knot by knot, block k = (lambda_{k-1}, x_k, y_k, theta_k, u_k),
/// which makes it block tridiagonal (7 x 7 blocks) with a border for h: solved in O(N)
/// by colloc/block_tridiag.h. Fixed variables keep their place (identity rows), so every
/// block has the same shape, as a kernel wants.
#pragma once

#include <algorithm>
#ifdef GTO_IP_TRACE
#include <cstdio>
#endif
#include <cmath>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "gto/colloc/block_tridiag.h"
#include "gto/colloc/dubins_interval.h"
#include "gto/colloc/edge.h"
#include "gto/linalg/core.h"

namespace gto {

/// KKT block size: three multipliers and four knot variables.
constexpr int kDubinsKktBlock = 7;

/// One normalized NLP instance: the pair, the bound on h and the objective.
template <typename T>
struct DubinsNlp {
  int n = 0;                     ///< intervals N
  Vector<T, 3> start;            ///< start pose (normalized; x = y = 0 in practice)
  Vector<T, 3> goal;             ///< goal pose, heading on the branch to reach
  T hMin = T(0);                 ///< lower bound of the interval length
  CostKind cost = CostKind::kPathLength;  ///< objective
  /// Interval j lasts scale[j] * h (a graded mesh; the scales sum to n). Empty: uniform.
  std::vector<T> scale;
};

/// Primal-dual point of the NLP: the solver's input (primal part) and output.
template <typename T>
struct DubinsPoint {
  std::vector<Vector<T, 4>> w;    ///< knots (x, y, theta, u), n + 1 of them
  T h = T(0);                     ///< interval length
  std::vector<Vector<T, 3>> lam;  ///< defect multipliers, one per interval
  std::vector<T> zl, zu;          ///< multipliers of u >= -1 and u <= 1, per knot
  T zh = T(0);                    ///< multiplier of h >= hMin
};

/// What a solve of one start reports.
struct DubinsSolveReport {
  EdgeStatus status = EdgeStatus::kNotSolved;  ///< why it stopped
  int iterations = 0;       ///< Newton iterations
  double objective = 0.0;   ///< f at the end (normalized)
  double primalInf = 0.0;   ///< max |c| at the end (normalized)
  double dualInf = 0.0;     ///< max |grad L| at the end
  double complInf = 0.0;    ///< max |complementarity| at the end (mu = 0)
  std::string message;      ///< reason, for failures
};

/// Interior-point solver with its workspace; one object can solve many problems in turn.
template <typename T>
class DubinsIpSolver {
 public:
  using Block = Matrix<T, kDubinsKktBlock, kDubinsKktBlock>;  ///< KKT block
  using BVec = Vector<T, kDubinsKktBlock>;                     ///< KKT block of a vector

  /// Takes tolerances and limits from opt (floats: tolerances clamped to kFloatTolFloor).
  explicit DubinsIpSolver(const SolveOptions& opt) : opt_(opt) {
    if (sizeof(T) == sizeof(float)) {
      opt_.tol = std::max(opt_.tol, kFloatTolFloor);
      opt_.primalTol = std::max(opt_.primalTol, kFloatTolFloor);
      opt_.dualTol = std::max(opt_.dualTol, kFloatTolFloor);
      opt_.complTol = std::max(opt_.complTol, kFloatTolFloor);
    }
  }

  /// Solves nlp from the primal guess in x (w, h; multipliers are initialized here).
  /// On return x holds the last iterate, whatever the status.
  DubinsSolveReport solve(const DubinsNlp<T>& nlp, DubinsPoint<T>& x) {
    DubinsSolveReport rep;
    nlp_ = nlp;
    n_ = nlp.n;
    resize();
    initialize(x);
    T mu = T(0.1);
    filter_.clear();
    T deltaLast = T(0);   // last nonzero Hessian regularization
    const T kappaEps = T(10), kappaMu = T(0.2), thetaMu = T(1.5);
    const T muMin = T(opt_.tol / 10);
    for (int iter = 0;; ++iter) {
      evaluate(x, true);
      Errors e0 = errors(x, T(0));
      rep.iterations = iter;
      rep.objective = double(objective(x));
      rep.primalInf = double(e0.primal);
      rep.dualInf = double(e0.dual);
      rep.complInf = double(e0.comp);
      if (!std::isfinite(rep.objective) || !std::isfinite(rep.primalInf) || !std::isfinite(rep.dualInf)) {
        rep.status = EdgeStatus::kNumericalFailure;
        rep.message = "non-finite iterate";
        return rep;
      }
      if (e0.overall <= T(opt_.tol) && e0.primal <= T(opt_.primalTol) && e0.dual <= T(opt_.dualTol) &&
          e0.comp <= T(opt_.complTol)) {
        rep.status = EdgeStatus::kConverged;
        return rep;
      }
      if (iter >= opt_.maxIterations) {
        rep.status = EdgeStatus::kMaxIterations;
        return rep;
      }
      // Barrier update (possibly several in a row, as Ipopt does).
      for (;;) {
        const Errors em = errors(x, mu);
        if (em.overall > kappaEps * mu || mu <= muMin) break;
        mu = std::max(muMin, std::min(kappaMu * mu, std::pow(mu, thetaMu)));
        filter_.clear();  // a new barrier problem starts with an empty filter
      }
      // Newton step with inertia-free regularization.
      T deltaW = T(0), deltaC = T(0);
      bool ok = false;
      for (int attempt = 0; attempt < 60; ++attempt) {
        assemble(x, mu, deltaW, deltaC);
        if (factorAndSolve() && curvatureOk()) {
          ok = true;
          break;
        }
        if (!factored_ && deltaC == T(0)) deltaC = T(1e-8) * std::pow(mu, T(0.25));
        if (deltaW == T(0))
          deltaW = deltaLast == T(0) ? T(1e-4) : std::max(T(1e-20), deltaLast / T(3));
        else
          deltaW *= deltaLast == T(0) ? T(100) : T(8);
        if (deltaW > T(1e20)) break;
      }
      if (!ok) {
        rep.status = EdgeStatus::kNumericalFailure;
        rep.message = "KKT system could not be regularized";
        return rep;
      }
      if (deltaW > T(0)) deltaLast = deltaW;
      boundSteps(x, mu);
      const T tau = std::max(T(0.99), T(1) - mu);
      const T alphaMax = fractionToBoundary(x, dw_, dh_, tau);
      T alphaZ = fractionToBoundaryDual(x, tau);
      const T phi0 = barrierObjective(x.w, x.h, mu);
      const T theta0 = c1_;
      if (iter == 0) {
        thetaMax_ = T(1e4) * std::max(T(1), theta0);
        thetaMin_ = T(1e-4) * std::max(T(1), theta0);
      }
      const T dirDeriv = directionalDerivative(x, mu);
      // Filter line search (Waechter & Biegler, section 2.3): a trial point is acceptable
      // if the filter does not dominate it and it improves feasibility or the barrier
      // objective enough; near feasibility, with a descent direction, Armijo decides.
      bool fType = false;
      auto acceptable = [&](T theta, T phi, T alpha) {
        if (!std::isfinite(double(phi)) || !(theta <= thetaMax_)) return false;
        for (const auto& f : filter_)
          if (theta >= f.first && phi >= f.second) return false;
        const bool switching = dirDeriv < T(0) &&
                               alpha * std::pow(-dirDeriv, T(2.3)) > std::pow(theta0, T(1.1));
        if (theta0 <= thetaMin_ && switching) {
          fType = true;
          return phi <= phi0 + T(1e-8) * alpha * dirDeriv;
        }
        fType = false;
        return theta <= (T(1) - T(1e-5)) * theta0 || phi <= phi0 - T(1e-5) * theta0;
      };
      T alpha = alphaMax;
      bool accepted = false;
      for (int ls = 0; ls < 50 && alpha > T(1e-14); ++ls) {
        trial(x, dw_, dh_, alpha);
        const T phi = barrierObjective(wt_, ht_, mu);
        if (acceptable(c1_, phi, alpha)) {
          accepted = true;
          break;
        }
        if (ls == 0 && std::isfinite(double(phi)) && c1_ >= theta0) {
          // Second-order correction: re-solve with the defects at the trial point.
          if (secondOrderCorrection(x, mu, alpha, tau, acceptable)) {
            accepted = true;
            alpha = T(1);  // the corrected step replaces the direction
            boundSteps(x, mu);
            alphaZ = fractionToBoundaryDual(x, tau);
            break;
          }
        }
        alpha *= T(0.5);
      }
      if (accepted && !fType) filter_.push_back({(T(1) - T(1e-5)) * theta0, phi0 - T(1e-5) * theta0});
      if (!accepted) {
        if (e0.primal > T(opt_.primalTol) && stationaryInfeasibility(x, e0.primal)) {
          rep.status = EdgeStatus::kLocallyInfeasible;
          rep.message = "line search failed at a stationary point of the constraint violation";
        } else {
          rep.status = EdgeStatus::kNumericalFailure;
          rep.message = "line search failed";
        }
        return rep;
      }
#ifdef GTO_IP_TRACE
      std::printf("it %3d f %.6f inf %.2e dual %.2e comp %.2e mu %.1e dW %.1e aMax %.2e a %.2e aZ %.2e f-type %d filter %zu h %.4f\n", iter, double(objective(x)), double(e0.primal), double(e0.dual), double(e0.comp), double(mu), double(deltaW), double(alphaMax), double(alpha), double(alphaZ), int(fType), filter_.size(), double(x.h));
#endif
      // Accept: primal (and defect multipliers) by alpha, bound multipliers by alphaZ.
      for (int k = 0; k <= n_; ++k) x.w[k] = wt_[k];
      x.h = ht_;
      for (int j = 0; j < n_; ++j) x.lam[j] = x.lam[j] + alpha * dlam(j);
      updateBoundMultipliers(x, alphaZ, mu);
    }
  }

  /// Objective at the primal point of x (normalized).
  T objective(const DubinsPoint<T>& x) const { return objectiveOf(x.w, x.h); }

  /// Defects of interval j at the last evaluation (normalized).
  const Vector<T, 3>& defect(int j) const { return ev_[j].c; }

 private:
  struct Errors {
    T overall, primal, dual, comp;
  };

  static constexpr int kB = kDubinsKktBlock;

  bool fixedVar(int k, int i) const { return i < 3 && (k == 0 || k == n_); }

  void resize() {
    ev_.resize(n_);
    D_.resize(n_ + 1);
    L_.resize(n_ + 1);
    bcol_.resize(n_ + 1);
    P_.resize(n_ + 1);
    rhs_.resize(n_ + 1);
    sol_.resize(n_ + 1);
    dw_.resize(n_ + 1);
    wt_.resize(n_ + 1);
    dzl_.resize(n_ + 1);
    dzu_.resize(n_ + 1);
    gw_.resize(n_ + 1);
    lamSoc_.resize(n_ + 1);
    socC_.resize(n_);
    socW_.resize(n_ + 1);
    solSave_.resize(n_ + 1);
  }

  static Vector<T, kDubinsLocalVars> localVars(const Vector<T, 4>& a, const Vector<T, 4>& b, T h) {
    Vector<T, kDubinsLocalVars> z;
    z.template segment<0, 4>() = a;
    z.template segment<4, 4>() = b;
    z.template ve<8>() = h;
    return z;
  }

  void initialize(DubinsPoint<T>& x) {
    x.w.resize(n_ + 1);
    x.w[0].template segment<0, 3>() = nlp_.start;
    x.w[n_].template segment<0, 3>() = nlp_.goal;
    // Push controls and h strictly inside their bounds (Ipopt's bound_push, 1e-2).
    for (int k = 0; k <= n_; ++k) {
      T& u = x.w[k].template ve<3>();
      u = std::min(T(0.99), std::max(T(-0.99), std::isfinite(double(u)) ? u : T(0)));
    }
    const T hPush = T(1e-2) * std::max(T(1), nlp_.hMin);
    if (!(x.h >= nlp_.hMin + hPush)) x.h = nlp_.hMin + hPush;
    x.zl.assign(n_ + 1, T(1));
    x.zu.assign(n_ + 1, T(1));
    x.zh = T(1);
    x.lam.assign(n_, Vector<T, 3>::zero());
    // Least-squares multipliers (Ipopt's default): solve [I J^T; J 0] [d; lam] = [-(g - z); 0].
    evaluate(x, false);
    assembleLeastSquares(x);
    if (factorAndSolve()) {
      T lamMax = T(0);
      for (int j = 0; j < n_; ++j) lamMax = std::max(lamMax, dlam(j).maxAbs());
      if (lamMax <= T(1e3))
        for (int j = 0; j < n_; ++j) x.lam[j] = dlam(j);
    }
  }

  // ---- evaluation ----

  /// Length of interval j for mean length h.
  T intervalLength(int j, T h) const { return nlp_.scale.empty() ? h : nlp_.scale[j] * h; }

  void evaluate(const DubinsPoint<T>& x, bool withHessian) {
    for (int j = 0; j < n_; ++j) {
      const Vector<T, kDubinsLocalVars> z = localVars(x.w[j], x.w[j + 1], intervalLength(j, x.h));
      dubinsInterval(z, withHessian ? &x.lam[j] : static_cast<const Vector<T, 3>*>(nullptr), ev_[j]);
      if (nlp_.scale.empty()) continue;
      // Chain rule for h_j = scale_j h: the h column and row pick up the factor.
      const T sj = nlp_.scale[j];
      for (int r = 0; r < 3; ++r) ev_[j].jac(r, 8) *= sj;
      if (!withHessian) continue;
      for (int i = 0; i < kDubinsLocalVars; ++i) {
        ev_[j].hess(i, 8) *= sj;
        ev_[j].hess(8, i) *= sj;
      }
    }
  }

  bool chord() const { return nlp_.cost == CostKind::kChordLength; }

  T objectiveOf(const std::vector<Vector<T, 4>>& w, T h) const {
    if (!chord()) return T(n_) * h;  // the sum of the interval lengths (the scales sum to n)
    T f = T(0);
    DubinsCostEval<T> ce;
    for (int j = 0; j < n_; ++j) {
      dubinsIntervalCost(true, localVars(w[j], w[j + 1], h), false, ce);
      f += ce.f;
    }
    return f;
  }

  /// Gradient of f into gw_ (knots) and returns df/dh.
  T objectiveGradient(const DubinsPoint<T>& x) {
    for (int k = 0; k <= n_; ++k) gw_[k] = Vector<T, 4>::zero();
    T gh = T(0);
    DubinsCostEval<T> ce;
    for (int j = 0; j < n_; ++j) {
      dubinsIntervalCost(chord(), localVars(x.w[j], x.w[j + 1], intervalLength(j, x.h)), false, ce);
      gw_[j] = gw_[j] + ce.grad.template segment<0, 4>();
      gw_[j + 1] = gw_[j + 1] + ce.grad.template segment<4, 4>();
      gh += ce.grad.template ve<8>() * (nlp_.scale.empty() ? T(1) : nlp_.scale[j]);
    }
    return gh;
  }

  /// Gradient of the Lagrangian f + lam^T c (no bound terms) into gw_; returns its h part.
  T lagrangianGradient(const DubinsPoint<T>& x) {
    const T gh = objectiveGradient(x);
    return gh + addJacobianTransposeTimes(x.lam.data(), gw_);
  }

  /// gw += sum_j J_j^T v_j over the knots of each interval; returns the h part.
  T addJacobianTransposeTimes(const Vector<T, 3>* v, std::vector<Vector<T, 4>>& gw) const {
    T gh = T(0);
    for (int j = 0; j < n_; ++j) {
      const Vector<T, kDubinsLocalVars> g = ev_[j].jac.transpose() * v[j];
      gw[j] = gw[j] + g.template segment<0, 4>();
      gw[j + 1] = gw[j + 1] + g.template segment<4, 4>();
      gh += g.template ve<8>();
    }
    return gh;
  }

  /// Ipopt's optimality error for barrier parameter mu (mu = 0: the NLP's).
  Errors errors(const DubinsPoint<T>& x, T mu) {
    const T gh = lagrangianGradient(x);
    T dual = std::abs(gh - x.zh), primal = T(0), comp = T(0);
    T zSum = x.zh, lamSum = T(0);
    for (int k = 0; k <= n_; ++k) {
      for (int i = 0; i < 4; ++i) {
        if (fixedVar(k, i)) continue;
        T g = gw_[k][i];
        if (i == 3) g += x.zu[k] - x.zl[k];
        dual = std::max(dual, std::abs(g));
      }
      const T u = x.w[k].template ve<3>();
      comp = std::max(comp, std::abs((u + T(1)) * x.zl[k] - mu));
      comp = std::max(comp, std::abs((T(1) - u) * x.zu[k] - mu));
      zSum += x.zl[k] + x.zu[k];
    }
    comp = std::max(comp, std::abs((x.h - nlp_.hMin) * x.zh - mu));
    for (int j = 0; j < n_; ++j) {
      primal = std::max(primal, ev_[j].c.maxAbs());
      for (int i = 0; i < 3; ++i) lamSum += std::abs(x.lam[j][i]);
    }
    const T nCons = T(3 * n_), nZ = T(2 * (n_ + 1) + 1);
    const T sMax = T(100);
    const T sd = std::max(sMax, (lamSum + zSum) / (nCons + nZ)) / sMax;
    const T sc = std::max(sMax, zSum / nZ) / sMax;
    Errors e;
    e.primal = primal;
    e.dual = dual;
    e.comp = comp;
    e.overall = std::max(dual / sd, std::max(primal, comp / sc));
    return e;
  }

  // ---- KKT ----

  void clearKkt() {
    for (int k = 0; k <= n_; ++k) {
      D_[k] = Block::zero();
      L_[k] = Block::zero();
      bcol_[k] = BVec::zero();
      rhs_[k] = Matrix<T, kB, 2>::zero();
    }
    dcorner_ = T(0);
    rh_ = T(0);
  }

  /// Adds the Jacobian pattern (and, if hess, the Hessian blocks) of every interval.
  void addIntervals(bool hess) {
    for (int j = 0; j < n_; ++j) {
      const auto& J = ev_[j].jac;
      const auto& H = ev_[j].hess;
      Block& Dn = D_[j + 1];
      Block& Ln = L_[j + 1];
      for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 4; ++c) {
          Dn(r, 3 + c) = J(r, 4 + c);
          Dn(3 + c, r) = J(r, 4 + c);
          Ln(r, 3 + c) = J(r, c);
        }
        bcol_[j + 1][r] = J(r, 8);
      }
      if (!hess) continue;
      for (int r = 0; r < 4; ++r) {
        for (int c = 0; c < 4; ++c) {
          D_[j](3 + r, 3 + c) += H(r, c);
          Dn(3 + r, 3 + c) += H(4 + r, 4 + c);
          Ln(3 + r, 3 + c) = H(4 + r, c);
        }
        bcol_[j][3 + r] += H(r, 8);
        bcol_[j + 1][3 + r] += H(4 + r, 8);
      }
      dcorner_ += H(8, 8);
    }
    if (hess && chord()) addCostHessian();

  }

  /// Adds the objective's Hessian (nonzero for the chord cost only) to the blocks.
  void addCostHessian() {
    DubinsCostEval<T> ce;
    for (int j = 0; j < n_; ++j) {
      dubinsIntervalCost(true, localVars(cur_->w[j], cur_->w[j + 1], cur_->h), true, ce);
      for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) {
          D_[j](3 + r, 3 + c) += ce.hess(r, c);
          D_[j + 1](3 + r, 3 + c) += ce.hess(4 + r, 4 + c);
          L_[j + 1](3 + r, 3 + c) += ce.hess(4 + r, c);
        }
    }
  }

  /// Identity rows and columns for fixed variables and block 0's unused multipliers.
  void applyFixed() {
    for (int k = 0; k <= n_; ++k) {
      for (int i = 0; i < kB; ++i) {
        const bool fixed = (k == 0 && i < 3) || (i >= 3 && fixedVar(k, i - 3));
        if (!fixed) continue;
        for (int c = 0; c < kB; ++c) {
          D_[k](i, c) = T(0);
          D_[k](c, i) = T(0);
          L_[k](i, c) = T(0);
          if (k < n_) L_[k + 1](c, i) = T(0);
        }
        D_[k](i, i) = T(1);
        bcol_[k][i] = T(0);
        rhs_[k](i, 0) = T(0);
      }
    }
  }

  void assemble(const DubinsPoint<T>& x, T mu, T deltaW, T deltaC) {
    cur_ = &x;
    clearKkt();
    addIntervals(true);
    const T gh = lagrangianGradient(x);
    for (int k = 0; k <= n_; ++k) {
      const T u = x.w[k].template ve<3>();
      const T sl = u + T(1), su = T(1) - u;
      for (int i = 0; i < 4; ++i) D_[k](3 + i, 3 + i) += deltaW;
      D_[k](6, 6) += x.zl[k] / sl + x.zu[k] / su;
      if (k > 0)
        for (int i = 0; i < 3; ++i) D_[k](i, i) -= deltaC;
      for (int i = 0; i < 4; ++i) rhs_[k](3 + i, 0) = -gw_[k][i];
      rhs_[k](6, 0) += mu / sl - mu / su;
      if (k > 0)
        for (int i = 0; i < 3; ++i) rhs_[k](i, 0) = -ev_[k - 1].c[i];
    }
    const T sh = x.h - nlp_.hMin;
    dcorner_ += x.zh / sh + deltaW;
    rh_ = -(gh - mu / sh);
    applyFixed();
  }

  /// The least-squares multiplier system: W = I, no barrier, zero defect right-hand side.
  void assembleLeastSquares(const DubinsPoint<T>& x) {
    cur_ = &x;
    clearKkt();
    addIntervals(false);
    const T gh = objectiveGradient(x);
    for (int k = 0; k <= n_; ++k) {
      for (int i = 0; i < 4; ++i) {
        D_[k](3 + i, 3 + i) = T(1);
        rhs_[k](3 + i, 0) = -gw_[k][i];
      }
      rhs_[k](6, 0) += x.zl[k] - x.zu[k];
    }
    dcorner_ = T(1);
    rh_ = -(gh - x.zh);
    applyFixed();
  }

  /// Factors the assembled KKT and solves it; the step lands in dw_, dh_ and sol_ (lam).
  bool factorAndSolve() {
    factored_ = BorderedBlockTridiag<T, kB, 3>::factor(n_, D_.data(), L_.data(), P_.data());
    if (!factored_) return false;
    T dh;
    if (!solveFactored(&dh)) return false;
    dh_ = dh;
    for (int k = 0; k <= n_; ++k) dw_[k] = sol_[k].template col<0>().template segment<3, 4>();
    return true;
  }

  /// Solves the factored KKT for rhs_ (and rh_) into column 0 of sol_ and *dh; false when
  /// the border's Schur complement is not positive (wrong inertia) or a value not finite.
  bool solveFactored(T* dh) {
    for (int k = 0; k <= n_; ++k) {
      sol_[k] = rhs_[k];
      sol_[k].template col<1>() = bcol_[k];
    }
    BorderedBlockTridiag<T, kB, 3>::template solve<2>(n_, L_.data(), P_.data(), sol_.data());
    T s = dcorner_, r = rh_;
    for (int k = 0; k <= n_; ++k) {
      s -= dot(bcol_[k], sol_[k].template col<1>());
      r -= dot(bcol_[k], sol_[k].template col<0>());
    }
    if (!(s > T(0)) || !std::isfinite(double(s))) return false;
    *dh = r / s;
    bool finite = std::isfinite(double(*dh));
    for (int k = 0; k <= n_; ++k) {
      const BVec v = sol_[k].template col<0>() - *dh * sol_[k].template col<1>();
      sol_[k].template col<0>() = v;
      for (int i = 0; i < kB; ++i) finite = finite && std::isfinite(double(v[i]));
    }
    return finite;
  }

  Vector<T, 3> dlam(int j) const { return sol_[j + 1].template col<0>().template segment<0, 3>(); }

  /// Chiang-Zavala curvature test on the primal step.
  bool curvatureOk() const {
    T quad = dcorner_ * dh_ * dh_, norm2 = dh_ * dh_;
    for (int k = 0; k <= n_; ++k) {
      const Vector<T, 4>& d = dw_[k];
      for (int a = 0; a < 4; ++a) {
        norm2 += d[a] * d[a];
        quad += T(2) * dh_ * bcol_[k][3 + a] * d[a];
        for (int b = 0; b < 4; ++b) {
          quad += d[a] * D_[k](3 + a, 3 + b) * d[b];
          if (k > 0) quad += T(2) * d[a] * L_[k](3 + a, 3 + b) * dw_[k - 1][b];
        }
      }
    }
    return quad >= T(1e-10) * norm2;
  }

  // ---- step, line search ----

  void boundSteps(const DubinsPoint<T>& x, T mu) {
    for (int k = 0; k <= n_; ++k) {
      const T u = x.w[k].template ve<3>(), du = dw_[k].template ve<3>();
      const T sl = u + T(1), su = T(1) - u;
      dzl_[k] = mu / sl - x.zl[k] - x.zl[k] / sl * du;
      dzu_[k] = mu / su - x.zu[k] + x.zu[k] / su * du;
    }
    const T sh = x.h - nlp_.hMin;
    dzh_ = mu / sh - x.zh - x.zh / sh * dh_;
  }

  T fractionToBoundary(const DubinsPoint<T>& x, const std::vector<Vector<T, 4>>& dw, T dh, T tau) const {
    T a = T(1);
    for (int k = 0; k <= n_; ++k) {
      const T u = x.w[k].template ve<3>(), du = dw[k].template ve<3>();
      if (du < T(0)) a = std::min(a, -tau * (u + T(1)) / du);
      if (du > T(0)) a = std::min(a, tau * (T(1) - u) / du);
    }
    if (dh < T(0)) a = std::min(a, -tau * (x.h - nlp_.hMin) / dh);
    // h may at most halve per step: far from feasibility the linearized defects let the
    // time shrink to its bound, where the transcription has no feasible point left.
    if (dh < T(0)) a = std::min(a, T(-0.5) * x.h / dh);
    return a;
  }

  T fractionToBoundaryDual(const DubinsPoint<T>& x, T tau) const {
    T a = T(1);
    for (int k = 0; k <= n_; ++k) {
      if (dzl_[k] < T(0)) a = std::min(a, -tau * x.zl[k] / dzl_[k]);
      if (dzu_[k] < T(0)) a = std::min(a, -tau * x.zu[k] / dzu_[k]);
    }
    if (dzh_ < T(0)) a = std::min(a, -tau * x.zh / dzh_);
    return a;
  }

  void trial(const DubinsPoint<T>& x, const std::vector<Vector<T, 4>>& dw, T dh, T alpha) {
    for (int k = 0; k <= n_; ++k) wt_[k] = x.w[k] + alpha * dw[k];
    ht_ = x.h + alpha * dh;
  }

  /// Barrier objective phi_mu at (w, h); leaves theta = ||c||_1 in c1_ and the trial
  /// defects in socC_. Infinite outside the bounds.
  T barrierObjective(const std::vector<Vector<T, 4>>& w, T h, T mu) {
    T barrier = T(0), c1 = T(0);
    for (int k = 0; k <= n_; ++k) {
      const T u = w[k].template ve<3>();
      if (!(u > T(-1) && u < T(1))) return std::numeric_limits<T>::infinity();
      barrier -= std::log(u + T(1)) + std::log(T(1) - u);
    }
    if (!(h > nlp_.hMin)) return std::numeric_limits<T>::infinity();
    barrier -= std::log(h - nlp_.hMin);
    for (int j = 0; j < n_; ++j) {
      dubinsInterval(localVars(w[j], w[j + 1], intervalLength(j, h)), static_cast<const Vector<T, 3>*>(nullptr),
                     trialEv_);
      socC_[j] = trialEv_.c;
      for (int i = 0; i < 3; ++i) c1 += std::abs(trialEv_.c[i]);
    }
    c1_ = c1;
    return objectiveOf(w, h) + mu * barrier;
  }

  /// grad(phi_mu)^T d along the Newton step.
  T directionalDerivative(const DubinsPoint<T>& x, T mu) {
    const T gh = objectiveGradient(x);
    T g = (gh - mu / (x.h - nlp_.hMin)) * dh_;
    for (int k = 0; k <= n_; ++k) {
      const T u = x.w[k].template ve<3>();
      for (int i = 0; i < 4; ++i) g += gw_[k][i] * dw_[k][i];
      g += (-mu / (u + T(1)) + mu / (T(1) - u)) * dw_[k].template ve<3>();
    }
    return g;
  }

  /// Ipopt's second-order correction (one): c_soc = alpha c(x) + c(x + alpha d).
  template <typename Accept>
  bool secondOrderCorrection(DubinsPoint<T>& x, T mu, T alpha, T tau, const Accept& acceptable) {
    for (int k = 1; k <= n_; ++k)
      for (int i = 0; i < 3; ++i) rhs_[k](i, 0) = -(alpha * ev_[k - 1].c[i] + socC_[k - 1][i]);
    // Re-solve with the same factorization and the same dual right-hand side.
    solSave_.swap(sol_);
    T dh;
    if (!solveFactored(&dh)) {
      sol_.swap(solSave_);
      return false;
    }
    std::vector<Vector<T, 4>>& dws = socW_;
    for (int k = 0; k <= n_; ++k) {
      dws[k] = sol_[k].template col<0>().template segment<3, 4>();
      lamSoc_[k] = sol_[k].template col<0>().template segment<0, 3>();
    }
    const T a = fractionToBoundary(x, dws, dh, tau);
    trial(x, dws, dh, a);
    const T phi = barrierObjective(wt_, ht_, mu);
    if (acceptable(c1_, phi, alpha)) {
      // Take the corrected step as the step (primal and defect multipliers, scaled by a).
      for (int k = 0; k <= n_; ++k) {
        dw_[k] = a * dws[k];
        sol_[k].template col<0>().template segment<0, 3>() = a * lamSoc_[k];
      }
      dh_ = a * dh;
      return true;
    }
    sol_.swap(solSave_);  // dw_, dh_ and the multiplier step stay those of the Newton step
    return false;
  }

  void updateBoundMultipliers(DubinsPoint<T>& x, T alphaZ, T mu) {
    const T kSigma = T(1e10);
    auto clamp = [&](T z, T s) { return std::max(std::min(z, kSigma * mu / s), mu / (kSigma * s)); };
    for (int k = 0; k <= n_; ++k) {
      const T u = x.w[k].template ve<3>();
      x.zl[k] = clamp(x.zl[k] + alphaZ * dzl_[k], u + T(1));
      x.zu[k] = clamp(x.zu[k] + alphaZ * dzu_[k], T(1) - u);
    }
    x.zh = clamp(x.zh + alphaZ * dzh_, x.h - nlp_.hMin);
  }

  /// True when the gradient of ||c||^2 / 2 (J^T c) is tiny compared with ||c||.
  bool stationaryInfeasibility(const DubinsPoint<T>& x, T primal) {
    evaluate(x, false);
    T g = T(0);
    std::vector<Vector<T, 4>> gw(n_ + 1, Vector<T, 4>::zero());
    std::vector<Vector<T, 3>> c(n_);
    for (int j = 0; j < n_; ++j) c[j] = ev_[j].c;
    const T gh = addJacobianTransposeTimes(c.data(), gw);
    for (int k = 0; k <= n_; ++k)
      for (int i = 0; i < 4; ++i)
        if (!fixedVar(k, i)) g = std::max(g, std::abs(gw[k][i]));
    g = std::max(g, std::abs(gh));
    return g <= T(1e-6) * primal;
  }

  SolveOptions opt_;
  DubinsNlp<T> nlp_;
  int n_ = 0;
  const DubinsPoint<T>* cur_ = nullptr;
  std::vector<DubinsIntervalEval<T>> ev_;
  DubinsIntervalEval<T> trialEv_;
  std::vector<Block> D_, L_;
  std::vector<BVec> bcol_;
  std::vector<Lu<T, kB>> P_;
  std::vector<Matrix<T, kB, 2>> rhs_, sol_, solSave_;
  std::vector<Vector<T, 4>> dw_, wt_, gw_, socW_;
  std::vector<Vector<T, 3>> lamSoc_;
  std::vector<Vector<T, 3>> socC_;
  std::vector<T> dzl_, dzu_;
  T dcorner_ = T(0), rh_ = T(0), dh_ = T(0), ht_ = T(0), dzh_ = T(0), c1_ = T(0);
  bool factored_ = false;
  std::vector<std::pair<T, T>> filter_;  ///< (theta, phi) pairs of the filter line search
  T thetaMax_ = T(0), thetaMin_ = T(0);
};

}  // namespace gto
