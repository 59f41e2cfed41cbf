#include "sincos.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

namespace violinhand::internal {
namespace {

// 2^-51: two units in the last place of 1.
constexpr double kTolerance = 4.440892098500626e-16;

void ExpectMatchesLibm(const std::vector<double>& angles) {
  std::vector<double> cosines(angles.size()), sines(angles.size());
  SinCosMany(static_cast<int>(angles.size()), angles.data(), cosines.data(), sines.data());
  for (size_t i = 0; i < angles.size(); ++i) {
    ASSERT_NEAR(cosines[i], std::cos(angles[i]), kTolerance) << "cos(" << angles[i] << ")";
    ASSERT_NEAR(sines[i], std::sin(angles[i]), kTolerance) << "sin(" << angles[i] << ")";
  }
}

TEST(SinCosMany, MatchesLibmOnJointAngles) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> angle(-2.0 * M_PI, 2.0 * M_PI);
  std::vector<double> angles(200001);
  for (double& a : angles) a = angle(rng);
  ExpectMatchesLibm(angles);
}

TEST(SinCosMany, MatchesLibmAtQuadrantBoundariesAndFarOut) {
  std::vector<double> angles;
  for (int k = -40; k <= 40; ++k) {
    const double boundary = k * M_PI / 4.0;
    for (double offset : {-1e-12, 0.0, 1e-12}) angles.push_back(boundary + offset);
  }
  for (double far : {1e3, -2.5e4, 9.99e5, -kSinCosReducedLimit}) angles.push_back(far);
  angles.push_back(0.0);
  angles.push_back(-0.0);
  angles.push_back(1e-300);
  ExpectMatchesLibm(angles);
}

TEST(SinCosMany, AnglesBeyondTheReductionGoToLibm) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<double> angles = {0.3, 1e9, -3e15};
  ExpectMatchesLibm(angles);
  double c[2], s[2];
  const double with_nan[2] = {0.3, nan};
  SinCosMany(2, with_nan, c, s);
  EXPECT_DOUBLE_EQ(c[0], std::cos(0.3));
  EXPECT_TRUE(std::isnan(c[1]) && std::isnan(s[1]));
}

}  // namespace
}  // namespace violinhand::internal
