/// @file
/// The Dubins interior-point solver as block-parallel phases: the one algorithm that the
/// CPU backends run through CpuBlockExec and the CUDA kernel runs with one thread block
/// per start (see colloc/block_exec.h and ../shared/DESIGN.md).
///
/// The NLP (normalized units: speed 1, turning radius 1, start at the origin):
///   min  f = N h  (path length)  or  sum_j |p_{j+1} - p_j|  (chord length)
///   s.t. c_j(w_j, w_{j+1}, h) = 0, j = 0..N-1        (midpoint defects, dubins_interval.h)
///        -1 <= u_j <= 1, j = 0..N                     (turn rate at every knot; u is linear
///                                                      in between, so bounded everywhere)
///        h >= h_min,  (x, y, theta) at knots 0 and N fixed to start and goal.
/// The method follows Waechter & Biegler's Ipopt (Math. Prog. 106, 2006): log barrier on
/// the bounds, primal-dual bound multipliers, Fiacco-McCormick barrier updates, fraction
/// to the boundary, exact Hessians, a filter line search with a second-order correction.
/// Instead of inertia from a symmetric indefinite factorization, the Hessian
/// regularization is driven by the inertia-free curvature test of Chiang & Zavala
/// (Comput. Optim. Appl. 2016): d^T (W + Sigma + delta I) d >= kappa d^T d, evaluated
/// from the solution and the right-hand side (d^T W d = d^T r_d - lambda^T (r_c + dc lambda)),
/// so no copy of the matrix survives the factorization.
///
/// The KKT matrix is ordered knot by knot, block k = (lambda_{k-1}, x_k, y_k, theta_k, u_k),
/// block tridiagonal (7 x 7 blocks) with a border for h. It is factored by block cyclic
/// reduction (Heller, SIAM J. Numer. Anal. 13, 1976): at stride s every block k = s, 3s, ...
/// is eliminated at once, log2(N) levels, each spread over the block's threads by
/// (block, column); each eliminated block keeps its LU and couplings so that later
/// right-hand sides (the second-order correction) reuse the factorization. The border is a
/// second right-hand side and a 1 x 1 Schur complement. Fixed variables keep their place
/// (identity rows), so every block has the same shape. A block's multipliers couple only
/// with its own knot (defect j links lambda_j to w_j and w_{j+1}), so every coupling with
/// the left neighbour has zero multiplier columns, and stays so through the reduction (a
/// new coupling L_e P_o^-1 L_o inherits L_o's zero columns): only its 7 x 4 part is stored
/// and multiplied, which halves the factorization's work and shrinks the workspace.
/// Each eliminated block o also gets (P_o^-1)_SS (4 x 4, S its knot rows) and P_o^-1 Lc_o
/// (7 x 4) once, in 8 solves spread over the threads, after which every update of its kept
/// neighbours is a small product: 8 solves per eliminated block instead of 15 per kept one.
///
/// Every loop over knots or intervals is an Exec phase; every scalar decision comes from an
/// Exec reduction, so all threads take the same branches (block-uniform control flow).
#pragma once

#include <cstddef>
#include <cstdint>
#include <type_traits>

#include "gto/colloc/block_exec.h"
#include "gto/colloc/dubins_interval.h"
#include "gto/colloc/edge.h"
#include "gto/config.h"
#include "gto/linalg/core.h"
#include "gto/linalg/lu.h"

namespace gto {

/// KKT block size: three multipliers and four knot variables.
constexpr int kDubinsKktBlock = 7;
/// Columns of a coupling block that can be nonzero: the left neighbour's knot variables.
constexpr int kDubinsCouplingCols = 4;
/// Widest reduction of the solver (scalars per thread in the reduction workspace).
constexpr int kDubinsReduceWidth = 5;
/// Largest filter the line search keeps (the oldest entry goes when it is full).
constexpr int kDubinsFilterCap = 64;

/// Scalars of reduction workspace a block of threads needs: one group of kDubinsReduceWidth a
/// warp for the kernel's fold across warps, none for one warp (CpuBlockExec keeps its own).
GTO_HD_INLINE constexpr int dubinsPartialScalars(int threads) {
  return threads > 32 ? (threads + 31) / 32 * kDubinsReduceWidth : 0;
}

/// The last position of the cyclic reduction over N + 1 blocks: N rounded up to a multiple of
/// 16, where the goal block sits (see dubinsReductionPad).
GTO_HD_INLINE constexpr int dubinsReductionPositions(int n) { return (n + 15) & ~15; }
/// Identity blocks the cyclic reduction puts before block 0, so that the goal block N sits at
/// a multiple of 16 and is eliminated at the fifth level or later. Its multipliers (the last
/// interval's defects) meet only u_N inside it, so on its own it is singular, and after only
/// its neighbour's elimination (a rank-one update: the null space of that knot's defect
/// Jacobian) it still is. Eliminated at the first level it had an exact zero pivot (then the
/// solver regularized the multipliers, which float could not resolve); at the second, a pivot
/// at rounding level that passed as regular and made the step garbage (N = 2 mod 4: almost
/// every edge failed, in double too); later, it is the worse conditioned the fewer knots it
/// has absorbed (float, warm start, 40 to 80 edges: N = 124 failed 47 of 60 at a multiple of
/// 4, 1 at 8; N = 200 17 of 50 at 8, 3 at 16; 32 gained little more). The identity blocks couple
/// with nothing; N = 32 and other multiples of 16 get none.
GTO_HD_INLINE constexpr int dubinsReductionPad(int n) { return dubinsReductionPositions(n) - n; }

/// Why a phased solve stopped without converging (the host turns it into a message).
enum class DubinsFailure : std::uint8_t {
  kNone = 0,              ///< converged or hit the iteration limit
  kNonFinite,             ///< an iterate was not finite
  kRegularization,        ///< the KKT system could not be regularized
  kLineSearch,            ///< the line search failed
  kStationaryInfeasible,  ///< the line search failed at a stationary point of the violation
};

/// One start of one edge as the phased solver sees it (normalized units).
template <typename T>
struct DubinsBlockProblem {
  int n = 0;                      ///< intervals N
  Vector<T, 3> start;             ///< start pose
  Vector<T, 3> goal;              ///< goal pose, heading on the branch to reach
  T hMin = T(0);                  ///< lower bound of the interval length
  CostKind cost = CostKind::kPathLength;  ///< objective
  const T* scale = nullptr;       ///< interval j lasts scale[j] * h (sum n); null: uniform
  T mu0 = T(0.1);                 ///< initial barrier parameter
  /// A guess near the optimum: bound multipliers start at mu0 / slack, not 1, and the controls
  /// are pushed less far inside their bounds (dubinsBoundPush).
  bool centralStart = false;
};

/// Dual residual accepted, as a multiple of dualTol, where the line search can make no
/// progress (Ipopt checks no unscaled dual residual at its acceptable level). At N = 200 in
/// float, 20 of 200 warm starts stalled with dual residuals of 1e-4 to 3e-3 (dualTol: 1e-4),
/// primal ones of 2e-7 to 2e-5 and costs within 2e-6 to 6e-4 of double's optimum, as close as
/// the float solves that converge (mean 1.1e-4, largest 5e-4).
constexpr double kDubinsAcceptDualFactor = 100.0;

/// Heading defect (normalized) that the bound push of a start on the central path may make in
/// an interval of an arc: the push is this over h, within [1e-3, 1e-2], so push * h (times the
/// interval's scale on a graded mesh) stays at this. Ipopt's 1e-2 pushes an arc's u off its
/// bound by a defect of 1e-2 h in every interval, and the first Newton steps crawl (fraction
/// to the boundary) while they undo it: on bench_trajopt's pairs in float, mean Newton
/// iterations 5.7 -> 4.5 at N = 32 and 7.9 -> 6.9 at N = 200 (with dubinsWarmStartKnot's
/// cell-averaged turn rates). A push of 1e-3 at N = 200 (h about 0.05) cost float 0.4% of its
/// edges, so the push grows where h is small.
constexpr double kDubinsCentralPushDefect = 3e-4;

/// How far inside |u| <= 1 a start's controls are put: Ipopt's bound_push (1e-2), or for a
/// start on the central path (a guess near the optimum, whose arcs sit on the bounds)
/// kDubinsCentralPushDefect / h within [1e-3, 1e-2]; h is the start's interval length.
template <typename T>
GTO_HD_INLINE T dubinsBoundPush(bool centralStart, T h) {
  return centralStart ? gto::min(T(1e-2), gto::max(T(1e-3), T(kDubinsCentralPushDefect) / h)) : T(1e-2);
}

/// The interval length a solve starts from: h0, raised to at least hMin + 1e-2 max(1, hMin)
/// (Ipopt's bound_push for h >= hMin); NaN is raised too.
template <typename T>
GTO_HD_INLINE T dubinsStartH(T h0, T hMin) {
  const T hPush = T(1e-2) * gto::max(T(1), hMin);
  return h0 >= hMin + hPush ? h0 : hMin + hPush;
}

/// Stopping rules of the phased solver, in the solver's arithmetic.
template <typename T>
struct DubinsBlockOptions {
  T tol = T(1e-8);        ///< overall (scaled) optimality error
  T primalTol = T(1e-9);  ///< max |defect|
  T dualTol = T(1e-6);    ///< max |gradient of the Lagrangian|
  T complTol = T(1e-6);   ///< max |complementarity|
  /// max |gradient of the Lagrangian| where the line search stalls (kDubinsAcceptDualFactor
  /// dualTol; a field, not a product in the kernel: the product moved float's registers)
  T acceptDualTol = T(1e-4);
  int maxIterations = 200;        ///< Newton iterations
  int filterCap = kDubinsFilterCap;  ///< filter entries kept (1 .. kDubinsFilterCap)
};

/// Options for precision T from SolveOptions (floats: tolerances clamped to kFloatTolFloor).
template <typename T>
DubinsBlockOptions<T> dubinsBlockOptions(const SolveOptions& opt) {
  const double floor = sizeof(T) == sizeof(float) ? kFloatTolFloor : 0.0;
  auto clampTol = [&](double t) { return T(t > floor ? t : floor); };
  DubinsBlockOptions<T> o;
  o.tol = clampTol(opt.tol);
  o.primalTol = clampTol(opt.primalTol);
  o.dualTol = clampTol(opt.dualTol);
  o.complTol = clampTol(opt.complTol);
  o.acceptDualTol = T(kDubinsAcceptDualFactor) * o.dualTol;
  o.maxIterations = opt.maxIterations;
  o.filterCap = opt.maxIterations < kDubinsFilterCap ? (opt.maxIterations > 0 ? opt.maxIterations : 1)
                                                     : kDubinsFilterCap;
  return o;
}

/// What one phased solve reports; the final point stays in the workspace (w, lam, zl, zu).
template <typename T>
struct DubinsBlockResult {
  EdgeStatus status = EdgeStatus::kNotSolved;  ///< why it stopped
  DubinsFailure failure = DubinsFailure::kNone;  ///< detail of a failure
  int iterations = 0;   ///< Newton iterations
  T objective = T(0);   ///< f at the end
  T primalInf = T(0);   ///< max |c| at the end
  T dualInf = T(0);     ///< max |grad L| at the end
  T complInf = T(0);    ///< max |complementarity| at the end (mu = 0)
  T h = T(0);           ///< final interval length
  T zh = T(0);          ///< final multiplier of h >= hMin
};

/// A symmetric 4 x 4 matrix by its upper triangle, row by row (10 entries).
template <typename T>
struct DubinsSym4 {
  T v[10];  ///< (0,0) (0,1) (0,2) (0,3) (1,1) (1,2) (1,3) (2,2) (2,3) (3,3)

