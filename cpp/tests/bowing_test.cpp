#include "violinhand/motion/bowing.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace violinhand {
namespace {

constexpr double kQuarterAt72 = 60.0 / 72.0;  // seconds

FingeredNote Note(double onset_s, double duration_s, int string, int slur = -1) {
  FingeredNote n;
  n.onset_s = onset_s;
  n.duration_s = duration_s;
  n.string = string;
  n.pitch_midi = ViolinModel().open_pitch_midi[string];
  n.slur = slur;
  return n;
}

// Distance from point p to the line through a with unit direction u.
double DistanceToLine(const glm::dvec3& p, const glm::dvec3& a, const glm::dvec3& u) {
  return glm::length(glm::cross(p - a, u));
}

TEST(Bowing, ASlurUsesTheWholeBowUnlessThatIsTooFast) {
  // Four quarters under one slur (3.33 s: whole bow at 0.195 m/s), then a separate eighth
  // (0.417 s: the whole hair would need 1.56 m/s, over the 0.8 m/s limit).
  const double q = kQuarterAt72;
  std::vector<FingeredNote> notes;
  for (int i = 0; i < 4; ++i) notes.push_back(Note(i * q, q, kStringA, 7));
  notes.push_back(Note(4 * q, 0.5 * q, kStringA));
  const BowOptions options;
  const Bowing bowing = PlanBowing(ViolinModel(), notes, options);
  ASSERT_EQ(bowing.strokes.size(), 2u);
  const BowStroke& slur = bowing.strokes[0];
  EXPECT_EQ(slur.direction, BowDirection::kDown);
  EXPECT_EQ(slur.first_note, 0);
  EXPECT_EQ(slur.last_note, 3);
  EXPECT_DOUBLE_EQ(slur.from_position, 0.0);
  EXPECT_DOUBLE_EQ(slur.to_position, 1.0);
  const ViolinModel violin;
  EXPECT_NEAR(bowing.At(violin, 2 * q).velocity_mps, 0.65 / (4 * q), 1e-12);
  const BowStroke& eighth = bowing.strokes[1];
  EXPECT_EQ(eighth.direction, BowDirection::kUp);
  // 0.8 m/s for 0.4167 s covers 0.3333 m: 51.3 % of the hair.
  EXPECT_NEAR(eighth.to_position, 1.0 - 0.8 * 0.5 * q / 0.65, 1e-12);
  EXPECT_NEAR(bowing.At(violin, 4.2 * q).velocity_mps, -0.8, 1e-12);
}

TEST(Bowing, TheBowReversesExactlyAtBowChangesAndStaysOnTheHair) {
  // Separate notes and slurs in turn, with a rest: every stroke alternates direction.
  const double q = kQuarterAt72;
  const std::vector<FingeredNote> notes = {Note(0, q, kStringG),
                                           Note(q, 0.5 * q, kStringD, 1),
                                           Note(1.5 * q, 0.5 * q, kStringD, 1),
                                           Note(2 * q, 0.25 * q, kStringA),
                                           Note(2.25 * q, 0.25 * q, kStringA),
                                           Note(3 * q, 2 * q, kStringE, 2),
                                           Note(5 * q, 2 * q, kStringE, 2),
                                           Note(7 * q, q, kStringG)};
  const ViolinModel violin;
  const Bowing bowing = PlanBowing(violin, notes, BowOptions());
  ASSERT_EQ(bowing.strokes.size(), 6u);
  for (size_t k = 0; k < bowing.strokes.size(); ++k) {
    const BowStroke& s = bowing.strokes[k];
    EXPECT_EQ(s.direction, k % 2 ? BowDirection::kUp : BowDirection::kDown);
    const double inside = bowing.At(violin, 0.5 * (s.start_s + s.end_s)).velocity_mps;
    EXPECT_EQ(inside > 0.0, s.direction == BowDirection::kDown);
    if (k == 0) continue;
    const BowStroke& previous = bowing.strokes[k - 1];
    if (previous.end_s == s.start_s) {
      // The sign flips at the change and nowhere else.
      const double before = bowing.At(violin, s.start_s - 1e-9).velocity_mps;
      const double after = bowing.At(violin, s.start_s).velocity_mps;
      EXPECT_LT(before * after, 0.0) << "stroke " << k;
    } else {
      EXPECT_EQ(bowing.At(violin, 0.5 * (previous.end_s + s.start_s)).velocity_mps, 0.0);
    }
  }
  double previous_position = bowing.At(violin, 0.0).position;
  for (double t = 0.0; t < 8 * q; t += 1e-3) {
    const BowFrame f = bowing.At(violin, t);
    EXPECT_GE(f.position, 0.0);
    EXPECT_LE(f.position, 1.0);
    EXPECT_LE(std::abs(f.position - previous_position), 1e-3 * 0.8 / 0.65 + 1e-12);
    previous_position = f.position;
  }
}

TEST(Bowing, TheHairTouchesTheBowedStringsAndClearsTheOthers) {
  const ViolinModel violin;
  const BowOptions options;
  const double x = violin.string_length_m - options.bridge_distance_m;
  const std::vector<std::array<int, 2>> cases = {{0, -1}, {1, -1}, {2, -1}, {3, -1},
                                                 {0, 1},  {1, 2},  {2, 3}};
  double previous_single_tilt = 1e9;
  for (const auto& strings : cases) {
    const double tilt = BowTilt(violin, strings, x);
    const glm::dmat4 pose = BowPose(violin, strings, x, tilt, 0.3, options.hair_length_m);
    const glm::dmat3 r(pose);
    EXPECT_NEAR(glm::determinant(r), 1.0, 1e-12);
    const glm::dmat3 rtr = glm::transpose(r) * r;
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) EXPECT_NEAR(rtr[i][j], i == j ? 1.0 : 0.0, 1e-12);
    }
    const glm::dvec3 hair(pose[0]);
    const glm::dvec3 origin(pose[3]);
    const glm::dvec3 contact = origin + 0.3 * options.hair_length_m * hair;
    EXPECT_NEAR(contact.x, x, 1e-12);  // at the bridge distance, across the strings
    EXPECT_NEAR(hair.x, 0.0, 1e-12);
    EXPECT_LT(hair.y, 0.0);  // frog on the E side, tip over the G side
    for (int s = 0; s < kStringCount; ++s) {
      const double clearance = DistanceToLine(StringPoint(violin, s, x), origin, hair) -
                               0.5 * violin.string_diameter_m[s];
      const bool bowed = s == strings[0] || s == strings[1];
      if (bowed) {
        EXPECT_NEAR(clearance, 0.0, 5e-5) << "string " << s;
      } else {
        EXPECT_GT(clearance, 5e-4) << "string " << s << " touched bowing " << strings[0];
      }
    }
    if (strings[1] < 0) {
      // The bow turns one way from G to E.
      EXPECT_LT(tilt, previous_single_tilt);
      previous_single_tilt = tilt;
    }
  }
  EXPECT_THROW(BowTilt(violin, {0, 2}, x), std::invalid_argument);
  EXPECT_THROW(BowTilt(violin, {4, -1}, x), std::out_of_range);
}

