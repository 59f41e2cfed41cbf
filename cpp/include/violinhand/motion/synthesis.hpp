// The synthesis driver: a fingered score -> the active-finger timeline -> per frame the
// wrist (by optimisation, or in NN mode from the wrist networks) and the finger solve -> the
// thumb on the neck -> the bow -> a Performance. When a frame cannot be made feasible because a
// finger cannot reach its stop, it asks the fingering search for another fingering with that
// placement forbidden and redoes the frames that changed (paper section 3).
#pragma once

#include <array>
#include <functional>
#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>
#include <string_view>
#include <vector>

#include "violinhand/fingering.hpp"
#include "violinhand/hand.hpp"
#include "violinhand/ik.hpp"
#include "violinhand/motion/bowing.hpp"
#include "violinhand/motion/timeline.hpp"
#include "violinhand/motion/wrist.hpp"
#include "violinhand/motion/wrist_networks.hpp"
#include "violinhand/violin.hpp"

namespace violinhand {

/// Settings of the synthesis. Each part's options keep their own documented defaults.
struct SynthesisOptions {
  double fps = 60.0;  ///< frames per second, (0, 1000]
  TimelineOptions timeline;
  BowOptions bow;
  WristOptions wrist;
  /// The thumb's IK onto the neck.
  IkOptions thumb_ik;
  /// Where along the neck the thumb rests: this share of the way from the first finger's
  /// stop to the second's in the hand's position (the thumb lies opposite the first and
  /// second fingers).
  double thumb_between_fingers = 0.5;
  /// When the thumb cannot reach the neck there, it may rest up to this far along the neck
  /// from that point (a thumb's breadth): about 1.5 cm.
  double thumb_slide_m = 0.015;
  /// The fastest the wrist turns, radians per second: a quick voluntary turn of the hand, a
  /// third of a revolution in a third of a second (the wrist's speed limit along the
  /// fingerboard is the hand's, HandModel::wrist_top_speed_mps).
  double wrist_top_turn_rate_rad_s = 6.0;
  /// Frames the first frame is solved again from its own result before the piece starts,
  /// so that the hand begins settled in its pose rather than pulled from its rest pose.
  int settle_frames = 30;
  /// At most this many times per piece the search is asked for another fingering.
  int max_refingerings = 16;
  /// NN mode (Synthesize with networks): the drift to the rest pose and the polish.
  NetworkWristOptions networks;