  /// Index of entry (r, c), r <= c, in v (resolved at compile time in unrolled loops).
  GTO_HD_INLINE static constexpr int index(int r, int c) { return r * 4 - r * (r - 1) / 2 + (c - r); }
  /// Entry (r, c) of the matrix, either triangle.
  GTO_HD_INLINE T at(int r, int c) const { return r <= c ? v[index(r, c)] : v[index(c, r)]; }
  /// The upper triangle of the 4 x 4 block of m at (R0, R0); the block is symmetric.
  template <int R0, int M>
  GTO_HD_INLINE static DubinsSym4 upperOf(const Matrix<T, M, M>& m) {
    DubinsSym4 s;
    GTO_UNROLL
    for (int r = 0; r < 4; ++r) {
      GTO_UNROLL
      for (int c = r; c < 4; ++c) s.v[index(r, c)] = m(R0 + r, R0 + c);
    }
    return s;
  }
};

/// What KKT block k takes from the Hessian of lambda^T c + f at the iterate for its
/// assembly only, summed over its two intervals (k - 1 and k) in the order the assembly of
/// the whole parts did: the knot block d2/dw_k^2 and the coupling d2/dw_k dw_{k-1}. (The
/// border d2/dw_k dh, which the solves read after the factorization, is kept beside it in
/// DubinsKnotHessKept, or apart in DubinsBlockWork::hb.)
template <typename T>
struct DubinsKnotHess {
  DubinsSym4<T> s;   ///< d2/dw_k^2 (interval k - 1's part, then interval k's)
  Matrix<T, 4, 4> c;  ///< d2/dw_k dw_{k-1} (interval k - 1): L_k's knot rows
};

/// DubinsKnotHess with the border d2/dw_k dh beside it, for the plain layout, which keeps
/// all three (see DubinsBlockWork::kCompact). Its own struct, not a derived one, so that its
/// members keep the order they had before the compact layout: double's kernel, at its register
/// limit, is the same code as before.
template <typename T>
struct DubinsKnotHessKept {
  DubinsSym4<T> s;    ///< d2/dw_k^2 (interval k - 1's part, then interval k's)
  Vector<T, 4> hb;    ///< d2/dw_k dh, likewise
  Matrix<T, 4, 4> c;  ///< d2/dw_k dw_{k-1} (interval k - 1): L_k's knot rows
};

/// Interval j's share of knot j + 1's DubinsKnotHess and hb, kept between the interval phase
/// and the knot phase of evaluate() (in the bytes of P, which are dead then).
template <typename T>
struct DubinsHessTail {
  DubinsSym4<T> s;  ///< d2/dw_{j+1}^2 of interval j
  Vector<T, 4> hb;  ///< d2/dw_{j+1} dh of interval j
};

/// What the cyclic reduction keeps of an eliminated block o for its level's kept-block
/// updates, so that those are small products instead of one or two 7 x 7 LU solves each:
/// g = (P_o^-1)_SS, the knot rows and columns of the inverse, and b = P_o^-1 Lc_o.
template <typename T>
struct DubinsElimScratch {
  Matrix<T, kDubinsCouplingCols, kDubinsCouplingCols> g;  ///< (P_o^-1)_SS
  Matrix<T, kDubinsKktBlock, kDubinsCouplingCols> b;      ///< P_o^-1 times o's left coupling
};

/// The solver's block-shared workspace: arrays in one buffer (shared memory on the GPU).
/// Knot arrays have n + 1 entries, interval arrays n, KKT arrays n + 1 (one per block).
template <typename T>
struct DubinsBlockWork {
  using Block = Matrix<T, kDubinsKktBlock, kDubinsKktBlock>;  ///< KKT block
  using BVec = Vector<T, kDubinsKktBlock>;                     ///< KKT block of a vector
  /// Coupling block: the columns of the left neighbour's knot variables (the others are 0).
  using Coupling = Matrix<T, kDubinsKktBlock, kDubinsCouplingCols>;
  /// Factor of a diagonal block: compact, 1 / u_kk on U's diagonal (the solves need no more).
  using Factor = Lu<T, kDubinsKktBlock, LuStorage::kCompact>;

  Vector<T, 4>* w = nullptr;     ///< knots (x, y, theta, u): the iterate; input and output
  Vector<T, 4>* wt = nullptr;    ///< trial knots
  Vector<T, 4>* dw = nullptr;    ///< Newton step of the knots
  Vector<T, 4>* socW = nullptr;  ///< corrected step of the knots
  Vector<T, 4>* gw = nullptr;    ///< gradient of the Lagrangian (no bound terms) per knot
  T* zl = nullptr;               ///< multipliers of u >= -1
  T* zu = nullptr;               ///< multipliers of u <= 1
  T* dzl = nullptr;              ///< their steps
  T* dzu = nullptr;              ///< their steps
  Vector<T, 3>* lam = nullptr;     ///< defect multipliers (interval j)
  Vector<T, 3>* dl = nullptr;      ///< their Newton step
  Vector<T, 3>* lamSoc = nullptr;  ///< their corrected step
  Vector<T, 3>* c = nullptr;       ///< defects at the iterate
  Vector<T, 3>* socC = nullptr;    ///< defects at the last trial point
  DubinsJacobianVarying<T>* jac = nullptr;  ///< defect Jacobians at the iterate (point-dependent entries)
  /// Float's compact layout: hk over the arrays that are dead from evaluate() to assemble(),
  /// the Hessian tails in P's bytes, reduction workspace only for the kernel's warps. It
  /// saves an eighth (3,664 B at N = 32: 24,240 B instead of 27,904), a block more per SM
  /// where shared memory is the bound on an H100: N = 37 to 57, 65 to 73, 83 to 96, 129 to
  /// 144, ... (N = 37: 6 instead of 5); at N = 32 registers keep one-warp blocks at 8.
  /// Double keeps the plain layout: its kernel is at 254 registers, and each of these changes
  /// alone takes it into a 56-byte stack frame (ptxas, sm_90; they change how the arrays'
  /// offsets are computed, and hk's needs a second evaluate() in the regularization loop),
  /// for no block more per SM (4 at N = 32 either way).
  static constexpr bool kCompact = kIsSingle<T>;
  /// What hk holds: the assembly's parts; in the plain layout, the border too.
  using KnotHess = std::conditional_t<kCompact, DubinsKnotHess<T>, DubinsKnotHessKept<T>>;
  /// d2/dw_k dh of lambda^T c + f at the iterate, per KKT block, in the compact layout (the
  /// solves read it after the factorization, so it is kept apart from hk); else in hk.
  Vector<T, 4>* hb = nullptr;
  /// The rest of the Hessian at the iterate, per KKT block, for assemble(). In the compact
  /// layout, it shares its bytes with the arrays that are dead from evaluate() to assemble()
  /// (wt, dw, ... as elim does), so factor() and the step overwrite it, and a second assembly
  /// at the same iterate (a larger regularization) evaluates it again.
  KnotHess* hk = nullptr;
  /// Coupling of block k with its left neighbour's w (reduced in place). L, U, P and r are
  /// indexed by the reduction's position, k + dubinsReductionPad(n): the identity blocks first.
  Coupling* L = nullptr;
  Coupling* U = nullptr;  ///< block k's right neighbour's L (its transpose couples them), kept at elimination
  /// Diagonal block k: assembled into P[k + pad].storage(), reduced there while block k is
  /// kept, factored in place when it is eliminated.
  /// The border column (the h entries) and the assembled right-hand side are not kept:
  /// borderColumn() and rhsColumn() rebuild them from jac, hb, gw, c and the bounds.
  Factor* P = nullptr;
  Matrix<T, kDubinsKktBlock, 2>* r = nullptr;  ///< right-hand sides, solved in place
  T* partial = nullptr;  ///< reduction workspace: dubinsPartialScalars(threads), plain layout threads * W
  T* filter = nullptr;   ///< filter pairs (theta, phi), filterCap of them
  /// elimCount(n) entries (the odd blocks of the first level), used only inside factor().
  /// They share their bytes with wt, dw, socW, dzl, dzu, dl, lamSoc and socC, which are
  /// written after factor() (by solveStep, boundSteps, trial, the correction) before they
  /// are read (and with hk, see kCompact), so the reduction costs no shared memory of its own.
  DubinsElimScratch<T>* elim = nullptr;
  /// n entries, used only inside evaluate() with the Hessian: in the compact layout in the
  /// bytes of P (which the next assemble() writes anew), else over the dead arrays as elim.
  DubinsHessTail<T>* tail = nullptr;

  /// Entries of elim: the most blocks one level eliminates (the identity blocks included).
  GTO_HD_INLINE static int elimCount(int n) { return (n + dubinsReductionPad(n) + 1) / 2; }

