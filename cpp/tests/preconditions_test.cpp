// Preconditions that Python can reach: each one throws std::invalid_argument or
// std::out_of_range (ValueError, IndexError) with a message naming what is wrong, rather than
// returning NaN, reading out of bounds or overflowing.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

#include "violinhand/hand.hpp"
#include "violinhand/mlp.hpp"
#include "violinhand/motion/timeline.hpp"
#include "violinhand/violin.hpp"

namespace violinhand {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Runs `call`, expecting an Exception whose message contains `needle`.
template <typename Exception, typename Call>
void ExpectThrowNaming(Call call, const std::string& needle) {
  try {
    call();
    ADD_FAILURE() << "expected an exception naming " << needle;
  } catch (const Exception& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

TEST(Preconditions, SemitonesAtNeedsAPointBeforeTheBridge) {
  const ViolinModel violin;
  EXPECT_NEAR(SemitonesAt(violin, StopDistance(violin, 7.0)), 7.0, 1e-12);
  for (double x : {violin.string_length_m, 1.0, kNaN}) {
    ExpectThrowNaming<std::invalid_argument>([&] { SemitonesAt(violin, x); }, "x_m");
  }
}

TEST(Preconditions, ViolinPoseMustBeFinite) {
  ViolinModel violin;
  violin.pose.yaw_rad = kNaN;
  ExpectThrowNaming<std::invalid_argument>([&] { violin.Validate(); }, "pose");
  violin = ViolinModel();
  violin.pose.nut_position_m.y = std::numeric_limits<double>::infinity();
  ExpectThrowNaming<std::invalid_argument>([&] { violin.Validate(); }, "nut_position_m");
}

TEST(Preconditions, StringAndStopIndicesAreRangeChecked) {
  const ViolinModel violin;
  ExpectThrowNaming<std::out_of_range>([&] { StringPoint(violin, 4, 0.1); }, "string");
  ExpectThrowNaming<std::out_of_range>([&] { StopPointOf(violin, -1, 3); }, "string");
  ExpectThrowNaming<std::out_of_range>([&] { StopPointOf(violin, 0, 1 << 30); }, "semitones");
}

TEST(Preconditions, DigitValidateCatchesFieldsPythonCanSet) {
  const HandModel adult = HandModel::Adult();
  DigitModel digit = adult.digits[kIndex];
  EXPECT_NO_THROW(digit.Validate());
  digit.pad_angle_rad = kNaN;
  ExpectThrowNaming<std::invalid_argument>([&] { digit.Validate(); }, "index.pad_angle_rad");
  digit = adult.digits[kIndex];
  digit.segment_length_m[1] = 1.0;  // a metre-long phalanx
  ExpectThrowNaming<std::invalid_argument>([&] { digit.Validate(); }, "segment_length_m[1]");
  digit = adult.digits[kIndex];
  digit.flexion2 = {kNaN, 1.0};
  ExpectThrowNaming<std::invalid_argument>([&] { digit.Validate(); }, "flexion2");
  HandModel hand = adult;
  hand.digits[kRing].pad_angle_rad = 2.0;
  ExpectThrowNaming<std::invalid_argument>([&] { hand.Validate(); }, "ring.pad_angle_rad");
  hand = adult;
  hand.wrist_top_speed_mps = std::numeric_limits<double>::infinity();
  ExpectThrowNaming<std::invalid_argument>([&] { hand.Validate(); }, "top speeds");
}

TEST(Preconditions, AdultSizeFactorIsBounded) {
  EXPECT_NO_THROW(HandModel::Adult(kMaxSizeFactor).Validate());
  for (double size : {0.0, -1.0, kNaN, 1e300, kMaxSizeFactor * 1.01}) {
    ExpectThrowNaming<std::invalid_argument>([&] { HandModel::Adult(size); }, "size_factor");
  }
}

TEST(Preconditions, MlpParameterCountIsBoundedBeforeAnyAllocation) {
  // 50,000 x 50,000 weights overflow an int; the check comes first, in 64 bits.
  ExpectThrowNaming<std::invalid_argument>([] { Mlp({50000, 50000}, {Activation::kLinear}); },
                                           "parameters");
  ExpectThrowNaming<std::invalid_argument>(
      [] { Mlp({1 << 20, 1 << 20, 1}, {Activation::kTanh, Activation::kLinear}); }, "parameters");
  EXPECT_NO_THROW(
      Mlp({16, 64, 64, 6}, {Activation::kTanh, Activation::kTanh, Activation::kLinear}));
}

TEST(Preconditions, NotesEndWithinADayAndFrameCountsFitAnInt) {
  const ViolinModel violin;
  const HandModel hand = HandModel::Adult();
  FingeredNote open_g;  // G3, the open G string
  open_g.pitch_midi = violin.open_pitch_midi[0];
  open_g.duration_s = 0.5;
  EXPECT_NO_THROW(BuildTimeline(violin, hand, {open_g}, {}));
  const std::pair<double, double> timings[] = {{-0.5, 0.5}, {kNaN, 0.5}, {0.0, kNaN},
                                               {0.0, 0.0},  {1e12, 0.5}, {kLongestPiece_s, 1e-3}};
  for (const auto& [onset_s, duration_s] : timings) {
    FingeredNote note = open_g;
    note.onset_s = onset_s;
    note.duration_s = duration_s;
    ExpectThrowNaming<std::invalid_argument>([&] { BuildTimeline(violin, hand, {note}, {}); },
                                             "note 0: onset must be >= 0");
  }
  // A day at the highest frame rate fits; a frame count beyond an int is refused, where
  // the conversion to int would be undefined.
  Timeline timeline;
  timeline.end_s = kLongestPiece_s;
  EXPECT_EQ(timeline.FrameCount(1000.0), 86'400'001);
  ExpectThrowNaming<std::invalid_argument>([&] { timeline.FrameCount(1e6); }, "frames");
  timeline.end_s = 1e300;
  ExpectThrowNaming<std::invalid_argument>([&] { timeline.FrameCount(60.0); }, "frames");
}

}  // namespace
}  // namespace violinhand
