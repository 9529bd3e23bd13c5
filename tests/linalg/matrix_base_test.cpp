#include <gtest/gtest.h>

#include "gto/linalg/matrix.h"

namespace {

TEST(MatrixBase, ElementAccessIsRowMajorAndAgrees) {
  gto::Matrix<float, 2, 3> m = gto::Matrix<float, 2, 3>::zero();
  m.me<1, 2>() = 7.0f;
  m(0, 1) = 3.0f;
  EXPECT_EQ(m[5], 7.0f);
  EXPECT_EQ(m[1], 3.0f);
  EXPECT_EQ((m.me<0, 1>()), 3.0f);
  gto::Vector<double, 4> v = gto::Vector<double, 4>::constant(2.5);
  v.ve<3>() = -1.0;
  EXPECT_EQ(v[3], -1.0);
  EXPECT_EQ(v[0], 2.5);
}

TEST(MatrixBase, IdentityOfNonSquareShape) {
  const auto m = gto::Matrix<double, 2, 4>::identity();
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 4; ++j) EXPECT_EQ(m(i, j), i == j ? 1.0 : 0.0);
}

}  // namespace
