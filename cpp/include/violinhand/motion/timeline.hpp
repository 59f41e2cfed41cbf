// The active-finger timeline (paper section 4, Figure 2): for every stopped note, the finger
// that plays it goes idle -> pre-fly -> push -> sound -> pull -> post-fly -> idle. The
// timeline turns a fingered score into per-frame pad targets (FrameTargets), the contract
// between the timeline and the per-frame wrist and finger solve.
//
// Frames and units: violin frame (see violin.hpp), metres, seconds.
#pragma once

#include <array>
#include <glm/glm.hpp>
#include <vector>

#include "violinhand/hand.hpp"
#include "violinhand/violin.hpp"

namespace violinhand {

/// A finger's state in one frame (paper Figure 2).
enum class FingerState : int {
  kIdle = 0,     ///< passive: follows the relaxed pose, no target
  kPreFly = 1,   ///< parabolic flight from where the fingertip was to above its stop point
  kPush = 2,     ///< straight down from above the stop onto the string (no slip)
  kSound = 3,    ///< pad on the stop point (also a finger kept down behind the sounding one)
  kPull = 4,     ///< straight up from the string
  kPostFly = 5,  ///< lifts a little further, then idle
};
constexpr int kFingerStateCount = 6;

/// One frame of the timeline. Violin frame, metres, seconds.
struct FrameTargets {
  double time_s = 0.0;
  std::array<FingerState, kFingerCount> state{};
  /// The pad must be exactly at `target`: push, sound, pull, or a finger kept down.
  std::array<bool, kFingerCount> pad_constrained{};
  /// Pad target of every finger that is not idle; during pre-fly and post-fly a point on the
  /// flight path (a soft target). For one finger across two strings (a fifth) the point
  /// between the two strings' pad targets. Idle fingers: unused (zero).
  std::array<glm::dvec3, kFingerCount> target{};
  /// String under the finger (the lower one for a fifth), -1 if none (idle).
  std::array<int, kFingerCount> string{-1, -1, -1, -1};
  /// Index of the score note whose stop the finger is heading to, holds or leaves; -1 idle.
  std::array<int, kFingerCount> note{-1, -1, -1, -1};
  /// Where the hand is along the fingerboard: distance from the nut of the first finger's
  /// stop in the fingering's position, metres (it moves smoothly during a shift).
  double hand_position_x_m = 0.0;
  /// Strings sounding open in this frame: no finger may touch them.
  std::array<bool, kStringCount> open_string_sounding{};
};

/// The latest a note may end, seconds: a day, as for the score loader (the longest works
/// ever performed last hours). At the highest frame rate, 1000 fps, a day's frames still
/// fit an int.
constexpr double kLongestPiece_s = 24.0 * 3600.0;

/// One note of a fingered score, as the timeline and the bowing read it: the Score's timing
/// and the Fingering's placement, index-aligned with the score.
struct FingeredNote {
  double onset_s = 0.0;     ///< seconds from the score's first beat, >= 0
  double duration_s = 0.0;  ///< seconds, > 0; the note ends by kLongestPiece_s
  int pitch_midi = 0;
  int string = 0;    ///< 0 G, 1 D, 2 A, 3 E
  int finger = 0;    ///< 0 open, 1 index .. 4 little
  int position = 1;  ///< conventional position number (open strings: the hand's current one)
  /// The fingering's hand frame: semitones above the open string of the first finger's
  /// natural stop; -1 when the fingering does not say (the timeline then estimates it).
  int hand_frame = -1;
  int chord = -1;  ///< group id of simultaneous notes, -1 for none
  int slur = -1;   ///< slur id, -1 for none
};

/// Settings of the timeline. Times in seconds, lengths in metres.
struct TimelineOptions {
  /// Push (straight down onto the string) and pull (straight up) each last this long: a
  /// finger falls onto the string in some tens of milliseconds.
  double push_time_s = 0.03;
  /// Pre-fly ends, push starts and pull ends this high above the pad target, along the
  /// fingerboard normal: violinists lift their fingers a few millimetres.
  double hover_height_m = 0.006;
  /// Post-fly lifts the pad this much further, in post_fly_time_s.
  double post_fly_lift_m = 0.004;
  double post_fly_time_s = 0.06;
  /// A flight takes at least this long when the notes leave the time, however short its way:
  /// a finger cannot start and stop at once (a lift and fall of a finger takes some 0.15 s
  /// at the 6-7 taps per second of fast finger tapping), and the wrist needs frames to
  /// follow it onto its stop.
  double min_flight_time_s = 0.1;
  /// The pre-fly parabola rises this far above the straight line between its ends.
  double flight_arc_height_m = 0.006;
  /// An idle finger is taken to hover this high above its string, over its place in the
  /// hand's position, when its next flight is planned (the driver re-anchors the flight at
  /// the pad's real position when it starts).
  double idle_height_m = 0.012;
  /// A note's sound is never cut below this share of its duration to make room for its
  /// finger's next move or for a shift; past that, push, pull and flight are compressed.
  double min_sound_fraction = 0.5;
  /// Share of the wrist's top speed that a shift's smooth hand motion reaches at its peak.
  double shift_speed_fraction = 0.5;
  /// Where the notes leave less time, a shift runs faster, up to this share of the top speed
  /// at its peak: the wrist also crosses strings and turns on the way, and the driver holds
  /// it to the top speeds in all three.
  double fastest_shift_fraction = 0.8;
  /// Where even the fastest shift would start too late, the note before it is cut down to
  /// this share of its duration (the finger leaves early, as before a leap); past that the
  /// hand arrives late.
  double shift_min_sound_fraction = 0.25;
  /// Keep a finger down while later notes on the same string are played by fingers ahead of
  /// it (closer to the bridge) in the same position, as violinists do ...
  bool keep_fingers_down = true;
  /// ... where the later finger and each finger between them have this much room along the
  /// string: 12 mm, two of the 6 mm bony cores of WristOptions::finger_radius_m (Greiner
  /// 1991) side by side. Semitones above the eighth stop lie closer (9.7 mm at the octave):
  /// there the finger lifts as the next lands, or their bones would press together.
  double kept_down_spacing_m = 0.012;

