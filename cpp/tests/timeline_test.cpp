#include "violinhand/motion/timeline.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace violinhand {
namespace {

constexpr double kEighthAt72 = 60.0 / 72.0 / 2.0;  // seconds

// A note on `string` at `semitones` above it, played by `finger` in `position`.
FingeredNote Note(double onset_s, double duration_s, int string, int semitones, int finger,
                  int position = 1, int chord = -1) {
  const ViolinModel violin;
  FingeredNote n;
  n.onset_s = onset_s;
  n.duration_s = duration_s;
  n.pitch_midi = violin.open_pitch_midi[string] + semitones;
  n.string = string;
  n.finger = finger;
  n.position = position;
  n.chord = chord;
  return n;
}

Timeline Build(const std::vector<FingeredNote>& notes, const TimelineOptions& options = {}) {
  return BuildTimeline(ViolinModel(), HandModel::Adult(), notes, options);
}

// The states finger `f` goes through, sampled every `step_s`, repeats removed.
std::vector<FingerState> StateSequence(const Timeline& timeline, int f, double step_s = 1e-3) {
  std::vector<FingerState> states;
  for (double t = -1.0; t <= timeline.end_s + 0.1; t += step_s) {
    const FingerState s = timeline.TargetsAt(t).state[f];
    if (states.empty() || states.back() != s) states.push_back(s);
  }
  return states;
}

const FingerSegment* FindSegment(const Timeline& timeline, int f, FingerState state, int nth = 0) {
  for (const FingerSegment& s : timeline.segments[f]) {
    if (s.state == state && nth-- == 0) return &s;
  }
  return nullptr;
}

// Arc length of from + u c + 4 h u (1 - u) b (b a unit normal to c) by Simpson's rule.
double ParabolaLengthBySimpson(double chord_m, double arc_height_m) {
  const int n = 2000;
  const auto speed = [&](double u) {
    const double bulge = 4.0 * arc_height_m * (1.0 - 2.0 * u);
    return std::sqrt(chord_m * chord_m + bulge * bulge);
  };
  double sum = speed(0.0) + speed(1.0);
  for (int i = 1; i < n; ++i) sum += (i % 2 ? 4.0 : 2.0) * speed(static_cast<double>(i) / n);
  return sum / (3.0 * n);
}

TEST(Timeline, OneNoteGoesThroughEveryStateOfFigure2) {
  const Timeline timeline = Build({Note(1.0, 0.5, kStringA, 4, 2)});
  const std::vector<FingerState> expected = {
      FingerState::kIdle, FingerState::kPreFly,  FingerState::kPush, FingerState::kSound,
      FingerState::kPull, FingerState::kPostFly, FingerState::kIdle};
  EXPECT_EQ(StateSequence(timeline, kMiddle), expected);
  for (int f : {kIndex, kRing, kLittle}) {
    EXPECT_EQ(StateSequence(timeline, f), std::vector<FingerState>{FingerState::kIdle});
  }
  const TimelineOptions options;
  const FingerSegment* push = FindSegment(timeline, kMiddle, FingerState::kPush);
  const FingerSegment* sound = FindSegment(timeline, kMiddle, FingerState::kSound);
  const FingerSegment* pull = FindSegment(timeline, kMiddle, FingerState::kPull);
  const FingerSegment* post = FindSegment(timeline, kMiddle, FingerState::kPostFly);
  ASSERT_TRUE(push && sound && pull && post);
  EXPECT_DOUBLE_EQ(push->start_s, 1.0 - options.push_time_s);
  EXPECT_DOUBLE_EQ(push->end_s, 1.0);
  EXPECT_DOUBLE_EQ(sound->start_s, 1.0);
  EXPECT_DOUBLE_EQ(sound->end_s, 1.5);
  EXPECT_NEAR(pull->end_s - pull->start_s, options.push_time_s, 1e-12);
  EXPECT_NEAR(post->end_s - post->start_s, options.post_fly_time_s, 1e-12);
  EXPECT_NEAR(timeline.end_s, 1.5 + options.push_time_s + options.post_fly_time_s, 1e-12);

  // During sound the pad is on the stop; push comes straight down the normal onto it.
  const StopPoint stop = StopPointOf(ViolinModel(), kStringA, 4);
  const FrameTargets at_onset = timeline.TargetsAt(1.0);
  EXPECT_EQ(at_onset.state[kMiddle], FingerState::kSound);
  EXPECT_TRUE(at_onset.pad_constrained[kMiddle]);
  EXPECT_EQ(at_onset.string[kMiddle], kStringA);
  EXPECT_EQ(at_onset.note[kMiddle], 0);
  EXPECT_LT(glm::length(at_onset.target[kMiddle] - stop.pad_target), 1e-12);
  const glm::dvec3 mid_push = timeline.TargetsAt(1.0 - 0.5 * options.push_time_s).target[kMiddle];
  const glm::dvec3 offset = mid_push - stop.pad_target;
  EXPECT_NEAR(glm::dot(offset, stop.surface_normal), 0.5 * options.hover_height_m, 1e-12);
  EXPECT_LT(glm::length(glm::cross(offset, stop.surface_normal)), 1e-12);
  EXPECT_FALSE(timeline.TargetsAt(1.0 - options.push_time_s - 1e-3).pad_constrained[kMiddle]);
}

TEST(Timeline, PreFlyStartsWhenJustEnoughTimeRemainsAtTopSpeed) {
  // Finger 1 on B4 (A string, 2 semitones), then on C#5 (4 semitones), a second apart: it
  // lifts, rests, and flies at the fingertip's top speed from where it rests to above C#5.
  TimelineOptions options;
  options.post_fly_lift_m = 0.0;    // the flight then starts at the first stop's hover point
  options.min_flight_time_s = 0.0;  // the top speed alone sets the start
  const HandModel hand = HandModel::Adult();
  const ViolinModel violin;
  const Timeline timeline = BuildTimeline(
      violin, hand, {Note(0.0, 0.5, kStringA, 2, 1), Note(1.5, 0.5, kStringA, 4, 1)}, options);
  const StopPoint b4 = StopPointOf(violin, kStringA, 2);
  const StopPoint cs5 = StopPointOf(violin, kStringA, 4);
  const glm::dvec3 from = b4.pad_target + options.hover_height_m * b4.surface_normal;
  const glm::dvec3 to = cs5.pad_target + options.hover_height_m * cs5.surface_normal;
  // The flight runs across the stop's normal (nearly: the string rises toward the bridge),
  // so it bulges by the full arc height times the sine of the angle between them.
  const glm::dvec3 along = glm::normalize(to - from);
  const double sine = glm::length(glm::cross(along, cs5.surface_normal));
  EXPECT_GT(sine, 0.999);
  const double arc_m = sine * options.flight_arc_height_m;
  const double length = ParabolaLengthBySimpson(glm::length(to - from), arc_m);
  const double flight_s = length / hand.fingertip_top_speed_mps;
  // About 32 mm from one hover point to the next, 6 mm bulge: some 35 ms at 1 m/s.
  EXPECT_NEAR(glm::length(to - from), 0.0317, 5e-4);
  const FingerSegment* flight = FindSegment(timeline, kIndex, FingerState::kPreFly, 1);
  ASSERT_NE(flight, nullptr);
  EXPECT_NEAR(flight->end_s, 1.5 - options.push_time_s, 1e-12);
  EXPECT_NEAR(flight->start_s, 1.5 - options.push_time_s - flight_s, 1e-9);
  EXPECT_LT(glm::length(flight->from - from), 1e-12);
  EXPECT_LT(glm::length(flight->to - to), 1e-12);
  EXPECT_NEAR(FlightLength(from, to, arc_m), length, 1e-12);
  EXPECT_NEAR(flight->arc_height_m, arc_m, 1e-15);

  // At constant speed: every small step covers top speed x time; the apex bulges by h.
  const int steps = 400;
  const double dt = (flight->end_s - flight->start_s) / steps;
  double largest_bulge = 0.0;
  for (int i = 0; i < steps; ++i) {
    const double t = flight->start_s + i * dt;
    const glm::dvec3 a = SegmentPoint(*flight, t), b = SegmentPoint(*flight, t + dt);
    EXPECT_NEAR(glm::length(b - a) / dt, hand.fingertip_top_speed_mps, 2e-3);
    largest_bulge = std::max(largest_bulge, glm::length(glm::cross(a - from, along)));
  }
  EXPECT_NEAR(largest_bulge, arc_m, 1e-6);
  // With the default minimum a short flight takes 0.1 s, slower than the top speed.
  const Timeline paced =
      BuildTimeline(violin, hand, {Note(0.0, 0.5, kStringA, 2, 1), Note(1.5, 0.5, kStringA, 4, 1)},
                    TimelineOptions());
  const FingerSegment* slow = FindSegment(paced, kIndex, FingerState::kPreFly, 1);
  EXPECT_NEAR(slow->end_s - slow->start_s, TimelineOptions().min_flight_time_s, 1e-12);
  // The targets follow the path: the flight is a soft target.
  const FrameTargets mid = timeline.TargetsAt(0.5 * (flight->start_s + flight->end_s));
  EXPECT_EQ(mid.state[kIndex], FingerState::kPreFly);
  EXPECT_FALSE(mid.pad_constrained[kIndex]);
}

TEST(Timeline, NotesShorterThanPushAndPullAreCompressedInProportion) {
  // Finger 1 alternates between two stops every 40 ms: less than push + pull (60 ms).
  const TimelineOptions options;
  const HandModel hand = HandModel::Adult();
  const double d = 0.04;
  std::vector<FingeredNote> notes;
  for (int i = 0; i < 6; ++i) notes.push_back(Note(1.0 + i * d, d, kStringE, i % 2 ? 3 : 1, 1));
  const Timeline timeline = BuildTimeline(ViolinModel(), hand, notes, options);
  for (int i = 1; i < 6; ++i) {
    const FingerSegment* sound = FindSegment(timeline, kIndex, FingerState::kSound, i - 1);
    const FingerSegment* pull = FindSegment(timeline, kIndex, FingerState::kPull, i - 1);
    const FingerSegment* flight = FindSegment(timeline, kIndex, FingerState::kPreFly, i);
    const FingerSegment* push = FindSegment(timeline, kIndex, FingerState::kPush, i);
    ASSERT_TRUE(sound && pull && flight && push);
    // The note keeps its minimum share of sound; the rest goes to pull, flight and push,
    // each shrunk by the same factor, and the finger still lands on the next onset.
    EXPECT_NEAR(sound->end_s - sound->start_s, options.min_sound_fraction * d, 1e-12);
    EXPECT_DOUBLE_EQ(push->end_s, notes[i].onset_s);
    EXPECT_NEAR(pull->end_s - pull->start_s, push->end_s - push->start_s, 1e-12);
    const double scale = (push->end_s - push->start_s) / options.push_time_s;
    EXPECT_LT(scale, 1.0);
    const double full_flight_s =
        FlightLength(flight->from, flight->to, flight->arc_height_m) / hand.fingertip_top_speed_mps;
    EXPECT_NEAR(flight->end_s - flight->start_s, scale * full_flight_s, 1e-12);
    EXPECT_NEAR(pull->start_s, sound->end_s, 1e-12);
    EXPECT_NEAR(flight->start_s, pull->end_s, 1e-12);
    EXPECT_NEAR(push->start_s, flight->end_s, 1e-12);
  }
}

TEST(Timeline, ARepeatedStopKeepsTheFingerDown) {
  std::vector<FingeredNote> notes;
  for (int i = 0; i < 4; ++i) notes.push_back(Note(i * 0.1, 0.1, kStringD, 5, 3));
  const Timeline timeline = Build(notes);
  const std::vector<FingerState> expected = {
      FingerState::kIdle, FingerState::kPreFly,  FingerState::kPush, FingerState::kSound,
      FingerState::kPull, FingerState::kPostFly, FingerState::kIdle};
  EXPECT_EQ(StateSequence(timeline, kRing), expected);
  const FingerSegment* sound = FindSegment(timeline, kRing, FingerState::kSound);
  EXPECT_DOUBLE_EQ(sound->start_s, 0.0);
  EXPECT_DOUBLE_EQ(sound->end_s, 0.4);
}

TEST(Timeline, FingersStayDownBehindHigherFingersOnTheSameString) {
  // B4 C#5 D5 C#5 B4 on the A string with fingers 1 2 3 2 1, then the open A.
  const double e = kEighthAt72;
  const std::vector<FingeredNote> notes = {
      Note(0 * e, e, kStringA, 2, 1), Note(1 * e, e, kStringA, 4, 2),
      Note(2 * e, e, kStringA, 5, 3), Note(3 * e, e, kStringA, 4, 2),
      Note(4 * e, e, kStringA, 2, 1), Note(5 * e, e, kStringA, 0, 0)};
  const Timeline timeline = Build(notes);
  const auto sound_span = [&](int f) {
    const FingerSegment* s = FindSegment(timeline, f, FingerState::kSound);
    EXPECT_NE(s, nullptr);
    EXPECT_EQ(FindSegment(timeline, f, FingerState::kSound, 1), nullptr) << "finger " << f;
    return std::array<double, 2>{s->start_s, s->end_s};
  };
  // Finger 1 stays down from its note to the open A, when every finger leaves the string;
  // finger 2 from its first note until finger 1 plays again; finger 3 only for its note.
  EXPECT_EQ(sound_span(kIndex), (std::array<double, 2>{0.0, 5 * e}));
  EXPECT_EQ(sound_span(kMiddle), (std::array<double, 2>{1 * e, 4 * e}));
  EXPECT_EQ(sound_span(kRing), (std::array<double, 2>{2 * e, 3 * e}));
  const FrameTargets during_d5 = timeline.TargetsAt(2.5 * e);
  for (int f : {kIndex, kMiddle, kRing}) EXPECT_TRUE(during_d5.pad_constrained[f]);
  const FrameTargets during_open = timeline.TargetsAt(5.5 * e);
  EXPECT_TRUE(during_open.open_string_sounding[kStringA]);
  EXPECT_FALSE(during_open.open_string_sounding[kStringE]);
  for (int f = 0; f < kFingerCount; ++f) EXPECT_FALSE(during_open.pad_constrained[f]);

  // Without keeping fingers down each finger lifts when its note ends.
  TimelineOptions lift;
  lift.keep_fingers_down = false;
  const Timeline lifted = Build(notes, lift);
  EXPECT_DOUBLE_EQ(FindSegment(lifted, kIndex, FingerState::kSound)->end_s, 1 * e);
}

TEST(Timeline, AFingerLiftsWhereTheNextOneHasNoRoomBesideIt) {
  // D#6 then E6 on the E string in sixth position, index then middle finger: the two stops
  // lie 9.7 mm apart, less than two fingers side by side, so the index lifts before the
  // middle lands (its pull and post-fly over as the middle's push begins). A semitone in
  // first position (C#5 D5 on the A string, 14.6 mm) leaves it room.
  const double e = kEighthAt72;
  const ViolinModel violin;
  const auto kept_until = [&](int string, int semitones, int position) {
    const Timeline t = Build({Note(0, e, string, semitones, 1, position),
                              Note(e, e, string, semitones + 1, 2, position),
                              Note(2 * e, e, string, semitones + 3, 3, position)});
    return FindSegment(t, kIndex, FingerState::kSound)->end_s;
  };
  const double high_gap_m = StopDistance(violin, 12) - StopDistance(violin, 11);
  ASSERT_LT(high_gap_m, TimelineOptions().kept_down_spacing_m);
  const TimelineOptions options;
  EXPECT_NEAR(kept_until(kStringE, 11, 6),
              e - options.push_time_s - options.push_time_s - options.post_fly_time_s, 1e-12);
  ASSERT_GT(StopDistance(violin, 5) - StopDistance(violin, 4),
            TimelineOptions().kept_down_spacing_m);
  EXPECT_DOUBLE_EQ(kept_until(kStringA, 4, 1), 3 * e);
  TimelineOptions crowded;
  crowded.kept_down_spacing_m = -1.0;
  EXPECT_THROW(crowded.Validate(), std::invalid_argument);
}

TEST(Timeline, AFingerLandsBesideAnotherOnlyOnceThatHasLeft) {
  // C#4 on the G string, little finger, then the ring finger on the same stop (Mozart
  // K. 155/i, bar 51): the little finger's pull and post-fly are over before the ring
  // finger's push begins, within the little finger's minimum share of its note; where the
  // note leaves less, the pull and the push are compressed so that they do not overlap.
  const TimelineOptions options;
  const Timeline timeline =
      Build({Note(0.0, 0.6, kStringG, 6, 4), Note(0.6, 0.6, kStringG, 6, 3)}, options);
  const FingerSegment* push = FindSegment(timeline, kRing, FingerState::kPush);
  const FingerSegment* pull = FindSegment(timeline, kLittle, FingerState::kPull);
  const FingerSegment* post = FindSegment(timeline, kLittle, FingerState::kPostFly);
  ASSERT_TRUE(push && pull && post);
  EXPECT_NEAR(post->end_s, push->start_s, 1e-12);
  EXPECT_NEAR(pull->start_s, 0.6 - 2 * options.push_time_s - options.post_fly_time_s, 1e-12);
  const double short_s = 0.05;
  const Timeline fast = Build(
      {Note(0.0, short_s, kStringG, 6, 4), Note(short_s, short_s, kStringG, 6, 3)}, options);
  const FingerSegment* fast_push = FindSegment(fast, kRing, FingerState::kPush);
  const FingerSegment* fast_pull = FindSegment(fast, kLittle, FingerState::kPull);
  ASSERT_TRUE(fast_push && fast_pull);
  EXPECT_NEAR(fast_pull->start_s, options.min_sound_fraction * short_s, 1e-12);
  EXPECT_LE(fast_pull->end_s, fast_push->start_s + 1e-12);
  EXPECT_NEAR(fast_push->end_s, short_s, 1e-12);
  // A5 on the E string, little finger, then D5 on the A string, ring finger, at the same
  // distance from the nut: the ring would land 7 mm from the little, beside it across the
  // strings. The little leaves first there too; a ring finger landing a string further
  // (G4 on the D string, 14 mm away) leaves it down.
  const auto little_leaves = [&](int string) {
    const Timeline t = Build({Note(0.0, 0.6, kStringE, 5, 4), Note(0.6, 0.6, string, 5, 3)});
    return FindSegment(t, kLittle, FingerState::kPull)->start_s;
  };
  EXPECT_NEAR(little_leaves(kStringA), 0.6 - 2 * options.push_time_s - options.post_fly_time_s,
              1e-12);
  EXPECT_DOUBLE_EQ(little_leaves(kStringD), 0.6);
}

TEST(Timeline, OpenStringsKeepTheHandInPlace) {
  const double e = kEighthAt72;
  const Timeline timeline = Build({Note(0, e, kStringD, 4, 2, 1), Note(e, e, kStringA, 0, 0, 1),
                                   Note(2 * e, e, kStringA, 2, 1, 1)});
  EXPECT_TRUE(timeline.shifts.empty());
  const FrameTargets open = timeline.TargetsAt(1.5 * e);
  EXPECT_TRUE(open.open_string_sounding[kStringA]);
  EXPECT_DOUBLE_EQ(open.hand_position_x_m, timeline.TargetsAt(0.0).hand_position_x_m);
  // The hand sits at the first finger's stop, averaged through the finger offsets:
  // D string 4 semitones with finger 2 says 2.5, A string 2 with finger 1 says 2.
  EXPECT_NEAR(open.hand_position_x_m, StopDistance(ViolinModel(), 2.25), 1e-12);
}

TEST(Timeline, TheFingeringsHandFrameSetsTheHandPosition) {
  // Half position (frame 1) then first position (frame 2): both position number 1.
  std::vector<FingeredNote> notes = {Note(0.0, 0.5, kStringA, 1, 1), Note(0.5, 0.5, kStringA, 4, 3),
                                     Note(1.0, 0.5, kStringA, 2, 1)};
  notes[0].hand_frame = notes[1].hand_frame = 1;
  notes[2].hand_frame = 2;
  const Timeline timeline = Build(notes);
  const ViolinModel violin;
  EXPECT_NEAR(timeline.TargetsAt(0.2).hand_position_x_m, StopDistance(violin, 1.0), 1e-15);
  EXPECT_NEAR(timeline.TargetsAt(1.2).hand_position_x_m, StopDistance(violin, 2.0), 1e-15);
  ASSERT_EQ(timeline.shifts.size(), 1u);
  notes[1].hand_frame = HighestSemitone(violin) + 1;
  EXPECT_THROW(Build(notes), std::invalid_argument);
}

TEST(Timeline, DoubleStopsAndFifthsHoldTwoStopsAtOnce) {
  // A sixth (finger 1 on D, finger 3 on A), then a fifth with finger 2 across D and A.
  const Timeline timeline =
      Build({Note(0.0, 0.5, kStringD, 2, 1, 1, 0), Note(0.0, 0.5, kStringA, 5, 3, 1, 0),
             Note(0.5, 0.5, kStringD, 4, 2, 1, 1), Note(0.5, 0.5, kStringA, 4, 2, 1, 1)});
  const FrameTargets sixth = timeline.TargetsAt(0.25);
  EXPECT_EQ(sixth.state[kIndex], FingerState::kSound);
  EXPECT_EQ(sixth.state[kRing], FingerState::kSound);
  EXPECT_EQ(sixth.string[kIndex], kStringD);
  EXPECT_EQ(sixth.string[kRing], kStringA);
  const FrameTargets fifth = timeline.TargetsAt(0.75);
  EXPECT_EQ(fifth.state[kMiddle], FingerState::kSound);
  EXPECT_EQ(fifth.string[kMiddle], kStringD);
  const ViolinModel violin;
  const glm::dvec3 between = 0.5 * (StopPointOf(violin, kStringD, 4).pad_target +
                                    StopPointOf(violin, kStringA, 4).pad_target);
  EXPECT_LT(glm::length(fifth.target[kMiddle] - between), 1e-12);
  EXPECT_EQ(FindSegment(timeline, kMiddle, FingerState::kSound, 1), nullptr);
}

TEST(Timeline, OneFingerOnTwoNotesIsOnlyAFifth) {
  EXPECT_THROW(Build({Note(0.0, 0.5, kStringD, 2, 1), Note(0.0, 0.5, kStringA, 4, 1)}),
               std::invalid_argument);
  EXPECT_THROW(Build({Note(0.0, 0.5, kStringG, 2, 1), Note(0.0, 0.5, kStringA, 2, 1)}),
               std::invalid_argument);
  EXPECT_THROW(Build({Note(0.0, 0.5, kStringA, 2, 0)}), std::invalid_argument);
  EXPECT_THROW(Build({Note(0.5, 0.5, kStringA, 2, 1), Note(0.0, 0.5, kStringA, 4, 2)}),
               std::invalid_argument);
  EXPECT_THROW(Build({Note(0.0, 0.0, kStringA, 2, 1)}), std::invalid_argument);
  EXPECT_THROW(Build({Note(0.0, 0.5, kStringA, 2, 5)}), std::invalid_argument);
}

TEST(Timeline, AShiftMovesTheHandSmoothlyWithinItsTopSpeed) {
  // The paper's piece 1 begins A3 with finger 1 in first position, B3 with finger 1 in
  // second: the same finger on a new stop, with the hand moving.
  const double e = kEighthAt72;
  const HandModel hand = HandModel::Adult();
  const TimelineOptions options;
  const Timeline timeline =
      BuildTimeline(ViolinModel(), hand,
                    {Note(0, e, kStringG, 2, 1, 1), Note(e, e, kStringD, 7, 4, 1),
                     Note(2 * e, e, kStringG, 4, 1, 2), Note(3 * e, e, kStringD, 9, 4, 2)},
                    options);
  ASSERT_EQ(timeline.shifts.size(), 1u);
  const HandShift& shift = timeline.shifts[0];
  EXPECT_DOUBLE_EQ(shift.end_s, 2 * e - options.push_time_s);
  const ViolinModel violin;
  EXPECT_NEAR(shift.from_x_m, StopDistance(violin, 2.0), 1e-12);
  EXPECT_NEAR(shift.to_x_m, StopDistance(violin, 4.0), 1e-12);
  double fastest = 0.0;
  const double dt = 1e-4;
  for (double t = 0.0; t < 4 * e; t += dt) {
    const double v = (timeline.HandPositionAt(t + dt) - timeline.HandPositionAt(t)) / dt;
    fastest = std::max(fastest, std::abs(v));
  }
  EXPECT_LE(fastest, options.shift_speed_fraction * hand.wrist_top_speed_mps * (1 + 1e-3));
  EXPECT_GT(fastest, 0.0);
  // The fingers of the old position are off the strings before the hand moves, and the new
  // one lands on its stop at its onset.
  const FingerSegment* old_little = FindSegment(timeline, kLittle, FingerState::kSound, 0);
  EXPECT_LE(old_little->end_s + options.push_time_s, shift.start_s + 1e-12);
  EXPECT_GE(old_little->end_s - old_little->start_s, options.min_sound_fraction * e - 1e-12);
  // The new stop's flight travels with the hand: it starts no later than the shift.
  const FingerSegment* flight = FindSegment(timeline, kIndex, FingerState::kPreFly, 1);
  ASSERT_NE(flight, nullptr);
  EXPECT_LE(flight->start_s, shift.start_s + 1e-12);
  const FrameTargets landing = timeline.TargetsAt(2 * e);
  EXPECT_EQ(landing.state[kIndex], FingerState::kSound);
  EXPECT_LT(glm::length(landing.target[kIndex] - StopPointOf(violin, kStringG, 4).pad_target),
            1e-12);
}

TEST(Timeline, ALeapTakesItsTimeFromTheNoteBefore) {
  // E6 with the ring finger high on the E string (the hand 17 cm from the nut), then B3 with
  // the first finger in first position: 13.5 cm down, which the hand covers at its fastest
  // only if the E6 is left well before half its length.
  const HandModel hand = HandModel::Adult();
  const TimelineOptions options;
  const double d = 0.6;
  const Timeline timeline = BuildTimeline(
      ViolinModel(), hand, {Note(0, d, kStringE, 16, 3, 8), Note(d, d, kStringG, 4, 1, 1)},
      options);
  ASSERT_EQ(timeline.shifts.size(), 1u);
  const HandShift& shift = timeline.shifts[0];
  double fastest = 0.0;
  const double dt = 1e-4;
  for (double t = 0.0; t < 2 * d; t += dt) {
    const double v = (timeline.HandPositionAt(t + dt) - timeline.HandPositionAt(t)) / dt;
    fastest = std::max(fastest, std::abs(v));
  }
  EXPECT_GT(fastest, options.shift_speed_fraction * hand.wrist_top_speed_mps);
  EXPECT_LE(fastest, options.fastest_shift_fraction * hand.wrist_top_speed_mps * (1 + 1e-3));
  // The ring finger is off the string before the hand moves: its note is cut below the
  // usual share, not below the leap's.
  const FingerSegment* sound = FindSegment(timeline, kRing, FingerState::kSound, 0);
  const FingerSegment* pull = FindSegment(timeline, kRing, FingerState::kPull, 0);
  ASSERT_TRUE(sound && pull);
  EXPECT_LE(pull->end_s, shift.start_s + 1e-12);
  EXPECT_LT(sound->end_s - sound->start_s, options.min_sound_fraction * d);
  EXPECT_GE(sound->end_s - sound->start_s, options.shift_min_sound_fraction * d - 1e-12);
  EXPECT_DOUBLE_EQ(shift.end_s, d - options.push_time_s);
}

TEST(Timeline, TheHandLeavesItsPlaceOnlyOnceItsLastNoteHasSounded) {
  // K. 80/i, bar 21: G5 A5 B5 with fingers 2, 3, 4 in first position, then C#6 and D6 with
  // 3 and 4 in third, 75 ms each. Going up from the little finger to the ring, the hand moves
  // a third position's worth in the time of one note: the shift may cut B5 down to its
  // least share before a leap, but must not start before the little finger has pressed it
  // that long.
  const TimelineOptions options;
  const double n = 0.075;
  const Timeline timeline =
      Build({Note(0, n, kStringE, 3, 2, 1), Note(n, n, kStringE, 5, 3, 1),
             Note(2 * n, n, kStringE, 7, 4, 1), Note(3 * n, n, kStringE, 9, 3, 3),
             Note(4 * n, n, kStringE, 10, 4, 3)});
  ASSERT_EQ(timeline.shifts.size(), 1u);
  const HandShift& shift = timeline.shifts[0];
  const FingerSegment* b5 = FindSegment(timeline, kLittle, FingerState::kSound, 0);
  ASSERT_NE(b5, nullptr);
  EXPECT_DOUBLE_EQ(b5->start_s, 2 * n);
  EXPECT_GE(b5->end_s - b5->start_s, options.shift_min_sound_fraction * n - 1e-12);
  EXPECT_LE(b5->end_s, shift.start_s);
  // While it sounds, the hand is where the first position has it.
  for (double t = b5->start_s; t <= b5->end_s; t += 1e-4) {
    EXPECT_DOUBLE_EQ(timeline.HandPositionAt(t), shift.from_x_m) << t;
  }
}

TEST(Timeline, ANoteCutShortBeforeAShiftStillShowsAtItsFirstFrame) {
  // A sixteenth at quarter = 100 (0.15 s) on the ring finger in first position, then a leap
  // to the third finger's stop in third position: the shift cuts the note's sound short.
  const std::vector<FingeredNote> notes = {Note(0.45, 0.15, kStringA, 5, 3, 1),
                                           Note(0.6, 0.3, kStringE, 8, 3, 3)};
  const double fps = 12.0;
  const Timeline without_frames = Build(notes);
  const FingerSegment* cut = FindSegment(without_frames, kRing, FingerState::kSound, 0);
  ASSERT_NE(cut, nullptr);
  // The first frame at or after the onset, at 0.5 s, falls within the note.
  const double frame_s = std::ceil(0.45 * fps) / fps;
  ASSERT_LT(frame_s, 0.6);
  EXPECT_LT(cut->end_s, frame_s);  // without frames the finger is gone by then
  const Timeline timeline = BuildTimeline(ViolinModel(), HandModel::Adult(), notes, {}, fps);
  const FrameTargets at_frame = timeline.TargetsAt(frame_s);
  EXPECT_EQ(at_frame.state[kRing], FingerState::kSound);
  EXPECT_EQ(at_frame.note[kRing], 0);
  // It still leaves before the next note: no frame shows it later.
  EXPECT_NE(timeline.TargetsAt(frame_s + 1.0 / fps).state[kRing], FingerState::kSound);
  EXPECT_THROW(BuildTimeline(ViolinModel(), HandModel::Adult(), notes, {}, -1.0),
               std::invalid_argument);
}

TEST(Timeline, FlightsStartFromTheRealFingertip) {
  Timeline timeline = Build({Note(1.0, 0.5, kStringA, 4, 2)});
  const FingerSegment* flight = FindSegment(timeline, kMiddle, FingerState::kPreFly);
  ASSERT_NE(flight, nullptr);
  const double arrival_s = flight->end_s;
  const glm::dvec3 arrival = flight->to;
  // Under way: the flight starts again from the pad reported, and keeps its arrival.
  const double t = flight->start_s + 0.25 * (flight->end_s - flight->start_s);
  const glm::dvec3 pad = flight->from + glm::dvec3(0.004, -0.003, 0.002);
  EXPECT_TRUE(timeline.FollowFingertip(kMiddle, t, pad, t));
  EXPECT_LT(glm::length(timeline.TargetsAt(t).target[kMiddle] - pad), 1e-12);
  EXPECT_LT(glm::length(timeline.TargetsAt(arrival_s - 1e-12).target[kMiddle] - arrival), 1e-9);
  EXPECT_DOUBLE_EQ(flight->end_s, arrival_s);
  EXPECT_FALSE(timeline.FollowFingertip(kMiddle, t + 1e-3, pad, t));  // once per flight
  EXPECT_FALSE(timeline.FollowFingertip(kMiddle, 1.2, pad, 1.2));       // on the string
  EXPECT_FALSE(timeline.FollowFingertip(kIndex, t, pad, t));          // no flight at all
  EXPECT_THROW(timeline.FollowFingertip(4, t, pad, t), std::out_of_range);

  // Idle, far from its stop: the flight starts as soon as the distance needs it to.
  Timeline early = Build({Note(1.0, 0.5, kStringA, 4, 2)});
  const FingerSegment* planned = FindSegment(early, kMiddle, FingerState::kPreFly);
  const glm::dvec3 far = planned->to + glm::dvec3(0.2, 0.0, 0.0);
  const double needed_s = FlightLength(far, planned->to, planned->arc_height_m) /
                          HandModel::Adult().fingertip_top_speed_mps;
  EXPECT_GT(planned->start_s, planned->end_s - needed_s);
  EXPECT_FALSE(early.FollowFingertip(kMiddle, planned->end_s - needed_s - 0.01, far, 0.0));
  EXPECT_TRUE(early.FollowFingertip(kMiddle, planned->end_s - needed_s + 1e-4, far, 0.0));
  EXPECT_EQ(early.TargetsAt(planned->end_s - needed_s + 2e-4).state[kMiddle], FingerState::kPreFly);
}

TEST(Timeline, AFlightIsKeptWhenThePadWasSeenBeforeThePullEnded) {
  // The middle finger stops E5 on the A string, then G#5 on the E string; at a low frame rate
  // the frame before the flight still saw the pad on its first stop.
  Timeline timeline = Build({Note(1.0, 0.2, kStringA, 7, 2), Note(1.5, 0.2, kStringE, 4, 2)});
  const FingerSegment* pull = FindSegment(timeline, kMiddle, FingerState::kPull);
  const FingerSegment* flight = FindSegment(timeline, kMiddle, FingerState::kPreFly, 1);
  ASSERT_TRUE(pull && flight);
  const FingerSegment planned = *flight;
  const glm::dvec3 on_the_stop = pull->from;
  const double t = flight->start_s + 0.25 * (flight->end_s - flight->start_s);
  EXPECT_FALSE(timeline.FollowFingertip(kMiddle, t, on_the_stop, pull->start_s));
  // The target is on the flight planned from above the old stop, not on the string.
  EXPECT_LT(glm::length(timeline.TargetsAt(t).target[kMiddle] - SegmentPoint(planned, t)), 1e-15);
  EXPECT_GT(glm::length(timeline.TargetsAt(t).target[kMiddle] - on_the_stop),
            TimelineOptions().hover_height_m);
  // Seen after the segment before the flight ended: the flight starts from the pad.
  const double seen_s = flight->start_s;
  const glm::dvec3 pad = SegmentPoint(planned, seen_s) + glm::dvec3(0.002, 0.0, 0.001);
  EXPECT_TRUE(timeline.FollowFingertip(kMiddle, t, pad, seen_s));
  EXPECT_LT(glm::length(timeline.TargetsAt(t).target[kMiddle] - pad), 1e-12);
}

TEST(Timeline, AFlightFromUnderTheNeckGoesRoundTheFingerboard) {
  // A fingertip curled under the neck on the G side, flying to C#6 on the E string.
  Timeline timeline = Build({Note(1.0, 0.5, kStringE, 4, 1)});
  const FingerSegment* flight = FindSegment(timeline, kIndex, FingerState::kPreFly);
  ASSERT_NE(flight, nullptr);
  const ViolinModel violin;
  const glm::dvec3 under_neck(0.030, -0.019, -0.040);
  ASSERT_LT(SignedDistanceToInstrument(violin, 0.5 * (under_neck + flight->to)), 0.0);
  const double t = flight->start_s;
  EXPECT_TRUE(timeline.FollowFingertip(kIndex, t, under_neck, t));
  EXPECT_TRUE(flight->has_via);
  EXPECT_LT(flight->via.y, -0.5 * FingerboardWidth(violin, under_neck.x));
  for (int i = 0; i <= 200; ++i) {
    const glm::dvec3 point = SegmentPoint(*flight, t + i * (flight->end_s - t) / 200);
    EXPECT_GE(SignedDistanceToInstrument(violin, point), 0.0) << "step " << i;
  }
  EXPECT_NEAR(PathLength(*flight),
              glm::length(flight->via - under_neck) +
                  FlightLength(flight->via, flight->to, flight->arc_height_m),
              1e-15);
  // Straight down onto the stop there is nothing to bulge round.
  Timeline above = Build({Note(1.0, 0.5, kStringE, 4, 1)});
  const FingerSegment* drop = FindSegment(above, kIndex, FingerState::kPreFly);
  const StopPoint stop = StopPointOf(violin, kStringE, 4);
  EXPECT_TRUE(above.FollowFingertip(kIndex, drop->start_s, drop->to + 0.02 * stop.surface_normal,
                                    drop->start_s));
  EXPECT_FALSE(drop->has_via);
  EXPECT_LT(drop->arc_height_m, 1e-12);
}

// The paper's Table 1 piece 1 (G major in broken octaves) with its published fingering, even
// eighths at quarter = 72: (string, semitones, finger, position); open strings carry the
// position before them.
std::vector<FingeredNote> PaperPieceOne() {
  const int table[16][4] = {{0, 0, 0, 1}, {1, 5, 3, 1}, {0, 2, 1, 1}, {1, 7, 4, 1},
                            {0, 4, 1, 2}, {1, 9, 4, 2}, {0, 5, 1, 3}, {1, 10, 4, 3},
                            {1, 0, 0, 3}, {2, 5, 3, 1}, {1, 2, 1, 1}, {2, 7, 4, 1},
                            {1, 4, 1, 2}, {2, 9, 4, 2}, {1, 5, 1, 3}, {2, 10, 4, 3}};
  std::vector<FingeredNote> notes;
  for (int i = 0; i < 16; ++i) {
    notes.push_back(
        Note(i * kEighthAt72, kEighthAt72, table[i][0], table[i][1], table[i][2], table[i][3]));
  }
  return notes;
}

TEST(Timeline, PaperPieceOneLandsEveryFingerOnItsStopAtItsOnset) {
  const std::vector<FingeredNote> notes = PaperPieceOne();
  const Timeline timeline = Build(notes);
  const ViolinModel violin;
  for (int f = 0; f < kFingerCount; ++f) {
    const auto& segments = timeline.segments[f];
    for (size_t i = 1; i < segments.size(); ++i) {
      EXPECT_LE(segments[i - 1].end_s, segments[i].start_s + 1e-12) << "finger " << f;
    }
  }
  for (size_t j = 0; j < notes.size(); ++j) {
    const FingeredNote& n = notes[j];
    const double middle_s = n.onset_s + 0.5 * n.duration_s;
    const FrameTargets at_onset = timeline.TargetsAt(n.onset_s);
    if (n.finger == 0) {
      EXPECT_TRUE(timeline.TargetsAt(middle_s).open_string_sounding[n.string]);
      for (int f = 0; f < kFingerCount; ++f) {
        EXPECT_FALSE(at_onset.pad_constrained[f] && at_onset.state[f] == FingerState::kSound &&
                     at_onset.string[f] == n.string)
            << "note " << j << " finger " << f;
      }
      continue;
    }
    const int f = n.finger - 1;
    const StopPoint stop =
        StopPointOf(violin, n.string, n.pitch_midi - violin.open_pitch_midi[n.string]);
    EXPECT_EQ(at_onset.state[f], FingerState::kSound) << "note " << j;
    EXPECT_EQ(at_onset.note[f], static_cast<int>(j));
    EXPECT_LT(glm::length(at_onset.target[f] - stop.pad_target), 1e-12) << "note " << j;
    EXPECT_EQ(timeline.TargetsAt(middle_s).state[f], FingerState::kSound) << "note " << j;
  }
  // Three shifts up (positions 1 2 3) on the G/D pair, then down to 1 and up again.
  EXPECT_EQ(timeline.shifts.size(), 5u);
}

TEST(Timeline, FramesCoverThePieceAtTheChosenRate) {
  const Timeline timeline = Build({Note(0.0, 1.0, kStringA, 4, 2)});
  const int frames = timeline.FrameCount(60.0);
  EXPECT_EQ(frames, static_cast<int>(std::floor(timeline.end_s * 60.0)) + 1);
  EXPECT_GE((frames - 1) / 60.0, timeline.end_s - 1.0 / 60.0);
  EXPECT_THROW(timeline.FrameCount(0.0), std::invalid_argument);
  EXPECT_THROW(timeline.FrameCount(std::nan("")), std::invalid_argument);
}

TEST(Timeline, OptionsOutOfRangeAreRejected) {
  TimelineOptions options;
  EXPECT_NO_THROW(options.Validate());
  options.min_sound_fraction = 1.0;
  EXPECT_THROW(options.Validate(), std::invalid_argument);
  options = TimelineOptions();
  options.push_time_s = 0.0;
  EXPECT_THROW(options.Validate(), std::invalid_argument);
  options = TimelineOptions();
  options.shift_speed_fraction = 1.5;
  EXPECT_THROW(options.Validate(), std::invalid_argument);
}

}  // namespace
}  // namespace violinhand
