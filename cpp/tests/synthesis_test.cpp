// The physical checks of the optimisation mode, on the paper's two pieces with their
// published fingerings (Table 1) and on a passage with what real music brings: double stops,
// a fifth, fast repeated notes, fingers kept down, slurs.
#include "violinhand/motion/synthesis.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "wrist_geometry.hpp"
#include "wrist_test_support.hpp"

namespace violinhand {
namespace {

constexpr double kEighthAt72 = 60.0 / 72.0 / 2.0;
// Tolerance of every contact check: a pad's soft tissue yields half a millimetre.
constexpr double kContactTolerance_m = 0.0005;
// Fingers interpenetrate when their bones do: a phalanx is about 10 mm wide (the soft tissue
// around it yields where neighbouring fingers press neighbouring stops).
constexpr double kBoneRadius_m = 0.005;
// The most the thumb may fall short of the neck: the depth of its pad's soft tissue.
constexpr double kThumbShortfall_m = 0.004;

// (string, semitones, finger, position) per note.
using Row = std::array<int, 4>;

std::vector<FingeredNote> Notes(const std::vector<Row>& rows, double step_s,
                                const std::vector<int>& slur = {}) {
  const ViolinModel violin;
  std::vector<FingeredNote> notes;
  for (size_t i = 0; i < rows.size(); ++i) {
    FingeredNote n;
    n.onset_s = i * step_s;
    n.duration_s = step_s;
    n.string = rows[i][0];
    n.pitch_midi = violin.open_pitch_midi[n.string] + rows[i][1];
    n.finger = rows[i][2];
    n.position = rows[i][3];
    if (!slur.empty()) n.slur = slur[i];
    notes.push_back(n);
  }
  return notes;
}

// Table 1 of the paper: the published strings and fingers; positions as printed (open
// strings carry the position before them).
std::vector<FingeredNote> PieceOne() {
  return Notes({{0, 0, 0, 1},
                {1, 5, 3, 1},
                {0, 2, 1, 1},
                {1, 7, 4, 1},
                {0, 4, 1, 2},
                {1, 9, 4, 2},
                {0, 5, 1, 3},
                {1, 10, 4, 3},
                {1, 0, 0, 3},
                {2, 5, 3, 1},
                {1, 2, 1, 1},
                {2, 7, 4, 1},
                {1, 4, 1, 2},
                {2, 9, 4, 2},
                {1, 5, 1, 3},
                {2, 10, 4, 3}},
               kEighthAt72);
}

std::vector<FingeredNote> PieceTwo() {
  return Notes({{0, 0, 0, 1},
                {0, 2, 1, 1},
                {0, 4, 2, 1},
                {1, 0, 0, 1},
                {0, 5, 3, 1},
                {1, 2, 1, 1},
                {0, 7, 4, 1},
                {1, 4, 2, 1},
                {0, 9, 3, 3},
                {1, 5, 1, 3},
                {0, 11, 4, 3},
                {1, 7, 2, 3},
                {0, 12, 3, 5},
                {1, 9, 1, 5},
                {0, 14, 4, 5},
                {1, 10, 2, 5}},
               kEighthAt72);
}

// A sixth and a third as double stops, a fifth with one finger, sixteenths repeated on one
// stop, a slurred scale with fingers kept down, in first position.
std::vector<FingeredNote> DoubleStopsAndRepeats() {
  const double q = 2 * kEighthAt72;
  std::vector<FingeredNote> notes;
  const auto add = [&](double onset, double duration, int string, int semitones, int finger,
                       int chord, int slur) {
    FingeredNote n;
    n.onset_s = onset;
    n.duration_s = duration;
    n.string = string;
    n.pitch_midi = ViolinModel().open_pitch_midi[string] + semitones;
    n.finger = finger;
    n.position = 1;
    n.chord = chord;
    n.slur = slur;
    notes.push_back(n);
  };
  add(0.0, q, kStringD, 2, 1, 0, -1);  // E4 + C#5: a sixth
  add(0.0, q, kStringA, 4, 2, 0, -1);
  add(q, q, kStringD, 4, 2, 1, -1);  // F#4 + A4 (open): a third
  add(q, q, kStringA, 0, 0, 1, -1);
  add(2 * q, q, kStringD, 7, 4, 2, -1);  // A4 + E5 with the little finger: a fifth
  add(2 * q, q, kStringA, 7, 4, 2, -1);
  for (int i = 0; i < 4; ++i) add(3 * q + i * 0.25 * q, 0.25 * q, kStringA, 2, 1, -1, -1);
  const int scale[5][2] = {{2, 1}, {4, 2}, {5, 3}, {7, 4}, {5, 3}};
  for (int i = 0; i < 5; ++i)
    add(4 * q + i * 0.5 * q, 0.5 * q, kStringA, scale[i][0], scale[i][1], -1, 7);
  return notes;
}

// The stop the note's finger holds: its own, or for a fifth the point between the two.
glm::dvec3 HeldStop(const ViolinModel& violin, const std::vector<FingeredNote>& notes, int j) {
  const auto stop = [&](int k) {
    return StopPointOf(violin, notes[k].string,
                       notes[k].pitch_midi - violin.open_pitch_midi[notes[k].string])
        .pad_target;
  };
  for (size_t k = 0; k < notes.size(); ++k) {
    if (int(k) != j && notes[k].finger == notes[j].finger && notes[k].onset_s == notes[j].onset_s) {
      return 0.5 * (stop(j) + stop(int(k)));
    }
  }
  return stop(j);
}

struct Physics {
  double sound_pad_error_m = 0.0;  // largest pad distance from its stop in sound
  double arrival_error_m = 0.0;    // largest pad distance from its stop one frame after onset
  int joint_limit_violations = 0;
  double passive_penetration_m = 0.0;  // deepest passive fingertip into a string or the wood
  double finger_overlap_m = 0.0;       // deepest overlap of two fingers' segments
  int overlap_frame = -1;
  std::array<int, 4> overlap_fingers{};  // the two fingers and their states
  double wrist_speed_mps = 0.0;          // fastest frame-to-frame wrist motion
  double wrist_turn_rate_rad_s = 0.0;    // fastest frame-to-frame wrist rotation
  int bow_reversals_off_change = 0;      // bow velocity sign changes away from a bow change
  int bow_changes_without_reversal = 0;
  bool bow_inside_hair = true;
};

Physics Check(const Performance& p, const HandModel& hand, const ViolinModel& violin,
              const SynthesisOptions& options) {
  Physics r;
  const int frames = static_cast<int>(p.time_s.size());
  HandData data;
  for (int n = 0; n < frames; ++n) {
    const HandPose& pose = p.poses[n];
    ForwardKinematics(hand, pose, data);
    for (int d = 0; d < kDigitCount; ++d) {
      const auto& a = pose.angles[d];
      if (!WithinLimits(hand.digits[d], {a[0], a[1], a[2]}, 1e-9) ||
          std::abs(a[3] - hand.digits[d].flexion3_ratio * a[2]) > 1e-12) {
        ++r.joint_limit_violations;
      }
    }
    for (int f = 0; f < kFingerCount; ++f) {
      const FingerState state = p.finger_states[n][f];
      EXPECT_LT(glm::length(data.pad_point[f] - p.fingertip_positions[n][f]), 1e-9);
      if (state == FingerState::kSound) {
        const glm::dvec3 stop = HeldStop(violin, p.notes, p.finger_notes[n][f]);
        r.sound_pad_error_m = std::max(r.sound_pad_error_m, glm::length(data.pad_point[f] - stop));
      }
      if (state == FingerState::kIdle || state == FingerState::kPreFly ||
          state == FingerState::kPostFly) {
        const double radius = hand.digits[f].pad_radius_m;
        const glm::dvec3 centre = data.pad_point[f] - radius * data.pad_normal[f];
        double depth = radius - SignedDistanceToInstrument(violin, centre);
        for (int s = 0; s < kStringCount; ++s) {
          const double gap =
              internal::SegmentDistance(centre, centre, StringPoint(violin, s, 0.0),
                                        StringPoint(violin, s, violin.string_length_m));
          depth = std::max(depth, radius + 0.5 * violin.string_diameter_m[s] - gap);
        }
        r.passive_penetration_m = std::max(r.passive_penetration_m, depth);
      }
    }
    // Segments: proximal, middle, distal phalanx (to the pad sphere's centre).
    const auto segment = [&](int f, int k, glm::dvec3& a, glm::dvec3& b) {
      a = data.joint_world[JointIndex(f, k)].translation;
      b = k < 2 ? data.joint_world[JointIndex(f, k + 1)].translation
                : data.pad_point[f] - hand.digits[f].pad_radius_m * data.pad_normal[f];
    };
    for (int f = 0; f < kFingerCount; ++f) {
      for (int g = f + 1; g < kFingerCount; ++g) {
        for (int i = 0; i < 3; ++i) {
          for (int j = 0; j < 3; ++j) {
            glm::dvec3 a, b, c, d;
            segment(f, i, a, b);
            segment(g, j, c, d);
            const double overlap = 2.0 * kBoneRadius_m - internal::SegmentDistance(a, b, c, d);
            if (overlap > r.finger_overlap_m) {
              r.finger_overlap_m = overlap;
              r.overlap_frame = n;
              r.overlap_fingers = {f, g, int(p.finger_states[n][f]), int(p.finger_states[n][g])};
            }
          }
        }
      }
    }
    if (n > 0) {
      const WristState &w0 = p.poses[n - 1].wrist, &w1 = pose.wrist;
      r.wrist_speed_mps =
          std::max(r.wrist_speed_mps, glm::length(w1.position - w0.position) * p.fps);
      const glm::dquat turn = glm::conjugate(w0.orientation) * w1.orientation;
      const double angle = 2.0 * std::acos(std::min(1.0, std::abs(turn.w)));
      r.wrist_turn_rate_rad_s = std::max(r.wrist_turn_rate_rad_s, angle * p.fps);
    }
  }
  for (size_t j = 0; j < p.notes.size(); ++j) {
    const FingeredNote& note = p.notes[j];
    if (note.finger == 0) continue;
    const int n = static_cast<int>(std::ceil(note.onset_s * p.fps - 1e-9));
    if (n >= frames) continue;
    r.arrival_error_m = std::max(
        r.arrival_error_m,
        glm::length(p.fingertip_positions[n][note.finger - 1] - HeldStop(violin, p.notes, int(j))));
  }
  // Bow changes from the score: every note (chord) starts a stroke unless it continues the
  // slur of the note before.
  std::vector<double> changes;
  for (size_t j = 1; j < p.notes.size(); ++j) {
    const FingeredNote &a = p.notes[j - 1], &b = p.notes[j];
    if (b.onset_s == a.onset_s) continue;
    if (b.slur >= 0 && b.slur == a.slur) continue;
    changes.push_back(b.onset_s);
  }
  for (int n = 0; n < frames; ++n) {
    const BowFrame& bow = p.bow[n];
    r.bow_inside_hair = r.bow_inside_hair && bow.position >= 0.0 && bow.position <= 1.0;
  }
  for (int n = 1; n < frames; ++n) {
    const double v0 = p.bow[n - 1].velocity_mps, v1 = p.bow[n].velocity_mps;
    const bool reversal = v0 * v1 < 0.0;
    const bool change = std::any_of(changes.begin(), changes.end(), [&](double t) {
      return t > p.time_s[n - 1] && t <= p.time_s[n];
    });
    if (reversal && !change) ++r.bow_reversals_off_change;
    if (change && !reversal && v0 != 0.0) ++r.bow_changes_without_reversal;
  }
  return r;
}

void ExpectPhysical(const Performance& p, const HandModel& hand, const ViolinModel& violin,
                    const SynthesisOptions& options) {
  // Not p.infeasible_frames: the solver's own test is stricter than physics (it keeps a
  // passive finger's soft tissue, not only its bone, off a neighbour); what the physics
  // needs is checked here, independently.
  const Physics r = Check(p, hand, violin, options);
  EXPECT_LE(r.sound_pad_error_m, kContactTolerance_m);
  EXPECT_LE(r.arrival_error_m, kContactTolerance_m);
  EXPECT_EQ(r.joint_limit_violations, 0);
  EXPECT_LE(r.passive_penetration_m, kContactTolerance_m);
  EXPECT_LE(r.finger_overlap_m, kContactTolerance_m)
      << "frame " << r.overlap_frame << ", fingers " << r.overlap_fingers[0] << " and "
      << r.overlap_fingers[1] << " in states " << r.overlap_fingers[2] << " and "
      << r.overlap_fingers[3];
  EXPECT_LE(r.wrist_speed_mps, hand.wrist_top_speed_mps);
  EXPECT_LE(r.wrist_turn_rate_rad_s, options.wrist_top_turn_rate_rad_s);
  EXPECT_EQ(r.bow_reversals_off_change, 0);
  EXPECT_EQ(r.bow_changes_without_reversal, 0);
  EXPECT_TRUE(r.bow_inside_hair);
}

// Synthesises `notes` with the adult hand, the default violin and options, and checks it.
void ExpectPhysicalPerformance(const std::vector<FingeredNote>& notes) {
  const HandModel hand = HandModel::Adult();
  const ViolinModel violin;
  const SynthesisOptions options;
  ExpectPhysical(Synthesize(hand, violin, notes, options), hand, violin, options);
}

TEST(Synthesis, PaperPieceOneIsPhysical) { ExpectPhysicalPerformance(PieceOne()); }

TEST(Synthesis, PaperPieceTwoIsPhysical) { ExpectPhysicalPerformance(PieceTwo()); }

TEST(Synthesis, DoubleStopsFifthsAndRepeatsArePhysical) {
  ExpectPhysicalPerformance(DoubleStopsAndRepeats());
}

// E6 with the ring finger high on the E string, then B3 with the first finger in first
// position: 13.5 cm down the fingerboard after `first_s` seconds.
std::vector<FingeredNote> Leap(double first_s) {
  std::vector<FingeredNote> notes = Notes({{kStringE, 16, 3, 8}, {kStringG, 4, 1, 1}}, first_s);
  notes[1].duration_s = 0.5;
  return notes;
}

TEST(Synthesis, ALeapInTimeArrivesOnTimeWithinTheTopSpeeds) {
  const HandModel hand = HandModel::Adult();
  const ViolinModel violin;
  const SynthesisOptions options;
  const Performance p = Synthesize(hand, violin, Leap(0.6), options);
  ExpectPhysical(p, hand, violin, options);
  EXPECT_EQ(p.late_arrivals, 0);
}

TEST(Synthesis, ALeapTooFastForAnyHandArrivesLateWithinTheTopSpeeds) {
  // 13.5 cm in a tenth of a second: faster than the hand's top speed even at once.
  const HandModel hand = HandModel::Adult();
  const ViolinModel violin;
  const SynthesisOptions options;
  ASSERT_GT(StopDistance(violin, 13) - StopDistance(violin, 2), 0.1 * hand.wrist_top_speed_mps);
  const Performance p = Synthesize(hand, violin, Leap(0.1), options);
  const Physics r = Check(p, hand, violin, options);
  EXPECT_LE(r.wrist_speed_mps, hand.wrist_top_speed_mps);
  EXPECT_LE(r.wrist_turn_rate_rad_s, options.wrist_top_turn_rate_rad_s);
  EXPECT_EQ(p.late_arrivals, 1);
  ASSERT_EQ(p.late.size(), 2u);
  EXPECT_EQ(p.late[0], 0);
  EXPECT_EQ(p.late[1], 1);
}

}  // namespace
}  // namespace violinhand