  /// Lays the arrays out from base (null: only sizes) and returns the bytes they take.
  GTO_HD static std::size_t layout(void* base, int n, int threads, int filterCap, DubinsBlockWork* out) {
    std::size_t off = 0;
    char* b = static_cast<char*>(base);
    auto take = [&](auto*& ptr, std::size_t count) {
      using P = std::remove_reference_t<decltype(*ptr)>;
      off = (off + 15) / 16 * 16;
      ptr = b != nullptr ? reinterpret_cast<P*>(b + off) : nullptr;
      off += count * sizeof(P);
    };
    DubinsBlockWork w;
    const std::size_t k = std::size_t(n) + 1, j = std::size_t(n);
    // L, U, P and r start with the reduction's identity blocks (block k is entry k + pad).
    const int pad = dubinsReductionPad(n);
    take(w.L, k + pad);
    take(w.U, k + pad);
    take(w.P, k + pad);
    if constexpr (kCompact) {
      // The Hessian tails in P's bytes: a factor is larger than a tail, and P has more entries.
      static_assert(sizeof(Factor) >= sizeof(DubinsHessTail<T>), "the Hessian tails must fit in P");
      w.tail = b != nullptr ? reinterpret_cast<DubinsHessTail<T>*>(w.P) : nullptr;
    }
    take(w.r, k + pad);
    take(w.jac, j);
    if constexpr (kCompact)
      take(w.hb, k);
    else
      take(w.hk, k);
    take(w.w, k);
    take(w.gw, k);
    take(w.zl, k);
    take(w.zu, k);
    take(w.lam, j);
    take(w.c, j);
    // The arrays that are dead from evaluate() through factor(), then the elimination scratch
    // and the assembly's Hessian parts (compact) or the tails (plain) over them.
    off = (off + 15) / 16 * 16;
    const std::size_t dead = off;
    take(w.wt, k);
    take(w.dw, k);
    take(w.socW, k);
    take(w.dzl, k);
    take(w.dzu, k);
    take(w.dl, j);
    take(w.lamSoc, j);
    take(w.socC, j);
    const std::size_t deadEnd = off;
    std::size_t end = deadEnd;
    off = dead;
    take(w.elim, std::size_t(elimCount(n)));
    end = off > end ? off : end;
    off = dead;
    if constexpr (kCompact)
      take(w.hk, k);
    else
      take(w.tail, j);
    off = off > end ? off : end;
    if constexpr (kCompact)
      take(w.partial, std::size_t(dubinsPartialScalars(threads)));
    else
      take(w.partial, std::size_t(threads) * kDubinsReduceWidth);
    take(w.filter, 2 * std::size_t(filterCap));
    if (out != nullptr) *out = w;
    return (off + 15) / 16 * 16;
  }
};

/// Threads per block the kernel uses for N intervals; the CPU runner orders its
/// reductions by the same count, so both run one algorithm.
GTO_HD_INLINE int dubinsBlockThreads(int n) {
  const int half = (n + 2) / 2;  // ceil((n + 1) / 2): two knots per thread
  const int t = (half + 31) / 32 * 32;
  return t < 32 ? 32 : (t > 256 ? 256 : t);
}

/// What the solver keeps of the last barrier objective so that the next iteration need not
/// evaluate it again at the accepted point (Keep false: nothing, and no bytes).
template <typename T, bool Keep>
struct DubinsPhiKeep {};
/// The kept parts: phi_mu = f + mu * barrier at a point inside the bounds.
template <typename T>
struct DubinsPhiKeep<T, true> {
  T phiF_ = T(0);         ///< cost at the point of the last barrierObjective()
  T phiBarrier_ = T(0);   ///< its barrier sum (the log terms, h's included)
  bool phiInside_ = false;  ///< whether it was inside the bounds
  bool phiKept_ = false;    ///< whether that point is the iterate
};

/// Test access to a solver's phases (defined by the tests only).
template <typename Solver>
struct DubinsBlockSolverProbe;

/// The phased interior-point solver of one start; every thread of a block holds one of
/// these (identical scalars), and all call solve() together. Float keeps the accepted point's
/// barrier objective (0.9 of a reduction an iteration); double does not: three more live
/// values take its kernel past 255 registers into a stack frame.
template <typename T, typename Exec>
class DubinsBlockSolver : private DubinsPhiKeep<T, kIsSingle<T>> {
  static constexpr bool kKeepPhi = kIsSingle<T>;
  friend struct DubinsBlockSolverProbe<DubinsBlockSolver>;

 public:
  using Work = DubinsBlockWork<T>;       ///< workspace type
  using Block = typename Work::Block;    ///< KKT block
  using BVec = typename Work::BVec;      ///< KKT block of a vector
  using Coupling = typename Work::Coupling;  ///< coupling block (7 x 4)
  using Factor = typename Work::Factor;      ///< factor of a diagonal block
  static constexpr int kB = kDubinsKktBlock;  ///< block size
  static constexpr int kC = kDubinsCouplingCols;  ///< coupling columns (offset kB - kC in the block)

  /// Binds the solver to its block's executor, problem, options and workspace.
  GTO_HD DubinsBlockSolver(const Exec& ex, const DubinsBlockProblem<T>& prob, const DubinsBlockOptions<T>& opt,
                           const Work& wk)
      : ex_(ex), prob_(prob), opt_(opt), wk_(wk), n_(prob.n) {}

  /// Solves from the primal guess in wk.w and h0; the last iterate stays in the workspace.
  GTO_HD_INLINE DubinsBlockResult<T> solve(T h0) {
    DubinsBlockResult<T> rep;
    h_ = h0;
    initialize();
    T mu = prob_.mu0;
    fc_ = 0;
    T deltaLast = T(0);  // last nonzero Hessian regularization
    bool stalled = false;  // the last line search cut its step to under 1/16
    const T kappaEps = T(10);
    const T muMin = opt_.tol / T(10);
    for (int iter = 0;; ++iter) {
      h88_ = evaluate(wk_.w, true);
      gh_ = gradient(wk_.lam, true);
      const Errors e0 = errors(T(0));
      rep.iterations = iter;
      rep.objective = objectiveOf(wk_.w, h_);
      rep.primalInf = e0.primal;
      rep.dualInf = e0.dual;
      rep.complInf = e0.comp;
      rep.h = h_;
      rep.zh = zh_;
      if (!finite(rep.objective) || !finite(rep.primalInf) || !finite(rep.dualInf)) {
        rep.status = EdgeStatus::kNumericalFailure;
        rep.failure = DubinsFailure::kNonFinite;
        return rep;
      }
      if (e0.overall <= opt_.tol && e0.primal <= opt_.primalTol && e0.dual <= opt_.dualTol &&
          e0.comp <= opt_.complTol) {
        rep.status = EdgeStatus::kConverged;
        return rep;
      }
      // Stalled at the last barrier parameter: the last step was cut to under 1/16 of the
      // largest, and the iterate is at the acceptable level (as where the line search fails,
      // below). In float the dual residual has a rounding floor above dualTol on some edges
      // (4e-4 against 1e-4), and the steps from there only move within it: one such edge of a
      // 1,000-edge batch took 8 more iterations, most of them long line searches, at the same
      // cost, and held up its whole batch (docs/benchmarks.md, nineteenth session).
      if (stalled && mu <= muMin && acceptableLevel(e0)) {
        rep.status = EdgeStatus::kConverged;
        return rep;
      }
      if (iter >= opt_.maxIterations) {
        rep.status = EdgeStatus::kMaxIterations;
        return rep;
      }
      // Barrier update (possibly several in a row, as Ipopt does).
      for (;;) {
        const Errors em = errors(mu);
        if (em.overall > kappaEps * mu || mu <= muMin) break;
        mu = nextBarrierProblem(mu, muMin);
      }
      // Newton step with inertia-free regularization.
      T deltaW = T(0), deltaC = T(0);
      bool ok = false;
      for (int attempt = 0; attempt < 60; ++attempt) {
        assembleAttempt(attempt, mu, deltaW, deltaC);
        const bool factored = factor();
        if (factored && solveStep(wk_.dw, wk_.dl, mu, false) && curvatureOk(deltaC)) {
          ok = true;
          break;
        }
        if (!factored && deltaC == T(0)) deltaC = T(1e-8) * gto::sqrt(gto::sqrt(mu));
        if (deltaW == T(0))
          deltaW = deltaLast == T(0) ? T(1e-4) : gto::max(T(1e-20), deltaLast / T(3));
        else
          deltaW *= deltaLast == T(0) ? T(100) : T(8);
        if (deltaW > T(1e20)) break;
      }
      if (!ok) {
        rep.status = EdgeStatus::kNumericalFailure;
        rep.failure = DubinsFailure::kRegularization;
        return rep;
      }
      if (deltaW > T(0)) deltaLast = deltaW;
      boundSteps(mu);
      const T tau = gto::max(T(0.99), T(1) - mu);
      const T alphaMax = fractionToBoundary(wk_.dw, dh_, tau);
      T alphaZ = fractionToBoundaryDual(tau);
      // Double calls barrierObjective() directly: through the wrapper, ptxas gives its kernel
      // a 16-byte stack frame at 255 registers.
      T phi0;
      if constexpr (kKeepPhi)
        phi0 = iterateBarrierObjective(mu);
      else
        phi0 = barrierObjective(wk_.w, h_, mu);
      const T theta0 = c1_;
      if (iter == 0) {
        thetaMax_ = T(1e4) * gto::max(T(1), theta0);
        thetaMin_ = T(1e-4) * gto::max(T(1), theta0);
      }
      const T dirDeriv = directionalDerivative(mu);
      // Filter line search (Waechter & Biegler, section 2.3): a trial point is acceptable
      // if the filter does not dominate it and it improves feasibility or the barrier
      // objective enough; near feasibility, with a descent direction, Armijo decides.
      LineSearch ls{theta0, phi0, dirDeriv, false};
      T alpha = alphaMax;
      bool accepted = false;
      for (int lsIt = 0; lsIt < 50 && alpha > T(1e-14); ++lsIt) {
        trial(wk_.dw, dh_, alpha);
        const T phi = barrierObjective(wk_.wt, ht_, mu);
        if (acceptable(ls, c1_, phi, alpha)) {
          accepted = true;
          break;
        }
        if (lsIt == 0 && finite(phi) && c1_ >= theta0) {
          // Second-order correction: re-solve with the defects at the trial point.
          if (secondOrderCorrection(mu, alpha, tau, ls)) {
            accepted = true;
            alpha = T(1);  // the corrected step replaces the direction
            boundSteps(mu);
            alphaZ = fractionToBoundaryDual(tau);
            break;
          }
        }
        alpha *= T(0.5);
      }
      stalled = accepted && alpha < T(0.0625) * alphaMax;
      if (accepted && !ls.fType) addToFilter((T(1) - T(1e-5)) * theta0, phi0 - T(1e-5) * theta0);
      if (!accepted) {
        // Ipopt's "solved to acceptable level": no trial point is accepted, but the iterate
        // meets the primal and complementarity tolerances, its dual residual acceptDualTol
        // (kDubinsAcceptDualFactor dualTol) and its overall error is within kAcceptFactor of tol.
        // Seen at N = 200 in double: the step is ~1e-11 relative, the dual residual stalls at
        // ~1e-7 from rounding, and the cost is the multi-start optimum to 1e-15. In float it
        // stalls at 1e-4 to 3e-3 (Ipopt checks no unscaled dual residual at that level).
        if (acceptableLevel(e0)) {
          rep.status = EdgeStatus::kConverged;
          return rep;
        }
        if (e0.primal > opt_.primalTol && stationaryInfeasibility(e0.primal)) {
          rep.status = EdgeStatus::kLocallyInfeasible;
          rep.failure = DubinsFailure::kStationaryInfeasible;
          return rep;
        }
        // Above the last barrier parameter, the barrier problem is solved as far as the
        // arithmetic allows: its error stays above kappaEps mu, so mu would never move, and
        // no step improves it. The next barrier problem (as Ipopt's monotone update, from the
        // same point, its filter empty) has steps that do. In float at N = 1024, 200 of 3,000
        // edges ended here at iteration 4 to 12 with defects of 1e-6 (complementarity 1e-4:
        // mu not yet reduced; dual residual 1e-3 to 6e-2).
        if (mu > muMin) {
          mu = nextBarrierProblem(mu, muMin);
          // The last barrier objective was a rejected trial point's: phi0 and theta0 are the
          // iterate's again. (The kept parts do not depend on mu: the update above keeps them.)
          if constexpr (kKeepPhi) this->phiKept_ = false;
          continue;
        }
        rep.status = EdgeStatus::kNumericalFailure;
        rep.failure = DubinsFailure::kLineSearch;
        return rep;
      }
      acceptStep(alpha, alphaZ, mu);
      // The last barrierObjective() was at the accepted point: the next phi0 and theta0.
      if constexpr (kKeepPhi) this->phiKept_ = true;
    }
  }

