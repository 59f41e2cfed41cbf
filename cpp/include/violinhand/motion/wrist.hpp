// The per-frame solve of the optimisation mode (Kim, Cordier and Magnenat-Thalmann 2000,
// sections 5 and 7): the wrist state S_W that minimises the evaluation function
// G(theta_C, theta_R, S_W), the constrained fingers' angles theta_C = IK(X_C, S_W), and the
// passive fingers theta_R that follow a spring-damper and are optimised only on collision.
//
// Wrist parameters. The 6-DOF wrist (hand.hpp's WristState: the hand frame's origin and
// orientation in the violin frame) is optimised as six numbers p = (position, rotation
// vector): p[0..2] the wrist position in the violin frame (metres), p[3..5] the rotation
// vector (radians) about the reference playing orientation R0, orientation = R0 exp(p[3..5])
// (hand.hpp's OrientationFrom). The neural networks of the next stage predict the same six.
//
// Reference playing orientation R0 (violin frame <- hand frame). The palm faces the neck from
// the E side: the back of the hand (+Z_hand) points toward +y (the E side), the metacarpals
// (+X_hand) point up (+z), so that flexing the fingers (toward -Z_hand) brings them over the
// fingerboard toward the G side; +Y_hand (toward the little finger) is +x, so the index lies
// toward the nut and the little finger toward the bridge. A tilt t about +x leans the
// metacarpals outward (toward +y), which turns the curled fingertips' pads onto the strings:
//   X_hand = (0, sin t, cos t),  Y_hand = (1, 0, 0),  Z_hand = (0, cos t, -sin t).
// The reference wrist position for a hand position along the fingerboard puts the middle
// finger, at `reference_angles`, on the point midway between the D and A strings at the
// middle finger's stop of that position (see ReferenceWrist).
#pragma once

#include <array>
#include <string_view>

#include <Eigen/Core>
#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>

#include "violinhand/hand.hpp"
#include "violinhand/ik.hpp"
#include "violinhand/motion/timeline.hpp"
#include "violinhand/powell.hpp"
#include "violinhand/violin.hpp"

namespace violinhand {

/// The terms of G, each a dimensionless sum of squared, scaled violations times its weight.
enum GTerm : int {
  kGWristShift = 0,  ///< (1) ease: wrist movement since the previous frame
  kGWristRest,       ///< (1) ease: distance from the reference wrist of this hand position
  kGFingerCrossing,  ///< (1) ease: fingertips out of their order across the hand
  kGFrictionCone,    ///< (2) sound: constrained pad normals outside the friction cone
  kGCollision,       ///< (3) collisions: fingers near the instrument or each other
  kGJointLimits,     ///< physical: active angles near their limits, spreads beyond the maximum
  kGIkResidual,      ///< physical: active pads away from their targets (unreachable)
};
constexpr int kGTermCount = 7;
/// Term names in GTerm order: "wrist_shift", "wrist_rest", "finger_crossing",
/// "friction_cone", "collision", "joint_limits", "ik_residual".
constexpr std::array<std::string_view, kGTermCount> kGTermNames{
    "wrist_shift", "wrist_rest",   "finger_crossing", "friction_cone",
    "collision",   "joint_limits", "ik_residual"};

constexpr int kWristParameterCount = 6;
using WristParameters = Eigen::Matrix<double, kWristParameterCount, 1>;

/// The passive fingers' spring-damper (section 7) and their collision optimisation.
struct PassiveFingerOptions {
  /// Undamped natural frequency of each free angle's spring, Hz. A relaxed finger settles
  /// within about 1/f (4 Hz: 0.25 s, the time a released finger takes to fall back into a
  /// relaxed curl in playing; a faster spring looks like a snap, a slower one like a drag).
  double natural_frequency_hz = 4.0;
  /// Damping ratio zeta >= 1: 1 is critical damping, the fastest approach to rest without
  /// overshoot from rest; larger is slower. The step is integrated exactly (closed form of
  /// the linear second-order equation), so it is stable at any frame interval.
  double damping_ratio = 1.0;
  /// Height of the relaxed fingertip's pad above the string it hovers over, metres: about
  /// 1 cm, the hover of good left-hand technique (Galamian 1962, ch. 2: fingers stay close
  /// above the strings).
  double hover_height_m = 0.010;
  /// Per-finger collision optimisation: weight of the squared deviation from the spring's
  /// pose, each angle measured in units of deviation_scale_rad, against the collision terms.
  double deviation_weight = 0.1;
  double deviation_scale_rad = 0.1;
  /// Powell settings of the per-finger optimisation over its three free angles (radians).
  PowellOptions powell = DefaultPowell();

