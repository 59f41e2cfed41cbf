// Module fingering: the string, finger and hand position of every note (paper section 8).
//
// The hand sits in a *frame*: the semitone (counted from the nut, the same on every string)
// where the index finger's pad rests naturally; the conventional position number follows from
// it (PositionNumber). A note is played by a Candidate (string, finger 0-4, frame); finger 0 is
// the open string, which carries the frame the hand already had. The effort of a fingering is
// a sum of per-note terms (finger stretch in the frame against this hand's span, high
// positions, open strings on sustained or loud notes) and per-transition terms (shift distance
// and the time there is for it, string crossings, the same finger on two different notes, a
// broken double stop split apart). FingeringGraph holds the candidates and these costs; the
// solvers (best-first search, the exact dynamic programme it is tested against, k best
// fingerings, min-marginals) all work on the same graph.
//
// Units: metres along the string from the nut (violin frame x), seconds, MIDI pitches.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <vector>

#include "violinhand/hand.hpp"
#include "violinhand/violin.hpp"

namespace violinhand {

/// Fingers as violinists number them: 0 = open string, 1 index .. 4 little.
constexpr int kOpenString = 0;
constexpr int kLastFinger = 4;
constexpr double kInfiniteEffort = std::numeric_limits<double>::infinity();

/// Where each finger's pad can lie along a string with the hand in one frame, from the hand's
/// dimensions. Index i is violin finger i + 1. Distances in metres along the string, measured
/// from the index's natural place toward the bridge.
///
/// The natural places are those of first position. Higher up, the hand's natural shape
/// shrinks with the intervals (the elbow swings under the instrument and the knuckle line
/// turns toward the string's normal, keeping the frame of a fourth: Galamian, Principles of
/// Violin Playing and Teaching, 1962), so a frame scales them by its posture scale: the
/// semitone's length there over first position's. Opening the hand beyond that (the index
/// toward the nut, the others toward the bridge) is abduction, whose reach in metres does not
/// scale. Closing it, a pad meets its neighbour's natural place (comfortable closing: the gap
/// between their natural places less a pad width; the index closes toward the middle
/// finger); beyond that the neighbours must close too, at most as far beyond the comfortable
/// closing as the finger opens beyond its comfortable opening (the same ratio), and never
/// past the pads touching: finger f + 1 no closer to the index's natural place than f pad
/// widths.
struct HandSpan {
  /// Natural place of each pad (natural_m[0] = 0: the index defines the frame).
  std::array<double, kFingerCount> natural_m{};
  /// How far each pad swings toward the nut (back) or the bridge (forward) by abduction,
  /// comfortably and at most. All positive.
  std::array<double, kFingerCount> comfortable_back_m{};
  std::array<double, kFingerCount> comfortable_forward_m{};
  std::array<double, kFingerCount> max_back_m{};
  std::array<double, kFingerCount> max_forward_m{};
  /// Width of a pad on the string: the closest two neighbouring pads on one string can be.
  double pad_width_m = 0.0;

  /// Throws std::invalid_argument unless every reach is positive and max >= comfortable,
  /// and the natural places rise by more than a pad width per finger.
  void Validate() const;

