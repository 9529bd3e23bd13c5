/// @file
/// The core of gto/linalg: Matrix and its expression templates, views, comma initializer
/// and reductions (everything but the factorizations and rotations). See gto/linalg.h.
#pragma once

#include "gto/linalg/scalar_math.h"
#include "gto/linalg/expression.h"
#include "gto/linalg/matrix.h"
#include "gto/linalg/cwise.h"
#include "gto/linalg/product.h"
#include "gto/linalg/transpose.h"
#include "gto/linalg/block.h"
#include "gto/linalg/comma_init.h"
#include "gto/linalg/reductions.h"
