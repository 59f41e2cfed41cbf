#include "violinhand/violin.hpp"

#include <algorithm>
#include <cmath>
#include <random>

#include <gtest/gtest.h>

namespace violinhand {
namespace {

TEST(Violin, DefaultModelIsValid) { EXPECT_NO_THROW(ViolinModel().Validate()); }

TEST(Violin, StopPointsFollowTheEqualTemperedFormula) {
  const ViolinModel violin;
  for (int s = 0; s < kStringCount; ++s) {
    for (int n = 0; n <= HighestSemitone(violin); ++n) {
      const StopPoint stop = StopPointOf(violin, s, n);
      const double expected = 0.328 * (1.0 - std::pow(2.0, -n / 12.0));
      EXPECT_NEAR(stop.x_m, expected, 1e-15);
      EXPECT_NEAR(stop.fingerboard_point.x, expected, 1e-15);
      EXPECT_NEAR(SemitonesAt(violin, stop.x_m), n, 1e-9);
    }
  }
  // The octave lies at half the string, the fifth at a third.
  EXPECT_NEAR(StopDistance(violin, 12), 0.164, 1e-15);
  EXPECT_NEAR(StopDistance(violin, 7), 0.328 * (1.0 - std::pow(2.0, -7.0 / 12.0)), 1e-15);
}

TEST(Violin, StopsOnOneStringAreMonotoneAndShrink) {
  const ViolinModel violin;
  double previous_x = -1.0, previous_gap = 1.0;
  for (int n = 0; n <= HighestSemitone(violin); ++n) {
    const double x = StopPointOf(violin, kStringA, n).x_m;
    EXPECT_GT(x, previous_x);
    if (n > 1) EXPECT_LT(x - previous_x, previous_gap);
    if (n > 0) previous_gap = x - previous_x;
    previous_x = x;
  }
}

TEST(Violin, HighestStopLiesOnTheFingerboard) {
  const ViolinModel violin;
  const int highest = HighestSemitone(violin);
  EXPECT_LE(StopDistance(violin, highest), violin.fingerboard_length_m - violin.fingerboard_end_margin_m);
  EXPECT_GT(StopDistance(violin, highest + 1), violin.fingerboard_length_m - violin.fingerboard_end_margin_m);
  EXPECT_THROW(StopPointOf(violin, kStringG, highest + 1), std::out_of_range);
  EXPECT_THROW(StopPointOf(violin, 4, 0), std::out_of_range);
  EXPECT_THROW(StopPointOf(violin, 0, -1), std::out_of_range);
}

TEST(Violin, PlacementsOfAPitch) {
  const ViolinModel violin;
  EXPECT_TRUE(PlacementsOf(violin, 54).empty()) << "F#3 lies below the G string";
  const auto g3 = PlacementsOf(violin, 55);
  ASSERT_EQ(g3.size(), 1u);
  EXPECT_EQ(g3[0].string, kStringG);
  EXPECT_EQ(g3[0].semitones, 0);
  const auto a4 = PlacementsOf(violin, 69);  // open A, or stopped on D and G
  ASSERT_EQ(a4.size(), 3u);
  EXPECT_EQ(a4[0].string, kStringG);
  EXPECT_EQ(a4[0].semitones, 14);
  EXPECT_EQ(a4[2].string, kStringA);
  EXPECT_EQ(a4[2].semitones, 0);
  for (const auto& p : PlacementsOf(violin, 81)) {
    EXPECT_EQ(violin.open_pitch_midi[p.string] + p.semitones, 81);
  }
}

TEST(Violin, StringsSitAboveTheFingerboardAtTheirHeights) {
  const ViolinModel violin;
  for (int s = 0; s < kStringCount; ++s) {
    const StopPoint nut = StopPointOf(violin, s, 0);
    const double radius = 0.5 * violin.string_diameter_m[s];
    // Height of the string's underside above the fingerboard at the nut, measured along the normal.
    const double gap = glm::dot(nut.resting_point - nut.fingerboard_point, nut.surface_normal) - radius;
    EXPECT_NEAR(gap, violin.string_height_nut_m[s], 1e-9);
    // Spacing at the nut and at the bridge.
    EXPECT_NEAR(StringLateral(violin, s, 0.0), (s - 1.5) / 3.0 * 0.0167, 1e-15);
    EXPECT_NEAR(StringLateral(violin, s, 0.328), (s - 1.5) / 3.0 * 0.034, 1e-15);
    // The pad target lies on the pressed string, below the unpressed one.
    const StopPoint mid = StopPointOf(violin, s, 7);
    EXPECT_GT(HeightAboveString(violin, s, mid.resting_point + 0.001 * mid.surface_normal), 0.0);
    EXPECT_LT(HeightAboveString(violin, s, mid.pad_target), 0.0);
    EXPECT_NEAR(glm::length(mid.surface_normal), 1.0, 1e-15);
  }
}

TEST(Violin, SignedDistanceSeparatesInsideFromOutside) {
  const ViolinModel violin;
  const double x = 0.05;
  EXPECT_NEAR(SignedDistanceToInstrument(violin, {x, 0.0, 0.002}), 0.002, 1e-12);
  EXPECT_LT(SignedDistanceToInstrument(violin, {x, 0.0, -0.002}), 0.0);
  EXPECT_LT(SignedDistanceToInstrument(violin, {x, 0.0, -0.015}), 0.0) << "inside the neck";
  EXPECT_GT(SignedDistanceToInstrument(violin, {x, 0.0, -0.05}), 0.0) << "below the neck";
  EXPECT_GT(SignedDistanceToInstrument(violin, {x, 0.03, -0.005}), 0.0) << "beside the fingerboard";
  for (double a : {0.3, 1.0, 1.57, 2.5}) {
    const glm::dvec3 p = NeckSurfacePoint(violin, x, a);
    EXPECT_NEAR(SignedDistanceToInstrument(violin, p), 0.0, 2e-3);
  }
  // Where the fingerboard's underside meets the neck, inside the wood: the depth below the
  // nearest outer surface (the side of the neck, sampled densely around its cross-section),
  // not the zero of a face that two touching solids share.
  const glm::dvec3 seam = NeckSurfacePoint(violin, x, 0.0) + glm::dvec3(0.0, 0.007, 0.0);
  double nearest = 1e9;
  for (int i = 0; i <= 2000; ++i) {
    nearest = std::min(nearest, glm::distance(seam, NeckSurfacePoint(violin, x, M_PI * i / 2000)));
  }
  EXPECT_LT(SignedDistanceToInstrument(violin, seam), -0.5 * nearest);
}

TEST(Violin, InstrumentDistanceBoundNeverExceedsTheDistance) {
  // The default violin, and one whose neck is shallower than the fingerboard is wide and
  // whose fingerboard narrows toward its end, where the bound's lateral factor and widest
  // half-width come from the other ends.
  ViolinModel narrowing;
  narrowing.fingerboard_width_nut_m = 0.044;
  narrowing.fingerboard_width_end_m = 0.030;
  narrowing.neck_depth_nut_m = 0.012;
  narrowing.neck_depth_heel_m = 0.018;
  for (const ViolinModel& violin : {ViolinModel(), narrowing}) {
    const InstrumentDistanceBound bound(violin);
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> x(-0.05, 0.40), yz(-0.08, 0.08);
    int positive = 0, clear = 0;
    for (int i = 0; i < 200000; ++i) {
      const glm::dvec3 p(x(rng), yz(rng), yz(rng));
      const double distance = SignedDistanceToInstrument(violin, p);
      ASSERT_LE(bound(p), distance) << p.x << " " << p.y << " " << p.z;
      if (distance > 0.01) {
        ++clear;
        positive += bound(p) > 0.0;
      }
    }
    // Useful: most points a centimetre clear of the wood are known to be clear.
    EXPECT_GT(positive, 0.8 * clear);
    // Over the crown the distance is the height, and so is the bound (less its nanometre).
    EXPECT_NEAR(bound({0.1, 0.0, 0.02}), 0.02, 2e-9);
  }
}

TEST(Violin, PlayingPoseIsARigidTransformThatTiltsTheESideDown) {
  const ViolinModel violin;
  const glm::dmat4 m = ViolinToWorld(violin);
  const glm::dmat3 r(m);
  const glm::dmat3 should_be_identity = glm::transpose(r) * r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) EXPECT_NEAR(should_be_identity[i][j], i == j ? 1.0 : 0.0, 1e-12);
  EXPECT_NEAR(glm::determinant(r), 1.0, 1e-12);
  EXPECT_LT(r[1].y, 0.0) << "E side (+y) lower than the G side";
  EXPECT_GT(r[2].y, 0.0) << "top plate faces up";
  EXPECT_LT(r[0].z, 0.0) << "strings run from the scroll toward the player";
  EXPECT_GT(r[0].y, -1.0);
  const glm::dvec4 nut = m * glm::dvec4(0, 0, 0, 1);
  EXPECT_NEAR(nut.y, violin.pose.nut_position_m.y, 1e-15);
}

TEST(Violin, ValidateNamesTheBadField) {
  ViolinModel violin;
  violin.string_length_m = -1.0;
  try {
    violin.Validate();
    FAIL() << "expected invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("string_length_m"), std::string::npos);
  }
}

}  // namespace
}  // namespace violinhand
