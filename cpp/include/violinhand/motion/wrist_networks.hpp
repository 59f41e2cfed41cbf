// The networks that replace the wrist optimisation (Kim, Cordier and Magnenat-Thalmann 2000,
// section 6): small multilayer perceptrons (module mlp) that learn, from the optimiser's
// results, the map from the active fingertips' pad targets to the wrist state, so that a
// frame needs no optimisation; the examples they learn from; their training; and the NN
// mode's per-frame solve.
//
// What the networks predict. The six wrist parameters of wrist.hpp, p = (position, rotation
// vector): p[0..2] the wrist position in the violin frame (metres), p[3..5] the rotation
// vector (radians) about the wrist module's reference playing orientation R0
// (ReferenceOrientation(WristOptions); orientation = R0 exp(p[3..5])). A set of networks is
// therefore read with the reference_tilt_rad of the WristOptions its examples were made with
// (the default one for the shipped weights). The position networks' outputs are the wrist
// position less the mean of the pad targets the network reads (WristNetworks::PositionAnchor):
// the wrist moves with the fingertips up and down the fingerboard, so an output measured from
// them spans centimetres instead of the 17 cm from first to tenth position, and the same
// relative error of a network is that much smaller in metres (the paper set's networks on
// their own training examples: 5.1 mm from the labels instead of 6.2 when they predicted the
// position itself, 1.6 mm instead of 3.3 with one finger down).
//
// The paper's network set (section 6.1). The pad-constrained fingers of a frame (push,
// sound, pull, or kept down: FrameTargets::pad_constrained) pick one member:
// - one finger i (1..4): NN_i, a position network 3-3 (no hidden layer) and an orientation
//   network 3-6-3, whose input is that finger's pad target;
// - two or more: NN_ij for the extreme ones i < j (the lowest and the highest constrained
//   finger; fingers in between change the wrist little, section 6.1), position 6-3 and
//   orientation 6-6-3, input the two pad targets (i's, then j's).
// Every layer is a binary sigmoid (section 6.2), trained by online backpropagation at
// learning rate 0.04 with the targets scaled onto the sigmoid's range (mlp.hpp's
// FitScaling). With no constrained finger (open strings, rests, fingers in flight) no
// network applies: NN mode lets the wrist drift to the rest pose (NetworkWristOptions).
//
// Beyond the paper (sections 6.3 and 11): one single network for every active set, input
// the four pad targets and four active flags (16), output the six wrist parameters, with
// tanh or ReLU hidden layers trained by Adam. An inactive finger's target reads as the
// centre of that feature's training range (0 in network units), so that its flag alone
// tells the network it is absent.
//
// Frames and units: violin frame, metres, seconds, radians.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "violinhand/hand.hpp"
#include "violinhand/mlp.hpp"
#include "violinhand/motion/timeline.hpp"
#include "violinhand/motion/wrist.hpp"
#include "violinhand/violin.hpp"

namespace violinhand {

/// Members of the paper's set: the four 1-finger networks NN_1..NN_4 (members 0..3), then the
/// six 2-finger networks NN_12, NN_13, NN_14, NN_23, NN_24, NN_34 (members 4..9).
constexpr int kWristNetworkMembers = 10;

/// The member that `constrained` (per finger 0..3) picks: the single finger's, or the pair of
/// the lowest and highest constrained finger; -1 when no finger is constrained.
int WristNetworkMember(const std::array<bool, kFingerCount>& constrained);

/// The fingers (0..3) whose pad targets feed member m: {i, i} for a 1-finger member, {i, j},
/// i < j, for a pair. std::out_of_range outside 0..9.
std::array<int, 2> WristNetworkFingers(int member);

/// The member's name in network files: the violinist's finger numbers, "1".."4", "12".."34".
std::string WristNetworkMemberName(int member);

/// Network inputs and outputs: 3 per pad target, 6 wrist parameters (3 and 3 for the set).
constexpr int kSingleNetworkInputs = 4 * kFingerCount;

enum class WristNetworkKind : int {
  kPaperSet = 0,  ///< the paper's ten members, a position and an orientation network each
  kSingle = 1,    ///< one network for every active set (beyond the paper)
};

/// "paper_set" or "single", and back (std::invalid_argument on an unknown name).
const char* WristNetworkKindName(WristNetworkKind kind);
WristNetworkKind WristNetworkKindFromName(const std::string& name);

/// Evaluation scratch of a WristNetworks: one MlpWorkspace per network and the input buffer.
/// Made once, then reused without allocating; one per thread.
struct WristNetworkWorkspace {
  std::vector<MlpWorkspace> networks;
  std::array<double, kSingleNetworkInputs> input{};
};

/// A set of wrist networks: the paper's set or the single network.
class WristNetworks {
 public:
  /// The paper's set with random initial weights: member m's networks are seeded with
  /// seed + 2m (position) and seed + 2m + 1 (orientation).
  static WristNetworks PaperSet(std::uint64_t seed);