  static PowellOptions DefaultPowell();
  void Validate() const;
};

/// The training mode's weights of the wrist terms (WristExampleOptions::TrainingWristOptions,
/// FrameSolver::SolveWithoutShift): no shift term, since a training example has no frame
/// before, and the rest term at the shift's usual weight in its place.
constexpr double kTrainingWristShiftWeight = 0.0;
constexpr double kTrainingWristRestWeight = 1.0;

/// Weights and scales of G, and the settings of the solves. A term's violation v counts as
/// weight * (v / scale)^2, so a weight says how many "1 cm of wrist shift" one scale unit of
/// that violation is worth.
struct WristOptions {
  // (1) Ease of execution: "remain in the same position" (paper section 5).
  /// Shift along the fingerboard (violin x) counts in units of 1 cm, the smallest semitone
  /// step high on the fingerboard; weight 1 is the unit every other weight is measured in.
  double weight_wrist_shift = 1.0;
  double shift_along_scale_m = 0.01;
  /// Wrist movement across and away from the fingerboard (violin y, z): 1 cm, the string
  /// spacing at the nut times two.
  double shift_across_scale_m = 0.01;
  /// Change of the wrist's orientation: 0.1 rad (6 degrees), what the wrist turns between
  /// neighbouring strings.
  double shift_rotation_scale_rad = 0.1;
  /// A pull toward the reference wrist of the frame's hand position, half the shift's
  /// weight with twice its scales: the hand keeps its frame in each position (Galamian
  /// 1962, ch. 2) and a long run of frames cannot drift it into a contorted pose. Much
  /// weaker, the shift term alone holds a wrist that reaches the stops wherever the frames
  /// before left it: at weight 0.01 the optimisation mode's wrist lies 19 mm and 15 degrees
  /// on average from the settled training-mode optimum of the same targets (the paper's
  /// piece 1 and Mozart K. 155 bars 1-16), at 0.5 4.3 mm and 2.7 degrees, so that networks
  /// that see only the fingertips can follow it. At par with the shift (1: 3.5 mm, 2.2
  /// degrees) it drags the hand toward the next position's frame while the last stop still
  /// sounds, faster than the wrist turns (the paper's piece 2).
  double weight_wrist_rest = 0.5;
  double rest_position_scale_m = 0.02;
  double rest_rotation_scale_rad = 0.2;
  /// Finger crossings: neighbouring fingertips out of order along the hand's +Y (index to
  /// little finger), in units of 5 mm (a third of a finger's breadth).
  double weight_finger_crossing = 1.0;
  double crossing_scale_m = 0.005;

  // (2) Sound quality: the force of a pressing pad lies inside the friction cone around
  // the string's surface normal (FingerboardNormal at the target).
  double weight_friction_cone = 1.0;
  /// Half-angle of the friction cone: atan(mu) for mu = 0.4, skin on a steel or wound string
  /// (dry skin on metal 0.3-0.5; Derler and Gerhardt 2012, Tribology Letters 45).
  double friction_cone_half_angle_rad = 0.3805;
  /// Excess angle beyond the cone in units of 0.1 rad.
  double friction_scale_rad = 0.1;