 private:
  struct Errors {
    T overall, primal, dual, comp;
  };

  /// The barrier parameter after mu (Ipopt's monotone update: max(muMin, min(kappa_mu mu,
  /// mu^1.5)), kappa_mu = 0.2); empties the filter, as a new barrier problem starts with none.
  GTO_HD_INLINE T nextBarrierProblem(T mu, T muMin) {
    fc_ = 0;
    return gto::max(muMin, gto::min(T(0.2) * mu, mu * gto::sqrt(mu)));
  }
  struct LineSearch {
    T theta0, phi0, dirDeriv;
    bool fType;
  };

  /// Overall error accepted, as a multiple of tol, where the line search can make no progress
  /// (Ipopt: acceptable_tol 1e-6 against tol 1e-8).
  static constexpr T kAcceptFactor = T(1000);

  /// Ipopt's acceptable level: the primal and complementarity tolerances, the dual residual
  /// within acceptDualTol and the overall error within kAcceptFactor tol.
  GTO_HD_INLINE bool acceptableLevel(const Errors& e) const {
    return e.primal <= opt_.primalTol && e.dual <= opt_.acceptDualTol && e.comp <= opt_.complTol &&
           e.overall <= kAcceptFactor * opt_.tol;
  }

  GTO_HD_INLINE static bool finite(T v) { return v - v == T(0); }
  GTO_HD_INLINE bool fixedVar(int k, int i) const { return i < 3 && (k == 0 || k == n_); }
  /// Identity blocks before block 0 in the cyclic reduction (block k is entry k + pad() of L,
  /// U, P and r). Computed, not kept: a member holds a register through the whole solve.
  GTO_HD_INLINE int pad() const { return dubinsReductionPad(n_); }
  /// The last position of the cyclic reduction, N + pad(): called where it is needed rather
  /// than held (in the kernel, one more value live through factor() spilled the double one).
  GTO_HD_INLINE int positions() const { return dubinsReductionPositions(n_); }
  /// Block k's d2/dw_k dh (see DubinsBlockWork::hb).
  GTO_HD_INLINE Vector<T, 4>& hbAt(int k) const {
    if constexpr (Work::kCompact)
      return wk_.hb[k];
    else
      return wk_.hk[k].hb;
  }
  GTO_HD_INLINE T scaleOf(int j) const { return prob_.scale != nullptr ? prob_.scale[j] : T(1); }
  GTO_HD_INLINE bool chord() const { return prob_.cost == CostKind::kChordLength; }

  GTO_HD_INLINE static Vector<T, kDubinsLocalVars> localVars(const Vector<T, 4>& a, const Vector<T, 4>& b, T h) {
    Vector<T, kDubinsLocalVars> z;
    z.template segment<0, 4>() = a;
    z.template segment<4, 4>() = b;
    z.template ve<8>() = h;
    return z;
  }

  template <int W, typename Item>
  GTO_HD_INLINE Vector<T, W> sum(int count, Item&& item GTO_PHASE_SITE_PARAM) const {
    return ex_.reduce(
        count, Vector<T, W>::zero(), wk_.partial, item,
        [](Vector<T, W>& a, const Vector<T, W>& v) {
          GTO_UNROLL
          for (int i = 0; i < W; ++i) a[i] += v[i];
        } GTO_PHASE_SITE_ARG);
  }
  template <typename Item>
  GTO_HD_INLINE T maxOf(int count, Item&& item GTO_PHASE_SITE_PARAM) const {
    return ex_.reduce(
        count, Vector<T, 1>(T(0)), wk_.partial, item,
        [](Vector<T, 1>& a, const Vector<T, 1>& v) { a[0] = gto::max(a[0], v[0]); } GTO_PHASE_SITE_ARG)[0];
  }
  template <typename Item>
  GTO_HD_INLINE T minOf(int count, T init, Item&& item GTO_PHASE_SITE_PARAM) const {
    return ex_.reduce(
        count, Vector<T, 1>(init), wk_.partial, item,
        [](Vector<T, 1>& a, const Vector<T, 1>& v) { a[0] = gto::min(a[0], v[0]); } GTO_PHASE_SITE_ARG)[0];
  }

  GTO_HD void initialize() {
    const Vector<T, 3> start = prob_.start, goal = prob_.goal;
    const int n = n_;
    h_ = dubinsStartH(h_, prob_.hMin);
    const bool central = prob_.centralStart;
    // Push controls strictly inside their bounds, by dubinsBoundPush of the h the solve starts
    // from (a warm start's h0 needs no push: the same push as from h0).
    const T uMax = T(1) - dubinsBoundPush(central, h_);
    ex_.forEach(n + 1, [&](int k) {
      Vector<T, 4>& wk = wk_.w[k];
      if (k == 0) wk.template segment<0, 3>() = start;
      if (k == n) wk.template segment<0, 3>() = goal;
      T& u = wk.template ve<3>();
      u = finite(u) ? gto::min(uMax, gto::max(-uMax, u)) : T(0);
      // On the central path (z s = mu0) or at 1; the slacks are at least 1e-3 (pushed above).
      wk_.zl[k] = central ? prob_.mu0 / (u + T(1)) : T(1);
      wk_.zu[k] = central ? prob_.mu0 / (T(1) - u) : T(1);
      if (k < n) wk_.lam[k] = Vector<T, 3>::zero();
    });
    zh_ = central ? prob_.mu0 / (h_ - prob_.hMin) : T(1);
    // Least-squares multipliers (Ipopt's default): solve [I J^T; J 0] [d; lam] = [-(g - z); 0].
    evaluate(wk_.w, false);
    gh_ = gradient(wk_.lam, false);
    assemble(T(0), T(0), T(0), true);
    if (factor() && solveStep(wk_.dw, wk_.dl, T(0), true)) {
      const T lamMax = maxOf(n, [&](int j) { return Vector<T, 1>(wk_.dl[j].maxAbs()); });
      if (lamMax <= T(1e3)) ex_.forEach(n, [&](int j) { wk_.lam[j] = wk_.dl[j]; });
    }
  }

  // ---- evaluation ----