  /// The single network 16 -> hidden... -> 6: `hidden` units per hidden layer (at least one
  /// layer), `activation` on every hidden layer, a linear output layer.
  static WristNetworks Single(const std::vector<int>& hidden, Activation activation,
                              std::uint64_t seed);

  /// From named networks, as in a network file: for the paper's set "position_<member>" and
  /// "orientation_<member>" for all ten members (WristNetworkMemberName), for the single
  /// network "single". Other names are ignored. Throws std::invalid_argument naming a
  /// network that is missing or whose input or output size does not fit.
  static WristNetworks FromNamed(const std::vector<std::pair<std::string, Mlp>>& networks,
                                 WristNetworkKind kind);

  /// Every network with its file name, in a fixed order (the set: position_1, orientation_1,
  /// position_2, ... orientation_34).
  std::vector<std::pair<std::string, const Mlp*>> Named() const;

  WristNetworkKind kind() const { return kind_; }
  int network_count() const { return static_cast<int>(networks_.size()); }
  Mlp& network(int index) { return networks_.at(index); }
  const Mlp& network(int index) const { return networks_.at(index); }
  /// Total weights and biases.
  int parameter_count() const;

  /// HandLength of the hand whose examples the networks learned, metres (the adult hand's
  /// unless set; network files record it). Their wrist suits that hand alone.
  double trained_hand_length_m() const { return trained_hand_length_m_; }
  /// std::invalid_argument unless positive and finite.
  void set_trained_hand_length_m(double length_m);

  /// A workspace that fits these networks.
  WristNetworkWorkspace MakeWorkspace() const;

  /// The wrist parameters (position, rotation vector about R0) for the frame's
  /// pad-constrained fingers, into `p`; returns false (p untouched) when no finger is
  /// constrained. Does not allocate.
  bool Predict(const FrameTargets& targets, WristNetworkWorkspace& workspace,
               WristParameters* p) const;

  /// The point the position outputs are measured from (violin frame, metres): the mean of
  /// the pad targets the network(s) for `constrained` read (the paper set's member: its one
  /// or two fingers; the single network: every constrained finger). `constrained` must hold
  /// at least one finger.
  glm::dvec3 PositionAnchor(const FrameTargets& targets,
                            const std::array<bool, kFingerCount>& constrained) const;

  /// The inputs the network(s) for `constrained` read from `targets`, in data units: the
  /// paper set's member inputs (3 or 6 entries), or the single network's 16 (inactive
  /// fingers at the centre of their training range). For building training examples.
  void Inputs(const FrameTargets& targets, const std::array<bool, kFingerCount>& constrained,
              double* input) const;

 private:
  WristNetworks(WristNetworkKind kind, std::vector<Mlp> networks);

  // PositionAnchor for the member that `constrained` picks (>= 0).
  glm::dvec3 Anchor(const FrameTargets& targets, const std::array<bool, kFingerCount>& constrained,
                    int member) const;