  /// Comfortable and maximal reach of finger f (1..4) when it opens the hand (index back,
  /// others forward), and when it closes it (toward the index; the index toward the middle
  /// finger) in a frame of the given posture scale.
  double OpeningComfortable(int finger) const;
  double OpeningMax(int finger) const;
  double ClosingComfortable(int finger, double posture_scale) const;
  double ClosingMax(int finger, double posture_scale) const;
};

/// How HandSpan is derived from a HandModel.
struct HandSpanOptions {
  /// The finger shape on the string: MCP flexion 10 deg, PIP 30 deg (DIP coupled), the
  /// rounded but open shape of a left hand in first position (Galamian, Principles of Violin
  /// Playing and Teaching, 1962, ch. 2: fingers curved, pads on the string). It sets each
  /// finger's lever for abduction: the distance from the knuckle to the pad in that shape.
  double playing_mcp_flexion_rad = 0.1745;
  double playing_pip_flexion_rad = 0.5236;
  /// Share of each finger's abduction range used without strain; the full range is the
  /// maximal reach.
  double comfortable_share = 0.5;
};

/// The span of `hand`: natural pad places are the knuckles' lateral positions (hand-frame Y,
/// which runs along the string toward the bridge in playing posture) plus each finger's fan
/// direction; the reaches come from swinging each finger through its abduction range with
/// the playing shape's lever. Lengths scale with the hand, so a smaller hand gets a smaller
/// span. Throws std::invalid_argument for an invalid hand or options.
HandSpan FingeringHandSpan(const HandModel& hand, const HandSpanOptions& options = {});

/// Weights of the effort function. Efforts are dimensionless; 1 is about the effort of a
/// finger at the edge of its comfortable reach. Defaults were set from the hand's physics,
/// violin pedagogy and the paper's Table 1 (tests/data/paper-table1.json), nothing else.
struct FingeringOptions {
  // --- per note ---
  /// Stretch: opening the hand costs stretch_weight x (d / c)^2, d the pad's distance from its
  /// natural place in the frame and c its comfortable opening reach; closing it costs
  /// contraction_weight x (d / c)^2 with c the comfortable closing (HandSpan). Beyond the
  /// maximum opening or closing a placement is not a candidate. Two fingers held down
  /// together (a double stop, a broken double stop) pay the same for the distance between
  /// their pads against their natural distance (reach: the two fingers' openings added;
  /// closing: their natural distance less the pad widths between them).
  double stretch_weight = 1.0;
  double contraction_weight = 1.0;
  /// High positions: weight per centimetre that the frame lies above first position (the
  /// frame at 2 semitones): intonation is tighter and the hand must reach round the body.
  double position_weight_per_cm = 0.02;
  /// Any stopped note out of position 1: away from the nut the hand loses its point of
  /// reference (the index's base against the neck at the nut, open strings at the same
  /// place), so violinists stay in first position unless something else pays for leaving.
  double outside_first_position_weight = 0.2;
  /// Beyond the neck's heel (ViolinModel.neck_length_m from the nut, about fifth position on
  /// a 4/4) the thumb leaves the neck and the hand reaches round the body: weight per
  /// centimetre that the frame lies beyond it.
  double beyond_heel_weight_per_cm = 0.3;
  /// Open string on a sustained note (no vibrato, a different colour): weight x
  /// min(1, duration / open_sustain_s).
  double open_sustain_weight = 0.8;
  double open_sustain_s = 1.0;
  /// Open string on a loud note: weight x (velocity - open_loud_velocity) / (1 - that), when
  /// positive. Velocity 0..1 from the dynamics (0.7 = f).
  double open_loud_weight = 0.5;
  double open_loud_velocity = 0.7;

  // --- per transition ---
  /// Shift: (shift_weight + shift_weight_per_cm x distance in cm) x (1 - discount), plus
  /// shift_speed_weight x (v / v_top)^2, v = distance / travel time and v_top the hand's
  /// wrist top speed. Free time (a rest, or the previous note on an open string, when no finger
  /// holds the hand) discounts the first part by up to shift_free_discount, fully once it
  /// reaches shift_free_full_s. The hand may travel during the last shift_hold_share of a
  /// stopped note, the whole of an open one, and any rest.
  double shift_weight = 1.4;
  double shift_weight_per_cm = 0.05;
  double shift_speed_weight = 0.25;
  double shift_free_discount = 0.7;
  double shift_free_full_s = 0.25;
  double shift_hold_share = 0.25;
  /// String crossing: crossing_weight for neighbouring strings plus crossing_skip_weight per
  /// string passed over, times (1 + crossing_fast_ioi_s / ioi) for the time between onsets
  /// (ioi >= 20 ms): the bow arm has less time to change level when the notes are fast.
  double crossing_weight = 0.15;
  double crossing_skip_weight = 1.5;
  double crossing_fast_ioi_s = 0.125;
  /// The same finger on two consecutive different notes (it must lift and move, or slide);
  /// across two strings at the same stop (a fifth) it only rolls.
  double same_finger_weight = 1.0;
  double same_finger_fifth_weight = 0.4;
  /// A broken double stop (successive notes alternating between two voices a third to an
  /// octave apart that move by step, as in broken thirds, sixths and octaves) is fingered as
  /// the double stop it breaks: neighbouring strings, lower note on the lower string, one
  /// frame, distinct fingers (Flesch, Das Skalensystem). Each pair fingered otherwise costs
  /// this much.
  double broken_double_stop_weight = 4.0;
  /// Moving a broken double stop to another pair of strings (the bow arm leaves the level it
  /// rocks at between the two strings).
  double broken_string_pair_change_weight = 5.0;

