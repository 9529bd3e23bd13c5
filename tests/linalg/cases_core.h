// Test cases for the core of gto/linalg (expressions, views, comma initializer, reductions),
// following tests/linalg/case.h. Each case's run() is GTO_HD and uses only gto/linalg; its
// reference() is host-only and written against an Eigen adapter E given as a template
// argument (tests/linalg/core_eigen_ref.h), so this header itself needs no Eigen and the
// CUDA harness can run CoreCases in a kernel.
#pragma once

#include <random>

#include "gto/linalg/core.h"
#include "linalg/case.h"

namespace gto::test {

/// Fills n scalars with values of magnitude in [0.25, 1] and random sign: never zero.
template <typename T>
inline void fillSigned(std::mt19937& rng, T* out, int n) {
  std::uniform_real_distribution<double> mag(0.25, 1.0);
  std::bernoulli_distribution neg(0.5);
  for (int k = 0; k < n; ++k) out[k] = static_cast<T>(neg(rng) ? -mag(rng) : mag(rng));
}

namespace core {

constexpr int nameLength(const char* s) {
  int n = 0;
  while (s[n] != '\0') ++n;
  return n;
}
constexpr int digitCount(int v) { return v < 10 ? 1 : 1 + digitCount(v / 10); }

/// "base<d0,d1,...>" as a compile-time string (case names such as "product<3,4,2>").
template <const char* base, int... dims>
struct CaseName {
  static constexpr int kLen =
      nameLength(base) + 2 + (digitCount(dims) + ...) + int(sizeof...(dims)) - 1 + 1;
  struct Buffer {
    char s[kLen];
  };
  static constexpr Buffer make() {
    Buffer b{};
    int p = 0;
    for (int k = 0; base[k] != '\0'; ++k) b.s[p++] = base[k];
    b.s[p++] = '<';
    const int ds[] = {dims...};
    for (int d = 0; d < int(sizeof...(dims)); ++d) {
      if (d > 0) b.s[p++] = ',';
      for (int q = digitCount(ds[d]) - 1, v = ds[d]; q >= 0; --q, v /= 10) b.s[p + q] = char('0' + v % 10);
      p += digitCount(ds[d]);
    }
    b.s[p++] = '>';
    b.s[p] = '\0';
    return b;
  }
  static constexpr Buffer kBuffer = make();
};

/// Common part of a case: kIn, kOut, and inputs drawn by fillSigned.
template <int In, int Out>
struct CaseBase {
  static constexpr int kIn = In;
  static constexpr int kOut = Out;
  template <typename T>
  static void makeInput(std::mt19937& rng, T* in) {
    fillSigned(rng, in, In);
  }
};

/// Writes an expression's entries (row-major) at out; returns the position after them.
template <typename E, typename T, int R, int C>
GTO_HD_INLINE T* put(const ExprBase<E, T, R, C>& e, T* out) {
  Matrix<T, R, C>(e).store(out);
  return out + R * C;
}
/// Writes a scalar at out; returns the position after it.
template <typename T>
GTO_HD_INLINE T* put(T s, T* out) {
  *out = s;
  return out + 1;
}
/// Loads an R x C matrix from in (row-major).
template <typename T, int R, int C>
GTO_HD_INLINE Matrix<T, R, C> get(const T* in) {
  return Matrix<T, R, C>::load(in);
}

inline constexpr char kCwise[] = "cwise";
inline constexpr char kScalar[] = "scalar";
inline constexpr char kCompound[] = "compound";
inline constexpr char kConstants[] = "constants";
inline constexpr char kTranspose[] = "transpose";
inline constexpr char kProduct[] = "product";
inline constexpr char kExprProduct[] = "exprProduct";
inline constexpr char kAlias[] = "alias";
inline constexpr char kNoAlias[] = "noalias";
inline constexpr char kBlockRead[] = "blockRead";
inline constexpr char kBlockWrite[] = "blockWrite";
inline constexpr char kSegment[] = "segment";
inline constexpr char kComma[] = "comma";
inline constexpr char kReduce[] = "reduce";
inline constexpr char kVector[] = "vector";
inline constexpr char kOuter[] = "outer";
inline constexpr char kCross[] = "cross";

// ---- Coefficient-wise ----------------------------------------------------------------------

/// a + b, a - b, -a, a.cwiseProduct(b), cwiseProduct(a, b + a).
template <int R, int C>
struct CwiseCase : CaseBase<2 * R * C, 5 * R * C> {
  static constexpr const char* kName = CaseName<kCwise, R, C>::kBuffer.s;
  template <typename T>
  GTO_HD static void run(const T* in, T* out) {
    const auto a = get<T, R, C>(in);
    const auto b = get<T, R, C>(in + R * C);
    out = put(a + b, out);
    out = put(a - b, out);
    out = put(-a, out);
    out = put(a.cwiseProduct(b), out);
    put(cwiseProduct(a, b + a), out);
  }
  template <typename T, typename E>
  static void reference(const T* in, T* out) {
    const auto a = E::template load<T, R, C>(in);
    const auto b = E::template load<T, R, C>(in + R * C);
    out = E::put(a + b, out);
    out = E::put(a - b, out);
    out = E::put(-a, out);
    out = E::put(a.cwiseProduct(b), out);
    E::put(a.cwiseProduct(b + a), out);
  }
};

/// s * a, a * s, a / s, 2 * a (integer literal), a.cast<other>() round trip.
template <int R, int C>
struct ScalarCase : CaseBase<R * C + 1, 4 * R * C> {
  static constexpr const char* kName = CaseName<kScalar, R, C>::kBuffer.s;
  template <typename T>
  GTO_HD static void run(const T* in, T* out) {
    const auto a = get<T, R, C>(in);
    const T s = in[R * C];
    out = put(s * a, out);
    out = put(a * s, out);
    out = put(a / s, out);
    put(2 * a, out);
  }
  template <typename T, typename E>
  static void reference(const T* in, T* out) {
    const auto a = E::template load<T, R, C>(in);
    const T s = in[R * C];
    out = E::put(s * a, out);
    out = E::put(a * s, out);
    out = E::put(a / s, out);
    E::put(T(2) * a, out);
  }
};

/// x += b; x -= 2a; x *= s; x /= s; and x += x.transpose() style self-reads through blocks.
template <int R, int C>
struct CompoundCase : CaseBase<2 * R * C + 1, 3 * R * C> {
  static constexpr const char* kName = CaseName<kCompound, R, C>::kBuffer.s;
  template <typename T>
  GTO_HD static void run(const T* in, T* out) {
    const auto a = get<T, R, C>(in);
    const auto b = get<T, R, C>(in + R * C);
    const T s = in[2 * R * C];
    auto x = a;
    x += b;
    out = put(x, out);
    x -= a * T(2);
    x *= s;
    out = put(x, out);
    x /= s;
    x -= x;  // reads its own target
    x += a;
    put(x, out);
  }
  template <typename T, typename E>
  static void reference(const T* in, T* out) {
    const auto a = E::template load<T, R, C>(in);
    const auto b = E::template load<T, R, C>(in + R * C);
    const T s = in[2 * R * C];
    auto x = a;
    x += b;
    out = E::put(x, out);
    x -= a * T(2);
    x *= s;
    out = E::put(x, out);
    x /= s;
    x -= x;
    x += a;
    E::put(x, out);
  }
};

/// zero(), identity(), constant(s), combined with an input.
template <int R, int C>
struct ConstantsCase : CaseBase<R * C + 1, 3 * R * C> {
  static constexpr const char* kName = CaseName<kConstants, R, C>::kBuffer.s;
  template <typename T>
  GTO_HD static void run(const T* in, T* out) {
    using M = Matrix<T, R, C>;
    const auto a = get<T, R, C>(in);
    const T s = in[R * C];
    out = put(a + M::zero(), out);
    out = put(a - M::identity() * s, out);
    put(M::constant(s) - a, out);
  }
  template <typename T, typename E>
  static void reference(const T* in, T* out) {
    using M = typename E::template Mat<T, R, C>;
    const auto a = E::template load<T, R, C>(in);
    const T s = in[R * C];
    out = E::put(a + M::Zero(), out);
    out = E::put(a - M::Identity() * s, out);
    E::put(M::Constant(s) - a, out);
  }
};

/// a.transpose(), transpose(a + b), a.transpose().transpose().
template <int R, int C>
struct TransposeCase : CaseBase<2 * R * C, 3 * R * C> {
  static constexpr const char* kName = CaseName<kTranspose, R, C>::kBuffer.s;
  template <typename T>
  GTO_HD static void run(const T* in, T* out) {
    const auto a = get<T, R, C>(in);
    const auto b = get<T, R, C>(in + R * C);
    out = put(a.transpose(), out);
    out = put(transpose(a + b), out);
    put(a.transpose().transpose() - b, out);
  }
  template <typename T, typename E>
  static void reference(const T* in, T* out) {
    const auto a = E::template load<T, R, C>(in);
    const auto b = E::template load<T, R, C>(in + R * C);
    out = E::put(a.transpose(), out);
    out = E::put((a + b).transpose(), out);
    E::put(a - b, out);
  }
};

// ---- Products --------------------------------------------------------------------------------

/// a * b for an R x K and a K x C matrix.
template <int R, int K, int C>
struct ProductCase : CaseBase<R * K + K * C, R * C> {
  static constexpr const char* kName = CaseName<kProduct, R, K, C>::kBuffer.s;
  template <typename T>
  GTO_HD static void run(const T* in, T* out) {
    const auto a = get<T, R, K>(in);
    const auto b = get<T, K, C>(in + R * K);
    put(a * b, out);
  }
  template <typename T, typename E>
  static void reference(const T* in, T* out) {
    const auto a = E::template load<T, R, K>(in);
    const auto b = E::template load<T, K, C>(in + R * K);
    E::put(a.lazyProduct(b), out);
  }
};

/// Products of expressions: (a + b) * c^T - 2 a.cwiseProduct(b), a * b * c, a^T * (b * v).
template <int N>
struct ExprProductCase : CaseBase<3 * N * N + N, 2 * N * N + N> {
  static constexpr const char* kName = CaseName<kExprProduct, N>::kBuffer.s;
  template <typename T>
  GTO_HD static void run(const T* in, T* out) {
    const auto a = get<T, N, N>(in);
    const auto b = get<T, N, N>(in + N * N);
    const auto c = get<T, N, N>(in + 2 * N * N);
    const auto v = get<T, N, 1>(in + 3 * N * N);
    out = put((a + b) * c.transpose() - T(2) * a.cwiseProduct(b), out);
    out = put(a * b * c, out);
    put(a.transpose() * (b * v), out);
  }
  template <typename T, typename E>
  static void reference(const T* in, T* out) {
    const auto a = E::template load<T, N, N>(in);
    const auto b = E::template load<T, N, N>(in + N * N);
    const auto c = E::template load<T, N, N>(in + 2 * N * N);
    const auto v = E::template load<T, N, 1>(in + 3 * N * N);
    out = E::put((a + b).lazyProduct(c.transpose()) - T(2) * a.cwiseProduct(b), out);
    out = E::put(a.lazyProduct(b).eval().lazyProduct(c), out);
    E::put(a.transpose().lazyProduct(b.lazyProduct(v).eval()), out);
  }
};

/// Assignments that read their own target: A = A * A, A = B * A, A = A^T, A *= B,
/// A += A^T, and overlapping blocks shifted up and down by one row.
template <int N>
struct AliasCase : CaseBase<2 * N * N, 7 * N * N> {
  static constexpr const char* kName = CaseName<kAlias, N>::kBuffer.s;
  template <typename T>
  GTO_HD static void run(const T* in, T* out) {
    const auto a = get<T, N, N>(in);
    const auto b = get<T, N, N>(in + N * N);
    auto x = a;
    x = x * x;
    out = put(x, out);
    x = a;
    x = b * x;
    out = put(x, out);
    x = a;
    x = x.transpose();
    out = put(x, out);
    x = a;
    x *= b;
    out = put(x, out);
    x = a;
    x += x.transpose();
    out = put(x, out);
    x = a;
    if constexpr (N > 1) x.template block<0, 0, N - 1, N>() = x.template block<1, 0, N - 1, N>();
    out = put(x, out);
    x = a;
    if constexpr (N > 1) x.template block<1, 0, N - 1, N>() = x.template block<0, 0, N - 1, N>();
    put(x, out);
  }
  template <typename T, typename E>
  static void reference(const T* in, T* out) {
    const auto a = E::template load<T, N, N>(in);
    const auto b = E::template load<T, N, N>(in + N * N);
    out = E::put(a.lazyProduct(a), out);
    out = E::put(b.lazyProduct(a), out);
    out = E::put(a.transpose(), out);
    out = E::put(a.lazyProduct(b), out);
    out = E::put(a + a.transpose(), out);
    auto x = a;
    if constexpr (N > 1) x.template topRows<N - 1>() = a.template bottomRows<N - 1>();
    out = E::put(x, out);
    x = a;
    if constexpr (N > 1) x.template bottomRows<N - 1>() = a.template topRows<N - 1>();
    E::put(x, out);
  }
};

/// noalias(): c.noalias() = a * b; c.noalias() += a * b; c.noalias() -= a; on a block too.
template <int N>
struct NoAliasCase : CaseBase<3 * N * N, 2 * N * N> {
  static constexpr const char* kName = CaseName<kNoAlias, N>::kBuffer.s;
  template <typename T>
  GTO_HD static void run(const T* in, T* out) {
    const auto a = get<T, N, N>(in);
    const auto b = get<T, N, N>(in + N * N);
    auto c = get<T, N, N>(in + 2 * N * N);
    c.noalias() += a * b;
    c.noalias() -= a;
    out = put(c, out);
    c.noalias() = a * b;
    c.template row<0>().noalias() = a.template row<N - 1>() * b;
    put(c, out);
  }
  template <typename T, typename E>
  static void reference(const T* in, T* out) {
    const auto a = E::template load<T, N, N>(in);
    const auto b = E::template load<T, N, N>(in + N * N);
    auto c = E::template load<T, N, N>(in + 2 * N * N);
    c += a.lazyProduct(b);
    c -= a;
    out = E::put(c, out);
    c = a.lazyProduct(b);
    c.row(0) = a.row(N - 1).lazyProduct(b);
    E::put(c, out);
  }
};

// ---- Blocks and views ------------------------------------------------------------------------

/// Reads from a 12 x 12 matrix: an N x N block, a row and a column of it, a block of an
/// expression and a block of a block.
template <int N>
struct BlockReadCase : CaseBase<2 * 144, 2 * N * N + 2 * N + 1> {
  static constexpr const char* kName = CaseName<kBlockRead, N>::kBuffer.s;
  static constexpr int r0 = (12 - N) / 2, c0 = 12 - N;
  template <typename T>
  GTO_HD static void run(const T* in, T* out) {
    const auto a = get<T, 12, 12>(in);
    const auto b = get<T, 12, 12>(in + 144);
    out = put(a.template block<r0, c0, N, N>(), out);
    out = put(a.template row<r0>().template block<0, c0, 1, N>(), out);
    out = put(a.template col<c0>().template segment<r0, N>(), out);
    out = put((a + b).template block<c0, r0, N, N>(), out);
    put(a.template block<r0, c0, N, N>().template block<N - 1, N - 1, 1, 1>().sum(), out);
  }
  template <typename T, typename E>
  static void reference(const T* in, T* out) {
    const auto a = E::template load<T, 12, 12>(in);
    const auto b = E::template load<T, 12, 12>(in + 144);
    out = E::put(a.template block<N, N>(r0, c0), out);
    out = E::put(a.row(r0).segment(c0, N), out);
    out = E::put(a.col(c0).segment(r0, N), out);
    out = E::put((a + b).template block<N, N>(c0, r0), out);
    E::put(a(r0 + N - 1, c0 + N - 1), out);
  }
};

/// Writes into a 12 x 12 matrix: a block from an expression, a row, a column, a block of a
/// block, and a block swap through a row and column view.
template <int N>
struct BlockWriteCase : CaseBase<144 + N * N, 144> {
  static constexpr const char* kName = CaseName<kBlockWrite, N>::kBuffer.s;
  static constexpr int r0 = 12 - N, c0 = (12 - N) / 2;
  template <typename T>
  GTO_HD static void run(const T* in, T* out) {
    auto m = get<T, 12, 12>(in);
    const auto x = get<T, N, N>(in + 144);
    m.template block<r0, c0, N, N>() = x * T(2) + x.transpose();
    m.template row<0>() = m.template row<11>() - m.template row<0>();
    m.template col<11>() = m.template col<0>();
    m.template block<0, 0, 6, 6>().template block<1, 2, 3, 1>() = x.template block<0, 0, 1, 1>().sum() *
                                                                  m.template block<6, 6, 3, 1>();
    m.template block<6, 0, 1, N>() += x.template row<N - 1>();
    put(m, out);
  }
  template <typename T, typename E>
  static void reference(const T* in, T* out) {
    auto m = E::template load<T, 12, 12>(in);
    const auto x = E::template load<T, N, N>(in + 144);
    m.template block<N, N>(r0, c0) = x * T(2) + x.transpose();
    m.row(0) = (m.row(11) - m.row(0)).eval();
    m.col(11) = m.col(0).eval();
    m.template block<3, 1>(1, 2) = (x(0, 0) * m.template block<3, 1>(6, 6)).eval();
    m.row(6).head(N) += x.row(N - 1);
    E::put(m, out);
  }
};

/// Vector views: segment, head, tail, read and written; ve<i> and me<i, j> of expressions.
template <int N>
struct SegmentCase : CaseBase<2 * N, 2 * N + 2> {
  static constexpr const char* kName = CaseName<kSegment, N>::kBuffer.s;
  static constexpr int s = N / 3, n = N - N / 2;
  template <typename T>
  GTO_HD static void run(const T* in, T* out) {
    auto v = get<T, N, 1>(in);
    const auto w = get<T, 1, N>(in + N);
    v.template segment<s, n>() = w.template head<n>().transpose() + v.template tail<n>();
    out = put(v, out);
    Matrix<T, 1, N> u = w;
    u.template tail<n>() = -v.template head<n>().transpose();
    out = put(u, out);
    out = put((v + w.transpose()).template ve<N - 1>(), out);
    put((v * w).template me<N - 1, 0>(), out);
  }
  template <typename T, typename E>
  static void reference(const T* in, T* out) {
    auto v = E::template load<T, N, 1>(in);
    const auto w = E::template load<T, 1, N>(in + N);
    v.template segment<n>(s) = (w.template head<n>().transpose() + v.template tail<n>()).eval();
    out = E::put(v, out);
    auto u = w;
    u.template tail<n>() = -v.template head<n>().transpose();
    out = E::put(u, out);
    out = E::put(v(N - 1) + w(N - 1), out);
    E::put(v(N - 1) * w(0), out);
  }
};

// ---- Comma initializer -----------------------------------------------------------------------

template <typename Init, typename T, int... k>
GTO_HD_INLINE void commaFill(Init&& init, const T* in, std::integer_sequence<int, k...>) {
  ((void)(init, ..., in[k + 1]));
}

/// m << in[0], in[1], ... (row-major), and the same into a block of a larger matrix.
template <int R, int C>
struct CommaCase : CaseBase<R * C, R * C + (R + 1) * (C + 1)> {
  static constexpr const char* kName = CaseName<kComma, R, C>::kBuffer.s;
  template <typename T>
  GTO_HD static void run(const T* in, T* out) {
    Matrix<T, R, C> m;
    commaFill(m << in[0], in, std::make_integer_sequence<int, R * C - 1>{});
    out = put(m, out);
    auto big = Matrix<T, R + 1, C + 1>::constant(in[0]);
    commaFill(big.template block<1, 1, R, C>() << in[0], in,
              std::make_integer_sequence<int, R * C - 1>{});
    put(big, out);
  }
  template <typename T, typename E>
  static void reference(const T* in, T* out) {
    const auto m = E::template load<T, R, C>(in);
    out = E::put(m, out);
    auto big = E::template Mat<T, R + 1, C + 1>::Constant(in[0]).eval();
    big.template block<R, C>(1, 1) = m;
    E::put(big, out);
  }
};

// ---- Reductions ------------------------------------------------------------------------------

/// sum, squaredNorm, norm, maxAbs, trace of a matrix and of an expression.
template <int R, int C>
struct ReduceCase : CaseBase<2 * R * C, 6> {
  static constexpr const char* kName = CaseName<kReduce, R, C>::kBuffer.s;
  template <typename T>
  GTO_HD static void run(const T* in, T* out) {
    const auto a = get<T, R, C>(in);
    const auto b = get<T, R, C>(in + R * C);
    out = put(a.sum(), out);
    out = put(a.squaredNorm(), out);
    out = put(a.norm(), out);
    out = put(a.maxAbs(), out);
    out = put(a.trace(), out);
    put((a - b).norm(), out);
  }
  template <typename T, typename E>
  static void reference(const T* in, T* out) {
    const auto a = E::template load<T, R, C>(in);
    const auto b = E::template load<T, R, C>(in + R * C);
    out = E::put(a.sum(), out);
    out = E::put(a.squaredNorm(), out);
    out = E::put(a.norm(), out);
    out = E::put(a.cwiseAbs().maxCoeff(), out);
    out = E::put(a.trace(), out);
    E::put((a - b).norm(), out);
  }
};

/// Vectors: dot (free and member, column and row), normalized, outer, norm of a sum.
template <int N>
struct VectorCase : CaseBase<2 * N, 4 + N + N * N> {
  static constexpr const char* kName = CaseName<kVector, N>::kBuffer.s;
  template <typename T>
  GTO_HD static void run(const T* in, T* out) {
    const auto a = get<T, N, 1>(in);
    const auto b = get<T, N, 1>(in + N);
    out = put(dot(a, b), out);
    out = put(a.dot(b), out);
    out = put(dot(a.transpose(), b + a), out);
    out = put((a + b).norm(), out);
    out = put(a.normalized(), out);
    put(outer(a, b), out);
  }
  template <typename T, typename E>
  static void reference(const T* in, T* out) {
    const auto a = E::template load<T, N, 1>(in);
    const auto b = E::template load<T, N, 1>(in + N);
    out = E::put(a.dot(b), out);
    out = E::put(a.dot(b), out);
    out = E::put(a.dot(b + a), out);
    out = E::put((a + b).norm(), out);
    out = E::put(a.normalized(), out);
    E::put(a * b.transpose(), out);
  }
};

/// outer(a, b) of an N- and an M-vector.
template <int N, int M>
struct OuterCase : CaseBase<N + M, N * M> {
  static constexpr const char* kName = CaseName<kOuter, N, M>::kBuffer.s;
  template <typename T>
  GTO_HD static void run(const T* in, T* out) {
    put(outer(get<T, N, 1>(in), get<T, M, 1>(in + N)), out);
  }
  template <typename T, typename E>
  static void reference(const T* in, T* out) {
    E::put(E::template load<T, N, 1>(in) * E::template load<T, M, 1>(in + N).transpose(), out);
  }
};

/// cross (free, member, of expressions, of row vectors), skew(v) and skew(v) * w.
struct CrossCase : CaseBase<6, 24> {
  static constexpr const char* kName = "cross<3>";
  template <typename T>
  GTO_HD static void run(const T* in, T* out) {
    const auto a = get<T, 3, 1>(in);
    const auto b = get<T, 3, 1>(in + 3);
    out = put(cross(a, b), out);
    out = put(a.cross(b), out);
    out = put(cross(a + b, T(2) * b), out);
    out = put(cross(a.transpose(), b.transpose()), out);
    out = put(skew(a), out);
    put(skew(a) * b, out);
  }
  template <typename T, typename E>
  static void reference(const T* in, T* out) {
    const auto a = E::template load<T, 3, 1>(in);
    const auto b = E::template load<T, 3, 1>(in + 3);
    out = E::put(a.cross(b), out);
    out = E::put(a.cross(b), out);
    out = E::put((a + b).cross(T(2) * b), out);
    out = E::put(a.transpose().cross(b.transpose()), out);
    typename E::template Mat<T, 3, 3> s;
    s << T(0), -a(2), a(1), a(2), T(0), -a(0), -a(1), a(0), T(0);
    out = E::put(s, out);
    E::put(a.cross(b), out);
  }
};

// ---- Size sweeps -----------------------------------------------------------------------------

#ifndef GTO_TEST_REDUCED_SIZES
/// Squares 1..12 and four non-square shapes.
template <template <int, int> class Case>
using ShapeSweep = CaseList<Case<1, 1>, Case<2, 2>, Case<3, 3>, Case<4, 4>, Case<5, 5>, Case<6, 6>,
                            Case<7, 7>, Case<8, 8>, Case<9, 9>, Case<10, 10>, Case<11, 11>,
                            Case<12, 12>, Case<1, 12>, Case<12, 1>, Case<3, 7>, Case<7, 3>>;
/// Sizes 1..12.
template <template <int> class Case>
using SizeSweep = CaseList<Case<1>, Case<2>, Case<3>, Case<4>, Case<5>, Case<6>, Case<7>, Case<8>,
                           Case<9>, Case<10>, Case<11>, Case<12>>;
#else
/// Reduced sweep (see case.h): squares 1, 2, 3, 7, 12 (one element, the smallest with
/// off-diagonal entries, small and larger non-powers of two, the maximum) and the same four
/// non-square shapes.
template <template <int, int> class Case>
using ShapeSweep = CaseList<Case<1, 1>, Case<2, 2>, Case<3, 3>, Case<7, 7>, Case<12, 12>,
                            Case<1, 12>, Case<12, 1>, Case<3, 7>, Case<7, 3>>;
/// Reduced sweep: sizes 1, 2, 3, 7, 12.
template <template <int> class Case>
using SizeSweep = CaseList<Case<1>, Case<2>, Case<3>, Case<7>, Case<12>>;
#endif

template <int N>
using SquareProduct = ProductCase<N, N, N>;
/// N x N times N x 1; for N = 1 a 1 x 2 row times a 2 x 1 column, since 1 x 1 x 1 is already
/// SquareProduct<1> (the harness requires distinct case names).
template <int N>
using MatVecProduct = ProductCase<N, (N == 1 ? 2 : N), 1>;
template <int N>
using SquareOuter = OuterCase<N, N>;

}  // namespace core

/// Coefficient-wise operations, constants, transpose.
using CoreCwiseCases =
    typename ConcatCases<core::ShapeSweep<core::CwiseCase>, core::ShapeSweep<core::ScalarCase>,
                         core::ShapeSweep<core::CompoundCase>, core::ShapeSweep<core::ConstantsCase>,
                         core::ShapeSweep<core::TransposeCase>>::type;
/// Products and assignment semantics (aliasing, noalias).
using CoreProductCases = typename ConcatCases<
    core::SizeSweep<core::SquareProduct>, core::SizeSweep<core::MatVecProduct>,
    CaseList<core::ProductCase<1, 12, 1>, core::ProductCase<12, 1, 12>, core::ProductCase<2, 3, 4>,
             core::ProductCase<4, 3, 2>, core::ProductCase<3, 12, 5>, core::ProductCase<1, 5, 7>,
             core::ProductCase<7, 5, 1>, core::ProductCase<1, 7, 12>>,
    core::SizeSweep<core::ExprProductCase>, core::SizeSweep<core::AliasCase>,
    core::SizeSweep<core::NoAliasCase>>::type;
/// Blocks, vector views, comma initializer.
using CoreBlockCases =
    typename ConcatCases<core::SizeSweep<core::BlockReadCase>, core::SizeSweep<core::BlockWriteCase>,
                         core::SizeSweep<core::SegmentCase>, core::ShapeSweep<core::CommaCase>>::type;
/// Reductions and vector helpers.
using CoreReduceCases = typename ConcatCases<
    core::ShapeSweep<core::ReduceCase>, core::SizeSweep<core::VectorCase>,
    core::SizeSweep<core::SquareOuter>,
    CaseList<core::OuterCase<3, 5>, core::OuterCase<5, 3>, core::OuterCase<1, 12>,
             core::OuterCase<12, 1>, core::CrossCase>>::type;

/// Every core case: the list the host tests and the CUDA harness run.
using CoreCases =
    typename ConcatCases<CoreCwiseCases, CoreProductCases, CoreBlockCases, CoreReduceCases>::type;

}  // namespace gto::test