  WristNetworkKind kind_;
  // The set: position network of member m at 2m, orientation network at 2m + 1. Single: one.
  std::vector<Mlp> networks_;
  double trained_hand_length_m_;
};

// ---------------------------------------------------------------------------------------
// Training examples from the wrist optimisation.

/// Settings of the sampling of fingertip configurations and of the training-mode solve.
struct WristExampleOptions {
  /// Configurations sampled; the infeasible ones are dropped.
  int samples = 20000;
  std::uint64_t seed = 0;
  /// Hand frames sampled: the semitone of the index's natural stop, uniformly from
  /// lowest_frame to highest_frame; 1 .. 17 covers positions 1 (half position) to 10.
  int lowest_frame = 1;
  int highest_frame = 17;
  /// Each finger's stop in a frame: that many semitones above the frame, one of its
  /// choices drawn uniformly. Index on the frame; middle a half or whole tone above; ring
  /// 2-4 (a minor or major third, or a fourth's diminished neighbour); little 4-6 (the
  /// fourth, its half-step contraction and the augmented-fourth extension): the stops of the
  /// major and minor finger patterns (Galamian 1962, ch. 2) and the usual extensions.
  std::array<std::vector<int>, kFingerCount> stop_offsets{
      std::vector<int>{0}, std::vector<int>{1, 2}, std::vector<int>{2, 3, 4},
      std::vector<int>{4, 5, 6}};
  /// Share of the samples with two or more constrained fingers (the other ones have one).
  /// The extreme pair's strings are the same or neighbouring ones.
  double pair_share = 0.6;
  /// Each finger between the extreme pair is also down (kept down, or a chord) with this
  /// probability, on one of the pair's strings at its own stop.
  double in_between_share = 0.3;
  /// Share of the 1-finger samples with the finger across two neighbouring strings (a
  /// fifth): its target midway between the two stops, as the timeline sets it.
  double fifth_share = 0.1;
  /// Share of the samples lifted off the strings by up to lift_max_m along the fingerboard
  /// normal (every pad target by the same height): the push and pull phases, which the
  /// timeline runs from 6 mm above the stop (TimelineOptions::hover_height_m).
  double lifted_share = 0.25;
  double lift_max_m = 0.006;

  /// The training-mode solve (TrainingWristOptions): the optimiser from the reference wrist
  /// of the sample's frame and from starts-1 more starts around it (each parameter stepped
  /// uniformly within +-start_position_m or +-start_rotation_rad), keeping the feasible
  /// result of lowest G. G has local minima (a pair of pads leaves the wrist a valley of
  /// poses); several starts make the examples a function of the targets.
  int starts = 4;
  double start_position_m = 0.01;
  double start_rotation_rad = 0.15;
  WristOptions wrist = TrainingWristOptions(WristOptions());
  /// Worker threads (>= 1). Each sample draws from its own seed, so the examples do not
  /// depend on the thread count.
  int threads = 1;

  /// Throws std::invalid_argument naming the first setting out of its range.
  void Validate() const;