  /// Throws std::invalid_argument naming the first weight that is negative or not finite.
  void Validate() const;
};

/// The constant part of the problem: the instrument, this hand's span and speed, the weights.
struct FingeringModel {
  ViolinModel violin;
  HandSpan span;
  double wrist_top_speed_mps = 0.8;  ///< the fastest the hand shifts (HandModel)
  FingeringOptions options;

  /// From a hand (span and top speed) and a violin. Validates all three.
  static FingeringModel From(const HandModel& hand, const ViolinModel& violin,
                             const FingeringOptions& options = {},
                             const HandSpanOptions& span_options = {});
  void Validate() const;
};

/// One note of the score, in score order.
struct FingeringNote {
  int pitch_midi = 0;
  double onset_s = 0.0;
  double duration_s = 0.0;
  double velocity = 0.5;  ///< 0..1, pp .. ff
  /// Notes that sound together share a chord id >= 0 and are adjacent in the list; -1 alone.
  int chord = -1;
  int string = -1;  ///< printed in the score (0 G .. 3 E), -1 free
  int finger = -1;  ///< printed in the score (0 open .. 4), -1 free
};

/// A visible placement: string, finger, conventional position. As a pattern (forbid), -1
/// means any.
struct Placement {
  int string = -1;
  int finger = -1;
  int position = -1;
};

/// "Do not play score note `note` like this" (the motion stage forbids a placement it cannot
/// reach and searches again).
struct ForbiddenPlacement {
  int note = 0;
  Placement placement;
};

/// Conventional position number of a frame (semitones of the index's natural stop): the
/// position whose first finger stands on that step of the string's major scale; a lowered
/// frame counts as the position above (half position = 1, "low second" = 2). Frame >= 1.
int PositionNumber(int frame_semitones);

/// One way to play one note.
struct Candidate {
  int string = 0;
  int finger = 0;     ///< 0 open .. 4
  int frame = 0;      ///< semitones of the index's natural stop; open strings: the carried one
  int semitones = 0;  ///< stop above the open string (0 open)
  int position = 0;   ///< PositionNumber(frame)
  /// On a note inside a chord of three or four (not its lowest or highest): the fingers
  /// (bit f for finger f, 1..4) stopping the chord's notes below it, which the notes above
  /// must not use again (FingeringGraph). 0 elsewhere. One placement is a candidate once
  /// for each set of fingers the notes below can leave, so that the search's state, the
  /// candidate, holds all the chord's rule needs. (Here, in the padding after the ints, it
  /// adds nothing to a candidate's size.)
  uint8_t chord_fingers = 0;
  double frame_x_m = 0.0;  ///< the frame's stop: metres from the nut (StopDistance(frame))
  double unary = 0.0;      ///< the note's own effort in this placement
};

/// Candidates and costs of one score under one model. The search runs over the notes in
/// serial order: score order with each chord's notes lowest first (paper). Each note of a
/// chord is played on the string above the previous one's, so a double stop takes
/// neighbouring strings and a three- or four-note chord consecutive strings, broken from the
/// bottom as violinists play them (2 + 1 or 2 + 2). The hand holds the whole chord, so its
/// stopped notes share one frame and use distinct fingers, except one finger across two
/// neighbouring strings for a fifth (never across three, nor across strings apart); an open
/// string in a chord keeps the hand's frame, and a shift into the chord has the time before
/// it. The fingers two or three notes down a chord are not the previous note's: the middle
/// notes of a chord carry them in their candidates (Candidate::chord_fingers), so every
/// solver's first-order chain sees them. Stretch is paid between neighbouring notes of a
/// chord.
class FingeringGraph {
 public:
  /// Throws std::invalid_argument for notes that are not physical (pitch no string can play,
  /// non-finite or decreasing onsets, durations <= 0, velocity outside 0..1, chords of more
  /// than four notes, a printed string or finger out of range) and std::out_of_range for a
  /// forbidden placement of a note that does not exist. Constraints that leave a note no
  /// candidate are not an error: feasible() is then false.
  FingeringGraph(const FingeringModel& model, const std::vector<FingeringNote>& notes,
                 const std::vector<ForbiddenPlacement>& forbidden = {});