  // (3) Collision avoidance.
  double weight_collision = 1.0;
  /// A fingertip off the strings (its pad sphere; idle or in flight) closer than this to a
  /// string, the fingerboard or the neck costs, and so does a pressing pad this close to a
  /// string that sounds open (FrameTargets::open_string_sounding); 2 mm keeps a finger from
  /// touching (muting) it.
  double tip_clearance_m = 0.002;
  /// Clearance of every finger's MCP, PIP and DIP joints (spheres of finger_radius_m) from
  /// the strings, fingerboard and neck; the MCP row stands for the palm's edge.
  double joint_clearance_m = 0.002;
  /// Radius of the finger segments as capsules for finger-finger contact: 6 mm, the bony
  /// core of a 15-18 mm wide adult finger (Greiner 1991, US Army hand anthropometry); the
  /// soft tissue outside it yields, so neighbouring fingers may touch but not come closer
  /// than two radii between their axes.
  double finger_radius_m = 0.006;
  /// Half the width of a phalanx's bone: shafts are 7-10 mm wide in adults (proximal
  /// phalanges 8-10 mm, distal 7-8 mm; radiographic hand anthropometry). Two constrained
  /// fingers may press their soft tissue together on neighbouring stops, never their bones:
  /// axes closer than two of these make a frame infeasible.
  double bone_radius_m = 0.0035;

  // Physical limits.
  /// Free angles within this margin of a limit cost, in units of the margin (10 degrees):
  /// a finger at the end of its range has no strength left (and no range for vibrato).
  double weight_joint_limits = 0.1;
  double joint_limit_margin_rad = 0.1745;
  /// Spread of neighbouring fingers' abductions beyond HandModel::max_spread_rad, in units
  /// of joint_limit_margin_rad, counts with this weight.
  double weight_spread = 1.0;
  /// Distance of an active pad from its target, in units of the feasibility threshold;
  /// 100 so that an unreachable target outweighs every comfort term.
  double weight_ik_residual = 100.0;
  double ik_residual_scale_m = 0.0005;
  /// The residual of a finger in flight (pre-fly, post-fly: a soft target on its path)
  /// counts with this share of the weight: the flight may lag its path, a stop may not.
  double flight_residual_ratio = 0.01;
  /// A frame is infeasible when a constrained pad ends farther than this from its target
  /// (0.5 mm: the physical checks' tolerance on a stop) ...
  double feasible_residual_m = 0.0005;
  /// ... or when, after the passive-finger optimisation, a fingertip or joint still lies
  /// deeper than this inside the instrument or a string (0.5 mm: the pad's compliance).
  double feasible_penetration_m = 0.0005;

  // The reference playing pose.
  /// Tilt t of the reference orientation (see the file comment): 0.29 rad (17 degrees) of
  /// outward lean, with which `reference_angles` press the pad straight onto the string
  /// (the pad normal along the fingerboard normal).
  double reference_tilt_rad = 0.29;
  /// Middle finger free angles of the reference pose (flexion 1, abduction 1, flexion 2):
  /// 40 and 70 degrees, the middle of a playing finger's curl.
  std::array<double, 3> reference_angles{0.698, 0.0, 1.222};
  /// The box of the wrist search around the reference: +-8 cm in position, +-1.2 rad in each
  /// rotation-vector component, beyond which no hand reaches a string anyway.
  double wrist_box_position_m = 0.08;
  double wrist_box_rotation_rad = 1.2;