namespace violinhand {
namespace {

// B4 with the first finger, then A6 with the little finger on the same string "in first
// position": 21 cm up the string while the first finger stays down, beyond any hand.
std::vector<FingeredNote> OutOfReach() {
  return Notes({{kStringA, 2, 1, 1}, {kStringA, 24, 4, 1}, {kStringA, 2, 1, 1}}, 2 * kEighthAt72);
}

std::vector<FingeringNote> ScoreOf(const std::vector<FingeredNote>& notes) {
  std::vector<FingeringNote> score;
  for (const FingeredNote& n : notes) {
    FingeringNote s;
    s.pitch_midi = n.pitch_midi;
    s.onset_s = n.onset_s;
    s.duration_s = n.duration_s;
    score.push_back(s);
  }
  return score;
}

TEST(Synthesis, AnInfeasibleFrameMakesTheSearchFingerAgain) {
  const HandModel hand = HandModel::Adult();
  const ViolinModel violin;
  const SynthesisOptions options;
  const std::vector<FingeredNote> notes = OutOfReach();
  // Without the feedback (and without the wrist's own rescue search, slow on a placement no
  // wrist can play) the frames of the impossible note stay infeasible.
  SynthesisOptions no_rescue = options;
  no_rescue.wrist.rescue_infeasible = false;
  const Performance alone = Synthesize(hand, violin, notes, no_rescue);
  EXPECT_GT(alone.infeasible_frames, 0);
  EXPECT_EQ(alone.refingerings, 0);

  const Performance p =
      Synthesize(hand, violin, notes, options,
                 SearchRefingering(FingeringModel::From(hand, violin), ScoreOf(notes)));
  EXPECT_GE(p.refingerings, 1);
  EXPECT_GE(p.refingered_notes, 1);
  EXPECT_LE(p.refingered_notes, 3);
  EXPECT_EQ(p.infeasible_frames, 0);
  int changed = 0;
  for (size_t j = 0; j < notes.size(); ++j) {
    EXPECT_EQ(p.notes[j].pitch_midi, notes[j].pitch_midi);
    changed += p.notes[j].string != notes[j].string || p.notes[j].finger != notes[j].finger ||
               p.notes[j].position != notes[j].position;
  }
  EXPECT_EQ(changed, p.refingered_notes);
  ExpectPhysical(p, hand, violin, options);
}

// NN mode with networks that hold the wrist at one pose, that of second position: the
// frames they leave infeasible are polished by the optimiser, and the piece stays physical.
TEST(Synthesis, NetworkModeTakesTheNetworksWristAndPolishesWhereItFails) {
  const HandModel hand = HandModel::Adult();
  const ViolinModel violin;
  const SynthesisOptions options;
  const WristParameters held = ToWristParameters(
      options.wrist, ReferenceWrist(hand, violin, options.wrist, StopDistance(violin, 4)));
  const WristNetworks networks = ConstantSet(held);
  const Performance p = Synthesize(hand, violin, PieceOne(), options, {}, {}, &networks);
  ExpectPhysical(p, hand, violin, options);
  int from_networks = 0, polished = 0;
  for (size_t n = 0; n < p.poses.size(); ++n) {
    bool constrained = false;
    for (int f = 0; f < kFingerCount; ++f) {
      const FingerState s = p.finger_states[n][f];
      constrained |= s == FingerState::kPush || s == FingerState::kSound || s == FingerState::kPull;
    }
    const WristSource source = p.wrist_source[n];
    EXPECT_NE(source, WristSource::kOptimised) << "frame " << n;
    if (source == WristSource::kRestDrift) EXPECT_FALSE(constrained) << "frame " << n;
    if (source == WristSource::kNetworks) {
      ++from_networks;
      // On the straight way to the networks' wrist, at most at the top speed.
      if (n > 0) {
        const glm::dvec3 to = FromWristParameters(options.wrist, held).position;
        const double before = glm::distance(p.poses[n - 1].wrist.position, to);
        EXPECT_NEAR(glm::distance(p.poses[n].wrist.position, to),
                    std::max(0.0, before - hand.wrist_top_speed_mps / options.fps), 1e-7)
            << "frame " << n;
      }
    }
    polished += source == WristSource::kPolished;
    // The networks alone make no evaluation of G: the polish does.
    if (source == WristSource::kNetworks) EXPECT_EQ(p.iterations[n], 0) << "frame " << n;
  }
  EXPECT_GT(from_networks, 0);
  EXPECT_GT(polished, 0);
}

TEST(Synthesis, ArraysCoverEveryFrameAndReportProgress) {
  const HandModel hand = HandModel::Adult();
  const ViolinModel violin;
  SynthesisOptions options;
  options.fps = 30.0;
  int calls = 0, last_done = 0, total = 0;
  const Performance p = Synthesize(hand, violin, PieceOne(), options, {}, [&](int done, int all) {
    EXPECT_GT(done, last_done);
    last_done = done;
    total = all;
    ++calls;
  });
  const size_t n = p.time_s.size();
  EXPECT_EQ(static_cast<int>(n), total);
  EXPECT_EQ(last_done, total);
  EXPECT_GT(calls, 1);
  EXPECT_EQ(p.poses.size(), n);
  EXPECT_EQ(p.bow.size(), n);
  EXPECT_EQ(p.g_terms.size(), n);
  for (size_t i = 0; i < n; ++i) EXPECT_DOUBLE_EQ(p.time_s[i], i / 30.0);
  EXPECT_GE(p.time_s.back(), PieceOne().back().onset_s + PieceOne().back().duration_s);
  // The thumb rests on the neck opposite the first two fingers. The wrist's optimisation
  // does not see the thumb: where it turns the hand past the thumb's abduction range, the
  // thumb falls a little short of the neck.
  size_t on_neck = 0;
  for (size_t i = 0; i < n; ++i) {
    const double gap = std::abs(SignedDistanceToInstrument(violin, p.thumb_positions[i]));
    EXPECT_LT(gap, kThumbShortfall_m) << "frame " << i;
    EXPECT_LT(p.thumb_residual_m[i], kThumbShortfall_m) << "frame " << i;
    on_neck += gap <= kContactTolerance_m;
  }
  EXPECT_GE(on_neck, 0.95 * n);
  SynthesisOptions bad;
  bad.fps = 0.0;
  EXPECT_THROW(Synthesize(hand, violin, PieceOne(), bad), std::invalid_argument);
  bad.fps = 1001.0;
  EXPECT_THROW(Synthesize(hand, violin, PieceOne(), bad), std::invalid_argument);
  EXPECT_THROW(Synthesize(hand, violin, {}, options), std::invalid_argument);
}

}  // namespace
}  // namespace violinhand