  int note_count() const { return static_cast<int>(order_.size()); }
  /// order()[k] = score index of the k-th note in serial order.
  const std::vector<int>& order() const { return order_; }
  int candidate_count(int k) const { return offsets_[k + 1] - offsets_[k]; }
  const Candidate& candidate(int k, int c) const { return candidates_[offsets_[k] + c]; }
  /// candidate(k, c).unary for c = 0 .. candidate_count(k) - 1, contiguous.
  const double* unary_efforts(int k) const { return hot_unary_.data() + offsets_[k]; }
  int64_t total_candidates() const { return static_cast<int64_t>(candidates_.size()); }
  /// False when some note has no allowed candidate.
  bool feasible() const;

  /// Effort of playing candidate b of serial note k + 1 right after candidate a of note k,
  /// without b's own unary effort; kInfiniteEffort when the pair is impossible.
  double TransitionCost(int k, int a, int b) const;
  /// costs[b] = TransitionCost(k, a, b) + candidate(k + 1, b).unary for every candidate b of
  /// note k + 1 (`costs` holds candidate_count(k + 1) values): one step of every solver.
  void StepCosts(int k, int a, double* costs) const;
  /// More semitones than a fingerboard has: a graph refuses a violin whose fingerboard reaches
  /// this far (frames are kept in a byte).
  static constexpr int kMaxFrames = 64;

  /// A run of one note's candidates: those on one string with one finger (or open), which
  /// come together, frames rising. The search bounds a step's cost run by run. (Small
  /// fields, 32 bytes: the search reads the runs of many notes in turn.)
  struct Run {
    int begin = 0, end = 0;                ///< the note's candidates begin .. end - 1
    double x_low_m = 0.0, x_high_m = 0.0;  ///< stops of frame_low, frame_high: m from the nut
    uint8_t string = 0, finger = 0;
    uint8_t semitones = 0;                  ///< their stop above the open string
    uint8_t frame_low = 0, frame_high = 0;  ///< their lowest and highest frame
  };
  /// Note k's runs on `string` are run(first_run(k, string)) .. run(first_run(k, string + 1)
  /// - 1); string = 0 .. kStringCount (first_run(k, kStringCount) = first_run(k + 1, 0)).
  /// Runs come in candidate order, string by string, and cover each candidate once.
  int first_run(int k, int string) const { return run_offsets_[k * kStringCount + string]; }
  const Run& run(int r) const { return runs_[r]; }

  /// One step from candidate a of note k, worked out once for any run of note k + 1.
  class Step {
   public:
    Step(const FingeringGraph& graph, int k, int a);
    /// No step onto a candidate of `run` (of note k + 1) costs less than this beyond its
    /// unary effort: the bound for its string (OnString), the shift to the run's nearest
    /// frame and, outside chords, the same-finger effort (every other term of a transition
    /// is >= 0). kInfiniteEffort when no candidate of the run can follow.
    double LowerBound(const Run& run) const;
    /// What the bounds of the runs on `string` (of note k + 1) share. No step onto the
    /// string costs less than `bound` beyond its target's unary effort: the string crossing
    /// and, in a broken double stop, the efforts of leaving its strings (every other term of
    /// a transition is >= 0); kInfiniteEffort for a string a chord cannot go on to.
    struct OnString {
      double bound = 0.0;
      double same_finger = 0.0;  ///< the same finger's effort onto its stopped notes
    };
    OnString Terms(int string) const;
    /// LowerBound(run) given Terms(run.string).
    double LowerBound(const Run& run, const OnString& on) const;
    /// costs[b - run.begin] = TransitionCost(k, a, b) + candidate(k + 1, b).unary for the
    /// candidates b of `run`.
    void RunCosts(const Run& run, double* costs) const;
    /// visit(b - run.begin, cost) for the candidates b of `run` in order, cost the value
    /// RunCosts gives b: for a caller that uses each cost once, without a buffer. Unless
    /// `kEvery`, candidates of an open string outside the frame of a (which cost infinity)
    /// are left out: false when some were.
    template <bool kEvery, typename Visit>
    bool VisitRunCosts(const Run& run, Visit&& visit) const;