  /// An infeasible frame is searched again from 12 starts (the reference wrist stepped by
  /// these along each parameter, both ways) before it is reported: a local minimum of G is
  /// then told apart from a frame no pose solves. Costs some 10^4 evaluations of G, only in
  /// such frames, and not again in the next frame when that one holds the same stops (the
  /// same finger states, the same targets of the fingers on the strings) and stays
  /// infeasible: its rescue would start from the same places toward the same stops. Still
  /// infeasible, the frame is solved once more from the reference wrist on G without its
  /// shift term (FrameSolver::SolveWithoutShift: with the reach steps and the polish, then
  /// with Powell to options.powell's tolerances), and takes that answer where it is feasible.
  /// Where a finger then still lies in the instrument or a neighbour, it is searched on from
  /// that wrist with weight_collision ten, a hundred and a thousand times as large, each
  /// answer completed on the frame's own G, and takes the first feasible one.
  bool rescue_infeasible = true;
  double rescue_position_step_m = 0.01;
  double rescue_rotation_step_rad = 0.3;

  /// Finger IK inside G: few iterations, warm-started from the previous frame's angles.
  IkOptions ik = DefaultIk();
  /// Powell settings of the wrist solve (coordinates p, scale 1 cm and 0.1 rad).
  PowellOptions powell = DefaultPowell();
  PassiveFingerOptions passive;

  static IkOptions DefaultIk();
  static PowellOptions DefaultPowell();
  /// Throws std::invalid_argument naming the first setting out of its range.
  void Validate() const;
};

/// The reference orientation R0 (violin frame <- hand frame) of the file comment.
glm::dquat ReferenceOrientation(const WristOptions& options);

/// x of the stop finger f (0 index .. 3 little) plays in the hand position whose index finger
/// stops at `hand_position_x_m` (violin frame, metres from the nut): the index's semitone plus
/// the timeline's kFingerSemitoneOffset (0, 1.5, 3, 5).
double FingerStopX(const ViolinModel& violin, double hand_position_x_m, int finger);

/// The reference wrist for a hand position: orientation R0, position such that the middle
/// finger at `options.reference_angles` puts its pad midway between the D and A strings,
/// on their surface, at FingerStopX(middle). `hand_position_x_m` is the index finger's stop
/// in the position (first position: two semitones above the open string, 36.8 mm).
WristState ReferenceWrist(const HandModel& hand, const ViolinModel& violin,
                          const WristOptions& options, double hand_position_x_m);

/// Wrist state <-> the six parameters (position, rotation vector about R0).
WristParameters ToWristParameters(const WristOptions& options, const WristState& wrist);
WristState FromWristParameters(const WristOptions& options, const WristParameters& p);

/// True for finger states with a target for IK (every state but idle).
constexpr bool IsActive(FingerState state) { return state != FingerState::kIdle; }

/// One free angle's spring-damper state.
struct SpringState {
  double angle_rad = 0.0;
  double velocity_rad_s = 0.0;
};

/// Advances x'' = -w^2 (x - rest) - 2 zeta w x' by `dt_s` exactly (closed form for
/// zeta >= 1, rest held constant over the step): stable for any dt.
void StepSpringDamper(const PassiveFingerOptions& options, double rest_rad, double dt_s,
                      SpringState& state);

/// The solved frame.
struct FrameSolution {
  HandPose pose;                                ///< wrist and every digit's angles
  std::array<double, kGTermCount> g_terms{};    ///< G's terms at the final pose
  PowellSummary wrist_summary;                  ///< the wrist's Powell solve (default if none)
  std::array<IkSummary, kFingerCount> ik{};     ///< per finger: its IK (active fingers)
  std::array<glm::dvec3, kFingerCount> pad_point{};  ///< violin frame, metres
  int passive_optimised = 0;   ///< fingers off the strings that needed the collision optimisation
  int evaluations = 0;         ///< evaluations of G and of the passive objectives
  bool feasible = true;
  int infeasible_finger = -1;  ///< 0..3 when infeasible: the finger that could not be placed
  /// Infeasible (also) because a finger lies in the instrument or presses a neighbour.
  bool collision = false;
  double g = 0.0;              ///< sum of g_terms
};

/// What SolveWithWrist does with a wrist from elsewhere (the networks) that leaves a
/// constrained pad off its stop or a finger inside the instrument.
struct WristRepair {
  /// Gauss-Newton steps that move the wrist onto the stops (0: none): each moves the whole
  /// hand rigidly, fingers' angles held, by the smallest change in G's shift metric
  /// (shift_across_scale_m per unit of translation, shift_rotation_scale_rad per unit of
  /// rotation) that puts every constrained pad on its target, then redoes their IK. Eight
  /// steps bring a wrist a few centimetres off within reach_tolerance_m when any wrist can.
  int reach_iterations = 0;
  /// Stop stepping once every constrained pad lies this close to its target: a fifth of
  /// WristOptions::feasible_residual_m (0.5 mm), so the IK of the completion lands on it.
  double reach_tolerance_m = 0.0001;
  /// Still infeasible: redo the frame with the wrist from Powell over G started at the
  /// (moved) wrist, and if that is infeasible too, by Solve (the optimisation mode's frame,
  /// its rescue search only with rescue_polished); not where the frame before held the same
  /// stops and ended infeasible after all that.
  bool polish_infeasible = false;
  /// Whether Solve after a failed polish also runs its rescue search (twelve more Powell
  /// searches, WristOptions::rescue_infeasible). NN mode's is off: on the whole first violin
  /// part of Mozart's K. 155 at 60 fps the rescue made 9 of the 105 frames it searched
  /// feasible, and took 40 % of NN mode's time.
  bool rescue_polished = false;
  /// Powell's ftol and xtol (PowellOptions) for the polish, its other settings those of
  /// WristOptions::powell: looser than the optimisation mode's 1e-6 and 1e-3, since the
  /// polish seeks a feasible pose near a wrist already close to one, not G's minimum to the
  /// micrometre. On the whole K. 155/i part they cut NN mode's evaluations of G from 70 to 43
  /// a frame, with 2 more infeasible frames of 17,106.
  double polish_ftol = 1e-4;
  double polish_xtol = 1e-2;