  /// The training mode's G: `base` without the wrist-shift term (an example has no previous
  /// frame: the hand is taken to have settled, which is where the shift term vanishes) and
  /// with the rest term's weight raised to 1 (a hundred times the optimisation mode's, the
  /// shift term's own weight). In the optimisation mode the shift term holds the wrist
  /// where the last frames left it; without it the valley of poses that reach the stops is
  /// nearly flat, and the weak rest term leaves the optimum wandering by a centimetre
  /// between neighbouring configurations. With weight 1 the examples are the reachable
  /// pose nearest the reference playing pose, traded against the comfort terms at par,
  /// which the networks learn better (on sampled configurations their mean position error
  /// falls from about 9 mm at weight 0.1 to about 6.5 mm).
  static WristOptions TrainingWristOptions(const WristOptions& base);
};

/// One example: a frame's targets (pad-constrained fingers only) and the optimiser's wrist.
struct WristExample {
  FrameTargets targets;
  WristParameters wrist = WristParameters::Zero();  ///< position, rotation vector about R0
  double g = 0.0;                                   ///< G there (training-mode weights)
};

struct WristExampleSet {
  std::vector<WristExample> examples;  ///< the feasible ones, in sample order
  int sampled = 0;                     ///< configurations drawn
  int infeasible = 0;                  ///< dropped: no start reached a feasible pose
  int evaluations = 0;                 ///< evaluations of G in all
};

/// Called now and then with the samples done and the samples in all.
using WristProgress = std::function<void(int done, int total)>;

/// Samples `options.samples` fingertip configurations over every string, the frames of
/// positions 1..10 and every finger combination of options (single fingers; extreme pairs
/// on the same or neighbouring strings, fingers between them down or up; fifths; push and
/// pull heights), and solves each in training mode. Deterministic given options.seed,
/// whatever options.threads. `progress` is called from the calling thread.
WristExampleSet GenerateWristExamples(const HandModel& hand, const ViolinModel& violin,
                                      const WristExampleOptions& options,
                                      const WristProgress& progress = {});

/// The configuration of sample `index` of a seed, as GenerateWristExamples draws it: the
/// constrained fingers' states, strings and pad targets, and the hand position they imply.
FrameTargets SampleWristConfiguration(const ViolinModel& violin, const WristExampleOptions& options,
                                      int index);

/// The hand position (index finger's stop, metres from the nut) that the constrained
/// fingers imply: each finger's stop less its natural offset in a hand position
/// (kFingerSemitoneOffset), averaged in semitones. The training examples' hand position, so
/// that the rest term of G, which pulls toward the reference wrist of the hand position,
/// depends on nothing the networks do not see. std::invalid_argument without a constrained
/// finger.
double ImpliedHandPosition(const ViolinModel& violin, const FrameTargets& targets);

/// What a training example of a frame's configuration holds: the pad-constrained fingers'
/// states, strings and targets, and the hand position they imply (ImpliedHandPosition); no
/// finger in flight and no open string sounding, which the sampled examples never have and
/// the networks never see. std::invalid_argument without a constrained finger.
FrameTargets ExampleTargets(const ViolinModel& violin, const FrameTargets& frame);

/// The training-mode solve of one frame: the lowest-G feasible wrist over options.starts
/// starts (see WristExampleOptions) for example.targets into example.wrist and example.g,
/// with `solver` built with options.wrist. `random_seed` draws the starts; the evaluations
/// of G are added to `evaluations` if given. Returns false when no start is feasible
/// (example then holds the lowest-G infeasible one).
bool SolveTrainingFrame(FrameSolver& solver, const WristExampleOptions& options,
                        std::uint64_t random_seed, WristExample& example,
                        int* evaluations = nullptr);

/// One frame's training-mode solve (SolveTrainingFrame).
struct TrainingFrameSolve {
  WristParameters wrist = WristParameters::Zero();  ///< position, rotation vector about R0
  double g = 0.0;                                   ///< G there (training-mode weights)
  bool feasible = false;
  int evaluations = 0;  ///< evaluations of G it took
};

/// SolveTrainingFrame for each of `targets`, each frame taken as its example
/// (ExampleTargets) and its starts drawn from the seed of
/// (options.seed, seed_indices[k]), the draw CompareNetworkWrists makes for frame n with
/// seed index n; each feasible answer then relabelled (RelabelTrainingFrame) from the
/// prediction of each of `labellers` in turn, as train() relabels its examples. On
/// options.threads threads; the result does not depend on them. std::invalid_argument when
/// the sizes differ or a frame has no constrained finger.
std::vector<TrainingFrameSolve> SolveTrainingFrames(
    const HandModel& hand, const ViolinModel& violin, const WristExampleOptions& options,
    const std::vector<FrameTargets>& targets, const std::vector<std::uint64_t>& seed_indices,
    const std::vector<WristNetworks>& labellers = {}, const WristProgress& progress = {});

/// Relabelling (continuation): the training-mode solve of example.targets from the wrist that
/// `labeller` (networks trained on the examples as first made) predicts there, one start,
/// which replaces example's wrist and G when it is feasible and of lower G. Where G has
/// several minima of nearly the same value (bench/label_floor.py: with two fingers down the
/// answers of two sets of four starts lie more than 3 mm apart in almost half the held-out
/// frames), which of them the starts pick varies from one configuration to the next; a start
/// from a smooth function of the targets picks the one near it, so the labels become more
/// nearly a function of the targets, and each is still a minimum of G no higher than before.
/// Returns whether it replaced them; the evaluations of G are added to `evaluations`.
bool RelabelTrainingFrame(FrameSolver& solver, const WristNetworks& labeller,
                          WristNetworkWorkspace& workspace, WristExample& example,
                          int* evaluations = nullptr);

/// RelabelTrainingFrame for every example, on options.threads threads (solvers built with
/// options.wrist; the result does not depend on the thread count). Returns how many were
/// replaced.
int RelabelWristExamples(const HandModel& hand, const ViolinModel& violin,
                         const WristExampleOptions& options, const WristNetworks& labeller,
                         std::vector<WristExample>& examples, int* evaluations = nullptr,
                         const WristProgress& progress = {});

// ---------------------------------------------------------------------------------------
// Training.

struct WristTrainOptions {
  /// Per network: the paper's recipe by default (online SGD, learning rate 0.04,
  /// section 6.2); the single network's in SingleNetworkTrainOptions.
  TrainOptions train;
  /// Share of each network's examples held out for early stopping (and its validation
  /// curve), drawn by `train.seed`; 0 trains on all with no early stopping.
  double validation_share = 0.1;
  /// Networks trained at once (>= 1); the result does not depend on it.
  int threads = 1;

  void Validate() const;

