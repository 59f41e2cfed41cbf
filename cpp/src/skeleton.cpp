#include "violinhand/skeleton.hpp"

#include <cmath>
#include <glm/gtc/quaternion.hpp>

namespace violinhand {
namespace {

// The pad radius of the default adult hand (HandModel::Adult scales it with the hand), so
// that segment radii below scale with the hand too.
constexpr double kAdultPadRadius = 0.005;

// Segment radii of the adult index finger at its joints (metres): about half the finger's
// breadth there, rounded down because a finger is flatter than it is broad (adult finger
// breadths: about 20 mm at the knuckle, 18 at the PIP, 15 at the DIP; hand anthropometry
// surveys such as Greiner 1991). The distal segment ends in the pad sphere.
constexpr double kKnuckleRadius = 0.0090;
constexpr double kPipRadius = 0.0080;
constexpr double kDipRadius = 0.0068;
// The other fingers are slimmer: middle as the index, ring 95 %, little 85 %.
constexpr double kFingerRadiusScale[kFingerCount] = {1.0, 1.0, 0.95, 0.85};
// Thumb: thicker at the CMC and MCP (about 24 and 21 mm broad).
constexpr double kThumbCmcRadius = 0.0120;
constexpr double kThumbMcpRadius = 0.0105;
constexpr double kThumbIpRadius = 0.0090;
// The carpus takes about the proximal fifth of the wrist-to-knuckle distance (carpus about
// 18 mm long, knuckles about 86 mm from the wrist's centre).
constexpr double kCarpusShare = 0.2;
// The thenar eminence runs from near the wrist (this share of the way to the CMC) to the CMC.
constexpr double kThenarStartShare = 0.3;
constexpr double kThenarRadius = 0.0120;
// Bars across the palm that fill the gaps between the metacarpals: at the carpus and across
// the metacarpals' middle; their radii make the palm about 25 mm thick.
constexpr double kCarpalBarRadius = 0.0120;
constexpr double kMidPalmBarRadius = 0.0110;

// The bones that move with each digit's joints 1..3.
const char* const kFingerBones[3] = {"proximal", "middle", "distal"};
const char* const kThumbBones[3] = {"metacarpal", "proximal", "distal"};

glm::dvec3 MetacarpalStart(const DigitModel& digit) {
  const glm::dvec3 axis = glm::mat3_cast(digit.base_orientation) * glm::dvec3(1.0, 0.0, 0.0);
  const glm::dvec3 head = digit.base_position;
  return head - ((1.0 - kCarpusShare) * head.x / axis.x) * axis;
}

}  // namespace

std::array<std::string, kJointCount> JointPaths(const HandModel& hand) {
  const auto names = JointNames(hand);
  const auto parents = JointParents();
  std::array<std::string, kJointCount> paths;
  for (int j = 0; j < kJointCount; ++j) {
    paths[j] = parents[j] < 0 ? names[j] : paths[parents[j]] + "/" + names[j];
  }
  return paths;
}

void SkeletonFramesOf(const HandModel& hand, const std::vector<HandPose>& poses,
                      SkeletonFrames& frames) {
  const size_t n = poses.size();
  frames.local_translation.resize(n * kJointCount * 3);
  frames.local_rotation.resize(n * kJointCount * 4);
  frames.skeleton_transform.resize(n * kJointCount * 16);
  HandData data;
  for (size_t f = 0; f < n; ++f) {
    ForwardKinematics(hand, poses[f], data);
    for (int j = 0; j < kJointCount; ++j) {
      const size_t k = f * kJointCount + j;
      const RigidTransform local = LocalJointTransform(data, j);
      for (int c = 0; c < 3; ++c) frames.local_translation[k * 3 + c] = local.translation[c];
      glm::dquat q = glm::normalize(glm::quat_cast(local.rotation));
      if (f > 0) {
        const double* previous = &frames.local_rotation[(k - kJointCount) * 4];
        const double dot =
            previous[0] * q.w + previous[1] * q.x + previous[2] * q.y + previous[3] * q.z;
        if (dot < 0.0) q = -q;
      }
      double* rotation = &frames.local_rotation[k * 4];
      rotation[0] = q.w;
      rotation[1] = q.x;
      rotation[2] = q.y;
      rotation[3] = q.z;
      const RigidTransform& world = data.joint_world[j];
      double* m = &frames.skeleton_transform[k * 16];
      for (int row = 0; row < 3; ++row) {
        for (int col = 0; col < 3; ++col) m[row * 4 + col] = world.rotation[col][row];
        m[row * 4 + 3] = world.translation[row];
      }
      m[12] = m[13] = m[14] = 0.0;
      m[15] = 1.0;
    }
  }
}

std::vector<BoneSegment> BoneSegments(const HandModel& hand) {
  std::vector<BoneSegment> segments;
  const double palm_scale = hand.digits[kMiddle].pad_radius_m / kAdultPadRadius;
  for (int d = 0; d < kDigitCount; ++d) {
    const DigitModel& digit = hand.digits[d];
    const double s = digit.pad_radius_m / kAdultPadRadius;
    double radius[4];
    if (d == kThumb) {
      radius[0] = s * kThumbCmcRadius;
      radius[1] = s * kThumbMcpRadius;
      radius[2] = s * kThumbIpRadius;
      segments.push_back({0, "thenar", kThenarStartShare * digit.base_position, digit.base_position,
                          s * kThenarRadius, s * kThumbCmcRadius});
    } else {
      const double f = s * kFingerRadiusScale[d];
      radius[0] = f * kKnuckleRadius;
      radius[1] = f * kPipRadius;
      radius[2] = f * kDipRadius;
      segments.push_back({0, digit.name + "_metacarpal", MetacarpalStart(digit),
                          digit.base_position, radius[0], radius[0]});
    }
    radius[3] = digit.pad_radius_m;
    for (int k = 0; k < 3; ++k) {
      const char* bone = (d == kThumb ? kThumbBones : kFingerBones)[k];
      segments.push_back({JointIndex(d, k), digit.name + "_" + bone, glm::dvec3(0.0),
                          glm::dvec3(digit.segment_length_m[k], 0.0, 0.0), radius[k],
                          radius[k + 1]});
    }
  }
  const DigitModel& index = hand.digits[kIndex];
  const DigitModel& little = hand.digits[kLittle];
  segments.push_back({0, "carpal_bar", MetacarpalStart(index), MetacarpalStart(little),
                      palm_scale * kCarpalBarRadius, palm_scale * kCarpalBarRadius});
  segments.push_back({0, "mid_palm_bar", 0.5 * (MetacarpalStart(index) + index.base_position),
                      0.5 * (MetacarpalStart(little) + little.base_position),
                      palm_scale * kMidPalmBarRadius, palm_scale * kMidPalmBarRadius});
  return segments;
}

}  // namespace violinhand