  /// Defects and Jacobians at (w, h) into c, jac; with hess, the Hessian parts of
  /// lam^T c + f into hk and hb (through tail). Returns the sum of the h-h Hessian entries (with hess).
  GTO_HD T evaluate(const Vector<T, 4>* w, bool hess) {
    const T h = h_;
    const bool chordCost = chord();
    const T hSum = sum<1>(n_, [&](int j) {
      DubinsIntervalEval<T> ev;
      const T sj = scaleOf(j);
      dubinsInterval(localVars(w[j], w[j + 1], sj * h), hess ? &wk_.lam[j] : static_cast<const Vector<T, 3>*>(nullptr),
                     ev);
      // Chain rule for h_j = scale_j h: the h column and row pick up the factor.
      GTO_UNROLL
      for (int r = 0; r < 3; ++r) ev.jac(r, 8) *= sj;
      wk_.c[j] = ev.c;
      wk_.jac[j] = DubinsJacobianVarying<T>::pack(ev.jac);
      Vector<T, 1> h88(T(0));
      if (!hess) return h88;
      if (chordCost) {
        DubinsCostEval<T> ce;
        dubinsIntervalCost(true, localVars(w[j], w[j + 1], h), true, ce);
        ev.hess = ev.hess + ce.hess;  // no h entries: the chord does not depend on h
      }
      // Knot j's parts stay in its slot until the knot phase below adds them to interval
      // j - 1's; knot j + 1's coupling is interval j's alone.
      wk_.hk[j].s = DubinsSym4<T>::template upperOf<0>(ev.hess);
      hbAt(j) = sj * ev.hess.template block<0, 8, 4, 1>();
      wk_.hk[j + 1].c = ev.hess.template block<4, 0, 4, 4>();
      DubinsHessTail<T>& tail = wk_.tail[j];
      tail.s = DubinsSym4<T>::template upperOf<4>(ev.hess);
      tail.hb = sj * ev.hess.template block<4, 8, 4, 1>();
      h88[0] = sj * sj * ev.hess(8, 8);
      return h88;
    })[0];
    if (!hess) return hSum;
    // Each knot's sum: interval k - 1's part first, then interval k's, each added to zero
    // as the assembly of the separate parts did (the same roundings, signed zeros included).
    const int n = n_;
    ex_.forEach(n + 1, [&](int k) {
      typename Work::KnotHess& hk = wk_.hk[k];
      DubinsSym4<T> s;
      Vector<T, 4> hb = Vector<T, 4>::zero();
      GTO_UNROLL
      for (int i = 0; i < 10; ++i) s.v[i] = T(0);
      if (k > 0) {
        const DubinsHessTail<T>& left = wk_.tail[k - 1];
        GTO_UNROLL
        for (int i = 0; i < 10; ++i) s.v[i] += left.s.v[i];
        hb = hb + left.hb;
      }
      if (k < n) {
        GTO_UNROLL
        for (int i = 0; i < 10; ++i) s.v[i] += hk.s.v[i];
        hb = hb + hbAt(k);
      }
      hk.s = s;
      hbAt(k) = hb;
    });
    return hSum;
  }

  /// Objective at (w, h).
  GTO_HD T objectiveOf(const Vector<T, 4>* w, T h) const {
    if (!chord()) return T(n_) * h;  // the sum of the interval lengths (the scales sum to n)
    return sum<1>(n_, [&](int j) {
      DubinsCostEval<T> ce;
      dubinsIntervalCost(true, localVars(w[j], w[j + 1], h), false, ce);
      return Vector<T, 1>(ce.f);
    })[0];
  }

  /// Gradient of f (cost) plus sum_j J_j^T v_j (v = lam, c, ...; withCost false: J^T v
  /// only) per knot into gw; returns its h part. Each knot gathers from its two intervals.
  GTO_HD T gradient(const Vector<T, 3>* v, bool withV, bool withCost = true) {
    return sum<1>(n_ + 1, [&](int k) {
      Vector<T, 4> g;
      const Vector<T, 1> gh(knotGradient(k, v, withV, withCost, g));
      wk_.gw[k] = g;
      return gh;
    })[0];
  }

  /// Knot k's part of gradient(): its four entries into g; returns its share of the h entry.
  GTO_HD_INLINE T knotGradient(int k, const Vector<T, 3>* v, bool withV, bool withCost, Vector<T, 4>& g) const {
    const T h = h_;
    const int n = n_;
    const bool chordCost = chord();
    g = Vector<T, 4>::zero();
    T gh = T(0);
    if (k > 0) {
      const int j = k - 1;
      if (withCost && chordCost) {
        DubinsCostEval<T> ce;
        dubinsIntervalCost(true, localVars(wk_.w[j], wk_.w[j + 1], h), false, ce);
        g = g + ce.grad.template segment<4, 4>();
      }
      if (withV) {
        const Vector<T, kDubinsLocalVars> jt = wk_.jac[j].full().transpose() * v[j];
        g = g + jt.template segment<4, 4>();
      }
    }
    if (k < n) {
      const int j = k;
      if (withCost) {
        if (chordCost) {
          DubinsCostEval<T> ce;
          dubinsIntervalCost(true, localVars(wk_.w[j], wk_.w[j + 1], h), false, ce);
          g = g + ce.grad.template segment<0, 4>();
        } else {
          gh += scaleOf(j);  // d(sum_j scale_j h)/dh
        }
      }
      if (withV) {
        const Vector<T, kDubinsLocalVars> jt = wk_.jac[j].full().transpose() * v[j];
        g = g + jt.template segment<0, 4>();
        gh += jt.template ve<8>();
      }
    }
    return gh;
  }

  /// Ipopt's optimality error for barrier parameter mu (mu = 0: the NLP's), from gw, gh_.
  GTO_HD Errors errors(T mu) const {
    const int n = n_;
    const Vector<T, kDubinsReduceWidth> v = ex_.reduce(
        n + 1, Vector<T, kDubinsReduceWidth>::zero(), wk_.partial,
        [&](int k) {
          Vector<T, kDubinsReduceWidth> e = Vector<T, kDubinsReduceWidth>::zero();
          GTO_UNROLL
          for (int i = 0; i < 4; ++i) {
            if (fixedVar(k, i)) continue;
            T g = wk_.gw[k][i];
            if (i == 3) g += wk_.zu[k] - wk_.zl[k];
            e[0] = gto::max(e[0], gto::abs(g));
          }
          const T u = wk_.w[k].template ve<3>();
          e[1] = gto::max(gto::abs((u + T(1)) * wk_.zl[k] - mu), gto::abs((T(1) - u) * wk_.zu[k] - mu));
          e[2] = wk_.zl[k] + wk_.zu[k];
          if (k < n) {
            e[3] = wk_.c[k].maxAbs();
            e[4] = gto::abs(wk_.lam[k][0]) + gto::abs(wk_.lam[k][1]) + gto::abs(wk_.lam[k][2]);
          }
          return e;
        },
        [](Vector<T, kDubinsReduceWidth>& a, const Vector<T, kDubinsReduceWidth>& b) {
          a[0] = gto::max(a[0], b[0]);
          a[1] = gto::max(a[1], b[1]);
          a[2] += b[2];
          a[3] = gto::max(a[3], b[3]);
          a[4] += b[4];
        });
    const T dual = gto::max(gto::abs(gh_ - zh_), v[0]);
    const T comp = gto::max(v[1], gto::abs((h_ - prob_.hMin) * zh_ - mu));
    const T zSum = zh_ + v[2];
    const T nCons = T(3 * n), nZ = T(2 * (n + 1) + 1);
    const T sMax = T(100);
    const T sd = gto::max(sMax, (v[4] + zSum) / (nCons + nZ)) / sMax;
    const T sc = gto::max(sMax, zSum / nZ) / sMax;
    Errors e;
    e.primal = v[3];
    e.dual = dual;
    e.comp = comp;
    e.overall = gto::max(dual / sd, gto::max(e.primal, comp / sc));
    return e;
  }

  // ---- KKT assembly ----

  /// Block k of the KKT matrix (ls: the least-squares multiplier system, W = I, no barrier).
  GTO_HD void assemble(T mu, T deltaW, T deltaC, bool ls) {
    const int n = n_;
    ex_.forEach(n + 1 + pad(), [&](int item) {
      const int k = item - pad();
      Block& D = wk_.P[item].storage();
      Coupling& L = wk_.L[item];
      D = Block::zero();
      L = Coupling::zero();
      if (k < 0) {  // an identity block of the reduction, written anew: a factorization that
        D = Block::identity();  // met a NaN must not leave one for the next attempt
        wk_.r[item] = Matrix<T, kB, 2>::zero();
        return;
      }
      if (k > 0) {
        const Matrix<T, 3, kDubinsLocalVars> J = wk_.jac[k - 1].full();
        GTO_UNROLL
        for (int r = 0; r < 3; ++r) {
          GTO_UNROLL
          for (int c = 0; c < 4; ++c) {
            D(r, 3 + c) = J(r, 4 + c);
            D(3 + c, r) = J(r, 4 + c);
            L(r, c) = J(r, c);
          }
        }
        if (!ls) {
          const Matrix<T, 4, 4>& hc = wk_.hk[k].c;
          GTO_UNROLL
          for (int r = 0; r < 4; ++r) {
            GTO_UNROLL
            for (int c = 0; c < 4; ++c) L(3 + r, c) = hc(r, c);
          }
        }
      }
      if (!ls) {
        // The knot rows had only zeros so far: the sum of the parts is the entry.
        const typename Work::KnotHess& hk = wk_.hk[k];
        GTO_UNROLL
        for (int r = 0; r < 4; ++r) {
          GTO_UNROLL
          for (int c = 0; c < 4; ++c) D(3 + r, 3 + c) = hk.s.at(r, c);
        }
      }
      const T u = wk_.w[k].template ve<3>();
      const T sl = u + T(1), su = T(1) - u;
      if (ls) {
        GTO_UNROLL
        for (int i = 0; i < 4; ++i) D(3 + i, 3 + i) = T(1);
      } else {
        GTO_UNROLL
        for (int i = 0; i < 4; ++i) D(3 + i, 3 + i) += deltaW;
        D(6, 6) += wk_.zl[k] / sl + wk_.zu[k] / su;
        if (k > 0) {
          GTO_UNROLL
          for (int i = 0; i < 3; ++i) D(i, i) -= deltaC;
        }
      }
      // Identity rows and columns for fixed variables and block 0's unused multipliers;
      // the columns of L for the fixed variables of the left neighbour.
      GTO_UNROLL
      for (int i = 0; i < kB; ++i) {
        const bool fixed = fixedRow(k, i);
        const bool leftFixed = k == 1 && i >= kB - kC && i < 6;  // block 0's (x, y, theta)
        GTO_UNROLL
        for (int c = 0; c < kB; ++c) {
          if (fixed) {
            D(i, c) = T(0);
            D(c, i) = T(0);
          }
          if (leftFixed) L(c, i - (kB - kC)) = T(0);
        }
        if (fixed) {
          GTO_UNROLL
          for (int c = 0; c < kC; ++c) L(i, c) = T(0);
        }
        if (fixed) D(i, i) = T(1);
      }
      wk_.r[item].template col<0>() = rhsColumn(k, mu, ls);
      wk_.r[item].template col<1>() = borderColumn(k, ls);
    });
    const T sh = h_ - prob_.hMin;
    dcorner_ = ls ? T(1) : h88_ + zh_ / sh + deltaW;
    rh_ = ls ? -(gh_ - zh_) : -(gh_ - mu / sh);
  }

