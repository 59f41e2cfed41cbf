// The violinist's left hand: dimensions, joints and their limits (HandModel), and forward
// kinematics into a reusable workspace (HandData), after pinocchio's Model/Data split.
//
// Hand frame (metres): origin at the wrist joint's centre; +X distal along the middle
// metacarpal, +Y toward the little finger (ulnar side of a left hand), +Z dorsal (out of the
// back of the hand). The palm faces -Z.
//
// Every digit is the same chain: a fixed base frame in the hand frame (the finger's MCP head,
// or the thumb's CMC joint), then joint 1 = abduction about the base's +Z followed by flexion
// about the rotated +Y (flexion bends the digit toward the palm, -Z), joint 2 = flexion about
// +Y, joint 3 = flexion about +Y coupled to joint 2 (DIP = ratio x PIP, Rijpkema 1991). The
// segments lie along each joint frame's +X. A digit therefore has three free angles.
#pragma once

#include <array>
#include <string>
#include <vector>

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>

namespace violinhand {

/// Digit indices. Fingers 0..3 are the violinist's fingers 1..4.
enum DigitIndex : int { kIndex = 0, kMiddle = 1, kRing = 2, kLittle = 3, kThumb = 4 };
constexpr int kFingerCount = 4;
constexpr int kDigitCount = 5;
/// Angles stored per digit, in this order: flexion 1 (MCP; thumb CMC), abduction 1,
/// flexion 2 (PIP; thumb MCP), flexion 3 (DIP; thumb IP, coupled to flexion 2).
constexpr int kAnglesPerDigit = 4;
/// Free angles per digit, in this order: flexion 1, abduction 1, flexion 2.
constexpr int kFreeAnglesPerDigit = 3;
/// Skeleton joints: the wrist, then per digit its three joints and its tip (pad point).
constexpr int kJointsPerDigit = 4;
constexpr int kJointCount = 1 + kDigitCount * kJointsPerDigit;

struct JointRange {
  double min_rad = 0.0;
  double max_rad = 0.0;
};

/// One digit's geometry and limits. Lengths in metres, angles in radians.
struct DigitModel {
  std::string name;                 ///< "index", "middle", "ring", "little", "thumb"
  glm::dvec3 base_position{0.0};    ///< hand frame: MCP head (fingers) or CMC (thumb)
  glm::dquat base_orientation{1.0, 0.0, 0.0, 0.0};  ///< hand frame <- digit base frame
  /// Segment lengths: proximal, middle, distal phalanx (thumb: metacarpal, proximal, distal).
  std::array<double, 3> segment_length_m{0.0, 0.0, 0.0};
  JointRange flexion1, abduction1, flexion2;
  double flexion3_ratio = 2.0 / 3.0;  ///< joint 3 = ratio x joint 2
  /// The fingertip is a sphere of this radius centred on the distal bone's end: the soft
  /// tissue beyond the bone (4-6 mm).
  double pad_radius_m = 0.005;
  /// Where on that sphere the pad touches: the angle from straight palmar (-Z) toward the
  /// tip (+X) in the distal frame. The pad point is c + r (sin a, 0, -cos a).
  double pad_angle_rad = 0.7;

  /// Throws std::invalid_argument naming the first field that is not physical.
  void Validate() const;
};

/// Longest bone segment a hand model accepts, metres: four times the longest adult segment
/// (the thumb's metacarpal, 46 mm); beyond it the model is no hand, and squared lengths in
/// the solvers lose their meaning long before they overflow.
constexpr double kMaxSegmentLength_m = 0.2;
/// Largest size factor of HandModel::Adult: three adult hands, every segment below
/// kMaxSegmentLength_m.
constexpr double kMaxSizeFactor = 3.0;

/// The left hand. Defaults: adult bone lengths of Buryanov and Kotiuk (2010), joint ranges of
/// DESIGN.md; `Adult(size)` scales every length by `size`.
struct HandModel {
  std::array<DigitModel, kDigitCount> digits;
  /// Largest abduction spread between neighbouring fingers (index-middle, middle-ring,
  /// ring-little): 17, 14, 32 degrees.
  std::array<double, kFingerCount - 1> max_spread_rad{0.297, 0.244, 0.559};
  double fingertip_top_speed_mps = 1.0;  ///< pre-fly flight speed limit of a fingertip
  double wrist_top_speed_mps = 0.8;      ///< shifting speed limit of the wrist