  /// Eight reach steps, then the polish (NN mode's repair).
  static WristRepair ReachAndPolish();
  /// This repair's reach steps alone, without the polish.
  WristRepair ReachOnly() const {
    WristRepair steps = *this;
    steps.polish_infeasible = false;
    return steps;
  }

  /// Throws std::invalid_argument naming the first setting out of its range.
  void Validate() const;
};

/// Solves frames in sequence. Owns every workspace: once constructed, Solve allocates
/// nothing. Not thread-safe; one solver per thread. The passive fingers' angular velocities
/// are state carried from one Solve to the next (the angles come from `previous`); Reset()
/// zeroes them, e.g. before a new piece.
class FrameSolver {
 public:
  FrameSolver(const HandModel& hand, const ViolinModel& violin,
              const WristOptions& options = WristOptions());

  /// A whole-hand rest pose for a hand position: the reference wrist, each finger hovering
  /// above the strings between D and A, the thumb relaxed. A first frame's `previous`.
  HandPose RestPose(double hand_position_x_m);

  /// The optimisation mode: Powell over the wrist from previous.wrist (and once more from
  /// the reference wrist when a constrained stop ends out of reach), then the completion of
  /// SolveWithWrist; an infeasible result is searched again (rescue_infeasible), unless the
  /// frame before (targets.time_s one dt_s earlier, the solver's last frame, solved by Solve)
  /// held the same stops and stayed infeasible after its rescue.
  /// wrist_summary adds up every search's iterations and evaluations.
  FrameSolution Solve(const FrameTargets& targets, const HandPose& previous, double dt_s);

  /// Everything but the wrist's optimisation, for a wrist from elsewhere (the networks; its
  /// wrist_summary is the default one, 0 evaluations):
  /// IK of the active fingers from the previous angles, the passive fingers' spring step
  /// and collision optimisation, G's terms and the feasibility check, after the `repair`
  /// of a wrist that leaves a stop out of reach (see WristRepair); wrist_summary adds up
  /// the polish's searches, `reach_steps` (if given) receives the reach steps taken.
  FrameSolution SolveWithWrist(const FrameTargets& targets, const HandPose& previous,
                               double dt_s, const WristState& wrist,
                               const WristRepair& repair = WristRepair(),
                               int* reach_steps = nullptr);