  /// The Newton system of regularization attempt `attempt` at the iterate. After the first,
  /// the last attempt's factorization and step have overwritten the Hessian parts that the
  /// assembly reads where they share bytes (DubinsBlockWork::hk): they are evaluated again,
  /// the same ones, since the iterate has not moved.
  GTO_HD_INLINE void assembleAttempt(int attempt, T mu, T deltaW, T deltaC) {
    if constexpr (Work::kCompact) {
      if (attempt > 0) evaluate(wk_.w, true);
    }
    assemble(mu, deltaW, deltaC, false);
  }

  /// Identity row i of block k: a fixed variable, or one of block 0's unused multipliers.
  GTO_HD_INLINE bool fixedRow(int k, int i) const { return (k == 0 && i < 3) || (i >= 3 && fixedVar(k, i - 3)); }

  /// Block k's border column (the h entries of the KKT matrix) as assemble() places it.
  /// Rebuilt where it is needed instead of kept: jac and hb change only with the iterate.
  GTO_HD_INLINE BVec borderColumn(int k, bool ls) const {
    BVec b = BVec::zero();
    if (k > 0) {
      const Matrix<T, 3, kDubinsLocalVars> J = wk_.jac[k - 1].full();
      GTO_UNROLL
      for (int r = 0; r < 3; ++r) b[r] = J(r, 8);
    }
    if (!ls) {
      GTO_UNROLL
      for (int r = 0; r < 4; ++r) b[3 + r] = hbAt(k)[r];
    }
    GTO_UNROLL
    for (int i = 0; i < kB; ++i)
      if (fixedRow(k, i)) b[i] = T(0);
    return b;
  }

  /// Block k's right-hand side for barrier parameter mu (ls: the least-squares system), as
  /// assemble() places it; gw, c, zl, zu and w do not change until the step is taken.
  GTO_HD_INLINE BVec rhsColumn(int k, T mu, bool ls) const {
    BVec rh = BVec::zero();
    const T u = wk_.w[k].template ve<3>();
    const T sl = u + T(1), su = T(1) - u;
    GTO_UNROLL
    for (int i = 0; i < 4; ++i) rh[3 + i] = -wk_.gw[k][i];
    if (ls) {
      rh[6] += wk_.zl[k] - wk_.zu[k];
    } else {
      rh[6] += mu / sl - mu / su;
      if (k > 0) {
        GTO_UNROLL
        for (int i = 0; i < 3; ++i) rh[i] = -wk_.c[k - 1][i];
      }
    }
    GTO_UNROLL
    for (int i = 0; i < kB; ++i)
      if (fixedRow(k, i)) rh[i] = T(0);
    return rh;
  }

  // ---- block cyclic reduction ----

  /// Pivot test of the blocks, relative to their largest entry: eps^2 (as block_tridiag.h).
  static constexpr T kPivotTol = Epsilon<T>::value * Epsilon<T>::value;

  /// Offset of the coupling columns (the knot variables) inside a block.
  static constexpr int kW = kB - kC;

  /// P^-1 b for b(i) a block vector's entries, read at constant indices and permuted by
  /// Lu::solve's swaps (selects on the device). Reading b in pivot order instead
  /// (Lu::solveGathered), with the factor's untaken swaps skipped by warp votes (c7311c4; the
  /// votes are gone), ran 11.7% fewer instructions but a 3.5-6% slower kernel on an H100
  /// (N = 32 float, 10^5 edges in one launch): the gathers' loads wait on the permutation's,
  /// the selects do not.
  template <typename G>
  GTO_HD_INLINE static BVec solveWith(const Factor& P, const G& b) {
    BVec v;
    GTO_UNROLL
    for (int i = 0; i < kB; ++i) v[i] = b(i);
    return P.solve(v);
  }
  /// P^-1 times column c of a block matrix: a coupling or a right-hand side block.
  template <typename Block>
  GTO_HD_INLINE static BVec solveColumn(const Factor& P, const Block& M, int c) {
    return solveWith(P, [&](int i) { return M(i, c); });
  }
  /// Column c of an eliminated block's b = P^-1 Lc, as a block vector.
  GTO_HD_INLINE static BVec elimColumn(const DubinsElimScratch<T>& es, int c) {
    BVec v;
    GTO_UNROLL
    for (int i = 0; i < kB; ++i) v[i] = es.b(i, c);
    return v;
  }
  /// M times the knot rows of x: a block column from the left neighbour's knot variables.
  /// (Products here and below go through the matrix library, so every sum of products in
  /// the solver has fusedSum's one order, on the host and the device alike.)
  GTO_HD_INLINE static BVec couplingTimes(const Coupling& M, const BVec& x) {
    return BVec(M * x.template segment<kW, kC>());
  }
  /// M^T x, placed in the knot rows of a block (zeros elsewhere).
  GTO_HD_INLINE static BVec couplingTransposeTimes(const Coupling& M, const BVec& x) {
    BVec y = BVec::zero();
    y.template segment<kW, kC>() = M.transpose() * x;
    return y;
  }

  /// Factors diagonal block P on a copy in registers, then stores the factor: in place, each
  /// of the pivot search's row swaps would be a store to shared memory (some 400 in PTX for a
  /// 7 x 7 block, against 54 this way); the arithmetic is the same. False if singular.
  /// (Factored in place, double ran 0.59x at N = 200 on an H100, where its workspace is in
  /// global memory; the copy fits its 255 registers since Lu keeps a flag, not a sum.)
  GTO_HD_INLINE static bool factorBlock(Factor& P) {
    Factor f;
    f.storage() = P.storage();
    f.factorInPlace(kPivotTol);
    P = f;
    return f.ok();
  }

  /// Whether the block solve keeps one code site for each kind of work: factor() factors
  /// block 0 at the levels' LU site, solveBlocks() solves it at the odd blocks' site, and
  /// the odd blocks' g and b columns share one solve. The kernel waits on instruction fetch,
  /// and float's is 269,312 bytes of SASS with it instead of 315,392 (194 registers instead of
  /// 218): on an H200 its fetch stalls fell from 0.62 to 0.43 cycles an instruction issued
  /// (ncu) and 10^5 edges at N = 32 took 50.4 ms instead of 56.0 (docs/benchmarks.md, sixteenth
  /// session). Double keeps its sites: with them merged ptxas gives its kernel a stack frame
  /// (72 bytes for the LU's alone, 416 with all three; sm_90).
  static constexpr bool kSharedSites = kIsSingle<T>;

  /// Column c of an odd block's g = (P_o^-1)_SS from x = P_o^-1 e_{kW + c} (its knot rows).
  GTO_HD_INLINE static void storeG(DubinsElimScratch<T>& es, int c, const BVec& x) {
    GTO_UNROLL
    for (int r = 0; r < kC; ++r) es.g(r, c) = x[kW + r];
  }
  /// Column c of an odd block's b = P_o^-1 L_o from x, that column solved.
  GTO_HD_INLINE static void storeB(DubinsElimScratch<T>& es, int c, const BVec& x) {
    GTO_UNROLL
    for (int r = 0; r < kB; ++r) es.b(r, c) = x[r];
  }

  /// Keeps column c of the right neighbour's coupling with odd block odd (level s overwrites
  /// that L) in U[odd]: here rather than with the factorization, whose registers are the
  /// kernel's peak.
  GTO_HD_INLINE void keepRightCoupling(int odd, int s, int c) {
    GTO_UNROLL
    for (int r = 0; r < kB; ++r) wk_.U[odd](r, c) = odd + s <= positions() ? wk_.L[odd + s](r, c) : T(0);
  }

  /// Factors the assembled block part by cyclic reduction; false if a pivot block is
  /// singular or not finite. The block at position k couples with its left neighbour o through
  /// L_k = [0 | Lc_k] (Lc_k = wk_.L[k], 7 x 4); the right neighbour's coupling is L_o^T.
  GTO_HD bool factor() {
    // Positions 0 .. positions(): the identity blocks, then blocks 0 .. N (see dubinsReductionPad).
    // In float the pass after the last level factors block 0 alone, at the same site as the
    // levels' blocks, so the LU's code is in the kernel once (see kSharedSites); double factors
    // block 0 after the loop.
    // (Double's loop and items are written as before kSharedSites, so its kernel is unchanged.)
    for (int s = 1; kSharedSites || s <= positions(); s *= 2) {
      const bool last = kSharedSites && s > positions();
      const int nOdd = last ? 1 : (positions() / s + 1) / 2;  // blocks s, 3s, 5s, ... <= positions()
      const T okAll = minOf(nOdd, T(1), [&](int m) {
        const int i = last ? 0 : s * (2 * m + 1);
        return Vector<T, 1>(factorBlock(wk_.P[i]) ? T(1) : T(0));
      });
      if (!(okAll > T(0))) return false;
      if (last) return true;
      // Odd block m = (i / s - 1) / 2: item (m, column), the 4 columns of g, then of b.
      ex_.forEach(nOdd * 2 * kC, [&](int it) {
        const int m = it / (2 * kC), c = it % (2 * kC);
        const int odd = s * (2 * m + 1);
        const Factor& P = wk_.P[odd];
        DubinsElimScratch<T>& es = wk_.elim[m];
        if constexpr (kSharedSites) {
          const bool gColumn = c < kC;
          if (gColumn) keepRightCoupling(odd, s, c);
          // Column c of (P_o^-1)_SS (P_o^-1 e_{kW + c}) or column c - kC of b = P_o^-1 L_o: one
          // solve site for both.
          const BVec x =
              solveWith(P, [&](int i) { return gColumn ? (i == kW + c ? T(1) : T(0)) : wk_.L[odd](i, c - kC); });
          if (gColumn)
            storeG(es, c, x);
          else
            storeB(es, c - kC, x);
        } else if (c < kC) {
          keepRightCoupling(odd, s, c);
          // Column c of (P_o^-1)_SS: P_o^-1 times the unit vector e_{kW + c}.
          storeG(es, c, solveWith(P, [&](int i) { return i == kW + c ? T(1) : T(0); }));
        } else {
          storeB(es, c - kC, solveColumn(P, wk_.L[odd], c - kC));
        }
      });
      // Kept blocks e = 0, 2s, 4s, ...: item (e, column), 7 columns of D_e, then the 4
      // columns of the new coupling with e - 2s. Their odd neighbours e -+ s have the
      // scratch entries e / (2s) - 1 and e / (2s).
      constexpr int kItems = kB + kC;
      const int nKept = positions() / (2 * s) + 1;
      ex_.forEach(nKept * kItems, [&](int it) {
        const int q = it / kItems, e = 2 * s * q;
        const int c = it % kItems;
        if (c < kB) {
          BVec y = BVec::zero();
          if (e >= s) {  // left neighbour o = e - s: D_e -= L_e P_o^-1 L_e^T = U_o g_o U_o^T col c
            const int o = e - s;
            const Matrix<T, kC, kC>& g = wk_.elim[q - 1].g;
            Vector<T, kC> uc;  // row c of U_o (c is the item's, known only at run time)
            GTO_UNROLL
            for (int b = 0; b < kC; ++b) uc[b] = wk_.U[o](c, b);
            BVec t = BVec::zero();
            t.template segment<kW, kC>() = g * uc;
            y = y + couplingTimes(wk_.U[o], t);
          }
          if (e + s <= positions() && c >= kW) {  // right neighbour o = e + s: D_e -= L_o^T P_o^-1 L_o = L_o^T b_o
            const int o = e + s;
            y = y + couplingTransposeTimes(wk_.L[o], elimColumn(wk_.elim[q], c - kW));
          }
          Block& D = wk_.P[e].storage();
          GTO_UNROLL
          for (int i = 0; i < kB; ++i) D(i, c) -= y[i];
        } else if (e >= 2 * s) {
          // The new coupling with e - 2s: -L_e P_o^-1 L_o = -U_o (b_o)_S with o = e - s.
          const int o = e - s, cc = c - kB;
          const BVec y = couplingTimes(wk_.U[o], elimColumn(wk_.elim[q - 1], cc));
          Coupling& L = wk_.L[e];
          GTO_UNROLL
          for (int i = 0; i < kB; ++i) L(i, cc) = -y[i];
        }
      });
    }
    if constexpr (!kSharedSites) {
      const T ok0 = minOf(1, T(1), [&](int) { return Vector<T, 1>(factorBlock(wk_.P[0]) ? T(1) : T(0)); });
      return ok0 > T(0);
    } else {
      return false;  // not reached: the loop returns after block 0
    }
  }