  /// The default adult hand, every length multiplied by `size_factor` (1 = adult);
  /// std::invalid_argument outside (0, kMaxSizeFactor].
  static HandModel Adult(double size_factor = 1.0);

  /// Throws std::invalid_argument naming the first field that is not physical.
  void Validate() const;
};

/// The wrist's 6-DOF state in the violin frame: the hand frame's origin and orientation
/// (violin frame <- hand frame).
struct WristState {
  glm::dvec3 position{0.0};
  glm::dquat orientation{1.0, 0.0, 0.0, 0.0};
};

/// A whole-hand pose: wrist plus kAnglesPerDigit angles per digit (see above for order).
struct HandPose {
  WristState wrist;
  std::array<std::array<double, kAnglesPerDigit>, kDigitCount> angles{};
};

/// The hand's length, metres: the mean over the four fingers of the wrist's distance to the
/// MCP head plus the three phalanges, the reach of an outstretched finger. Adult(size) has
/// size times the adult's. It tells whether wrist networks learned the hand that plays.
double HandLength(const HandModel& hand);

/// A rigid transform (rotation then translation): p' = rotation * p + translation.
struct RigidTransform {
  glm::dmat3 rotation{1.0};
  glm::dvec3 translation{0.0};
};

/// Workspace and results of forward kinematics, reusable across calls without allocation.
struct HandData {
  /// Per joint, its frame in the violin frame (LocalJointTransform gives it relative to its
  /// parent).
  std::array<RigidTransform, kJointCount> joint_world;
  /// Per digit, the pad point (violin frame, metres) and the pad's outward unit normal.
  std::array<glm::dvec3, kDigitCount> pad_point;
  std::array<glm::dvec3, kDigitCount> pad_normal;
};

/// Joint names in skeleton order: "wrist", then per digit "<name>_<joint>" with joints
/// mcp, pip, dip, tip (thumb: cmc, mcp, ip, tip).
std::array<std::string, kJointCount> JointNames(const HandModel& hand);

/// Parent of each joint in skeleton order (-1 for the wrist).
std::array<int, kJointCount> JointParents();

/// Index of a digit's joint k (0..3, 3 = tip) in skeleton order.
constexpr int JointIndex(int digit, int k) { return 1 + digit * kJointsPerDigit + k; }

/// Full angles from the three free ones (joint 3 from the coupling ratio).
std::array<double, kAnglesPerDigit> CoupledAngles(const DigitModel& digit,
                                                  const std::array<double, 3>& free_angles);

/// True when every free angle lies inside its range (inclusive, with `tolerance_rad`).
bool WithinLimits(const DigitModel& digit, const std::array<double, 3>& free_angles,
                  double tolerance_rad = 0.0);

/// A digit's relaxed free angles: mid-range curl, no abduction.
std::array<double, 3> RelaxedAngles(const DigitModel& digit);

/// Forward kinematics of the whole hand: fills `data` for `pose`. With `digit_count` < 5,
/// only the wrist and the first digit_count digits (index first; 4: the fingers without the
/// thumb) are posed, for callers that read no other; the other digits' entries keep their
/// values. Throws std::out_of_range for a digit_count outside 0..5.
void ForwardKinematics(const HandModel& hand, const HandPose& pose, HandData& data,
                       int digit_count = kDigitCount);

/// Frame of `joint` relative to its parent's (the wrist's: relative to the violin frame),
/// derived from a forward kinematics result. Throws std::out_of_range for a bad index.
RigidTransform LocalJointTransform(const HandData& data, int joint);

/// Pad point of one digit in its base frame (no wrist), for angles in the free order. Used by
/// IK and by the fingering model's reach estimates.
glm::dvec3 DigitPadInBase(const DigitModel& digit, const std::array<double, 3>& free_angles);

/// Forward kinematics of many poses: pad points, (N, 5, 3) flattened row-major into
/// `pad_points`, violin frame, metres. Sizes must match (std::invalid_argument otherwise).
void ForwardKinematicsBatch(const HandModel& hand, const std::vector<HandPose>& poses,
                            std::vector<double>& pad_points);

/// Wrist orientation as a rotation vector about a reference orientation, and back:
/// orientation = reference * exp(rotation_vector). The 6-DOF wrist parameters used by the
/// optimiser and the networks are (position, rotation vector).
glm::dvec3 RotationVectorFrom(const glm::dquat& reference, const glm::dquat& orientation);
glm::dquat OrientationFrom(const glm::dquat& reference, const glm::dvec3& rotation_vector);

}  // namespace violinhand