TEST(Bowing, StringCrossingsTiltTheBowSmoothlyAndChordsSplitInTwo) {
  const ViolinModel violin;
  const double q = kQuarterAt72;
  std::vector<FingeredNote> notes = {Note(0, q, kStringG), Note(q, q, kStringE)};
  for (int s = 0; s < 3; ++s) notes.push_back(Note(2 * q, q, s));  // G D A chord
  const Bowing bowing = PlanBowing(violin, notes, BowOptions());
  EXPECT_EQ(bowing.At(violin, 0.5 * q).strings, (std::array<int, 2>{0, -1}));
  EXPECT_EQ(bowing.At(violin, 1.5 * q).strings, (std::array<int, 2>{3, -1}));
  EXPECT_EQ(bowing.At(violin, 2.2 * q).strings, (std::array<int, 2>{0, 1}));
  EXPECT_EQ(bowing.At(violin, 2.7 * q).strings, (std::array<int, 2>{1, 2}));
  // The bow's axes turn continuously, most quickly through the crossing from G to E.
  glm::dvec3 previous_hair(bowing.At(violin, 0.0).pose[0]);
  const double dt = 1e-3;
  for (double t = dt; t < 3 * q; t += dt) {
    const glm::dvec3 hair(bowing.At(violin, t).pose[0]);
    EXPECT_LT(std::acos(std::min(1.0, glm::dot(hair, previous_hair))), 0.05) << "t " << t;
    previous_hair = hair;
  }
}

TEST(Bowing, OptionsOutOfRangeAreRejected) {
  BowOptions options;
  EXPECT_NO_THROW(options.Validate());
  options.hair_length_m = 0.8;
  EXPECT_THROW(options.Validate(), std::invalid_argument);
  options = BowOptions();
  options.max_bow_speed_mps = 0.0;
  EXPECT_THROW(options.Validate(), std::invalid_argument);
  EXPECT_THROW(PlanBowing(ViolinModel(), {}, BowOptions()).At(ViolinModel(), 0.0),
               std::invalid_argument);
}

}  // namespace
}  // namespace violinhand