  /// Throws std::invalid_argument naming the first setting out of its range.
  void Validate() const;
};

/// One piece of a finger's timeline. Between segments the finger is idle.
struct FingerSegment {
  FingerState state = FingerState::kIdle;
  double start_s = 0.0;
  double end_s = 0.0;
  glm::dvec3 from{0.0};  ///< pad point at start_s, violin frame
  glm::dvec3 to{0.0};    ///< pad point at end_s
  /// Pre-fly only: a flight that would pass through the fingerboard or the neck (a fingertip
  /// resting under the neck) first rises straight to `via`, beside the fingerboard's edge,
  /// and flies on from there.
  bool has_via = false;
  glm::dvec3 via{0.0};
  /// Pre-fly only: unit direction of the parabola's bulge (perpendicular to its chord, from
  /// `from` or `via` to `to`), its height, and the stop's surface normal it derives from.
  glm::dvec3 arc_direction{0.0};
  double arc_height_m = 0.0;
  glm::dvec3 stop_normal{0.0, 0.0, 1.0};
  int string = -1;  ///< string under the finger (the lower one for a fifth)
  int note = -1;    ///< the score note of the stop this segment belongs to
  /// Pre-fly only: re-planned from the fingertip's real position (Timeline::FollowFingertip).
  bool anchored = false;
};

/// A stretch of time in which the hand moves from one position to the next.
struct HandShift {
  double start_s = 0.0;
  double end_s = 0.0;
  double from_x_m = 0.0;  ///< hand position (first finger's stop) before, metres from the nut
  double to_x_m = 0.0;
};

/// The whole timeline of a fingered score.
struct Timeline {
  /// Per finger, its segments in time order, not overlapping.
  std::array<std::vector<FingerSegment>, kFingerCount> segments;
  /// Hand position before the first shift, and the shifts in time order.
  double initial_hand_x_m = 0.0;
  std::vector<HandShift> shifts;
  /// Per string, the intervals [start, end) in which it sounds open.
  std::array<std::vector<std::array<double, 2>>, kStringCount> open_intervals;
  double end_s = 0.0;  ///< when the last note has ended and the last finger is idle again
  double fingertip_top_speed_mps = 0.0;  ///< the hand's: the speed of every flight
  double flight_arc_height_m = 0.0;      ///< TimelineOptions': the bulge of every flight
  ViolinModel violin;                    ///< the instrument flights are routed around

