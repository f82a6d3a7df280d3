#include "planner/extraction/principal_stretch.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <cmath>
#include <vector>

namespace flexcast {
namespace {

TEST(SimulationPrincipalStretch, RigidMotionHasStretchOne) {
  const Eigen::Vector3d a(0, 0, 0), b(3, 0.5, 0.2), c(0.7, 2, -0.4);
  const TriangleRest rest = triangle_rest(a, b, c);
  const Eigen::Matrix3d r =
      Eigen::AngleAxisd(1.234, Eigen::Vector3d(1, -2, 0.5).normalized()).toRotationMatrix();
  const Eigen::Vector3d t(10, -20, 30);
  const auto f = deformation_gradient(rest, r * a + t, r * b + t, r * c + t);
  EXPECT_NEAR(max_principal_stretch(f), 1.0, 1e-6);
  // The projection of a rotated gradient is that rotation.
  EXPECT_LT((closest_rotation(f) - f).norm(), 1e-9);
}

TEST(SimulationPrincipalStretch, UniaxialStretchIsItsFactor) {
  const Eigen::Vector3d a(0, 0, 0), b(1, 0, 0), c(0, 1, 0);
  const TriangleRest rest = triangle_rest(a, b, c);
  const auto f = deformation_gradient(rest, a, 1.3 * b, c);
  EXPECT_NEAR(max_principal_stretch(f), 1.3, 1e-12);
  const auto r = closest_rotation(f);
  EXPECT_NEAR((r.transpose() * r - Eigen::Matrix2d::Identity()).norm(), 0, 1e-12);
}

TEST(SimulationPrincipalStretch, ShearMatchesSingularValue) {
  const Eigen::Vector3d a(0, 0, 0), b(1, 0, 0), c(0, 1, 0);
  const TriangleRest rest = triangle_rest(a, b, c);
  const auto f = deformation_gradient(rest, a, b, Eigen::Vector3d(0.5, 1, 0));
  Eigen::JacobiSVD<Eigen::Matrix<double, 3, 2>> svd(f);
  EXPECT_NEAR(max_principal_stretch(f), svd.singularValues()[0], 1e-12);
}

// The polar rotation U Vᵀ from Eigen's SVD of F (thin U: 3×2).
Eigen::Matrix<double, 3, 2> svd_rotation(const Eigen::Matrix<double, 3, 2>& f) {
  const Eigen::MatrixXd dynamic = f;  // thin U needs a dynamic-size matrix
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(dynamic, Eigen::ComputeThinU | Eigen::ComputeThinV);
  return svd.matrixU() * svd.matrixV().transpose();
}

TEST(SimulationPrincipalStretch, ClosestRotationIsThePolarFactorOfTheSvd) {
  // Sheared, stretched, compressed and turned gradients, the last two with their columns 0.5° and
  // 0.001° apart (the second is past the closed form's cancellation bound and takes the frame).
  std::vector<Eigen::Matrix<double, 3, 2>> gradients(5);
  gradients[0] << 1.2, 0.3, -0.1, 0.9, 0.4, 0.2;
  gradients[1] << 0.3, -0.8, 2.0, 0.1, -0.5, 1.5;
  gradients[2] << 0.05, 0.0, 0.0, 0.07, 0.01, -0.02;
  for (int k = 3; k < 5; ++k) {
    const double angle = (k == 3 ? 0.5 : 0.001) * M_PI / 180;
    gradients[k] << 1, 2 * std::cos(angle), 0, 2 * std::sin(angle), 0, 0;
  }
  for (std::size_t k = 0; k < gradients.size(); ++k) {
    SCOPED_TRACE(k);
    const auto r = closest_rotation(gradients[k]);
    EXPECT_NEAR((r.transpose() * r - Eigen::Matrix2d::Identity()).norm(), 0, 1e-9);
    EXPECT_LT((r - svd_rotation(gradients[k])).norm(), k == 4 ? 1e-6 : 1e-9);
  }
}

}  // namespace
}  // namespace flexcast