   private:
    // TransitionCost(k, a, b) + candidate(k + 1, b).unary through the general transition
    // (chords and broken double stops).
    double GeneralCost(int b) const;

    const FingeringGraph& graph_;
    int k_;
    const Candidate& from_;
    int from_string_, from_finger_, from_semitones_;
    double from_x_m_;
    double crossing_[kStringCount];
    double string_bound_[kStringCount];  // OnString::bound
    // A melody step (no chord, no broken double stop) has its costs worked out here; the
    // others through Transition(). The bounds' shift coefficients and same-finger efforts
    // hold for every step.
    bool melody_;
    double shift_fixed_ = 0.0, shift_per_m_ = 0.0, shift_speed_ = 0.0;
    double same_on_string_[kStringCount];  // OnString::same_finger
  };

  const FingeringModel& model() const { return model_; }

 private:
  struct Edge {
    bool chord = false;        // k and k + 1 sound together
    bool broken_pair = false;  // k, k + 1 are a broken double stop
    bool broken_run = false;   // k ends one pair of a broken double-stop run, k + 1 starts the next
    bool held_together = false;  // both notes' fingers stay down together (chord or broken pair)
    bool carries_chord_fingers = false;  // k + 1 is a middle note of a chord (chord_fingers)
    bool same_pitch = false;
    bool melody = true;          // neither chord nor broken double stop: Step works its costs out
    double crossing_factor = 1;  // 1 + crossing_fast_ioi_s / ioi
    // Shift cost = discount[o] * (w + w_cm * d) + speed[o] * d^2, o = previous note open.
    std::array<double, 2> discount{1.0, 1.0};
    std::array<double, 2> speed{0.0, 0.0};
    // Worked out once for every Step over the edge: the string crossing by the number of
    // strings crossed (0 in a chord); per o, the shift's terms discount[o] * w and
    // discount[o] * w_cm (per metre), and the same finger's effort on two different notes
    // and across a fifth (0 in a chord, where it is allowed only across a fifth, free).
    std::array<double, kStringCount> crossing{};
    std::array<double, 2> shift_fixed{}, shift_per_m{};
    std::array<std::array<double, 2>, 2> same_finger{};
  };

  void BuildEdges(const std::vector<FingeringNote>& notes, const std::vector<int>& group);
  void BuildCandidates(const std::vector<FingeringNote>& notes,
                       const std::vector<ForbiddenPlacement>& forbidden);
  double ShiftCost(const Edge& edge, bool from_open, int frame_a, int frame_b) const;
  double PairStretch(const Candidate& a, const Candidate& b) const;
  static double CrossingCost(const Edge& edge, int string_a, int string_b) {
    return edge.crossing[std::abs(string_b - string_a)];
  }
  double Transition(const Edge& edge, const Candidate& a, const Candidate& b) const;