  /// Targets at `time_s`, a pure function of time: each segment's SegmentPoint, but that
  /// a finger off the string while the hand shifts travels with the hand along the strings
  /// (+x): its pull and post-fly from the moment its pad leaves the string, its pre-fly on a
  /// path planned in the frame of the hand's position at the flight's end (so that it
  /// still lands on its stop).
  FrameTargets TargetsAt(double time_s) const;

  /// Flights start from where the fingertip really is, which only the per-frame solve knows:
  /// the synthesis driver reports the pad of every finger that is not on a string at each
  /// frame. If `finger` is idle at `time_s` and its next flight needs to start by then to
  /// arrive in time from `pad` at the fingertip's top speed, or if a flight is under way
  /// and was not re-planned yet, that flight starts at `time_s` from `pad`, keeping its
  /// arrival. `pad` is where the fingertip was at `pad_time_s` (<= time_s, the frame
  /// before): a finger that was still on the segment before the flight then (pull or
  /// post-fly, which a low frame rate steps over) has since followed the timeline's own
  /// path, so its flight is kept as planned. Returns whether it re-planned a flight.
  /// std::out_of_range for a finger outside 0..3.
  bool FollowFingertip(int finger, double time_s, const glm::dvec3& pad, double pad_time_s);

  /// Number of frames at `fps` from time 0 to end_s inclusive; frame n is at n / fps.
  /// std::invalid_argument unless fps is finite and > 0 and the count fits an int.
  int FrameCount(double fps) const;

  /// Hand position at `time_s`: constant between shifts, a smooth step during one.
  double HandPositionAt(double time_s) const;
};

/// Semitones above the first finger's stop at which each finger (1..4) stops in a hand
/// position, on average over major and minor finger patterns: 0, 1.5, 3, 5.
constexpr std::array<double, kFingerCount> kFingerSemitoneOffset{0.0, 1.5, 3.0, 5.0};
/// The first finger's stop in first position: a whole tone above the open string. Where the
/// hand waits in a piece of open strings only.
constexpr double kFirstPositionSemitone = 2.0;

/// Builds the timeline of `notes` (time order: onsets never decrease). Throws
/// std::invalid_argument for a note that cannot be placed (timing outside
/// [0, kLongestPiece_s], string, finger or stop out of
/// range, a pitch the string cannot sound, a finger used twice at once except across two
/// adjacent strings at the same stop), or for `fps` not 0 and not finite and > 0.
///
/// `fps`: the frame rate the timeline will be sampled at (frame n at n / fps), 0 for none.
/// Where a move cuts a note's sound short, the sound still lasts past the first frame at or
/// after the note's onset if that frame falls within the note: a note that spans a frame
/// shows its finger on its stop there, however few frames a second are drawn.
Timeline BuildTimeline(const ViolinModel& violin, const HandModel& hand,
                       const std::vector<FingeredNote>& notes, const TimelineOptions& options,
                       double fps = 0.0);

/// Arc length of a pre-fly parabola from `from` to `to` bulging by `arc_height_m`.
double FlightLength(const glm::dvec3& from, const glm::dvec3& to, double arc_height_m);

/// Length of a segment's path, metres: a pre-fly's rise to `via` and its parabola.
double PathLength(const FingerSegment& segment);

/// Point of a segment at `time_s` (clamped to the segment): linear for push, pull and
/// post-fly; for pre-fly its path at constant speed; the stop for sound.
glm::dvec3 SegmentPoint(const FingerSegment& segment, double time_s);

}  // namespace violinhand