  /// The back substitution at odd position i of stride s, column c: r_i holds
  /// z_i = P_i^-1 r_i (the forward pass's), so x_i = z_i - P_i^-1 (L_i x_{i-s} + U_i^T x_{i+s}),
  /// the x's of the kept neighbours already in r.
  GTO_HD_INLINE BVec backSolveColumn(int i, int s, int c) const {
    const BVec xl = colAt(wk_.r[i - s], c);
    const bool right = i + s <= positions();
    BVec w = couplingTimes(wk_.L[i], xl);
    if (right) w = w + couplingTransposeTimes(wk_.U[i], colAt(wk_.r[i + s], c));
    w = wk_.P[i].solve(w);
    return colAt(wk_.r[i], c) - w;
  }

  /// Solves the factored block part for both columns of r in place. Forward: at each level,
  /// every odd block's r_o becomes z_o = P_o^-1 r_o, once (both kept neighbours need it:
  /// solved by each, it was twice), and the kept blocks take their neighbours' z's through
  /// the couplings; back: x_o = z_o - P_o^-1 (couplings times the kept neighbours' x).
  GTO_HD void solveBlocks() {
    int sTop = 1;
    // In float the pass after the last level solves block 0 (x_0 = P_0^-1 r_0) at the odd
    // blocks' site (see kSharedSites); double solves it after the loop.
    for (int s = 1; kSharedSites || s <= positions(); s *= 2) {
      const bool last = kSharedSites && s > positions();
      const int nOdd = last ? 1 : (positions() / s + 1) / 2;
      ex_.forEach(nOdd * 2, [&](int it) {
        const int o = last ? 0 : s * (2 * (it / 2) + 1), c = it % 2;
        const BVec z = solveColumn(wk_.P[o], wk_.r[o], c);
        GTO_UNROLL
        for (int i = 0; i < kB; ++i) wk_.r[o](i, c) = z[i];
      });
      if (last) break;
      sTop = s;
      const int nKept = positions() / (2 * s) + 1;
      ex_.forEach(nKept * 2, [&](int it) {
        const int e = 2 * s * (it / 2), c = it % 2;
        BVec y = BVec::zero();
        if (e >= s) y = y + couplingTimes(wk_.U[e - s], colAt(wk_.r[e - s], c));  // L_e z_o, L_e = [0 | U_o]
        if (e + s <= positions()) y = y + couplingTransposeTimes(wk_.L[e + s], colAt(wk_.r[e + s], c));  // L_o^T z_o
        GTO_UNROLL
        for (int i = 0; i < kB; ++i) wk_.r[e](i, c) -= y[i];
      });
    }
    if constexpr (!kSharedSites) {
      ex_.forEach(2, [&](int c) {
        const BVec x = solveColumn(wk_.P[0], wk_.r[0], c);
        GTO_UNROLL
        for (int i = 0; i < kB; ++i) wk_.r[0](i, c) = x[i];
      });
    }
    for (int s = sTop; s >= 1; s /= 2) {
      const int nOdd = (positions() / s + 1) / 2;
      ex_.forEach(nOdd * 2, [&](int it) {
        const int i = s * (2 * (it / 2) + 1), c = it % 2;
        const BVec x = backSolveColumn(i, s, c);
        GTO_UNROLL
        for (int q = 0; q < kB; ++q) wk_.r[i](q, c) = x[q];
      });
    }
  }

  /// Solves the factored KKT for the assembled right-hand sides and the border; the step
  /// lands in (dwOut, dlOut, dh_). False when the border's Schur complement is not
  /// positive (wrong inertia) or a value is not finite. Leaves the sums the curvature
  /// test needs.
  GTO_HD bool solveStep(Vector<T, 4>* dwOut, Vector<T, 3>* dlOut, T mu, bool ls) {
    solveBlocks();
    const Vector<T, 2> sr = sum<2>(n_ + 1, [&](int k) {
      const BVec b = borderColumn(k, ls);
      Vector<T, 2> v;
      v[0] = dot(b, BVec(wk_.r[k + pad()].template col<1>()));
      v[1] = dot(b, BVec(wk_.r[k + pad()].template col<0>()));
      return v;
    });
    const T s = dcorner_ - sr[0];
    if (!(s > T(0)) || !finite(s)) return false;
    const T dh = (rh_ - sr[1]) / s;
    if (!finite(dh)) return false;
    // x = y0 - dh y1, and the quantities of the curvature test.
    const Vector<T, kDubinsReduceWidth> q = sum<kDubinsReduceWidth>(n_ + 1, [&](int k) {
      const BVec x = BVec(wk_.r[k + pad()].template col<0>()) - dh * BVec(wk_.r[k + pad()].template col<1>());
      const BVec r0 = rhsColumn(k, mu, ls);  // the assembled one, not the correction's
      Vector<T, kDubinsReduceWidth> e = Vector<T, kDubinsReduceWidth>::zero();
      T bad = T(0);
      GTO_UNROLL
      for (int i = 0; i < kB; ++i) bad += finite(x[i]) ? T(0) : T(1);
      e[0] = x.template segment<3, 4>().dot(r0.template segment<3, 4>());
      e[1] = x.template segment<3, 4>().squaredNorm();
      if (k > 0) {
        e[2] = x.template segment<0, 3>().dot(r0.template segment<0, 3>());
        e[3] = x.template segment<0, 3>().squaredNorm();
        dlOut[k - 1] = x.template segment<0, 3>();
      }
      e[4] = bad;
      dwOut[k] = x.template segment<3, 4>();
      return e;
    });
    if (q[4] > T(0)) return false;
    dhSolve_ = dh;
    if (dwOut == wk_.dw) dh_ = dh;
    curvQuad_ = q[0] + dh * rh_ - q[2];
    curvNorm_ = q[1] + dh * dh;
    curvLam_ = q[3];
    return true;
  }

  /// Chiang-Zavala curvature test on the primal step, d^T W d from the solve's sums.
  GTO_HD bool curvatureOk(T deltaC) const {
    return curvQuad_ - deltaC * curvLam_ >= T(1e-10) * curvNorm_;
  }

  // ---- step, line search ----

  GTO_HD void boundSteps(T mu) {
    ex_.forEach(n_ + 1, [&](int k) {
      const T u = wk_.w[k].template ve<3>(), du = wk_.dw[k].template ve<3>();
      const T sl = u + T(1), su = T(1) - u;
      wk_.dzl[k] = mu / sl - wk_.zl[k] - wk_.zl[k] / sl * du;
      wk_.dzu[k] = mu / su - wk_.zu[k] + wk_.zu[k] / su * du;
    });
    const T sh = h_ - prob_.hMin;
    dzh_ = mu / sh - zh_ - zh_ / sh * dh_;
  }

  GTO_HD T fractionToBoundary(const Vector<T, 4>* dw, T dh, T tau) const {
    T a = minOf(n_ + 1, T(1), [&](int k) {
      const T u = wk_.w[k].template ve<3>(), du = dw[k].template ve<3>();
      T ak = T(1);
      if (du < T(0)) ak = gto::min(ak, -tau * (u + T(1)) / du);
      if (du > T(0)) ak = gto::min(ak, tau * (T(1) - u) / du);
      return Vector<T, 1>(ak);
    });
    if (dh < T(0)) a = gto::min(a, -tau * (h_ - prob_.hMin) / dh);
    // h may at most halve per step: far from feasibility the linearized defects let the
    // time shrink to its bound, where the transcription has no feasible point left.
    if (dh < T(0)) a = gto::min(a, T(-0.5) * h_ / dh);
    return a;
  }