  FingeringModel model_;
  std::vector<int> order_;
  std::vector<int> pitch_;  // per serial note
  std::vector<int> offsets_;
  std::vector<Candidate> candidates_;
  // The fields a step reads, one array each for its inner loops, and each note's runs.
  struct HotPlacement {  // together: a step reads them at once
    uint8_t string, finger, semitones;
  };
  std::vector<HotPlacement> hot_placement_;
  std::vector<double> hot_unary_, hot_x_m_;  // hot_x_m_: frame_x_m
  std::vector<Run> runs_;
  std::vector<int> run_offsets_;       // per note and string, and one past the last
  std::vector<Edge> edges_;            // edges_[k]: serial k -> k + 1
  std::vector<double> frame_x_m_;      // x of the stop `s` semitones up, s = 0 .. highest
  std::vector<double> posture_scale_;  // per frame: its semitone's length over first position's
  int highest_semitone_ = 0;
};

inline FingeringGraph::Step::Step(const FingeringGraph& graph, int k, int a)
    : graph_(graph), k_(k), from_(graph.candidate(k, a)) {
  // The step reads the candidate's fields from the hot arrays, which relaxing note k brought
  // into the cache; from_ itself is read only for chords and broken double stops.
  const int c = graph.offsets_[k] + a;
  const HotPlacement& placement = graph.hot_placement_[c];
  from_string_ = placement.string;
  from_finger_ = placement.finger;
  from_semitones_ = placement.semitones;
  from_x_m_ = graph.hot_x_m_[c];
  const Edge& edge = graph.edges_[k];
  const int from_open = from_finger_ == kOpenString;
  for (int s = 0; s < kStringCount; ++s) {
    crossing_[s] = graph.CrossingCost(edge, from_string_, s);
    string_bound_[s] = crossing_[s];
    same_on_string_[s] = edge.same_finger[from_open][0];
  }
  // Across a fifth (the same stop on the next string up) the same finger only rolls. (By
  // arithmetic on the tests: where that happens is as good as random to a branch predictor.)
  const int up = std::min(from_string_ + 1, kStringCount - 1);
  const bool fifth =
      (from_string_ + 1 < kStringCount) &
      (graph.pitch_[k + 1] - graph.model_.violin.open_pitch_midi[up] == from_semitones_);
  same_on_string_[up] = edge.same_finger[from_open][fifth];
  melody_ = edge.melody;
  if (!melody_) {
    // Transition()'s terms that depend on the strings alone: a chord rises one string at a
    // time; a broken double stop pays for leaving its pair of neighbouring strings, a run of
    // them for moving to another pair.
    const FingeringOptions& o = graph.model_.options;
    for (int s = 0; s < kStringCount; ++s) {
      if (edge.chord && s != from_string_ + 1) string_bound_[s] = kInfiniteEffort;
      if (edge.broken_pair && s != from_string_ + 1) {
        string_bound_[s] += o.broken_double_stop_weight;
      }
      if (edge.broken_run && s != from_string_ - 1) {
        string_bound_[s] += o.broken_string_pair_change_weight;
      }
    }
  }
  shift_fixed_ = edge.shift_fixed[from_open];
  shift_per_m_ = edge.shift_per_m[from_open];
  shift_speed_ = edge.speed[from_open];
}

inline FingeringGraph::Step::OnString FingeringGraph::Step::Terms(int string) const {
  return {string_bound_[string], same_on_string_[string]};
}

inline double FingeringGraph::Step::LowerBound(const Run& run, const OnString& on) const {
  // The distance from the hand's stop to the run's nearest (positive outside the run's
  // frames: frames and their stops rise together).
  const double d = std::max(run.x_low_m - from_x_m_, from_x_m_ - run.x_high_m);
  const bool outside = d > 0.0;
  // An open string keeps the hand's frame: only from a frame among the run's.
  if (run.finger == kOpenString) return outside ? kInfiniteEffort : on.bound;
  // The shift grows with the distance, so the run's nearest frame costs least.
  const double shift = shift_fixed_ + d * (shift_per_m_ + shift_speed_ * d);
  return on.bound + static_cast<double>(run.finger == from_finger_) * on.same_finger +
         static_cast<double>(outside) * shift;
}

inline double FingeringGraph::Step::LowerBound(const Run& run) const {
  return LowerBound(run, Terms(run.string));
}

template <bool kEvery, typename Visit>
inline bool FingeringGraph::Step::VisitRunCosts(const Run& run, Visit&& visit) const {
  const int count = run.end - run.begin;
  if (!melody_) {
    for (int i = 0; i < count; ++i) visit(i, GeneralCost(run.begin + i));
    return true;
  }
  // The common step between two melody notes: Transition() with its terms for chords and
  // broken double stops dropped. A run's candidates share the crossing and the same-finger
  // effort; each pays the shift to its frame (frames and their stops rise together, so the
  // frames differ where the stops do).
  const int first = graph_.offsets_[k_ + 1] + run.begin;
  const double* unary = graph_.hot_unary_.data() + first;
  const double* x_m = graph_.hot_x_m_.data() + first;
  const double crossing = crossing_[run.string];
  if (run.finger == kOpenString) {
    // An open string keeps the hand's frame: its candidates there (they come frames rising).
    if (kEvery) {
      for (int i = 0; i < count; ++i) {
        visit(i, x_m[i] == from_x_m_ ? unary[i] + crossing : kInfiniteEffort);
      }
      return true;
    }
    for (const double* here = std::lower_bound(x_m, x_m + count, from_x_m_);
         here != x_m + count && *here == from_x_m_; ++here) {
      visit(static_cast<int>(here - x_m), unary[here - x_m] + crossing);
    }
    return false;
  }
  const double same_finger =
      static_cast<double>(run.finger == from_finger_) * Terms(run.string).same_finger;
  const double shared = crossing + same_finger;
  for (int i = 0; i < count; ++i) {
    const double d = std::abs(x_m[i] - from_x_m_);
    const double shift =
        x_m[i] != from_x_m_ ? shift_fixed_ + d * (shift_per_m_ + shift_speed_ * d) : 0.0;
    visit(i, unary[i] + shared + shift);
  }
  return true;
}

inline void FingeringGraph::Step::RunCosts(const Run& run, double* costs) const {
  VisitRunCosts<true>(run, [costs](int i, double cost) { costs[i] = cost; });
}

/// A fingering in score order.
struct Fingering {
  std::vector<int> string, finger, position, frame;
  std::vector<double> cost;  ///< per note: its unary effort plus the transition into it
  double total_cost = 0.0;
};

enum class FingeringStatus : int {
  kOptimal = 0,     ///< the minimum total effort was found
  kInfeasible = 1,  ///< constraints leave no fingering
};

struct FingeringSummary {
  FingeringStatus status = FingeringStatus::kInfeasible;
  double initial_cost = 0.0;            ///< the cheapest one-note prefix, where the search starts
  double total_cost = kInfiniteEffort;  ///< final cost: the optimum
  int64_t candidates = 0;               ///< nodes of the graph
  int64_t nodes_expanded = 0;           ///< prefixes taken off the queue and extended
  int64_t nodes_generated = 0;          ///< prefixes put on the queue (or made cheaper there)
  /// Prefixes dropped because one at least as cheap already reached the same state (or the
  /// step is impossible).
  int64_t duplicates_pruned = 0;
  int64_t peak_queue = 0;  ///< largest queue size
  /// Working memory of the solve at its peak (per-node arrays and the queue), bytes.
  int64_t peak_memory_bytes = 0;
};

/// Best-first search over fingering prefixes (paper section 8): the cheapest prefix is
/// extended first, by every candidate of the next note; prefixes ending in the same candidate
/// of the same note (the hand state the rest of the cost depends on) are duplicates, and
/// only the cheapest is kept. Efforts are never negative, so the first complete fingering
/// taken off the queue has the minimum total effort (uniform-cost search). Memory: linear in
/// the notes (a few numbers per candidate).
Fingering SolveBestFirst(const FingeringGraph& graph, FingeringSummary* summary = nullptr);

/// The exact dynamic programme (Viterbi) over the same graph; the reference for the search.
Fingering SolveDynamicProgramming(const FingeringGraph& graph, FingeringSummary* summary = nullptr);

/// The `k` cheapest fingerings that differ in the visible placement (string, finger,
/// position) of at least one note, cheapest first (Lawler's partition of the solution space
/// over the exact forward and backward costs). Fewer when fewer exist.
std::vector<Fingering> KBestFingerings(const FingeringGraph& graph, int k);

/// A placement of one note and the total effort of the cheapest complete fingering using it.
struct Alternative {
  Placement placement;
  int frame = 0;
  double total_cost = 0.0;
};

/// Exact min-marginals: for every score note, each feasible visible placement with the total
/// effort of the best complete fingering through it, cheapest first (forward and backward
/// pass over the graph). The first entry of every note is the optimum.
std::vector<std::vector<Alternative>> PlacementAlternatives(const FingeringGraph& graph);

/// The fingering of a path (one candidate index per serial note), with its per-note costs.
Fingering FingeringOfPath(const FingeringGraph& graph, const std::vector<int>& path);

}  // namespace violinhand
