#include "violinhand/hand.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "digit_chain.hpp"
#include "sincos.hpp"

namespace violinhand {
namespace {

constexpr double kDegree = M_PI / 180.0;

// Adult bone lengths in metres (Buryanov and Kotiuk 2010): metacarpal, proximal, middle,
// distal; the thumb has no middle phalanx.
constexpr double kMetacarpal[kFingerCount] = {0.0681, 0.0646, 0.0580, 0.0537};
constexpr double kPhalanges[kDigitCount][3] = {{0.0398, 0.0224, 0.0158},
                                               {0.0446, 0.0263, 0.0174},
                                               {0.0414, 0.0257, 0.0173},
                                               {0.0326, 0.0181, 0.0160},
                                               {0.0462, 0.0316, 0.0217}};
// Where the metacarpals leave the carpus (hand frame, metres): the carpus is about 18 mm
// long, and the bases fan out across a palm about 80 mm wide at the knuckles.
constexpr double kCarpalBaseX = 0.018;
constexpr double kCarpalBaseY[kFingerCount] = {-0.011, -0.002, 0.007, 0.015};
// Knuckle (MCP head) lateral positions, about 17 mm apart, and the palmar arch that lowers
// the ring and little knuckles.
constexpr double kKnuckleY[kFingerCount] = {-0.024, -0.006, 0.011, 0.026};
constexpr double kKnuckleZ[kFingerCount] = {0.0, 0.0, -0.004, -0.009};
// Thumb CMC joint and the directions of its metacarpal and of its nail at zero angles: the
// thumb points distally, radially and toward the palm, its nail turned radially.
constexpr double kThumbCmc[3] = {0.012, -0.026, -0.010};
constexpr double kThumbAxis[3] = {0.55, -0.60, -0.58};
constexpr double kThumbNail[3] = {-0.20, -0.75, 0.60};

const char* const kDigitNames[kDigitCount] = {"index", "middle", "ring", "little", "thumb"};
const char* const kFingerJointNames[kJointsPerDigit] = {"mcp", "pip", "dip", "tip"};
const char* const kThumbJointNames[kJointsPerDigit] = {"cmc", "mcp", "ip", "tip"};

// Rotation whose +X is `axis` and whose +Z is `dorsal` made orthogonal to it.
glm::dquat FrameFromAxes(const glm::dvec3& axis, const glm::dvec3& dorsal) {
  const glm::dvec3 x = glm::normalize(axis);
  const glm::dvec3 z = glm::normalize(dorsal - glm::dot(dorsal, x) * x);
  return glm::quat_cast(glm::dmat3(x, glm::cross(z, x), z));
}

void RequireRange(const JointRange& range, const std::string& where) {
  if (!std::isfinite(range.min_rad) || !std::isfinite(range.max_rad) ||
      !(range.min_rad < range.max_rad)) {
    throw std::invalid_argument(where + " must satisfy min_rad < max_rad (finite), got [" +
                                std::to_string(range.min_rad) + ", " +
                                std::to_string(range.max_rad) + "]");
  }
}

}  // namespace

double HandLength(const HandModel& hand) {
  double sum = 0.0;
  for (int f = 0; f < kFingerCount; ++f) {
    const DigitModel& d = hand.digits[f];
    sum += glm::length(d.base_position) + d.segment_length_m[0] + d.segment_length_m[1] +
           d.segment_length_m[2];
  }
  return sum / kFingerCount;
}

HandModel HandModel::Adult(double size_factor) {
  if (!(size_factor > 0.0 && size_factor <= kMaxSizeFactor)) {
    throw std::invalid_argument("size_factor must lie in (0, " + std::to_string(kMaxSizeFactor) +
                                "], got " + std::to_string(size_factor));
  }
  HandModel hand;
  for (int i = 0; i < kDigitCount; ++i) {
    DigitModel& d = hand.digits[i];
    d.name = kDigitNames[i];
    for (int k = 0; k < 3; ++k) d.segment_length_m[k] = size_factor * kPhalanges[i][k];
    d.pad_radius_m = size_factor * 0.005;
    if (i == kThumb) {
      d.base_position = size_factor * glm::dvec3(kThumbCmc[0], kThumbCmc[1], kThumbCmc[2]);
      d.base_orientation =
          FrameFromAxes(glm::dvec3(kThumbAxis[0], kThumbAxis[1], kThumbAxis[2]),
                        glm::dvec3(kThumbNail[0], kThumbNail[1], kThumbNail[2]));
      // CMC flexion/abduction, MCP flexion, IP following the MCP (thumb ranges of motion
      // from the clinical literature, narrowed to what a thumb under the neck uses).
      d.flexion1 = {-20.0 * kDegree, 50.0 * kDegree};
      d.abduction1 = {-20.0 * kDegree, 40.0 * kDegree};
      d.flexion2 = {0.0, 60.0 * kDegree};
      d.flexion3_ratio = 0.8;
      continue;
    }
    const glm::dvec3 base(kCarpalBaseX, kCarpalBaseY[i], 0.0);
    glm::dvec3 along(0.0, kKnuckleY[i] - kCarpalBaseY[i], kKnuckleZ[i]);
    along.x = std::sqrt(kMetacarpal[i] * kMetacarpal[i] - along.y * along.y - along.z * along.z);
    d.base_position = size_factor * (base + along);
    d.base_orientation = FrameFromAxes(along, glm::dvec3(0.0, 0.0, 1.0));
    d.flexion1 = {-30.0 * kDegree, 90.0 * kDegree};
    const double abduction = (i == kLittle ? 30.0 : 20.0) * kDegree;
    d.abduction1 = {-abduction, abduction};
    d.flexion2 = {0.0, 110.0 * kDegree};
    d.flexion3_ratio = 2.0 / 3.0;
  }
  hand.fingertip_top_speed_mps = 1.0;
  hand.wrist_top_speed_mps = 0.8;
  return hand;
}

void DigitModel::Validate() const {
  const std::string where = "HandModel." + name;
  for (int k = 0; k < 3; ++k) {
    if (!(segment_length_m[k] > 0.0 && segment_length_m[k] <= kMaxSegmentLength_m)) {
      throw std::invalid_argument(where + ".segment_length_m[" + std::to_string(k) +
                                  "] must be a positive length in metres up to " +
                                  std::to_string(kMaxSegmentLength_m) + ", got " +
                                  std::to_string(segment_length_m[k]));
    }
  }
  RequireRange(flexion1, where + ".flexion1");
  RequireRange(abduction1, where + ".abduction1");
  RequireRange(flexion2, where + ".flexion2");
  if (!(flexion3_ratio >= 0.0 && flexion3_ratio <= 1.5)) {
    throw std::invalid_argument(where + ".flexion3_ratio must lie in [0, 1.5], got " +
                                std::to_string(flexion3_ratio));
  }
  if (!(pad_radius_m > 0.0) || !std::isfinite(pad_radius_m)) {
    throw std::invalid_argument(where + ".pad_radius_m must be positive, got " +
                                std::to_string(pad_radius_m));
  }
  if (!(std::abs(pad_angle_rad) <= 0.5 * M_PI)) {
    throw std::invalid_argument(where + ".pad_angle_rad must lie in [-pi/2, pi/2], got " +
                                std::to_string(pad_angle_rad));
  }
  for (int c = 0; c < 3; ++c) {
    if (!std::isfinite(base_position[c])) {
      throw std::invalid_argument(where + ".base_position must be finite");
    }
  }
  if (!(std::abs(glm::length(base_orientation) - 1.0) <= 1e-9)) {
    throw std::invalid_argument(where + ".base_orientation must be a unit quaternion");
  }
}

void HandModel::Validate() const {
  for (const DigitModel& d : digits) d.Validate();
  for (double spread : max_spread_rad) {
    if (!(spread > 0.0) || !std::isfinite(spread)) {
      throw std::invalid_argument("HandModel.max_spread_rad must be positive and finite");
    }
  }
  if (!(fingertip_top_speed_mps > 0.0) || !std::isfinite(fingertip_top_speed_mps) ||
      !(wrist_top_speed_mps > 0.0) || !std::isfinite(wrist_top_speed_mps)) {
    throw std::invalid_argument("HandModel top speeds must be positive and finite");
  }
}

std::array<std::string, kJointCount> JointNames(const HandModel& hand) {
  std::array<std::string, kJointCount> names;
  names[0] = "wrist";
  for (int d = 0; d < kDigitCount; ++d) {
    const char* const* joints = d == kThumb ? kThumbJointNames : kFingerJointNames;
    for (int k = 0; k < kJointsPerDigit; ++k) {
      names[JointIndex(d, k)] = hand.digits[d].name + "_" + joints[k];
    }
  }
  return names;
}

std::array<int, kJointCount> JointParents() {
  std::array<int, kJointCount> parents;
  parents[0] = -1;
  for (int d = 0; d < kDigitCount; ++d) {
    parents[JointIndex(d, 0)] = 0;
    for (int k = 1; k < kJointsPerDigit; ++k) parents[JointIndex(d, k)] = JointIndex(d, k - 1);
  }
  return parents;
}

std::array<double, kAnglesPerDigit> CoupledAngles(const DigitModel& digit,
                                                  const std::array<double, 3>& free_angles) {
  return {free_angles[0], free_angles[1], free_angles[2], digit.flexion3_ratio * free_angles[2]};
}

bool WithinLimits(const DigitModel& digit, const std::array<double, 3>& a, double tolerance_rad) {
  const JointRange* ranges[3] = {&digit.flexion1, &digit.abduction1, &digit.flexion2};
  for (int k = 0; k < 3; ++k) {
    if (!(a[k] >= ranges[k]->min_rad - tolerance_rad && a[k] <= ranges[k]->max_rad + tolerance_rad)) {
      return false;
    }
  }
  return true;
}

std::array<double, 3> RelaxedAngles(const DigitModel& digit) {
  return {0.5 * (digit.flexion1.min_rad + digit.flexion1.max_rad), 0.0,
          0.5 * (digit.flexion2.min_rad + digit.flexion2.max_rad)};
}

glm::dvec3 DigitPadInBase(const DigitModel& digit, const std::array<double, 3>& a) {
  double pad[3];
  internal::DigitPadPoint(digit, a[0], a[1], a[2], pad);
  return glm::dvec3(pad[0], pad[1], pad[2]);
}

void ForwardKinematics(const HandModel& hand, const HandPose& pose, HandData& data,
                       int digit_count) {
  if (digit_count < 0 || digit_count > kDigitCount) {
    throw std::out_of_range("digit_count must be 0.." + std::to_string(kDigitCount) + ", got " +
                            std::to_string(digit_count));
  }
  // Every digit's chain angles first, so that their cosines and sines come from one loop
  // (element by element: a digit's values do not depend on how many others share the call).
  constexpr int kAngles = internal::kChainAngleCount;
  double angles[kDigitCount * kAngles], cosines[kDigitCount * kAngles],
      sines[kDigitCount * kAngles];
  for (int d = 0; d < digit_count; ++d) {
    const auto& q = pose.angles[d];
    internal::ChainAngles(hand.digits[d], q[0], q[1], q[2], q[3], angles + d * kAngles);
  }
  internal::SinCosMany(digit_count * kAngles, angles, cosines, sines);
  const glm::dmat3 wrist_rotation = glm::mat3_cast(pose.wrist.orientation);
  data.joint_world[0] = {wrist_rotation, pose.wrist.position};
  for (int d = 0; d < digit_count; ++d) {
    const DigitModel& digit = hand.digits[d];
    internal::PlanarDigit<double> c;
    internal::EvaluatePlanarDigit(digit, cosines + d * kAngles, sines + d * kAngles, c);
    // The abducted base frame in the violin frame, m Rz(abduction); its +X and +Z span the
    // digit's plane.
    const glm::dmat3 m = wrist_rotation * glm::mat3_cast(digit.base_orientation);
    const glm::dmat3 abducted(c.cos_abduction * m[0] + c.sin_abduction * m[1],
                              c.cos_abduction * m[1] - c.sin_abduction * m[0], m[2]);
    const glm::dvec3 origin = pose.wrist.position + wrist_rotation * digit.base_position;
    for (int k = 0; k < kJointsPerDigit; ++k) {
      // Joint frame k: Ry(phi_k) after the abducted frame, origin at its in-plane point. The
      // tip keeps the distal frame (joint 2); its origin is the pad point.
      const int f = k < 3 ? k : 2;
      const double u = k == 0 ? 0.0 : (k < 3 ? c.u[k - 1] : c.pad_u);
      const double w = k == 0 ? 0.0 : (k < 3 ? c.w[k - 1] : c.pad_w);
      const double cos_phi = c.cos_phi[f], sin_phi = c.sin_phi[f];
      data.joint_world[JointIndex(d, k)] = {
          glm::dmat3(cos_phi * abducted[0] - sin_phi * abducted[2], abducted[1],
                     sin_phi * abducted[0] + cos_phi * abducted[2]),
          origin + u * abducted[0] + w * abducted[2]};
    }
    data.pad_point[d] = data.joint_world[JointIndex(d, 3)].translation;
    data.pad_normal[d] = c.normal_u * abducted[0] + c.normal_w * abducted[2];
  }
}

RigidTransform LocalJointTransform(const HandData& data, int joint) {
  if (joint < 0 || joint >= kJointCount) {
    throw std::out_of_range("joint must be 0 .. " + std::to_string(kJointCount - 1) + ", got " +
                            std::to_string(joint));
  }
  static const std::array<int, kJointCount> parents = JointParents();
  const RigidTransform& world = data.joint_world[joint];
  if (parents[joint] < 0) return world;
  const RigidTransform& parent = data.joint_world[parents[joint]];
  const glm::dmat3 to_parent = glm::transpose(parent.rotation);
  return {to_parent * world.rotation, to_parent * (world.translation - parent.translation)};
}

void ForwardKinematicsBatch(const HandModel& hand, const std::vector<HandPose>& poses,
                            std::vector<double>& pad_points) {
  pad_points.resize(poses.size() * kDigitCount * 3);
  HandData data;
  for (size_t n = 0; n < poses.size(); ++n) {
    ForwardKinematics(hand, poses[n], data);
    for (int d = 0; d < kDigitCount; ++d) {
      for (int c = 0; c < 3; ++c) pad_points[(n * kDigitCount + d) * 3 + c] = data.pad_point[d][c];
    }
  }
}

glm::dvec3 RotationVectorFrom(const glm::dquat& reference, const glm::dquat& orientation) {
  glm::dquat delta = glm::conjugate(reference) * orientation;
  if (delta.w < 0.0) delta = -delta;  // the shorter way round
  const glm::dvec3 axis(delta.x, delta.y, delta.z);
  const double s = glm::length(axis);
  if (s < 1e-12) return 2.0 * axis;
  return (2.0 * std::atan2(s, delta.w) / s) * axis;
}

glm::dquat OrientationFrom(const glm::dquat& reference, const glm::dvec3& rotation_vector) {
  const double angle = glm::length(rotation_vector);
  glm::dquat delta;
  if (angle < 1e-12) {
    delta = glm::normalize(glm::dquat(1.0, 0.5 * rotation_vector.x, 0.5 * rotation_vector.y,
                                      0.5 * rotation_vector.z));
  } else {
    const glm::dvec3 v = (std::sin(0.5 * angle) / angle) * rotation_vector;
    delta = glm::dquat(std::cos(0.5 * angle), v.x, v.y, v.z);
  }
  return reference * delta;
}

}  // namespace violinhand