  /// The last resort for a frame that every search anchored on the frame before leaves
  /// infeasible: SolveWithWrist from `start` with `repair` on G without its shift term and
  /// with the rest term at weight 1 (the training mode's G,
  /// WristExampleOptions::TrainingWristOptions), then the completion of SolveWithWrist at the
  /// wrist found (reach steps only), whose G weighs the terms as the solver's options do. The
  /// shift term's pull toward the frame before can hold every other search in a collision
  /// while a feasible wrist lies centimetres away; the driver then brings the hand there
  /// within its top speeds. wrist_summary and evaluations count both solves.
  FrameSolution SolveWithoutShift(const FrameTargets& targets, const HandPose& previous,
                                  double dt_s, const WristState& start, const WristRepair& repair);

  /// Sets the frame that EvaluateG and MinimizeWrist work on: the targets, the previous
  /// pose (IK starts, the wrist shift's origin) and the passive fingers' predicted angles
  /// one spring step of `dt_s` ahead. Throws std::invalid_argument for a non-finite target,
  /// a string outside 0..3 for a constrained finger, or dt_s <= 0.
  void BeginFrame(const FrameTargets& targets, const HandPose& previous, double dt_s);

  /// G at wrist parameters p for the frame set by BeginFrame; terms into `terms` if given.
  double EvaluateG(const WristParameters& p, std::array<double, kGTermCount>* terms = nullptr);

  /// Powell over p from its value, for the frame set by BeginFrame; p holds the result.
  PowellSummary MinimizeWrist(WristParameters& p);

  /// Zeroes the passive fingers' velocities and forgets the last failed rescue.
  void Reset();

  /// What the solver carries from one frame to the next: the passive fingers' angular
  /// velocities (rad/s) and the last failed rescue. Taken before frames solved on trial and
  /// put back with Restore when the trial is dropped, so that the next frame continues from
  /// the frames kept.
  struct Carried {
    std::array<double, kFingerCount * kFreeAnglesPerDigit> velocity{};
    long long begun_frames = 0;
    bool rescue_failed = false;
    long long rescue_failed_begun = 0;
    FrameTargets rescue_failed_targets;
  };
  /// The state the next frame would start from.
  Carried carried() const;
  /// Puts back a state taken by carried().
  void Restore(const Carried& carried);

  const HandModel& hand() const { return hand_; }
  const ViolinModel& violin() const { return violin_; }
  const WristOptions& options() const { return options_; }

 private:
  // Two solves of a frame on a differently weighed G (SolveWithoutShift, the collision
  // continuation): SolveWithWrist from `start` with `repair` on G as `weigh` (a callable
  // that changes a WristOptions' term weights) leaves it, the weights put back after (also
  // when it throws), then the completion at the wrist found (reach steps only) on the
  // frame's own G.
  template <typename Weigh>
  FrameSolution SolveReweighted(const FrameTargets& targets, const HandPose& previous,
                                double dt_s, const WristState& start, const WristRepair& repair,
                                Weigh weigh);

  struct StringLine {
    glm::dvec3 origin;     // centre at the nut
    glm::dvec3 direction;  // unit, toward the bridge
    double length = 0.0;   // nut to bridge along direction
    double radius = 0.0;
  };