  /// Adam at 2e-3 on batches of 128, the step decaying by 0.985 an epoch (to a hundredth
  /// in 300 epochs), early stopping after 30 epochs without improvement. On a tenth of the
  /// relabelled examples held out, tanh layers trained so for 300 epochs lay, in position,
  /// 2.7 mm from the labels with three layers of 128 (2.3 mm with four, which came no nearer
  /// on bench/nn_quality.py's held-out frames: 3.4 against 3.3 mm at 10 fps, whole-frame
  /// reference); on the examples as relabelled by the recipe before, three of 128 2.7 mm,
  /// three of 64 3.3 mm, two of 128 3.5 mm, and two of 64 at the recipe before (Adam at 1e-3
  /// on batches of 32, decay 0.99) 3.6 mm. A decaying step beats a constant one (4.25
  /// against 4.50 mm on held-out frames, whole-frame reference).
  static WristTrainOptions SingleNetworkTrainOptions();
};

struct WristTrainSummary {
  std::vector<std::string> names;        ///< per network, as in WristNetworks::Named
  std::vector<int> training_examples;    ///< per network
  std::vector<int> validation_examples;  ///< per network
  std::vector<TrainSummary> summaries;   ///< per network
};

/// Called as networks finish: networks done, networks in all.
using WristTrainProgress = std::function<void(int done, int total)>;

/// Fits each network's scalings to its share of `examples` (each example trains the member
/// its constrained fingers pick; the single network all) and trains it. A member with no
/// example keeps its initial weights and reports 0 examples. Deterministic.
WristTrainSummary TrainWristNetworks(WristNetworks& networks,
                                     const std::vector<WristExample>& examples,
                                     const WristTrainOptions& options,
                                     const WristTrainProgress& progress = {});

// ---------------------------------------------------------------------------------------
// NN mode: one frame with the wrist from the networks.

struct NetworkWristOptions {
  /// With no constrained finger the wrist drifts from where it is toward the reference
  /// wrist of the frame's hand position (ReferenceWrist), each parameter exponentially with
  /// this time constant: 0.5 s, slow enough that a few frames of open string between two
  /// stopped notes leave the hand nearly where it was, fast enough that a long rest brings
  /// it back to the playing pose.
  double rest_time_constant_s = 0.5;
  /// When the networks' wrist leaves a constrained pad off its stop: move the hand onto
  /// the stops (a few Gauss-Newton steps, microseconds: with two fingers down the wrists
  /// that reach both stops form a thin valley, which a few millimetres of network error
  /// miss), and only where the frame is still infeasible polish it by the optimiser's
  /// Powell search from there (G with the shift term from the previous frame, as in the
  /// optimisation mode).
  WristRepair repair = DefaultRepair();
  /// Where the frame is still infeasible after the repair (a finger in the instrument or
  /// pressing a neighbour's bone that the polish and the solve after it left): the hand
  /// holds the wrist of the frame before, moved onto the stops by the reach steps; if that
  /// is infeasible too, the frame is solved as in the optimisation mode with its rescue
  /// search (FrameSolver::Solve from the frame before); if that is infeasible too, the frame
  /// is solved on G without the shift term from the networks' own wrist
  /// (FrameSolver::SolveWithoutShift with `repair`: its polish is what solves there; the
  /// driver keeps the hand within its top speeds). The
  /// first of them that is feasible replaces the frame. On the whole first violin part of
  /// Mozart's K. 155 at 60 fps with the shipped networks the first two took 13 -> 7
  /// infeasible frames of 17,106 (a pre-flying little finger 3.2 mm inside the instrument in
  /// bars 1-16 among those made feasible), 8 % more CPU time; the third (with the
  /// optimisation mode's own last resort) took K. 458/i's first violin part from 25 to 22
  /// and K. 80/i's from 7 to 4, and with networks trained for the 0.8 hand K. 155/i's from
  /// 84 to 15, where a run of 60 frames was held in a collision 35 mm from the optimiser's
  /// wrist.
  bool hold_or_solve_infeasible = true;

  static WristRepair DefaultRepair();

