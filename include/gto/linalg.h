/// @file
/// gto/linalg: compile-time-sized, compile-time-indexed small matrices for host and device.
///
/// Everything is header-only and GTO_HD. An expression's entries are computed by
/// `coeff<i, j>()` with i, j known at compile time, so in a kernel an expression tree
/// becomes straight-line code on registers: no runtime indexing, no local memory.
///
/// Types: Matrix<T, R, C> (row-major plain array; standard-layout, trivially copyable),
/// Vector<T, N> = Matrix<T, N, 1>. All expressions derive from ExprBase<E, T, R, C>.
///
/// Spelling (Eigen's, so Eigen users guess right):
///  - members for what acts on one expression: a.transpose(), a.block<r0, c0, R, C>(),
///    a.row<i>(), a.col<j>(), v.segment<s, n>(), v.head<n>(), v.tail<n>(), a.eval(),
///    a.cast<U>(), a.squaredNorm(), a.norm(), a.normalized(), a.trace(), a.sum(),
///    a.maxAbs(), a.me<i, j>(), v.ve<i>(), m.noalias(), Matrix::zero()/identity()/constant(v),
///    Matrix::load(p), m.store(p);
///  - operators: a + b, a - b, -a, a * b (matrix product), a * s, s * a, a / s,
///    +=, -=, *= (scalar or square matrix), /= scalar, m << v0, v1, ... (comma initializer);
///  - free functions for what combines two: dot(a, b), cross(a, b), outer(a, b),
///    cwiseProduct(a, b), plus skew(v) and transpose(a). Eigen's members a.dot(b),
///    a.cross(b), a.cwiseProduct(b) exist too and call the free functions.
///
/// Assignment to a Matrix or block evaluates into a temporary, so `A = A * A` is correct;
/// `m.noalias() = e` (and +=, -=) writes directly and is only correct if e does not read m.
/// Expressions hold leaf matrices by reference: keep them only while their operands live.
#pragma once

#include "gto/linalg/core.h"

// ---- Factorizations and rotations (added by their owners) ---------------------------------
#include "gto/linalg/lu.h"
#include "gto/linalg/cholesky.h"
#include "gto/linalg/rotation.h"