  // Distance from a sphere (centre, radius) to string `string`, or to the nearest string,
  // fingerboard or neck surface: negative when it penetrates.
  double StringClearance(const glm::dvec3& centre, double radius, int string) const;
  double InstrumentClearance(const glm::dvec3& centre, double radius) const;
  // What ClearsInstrument holds spheres against: their radius, the clearance they must keep
  // plus the bounds' margin, and the squared distance from the strings' box beyond which
  // every string is cleared.
  struct ClearanceTest {
    double radius = 0.0;
    double needed = 0.0;
    double strings_needed_squared = 0.0;
    double strings_needed = 0.0;  // its square root
  };
  ClearanceTest MakeClearanceTest(double radius, double clearance) const;
  // Whether lower bounds alone show InstrumentClearance(centre, test's radius) >= its
  // clearance, so that a term that counts only a shortfall of it is exactly 0 (false: not
  // known).
  bool ClearsInstrument(const glm::dvec3& centre, const ClearanceTest& test) const;
  // Squared-violation sums of the parts of G, from `data_` for `pose_`.
  double CollisionViolation(int finger) const;
  // The same with the fingertip's centre (pad point less the pad radius along its normal).
  double CollisionViolation(int finger, const glm::dvec3& tip) const;
  // Segment pairs of fingers a and b whose axes are closer than `contact`.
  double FingerFingerViolation(int a, int b, double contact) const;
  double CrossingViolation(int a, int b) const;
  double LimitViolation(int finger) const;
  double SpreadViolation(int a, int b) const;
  double FrictionViolation(int finger) const;
  // Sets finger f's IK start for the evaluations of G (ik_start_, start_chain_) from its
  // free angles (projected into the limits).
  void SetIkStart(int finger, const std::array<double, 3>& free_angles);
  // Poses every active finger by IK at `wrist` (from the frame's starts) and every passive
  // one at passive_ into pose_.
  void PoseFingers(const WristState& wrist);
  // What G reads of the forward kinematics of pose_ into data_: the wrist's frame, every
  // finger's joint origins (MCP, PIP, DIP, pad point) and pad normal, not the fingers' joint
  // rotations nor the thumb. A finger's points in the hand frame are kept while its angles
  // stay, as a passive finger's do through a wrist solve.
  void PoseForG();
  void Terms(const WristState& wrist, std::array<double, kGTermCount>& terms) const;
  // Rest angles of passive finger f for a wrist: the IK pose that hovers its pad above the
  // string it belongs to at its stop.
  std::array<double, 3> HoverAngles(const WristState& wrist, int finger);
  // Spring step of every passive finger toward its hover pose at `wrist` into pose_ (and,
  // with commit, into the carried velocities).
  void StepPassive(const WristState& wrist, bool commit);
  // Collision violations that involve passive finger f: its own and against its neighbours.
  double PassiveCollision(int finger) const;
  // Per-finger collision optimisation of finger f, off the strings, around passive_[f]: an
  // idle finger's spring pose, or a flying finger's pose on its path. Where that search ends
  // deeper in the instrument or a neighbour than the feasibility tolerance, it is run again
  // from the finger's hover pose, and the lower of the two ends is kept.
  int OptimisePassive(int finger);
  // The feasibility tests of Complete: whether finger f's joints (or its tip, unless its pad
  // is constrained) lie deeper in the instrument than options_.feasible_penetration_m, and
  // whether fingers f and f + 1 press closer than they may (bone on bone, or a finger into
  // its neighbour's soft tissue beyond that tolerance).
  bool PenetratesInstrument(int finger) const;
  bool PressesNeighbour(int finger) const;
  FrameSolution Complete(const WristState& wrist, const PowellSummary& summary);
  // Moves `wrist` rigidly onto the constrained stops (WristRepair::reach_iterations) for
  // the frame set by BeginFrame; returns the steps taken.
  int ReachStops(const WristRepair& repair, WristState& wrist);
  // True when the frame just begun holds the stops of the frame begun just before it, which
  // ended infeasible after its rescue search (then this one counts as such a frame too).
  bool FollowsHopelessFrame();
  // Solve, with its rescue search of an infeasible frame or without.
  FrameSolution Optimise(const FrameTargets& targets, const HandPose& previous, double dt_s,
                         bool rescue);