  void Validate() const;
};

/// What the networks did in one frame.
struct NetworkFrameInfo {
  int member = -1;         ///< member of the paper's set used, -1: no constrained finger
  bool predicted = false;  ///< the networks gave the wrist (false: held or drifting)
  int reach_steps = 0;     ///< Gauss-Newton steps that moved the wrist onto the stops
  bool polished = false;   ///< the Powell polish ran, or the frame was solved by Powell
  bool held = false;       ///< the wrist of the frame before, moved onto the stops
};

/// NN mode's solve of one frame: the wrist from the networks, or drifting to the rest pose
/// when no finger is constrained; the wrist follows the networks from previous.wrist at most
/// at the hand's wrist_top_speed_mps and `top_turn_rate_rad_s` (the angle between the two
/// orientations; SynthesisOptions::wrist_top_turn_rate_rad_s), since the networks jump when
/// the constrained set changes. Then FrameSolver::SolveWithWrist (IK of the active fingers,
/// passive fingers, G's terms, feasibility) with options.repair for a wrist that leaves a
/// stop out of reach, and options.hold_or_solve_infeasible for a frame that stays
/// infeasible. `networks` must have been trained with the solver's WristOptions' reference
/// orientation.
FrameSolution SolveFrameWithNetworks(FrameSolver& solver, const WristNetworks& networks,
                                     WristNetworkWorkspace& workspace,
                                     const NetworkWristOptions& options,
                                     const FrameTargets& targets, const HandPose& previous,
                                     double dt_s, double top_turn_rate_rad_s,
                                     NetworkFrameInfo* info = nullptr);

// ---------------------------------------------------------------------------------------
// How good: the networks against the optimiser on the frames of a piece.

/// The frames of a performance that have a constrained finger: `notes` as played, drawn at
/// `fps` for `frame_count` frames (BuildTimeline with `timeline`), the frames
/// CompareNetworkWrists compares.
struct ConstrainedFrames {
  std::vector<int> frames;            ///< indices into the performance's frames, ascending
  std::vector<FrameTargets> targets;  ///< the timeline's targets of those frames
};
ConstrainedFrames FramesWithConstrainedFinger(const HandModel& hand, const ViolinModel& violin,
                                              const std::vector<FingeredNote>& notes,
                                              int frame_count, double fps,
                                              const TimelineOptions& timeline);

/// One frame with a constrained finger, compared.
struct NetworkWristComparison {
  int frame = 0;    ///< index into the performance's frames
  int member = -1;  ///< the set's member the constrained fingers pick
  /// The wrist of the optimisation mode's performance, of the training-mode optimiser on
  /// this frame's example (ExampleTargets: what the networks see and learn), and of the
  /// networks (no rate limit).
  WristParameters optimised = WristParameters::Zero();
  WristParameters training = WristParameters::Zero();
  WristParameters predicted = WristParameters::Zero();
  /// The training-mode wrist relabelled from each labeller's prediction in turn
  /// (RelabelTrainingFrame; `training` without labellers), as the examples of networks
  /// trained on relabelled examples were made.
  WristParameters relabelled = WristParameters::Zero();
  bool training_feasible = false;
  /// The same relabelled training-mode wrist on the frame's whole targets (its own implied
  /// hand position): the fingers flying to or from their stops, whose soft targets G
  /// follows, and the open strings sounding included, which no example has.
  WristParameters relabelled_whole_frame = WristParameters::Zero();
  bool whole_frame_feasible = false;
  /// At the networks' wrist: IK puts every constrained pad within feasible_residual_m of its
  /// target; and the whole frame is feasible (FrameSolver's check, collisions included).
  bool reaches = false;
  bool feasible = false;
  /// The same after NN mode's reach steps (NetworkWristOptions::DefaultRepair, no polish).
  bool reaches_after_steps = false;
  /// G of the optimisation mode in this frame (previous frame's pose as the optimisation
  /// mode had it), at the optimised wrist and at the networks' wrist, with their terms.
  double g_optimised = 0.0;
  double g_predicted = 0.0;
  std::array<double, kGTermCount> terms_optimised{};
  std::array<double, kGTermCount> terms_predicted{};
};

/// Compares `networks` with the optimiser on every frame of an optimisation-mode performance
/// that has a constrained finger: `notes` as played (the performance's final fingering) and
/// `poses` its per-frame poses at `fps`; the targets are the timeline's (BuildTimeline with
/// `timeline`), the optimisation mode's G is that of `wrist`, the training mode's that of
/// `training.wrist` (SolveTrainingFrame, seeded by the frame index, on the frame's example
/// and on its whole targets), then relabelled from each of `labellers` in turn. `progress`
/// as for GenerateWristExamples.
std::vector<NetworkWristComparison> CompareNetworkWrists(
    const HandModel& hand, const ViolinModel& violin, const std::vector<FingeredNote>& notes,
    const std::vector<HandPose>& poses, double fps, const TimelineOptions& timeline,
    const WristOptions& wrist, const WristNetworks& networks, const WristExampleOptions& training,
    const std::vector<WristNetworks>& labellers = {}, const WristProgress& progress = {});

}  // namespace violinhand