  /// Throws std::invalid_argument naming the first setting out of its range.
  void Validate() const;
};

/// The fingering search's answer to an infeasible frame: called with the notes as fingered
/// so far and the index of the note whose placement (string, finger, position) could not
/// be played, it forbids that placement, searches again and writes the new string, finger
/// and position of every note into `notes`; it returns false when no other fingering
/// exists. Empty: no feedback, infeasible frames are kept and counted.
using Refingering = std::function<bool(int note, std::vector<FingeredNote>& notes)>;

/// The feedback through the fingering search (module fingering): each call adds the note's
/// current placement to the placements forbidden so far and searches `score` again
/// (best-first); the answer's string, finger, position and hand frame replace every note's.
Refingering SearchRefingering(const FingeringModel& model, std::vector<FingeringNote> score);

/// Called now and then with the frames done and the frames in all.
using SynthesisProgress = std::function<void(int done, int total)>;

/// Where a frame's wrist came from (Performance::wrist_source).
enum class WristSource : int {
  kOptimised = 0,    ///< Powell on G (the optimisation mode)
  kNetworks = 1,     ///< the wrist networks (NN mode)
  /// The networks', infeasible there, then Powell on G from it (or, where that stays
  /// infeasible, the optimisation mode's solve: NetworkWristOptions::hold_or_solve_infeasible)
  kPolished = 2,
  kRestDrift = 3,    ///< NN mode with no constrained finger: drifting to the rest pose
  kApproaching = 4,  ///< on the way to a wrist beyond the top speeds, solved again
  /// The networks' (or, where they stay infeasible, the frame before's:
  /// NetworkWristOptions::hold_or_solve_infeasible), moved onto the stops
  /// (WristRepair::reach_iterations)
  kReached = 5,
  /// The optimisation mode's wrist beyond the top speeds that no approach from the frames
  /// before reached: the wrist on its way there no faster than the hand goes (the farthest
  /// share of the way the frame is feasible at, else moved onto the stops by the reach steps
  /// within the top speeds), the fingers solved for it (a finger may then reach its stop
  /// late).
  kSpeedLimited = 6,
};

/// The result: per frame (N frames at fps from time 0), per note, and diagnostics.
struct Performance {
  double fps = 0.0;
  // Per frame.
  std::vector<double> time_s;   ///< (N,), seconds
  std::vector<HandPose> poses;  ///< (N,) wrist and digit angles
  std::vector<std::array<glm::dvec3, kFingerCount>> fingertip_positions;  ///< (N, 4) pads
  std::vector<std::array<FingerState, kFingerCount>> finger_states;       ///< (N, 4)
  /// (N, 4) the note whose stop each finger is heading to, holds or leaves; -1 idle.
  std::vector<std::array<int, kFingerCount>> finger_notes;
  std::vector<glm::dvec3> thumb_positions;  ///< (N,) thumb pad
  std::vector<BowFrame> bow;                ///< (N,)
  // Per note, index-aligned with the score: the fingering that was played.
  std::vector<FingeredNote> notes;
  // Diagnostics, per frame.
  std::vector<std::array<double, kGTermCount>> g_terms;  ///< (N, K) terms of G
  std::vector<int> evaluations;           ///< evaluations of G and the passive objectives
  std::vector<int> iterations;            ///< Powell iterations of the wrist
  std::vector<char> feasible;             ///< 1 when every constrained pad reached its stop
  std::vector<double> thumb_residual_m;   ///< thumb pad's distance from its neck point
  std::vector<WristSource> wrist_source;  ///< where each frame's wrist came from
  // Diagnostics, per piece.
  int refingerings = 0;       ///< times the search was asked for another fingering
  int refingered_notes = 0;   ///< notes whose placement differs from the first fingering
  int infeasible_frames = 0;  ///< frames still infeasible at the end
  /// Times a solved wrist lay beyond the top speeds from the frame before and was reached
  /// over the frames before it instead.
  int approached_jumps = 0;
  /// Per note, index-aligned with the score: 1 when its finger reached its stop only after
  /// the note began, because the hand could not get there in time (kSpeedLimited frames).
  std::vector<char> late;
  int late_arrivals = 0;  ///< notes that are late

  /// Names of the G terms, in the order of g_terms' columns.
  static std::array<std::string_view, kGTermCount> GTermNames() { return kGTermNames; }
};

/// Synthesises the performance of `notes` (time order, as for BuildTimeline). Without
/// `networks`, the optimisation mode: every frame's wrist by Powell on G. With them, NN mode
/// (paper section 6): every frame's wrist from the networks (SolveFrameWithNetworks with
/// options.networks and the top turn rate), which must have been trained with
/// options.wrist's reference orientation; the rest (feedback to the search, the approach of
/// wrists beyond the top speeds, thumb, bow) is the same.
Performance Synthesize(const HandModel& hand, const ViolinModel& violin,
                       std::vector<FingeredNote> notes, const SynthesisOptions& options,
                       const Refingering& refingering = {}, const SynthesisProgress& progress = {},
                       const WristNetworks* networks = nullptr);

/// Where the thumb rests in one frame.
struct ThumbPlacement {
  std::array<double, 3> free_angles{};  ///< flexion 1, abduction 1, flexion 2, radians
  glm::dvec3 pad{0.0};                  ///< its pad, violin frame
  glm::dvec3 target{0.0};               ///< the point of the neck it was placed on
  double residual_m = 0.0;              ///< |pad - target|
};

/// Places the thumb's pad on the neck's surface at `thumb_between_fingers` of the way from
/// the first finger's stop to the second's (hand position `hand_position_x_m`), at the point
/// of the neck's cross-section nearest to where its relaxed pad would be; while IK leaves
/// it short, at the point of the neck within thumb_slide_m of there nearest to where the pad
/// got. `free_angles` start the IK.
ThumbPlacement PlaceThumb(const HandModel& hand, const ViolinModel& violin,
                          const SynthesisOptions& options, const WristState& wrist,
                          double hand_position_x_m, const std::array<double, 3>& free_angles);

}  // namespace violinhand