  HandModel hand_;
  ViolinModel violin_;
  WristOptions options_;
  glm::dquat reference_orientation_;
  std::array<StringLine, kStringCount> strings_;
  // The box around every string's centre line, the thickest string's radius and the bound
  // on the instrument's distance, for ClearsInstrument.
  glm::dvec3 strings_low_{0.0}, strings_high_{0.0};
  double thickest_string_radius_ = 0.0;
  // A plane no string's centre line rises above, z - slope x = offset (violin frame): the
  // height above it, (z - slope x - offset) / sqrt(1 + slope^2), bounds a point's distance
  // to every string's centre line from below where the strings' box is no bound (a finger
  // above the strings, within their box).
  double strings_plane_slope_ = 0.0, strings_plane_offset_ = 0.0, strings_plane_scale_ = 1.0;
  InstrumentDistanceBound instrument_bound_;
  // ClearsInstrument's tests of the joints (finger_radius_m, joint_clearance_m) and of each
  // fingertip (its pad radius, tip_clearance_m).
  ClearanceTest joint_test_;
  std::array<ClearanceTest, kFingerCount> tip_test_{};
  // Above this cosine of a pad's angle to its cone's axis the friction term is 0.
  double inside_cone_cosine_ = 1.0;
  // The frame.
  FrameTargets targets_;
  HandPose previous_;
  double dt_s_ = 0.0;
  WristState reference_;
  // Per active finger: the IK start of every evaluation of G (its solution at the previous
  // wrist), with the pad and Jacobian there.
  std::array<IkStart, kFingerCount> ik_start_{};
  std::array<std::array<double, 3>, kFingerCount> passive_{};
  std::array<double, kFingerCount> residual_m_{};
  // Per constrained finger: the fingerboard normal at its target (friction cone's axis).
  std::array<glm::dvec3, kFingerCount> target_normal_{};
  std::array<IkSummary, kFingerCount> ik_summary_{};
  std::array<double, kFingerCount * kFreeAnglesPerDigit> velocity_{};
  // Frames begun (BeginFrame calls); the last rescue's targets, whether it left its frame
  // infeasible, and the count of frames begun then.
  long long begun_frames_ = 0;
  bool rescue_failed_ = false;
  long long rescue_failed_begun_ = 0;
  FrameTargets rescue_failed_targets_;
  // Workspaces.
  HandPose pose_;
  HandData data_;
  // Per finger, for PoseForG: the angles last posed, and its joint origins (MCP, PIP, DIP,
  // pad point) and pad normal in the hand frame for them.
  struct FingerInHand {
    bool posed = false;
    std::array<double, kAnglesPerDigit> angles{};
    std::array<glm::dvec3, kJointsPerDigit> points{};
    glm::dvec3 pad_normal{0.0};
  };
  std::array<FingerInHand, kFingerCount> in_hand_{};
  // Each finger's base orientation in the hand frame as a matrix, and its inverse.
  std::array<glm::dmat3, kFingerCount> base_rotation_{};
  std::array<glm::dquat, kFingerCount> base_from_hand_{};
  // A finger's joint angles and the cosines and sines of its chain's angles for them (the
  // chain of the forward kinematics: abduction, the three cumulative flexions, the pad
  // normal's angle). Per active finger: at its IK start (start_chain_) and at its last IK
  // solution (solved_chain_), which the IK worked out at its last step and PoseForG takes
  // instead of working them out again.
  static constexpr int kChainAngles = 5;
  struct ChainTrig {
    std::array<double, kAnglesPerDigit> angles{};
    std::array<double, kChainAngles> cosines{}, sines{};
  };
  std::array<ChainTrig, kFingerCount> start_chain_{}, solved_chain_{};
  PowellOptions wrist_powell_;
  PowellWorkspace wrist_workspace_;
  std::array<PowellOptions, kFingerCount> passive_powell_;  // boxes: each finger's limits
  PowellWorkspace passive_workspace_;
  Eigen::VectorXd passive_x_;
  int evaluations_ = 0;
};

}  // namespace violinhand