  GTO_HD T fractionToBoundaryDual(T tau) const {
    T a = minOf(n_ + 1, T(1), [&](int k) {
      T ak = T(1);
      if (wk_.dzl[k] < T(0)) ak = gto::min(ak, -tau * wk_.zl[k] / wk_.dzl[k]);
      if (wk_.dzu[k] < T(0)) ak = gto::min(ak, -tau * wk_.zu[k] / wk_.dzu[k]);
      return Vector<T, 1>(ak);
    });
    if (dzh_ < T(0)) a = gto::min(a, -tau * zh_ / dzh_);
    return a;
  }

  GTO_HD void trial(const Vector<T, 4>* dw, T dh, T alpha) {
    ex_.forEach(n_ + 1, [&](int k) { wk_.wt[k] = wk_.w[k] + alpha * dw[k]; });
    ht_ = h_ + alpha * dh;
  }

  /// Barrier objective phi_mu at (w, h); leaves theta = ||c||_1 in c1_ and the defects
  /// in socC. Infinite outside the bounds.
  GTO_HD T barrierObjective(const Vector<T, 4>* w, T h, T mu) {
    const int n = n_;
    const bool chordCost = chord();
    const Vector<T, 4> v = ex_.reduce(
        n + 1, Vector<T, 4>::zero(), wk_.partial,
        [&](int k) {
          Vector<T, 4> e = Vector<T, 4>::zero();
          const T u = w[k].template ve<3>();
          if (u > T(-1) && u < T(1))
            e[0] = -(gto::log(u + T(1)) + gto::log(T(1) - u));
          else
            e[1] = T(1);
          if (k < n) {
            DubinsIntervalEval<T> ev;
            dubinsInterval(localVars(w[k], w[k + 1], scaleOf(k) * h), static_cast<const Vector<T, 3>*>(nullptr), ev);
            wk_.socC[k] = ev.c;
            e[2] = gto::abs(ev.c[0]) + gto::abs(ev.c[1]) + gto::abs(ev.c[2]);
            if (chordCost) {
              DubinsCostEval<T> ce;
              dubinsIntervalCost(true, localVars(w[k], w[k + 1], h), false, ce);
              e[3] = ce.f;
            }
          }
          return e;
        },
        [](Vector<T, 4>& a, const Vector<T, 4>& b) {
          a[0] += b[0];
          a[1] = gto::max(a[1], b[1]);
          a[2] += b[2];
          a[3] += b[3];
        });
    c1_ = v[2];
    if (v[1] > T(0) || !(h > prob_.hMin)) {
      if constexpr (kKeepPhi) this->phiInside_ = false;
      return largeValue();
    }
    const T f = chordCost ? v[3] : T(n) * h;
    if constexpr (kKeepPhi) {
      const T barrier = v[0] - gto::log(h - prob_.hMin);
      this->phiF_ = f;
      this->phiBarrier_ = barrier;
      this->phiInside_ = true;
      return f + mu * barrier;
    } else {
      return f + mu * (v[0] - gto::log(h - prob_.hMin));
    }
  }

  /// phi_mu at the iterate: the accepted trial point's parts where kept (the same sums, so the
  /// same value; theta stays in c1_), else barrierObjective().
  GTO_HD_INLINE T iterateBarrierObjective(T mu) {
    if constexpr (kKeepPhi) {
      if (this->phiKept_) return this->phiInside_ ? this->phiF_ + mu * this->phiBarrier_ : largeValue();
    }
    return barrierObjective(wk_.w, h_, mu);
  }

  /// grad(phi_mu)^T d along the Newton step. The cost gradient stays in registers: gw
  /// keeps the Lagrangian's, which the second-order correction's right-hand side needs.
  GTO_HD T directionalDerivative(T mu) {
    const Vector<T, 2> sg = sum<2>(n_ + 1, [&](int k) {
      Vector<T, 4> gc;
      Vector<T, 2> e;
      e[0] = knotGradient(k, wk_.lam, false, true, gc);  // cost gradient only
      const T u = wk_.w[k].template ve<3>();
      e[1] = gto::fmadd(-mu / (u + T(1)) + mu / (T(1) - u), wk_.dw[k].template ve<3>(), gc.dot(wk_.dw[k]));
      return e;
    });
    return sg[1] + (sg[0] - mu / (h_ - prob_.hMin)) * dh_;
  }

  GTO_HD bool acceptable(LineSearch& ls, T theta, T phi, T alpha) const {
    if (!finite(phi) || !(theta <= thetaMax_)) return false;
    for (int i = 0; i < fc_; ++i)
      if (theta >= wk_.filter[2 * i] && phi >= wk_.filter[2 * i + 1]) return false;
    const bool switching = ls.dirDeriv < T(0) &&
                           alpha * powPos(-ls.dirDeriv, T(2.3)) > powPos(ls.theta0, T(1.1));
    if (ls.theta0 <= thetaMin_ && switching) {
      ls.fType = true;
      return phi <= ls.phi0 + T(1e-8) * alpha * ls.dirDeriv;
    }
    ls.fType = false;
    return theta <= (T(1) - T(1e-5)) * ls.theta0 || phi <= ls.phi0 - T(1e-5) * ls.theta0;
  }

  /// A value no acceptable phi reaches (infinity would need <limits> on the device).
  GTO_HD_INLINE static T largeValue() { return T(1) / T(0); }

  /// Column c (runtime) of a right-hand-side pair.
  GTO_HD_INLINE static BVec colAt(const Matrix<T, kB, 2>& m, int c) {
    BVec v;
    GTO_UNROLL
    for (int i = 0; i < kB; ++i) v[i] = m(i, c);
    return v;
  }

  /// x^p for x >= 0.
  GTO_HD_INLINE static T powPos(T x, T p) { return x > T(0) ? gto::exp(p * gto::log(x)) : T(0); }

  GTO_HD void addToFilter(T theta, T phi) {
    const int cap = opt_.filterCap;
    const int fc = fc_;
    ex_.single([&] {
      if (fc == cap)
        for (int i = 0; i + 1 < cap; ++i) {
          wk_.filter[2 * i] = wk_.filter[2 * i + 2];
          wk_.filter[2 * i + 1] = wk_.filter[2 * i + 3];
        }
      const int at = fc == cap ? cap - 1 : fc;
      wk_.filter[2 * at] = theta;
      wk_.filter[2 * at + 1] = phi;
    });
    if (fc_ < cap) ++fc_;
  }

  /// Ipopt's second-order correction (one): c_soc = alpha c(x) + c(x + alpha d).
  GTO_HD bool secondOrderCorrection(T mu, T alpha, T tau, LineSearch& ls) {
    ex_.forEach(n_ + 1, [&](int k) {
      BVec r0 = rhsColumn(k, mu, false);
      if (k > 0) {
        GTO_UNROLL
        for (int i = 0; i < 3; ++i) r0[i] = -(alpha * wk_.c[k - 1][i] + wk_.socC[k - 1][i]);
      }
      wk_.r[k + pad()].template col<0>() = r0;
      wk_.r[k + pad()].template col<1>() = borderColumn(k, false);
    });
    // Re-solve with the same factorization and the same dual right-hand side.
    if (!solveStep(wk_.socW, wk_.lamSoc, mu, false)) return false;
    const T dh = dhSolve_;
    const T a = fractionToBoundary(wk_.socW, dh, tau);
    trial(wk_.socW, dh, a);
    const T phi = barrierObjective(wk_.wt, ht_, mu);
    if (!acceptable(ls, c1_, phi, alpha)) return false;  // dw, dl, dh_ stay the Newton step's
    // Take the corrected step as the step (primal and defect multipliers, scaled by a).
    ex_.forEach(n_ + 1, [&](int k) {
      wk_.dw[k] = a * wk_.socW[k];
      if (k > 0) wk_.dl[k - 1] = a * wk_.lamSoc[k - 1];
    });
    dh_ = a * dh;
    return true;
  }

  /// Primal (and defect multipliers) by alpha from the trial point, bound multipliers by alphaZ.
  GTO_HD void acceptStep(T alpha, T alphaZ, T mu) {
    const T kSigma = T(1e10);
    const int n = n_;
    ex_.forEach(n + 1, [&](int k) {
      wk_.w[k] = wk_.wt[k];
      if (k < n) wk_.lam[k] = wk_.lam[k] + alpha * wk_.dl[k];
      const T u = wk_.w[k].template ve<3>();
      wk_.zl[k] = clampZ(wk_.zl[k] + alphaZ * wk_.dzl[k], u + T(1), mu, kSigma);
      wk_.zu[k] = clampZ(wk_.zu[k] + alphaZ * wk_.dzu[k], T(1) - u, mu, kSigma);
    });
    h_ = ht_;
    zh_ = clampZ(zh_ + alphaZ * dzh_, h_ - prob_.hMin, mu, kSigma);
  }

  GTO_HD_INLINE static T clampZ(T z, T s, T mu, T kSigma) {
    return gto::max(gto::min(z, kSigma * mu / s), mu / (kSigma * s));
  }

  /// True when the gradient of ||c||^2 / 2 (J^T c) is tiny compared with ||c||.
  GTO_HD bool stationaryInfeasibility(T primal) {
    evaluate(wk_.w, false);
    const T gh = gradient(wk_.c, true, false);
    const T g = maxOf(n_ + 1, [&](int k) {
      T gk = T(0);
      GTO_UNROLL
      for (int i = 0; i < 4; ++i)
        if (!fixedVar(k, i)) gk = gto::max(gk, gto::abs(wk_.gw[k][i]));
      return Vector<T, 1>(gk);
    });
    return gto::max(g, gto::abs(gh)) <= T(1e-6) * primal;
  }

  const Exec& ex_;
  DubinsBlockProblem<T> prob_;
  DubinsBlockOptions<T> opt_;
  Work wk_;
  int n_;
  int fc_ = 0;  ///< filter entries in use
  T h_ = T(0), zh_ = T(0), ht_ = T(0), dh_ = T(0), dzh_ = T(0), dhSolve_ = T(0);
  T h88_ = T(0), gh_ = T(0), dcorner_ = T(0), rh_ = T(0), c1_ = T(0);
  T curvQuad_ = T(0), curvNorm_ = T(0), curvLam_ = T(0);
  T thetaMax_ = T(0), thetaMin_ = T(0);
};

}  // namespace gto
