#include "violinhand/skeleton.hpp"

#include <gtest/gtest.h>

#include <glm/gtc/quaternion.hpp>
#include <random>

namespace violinhand {
namespace {

std::vector<HandPose> RandomPoses(const HandModel& hand, int count, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const auto in = [&](const JointRange& r) {
    return r.min_rad + unit(rng) * (r.max_rad - r.min_rad);
  };
  std::vector<HandPose> poses(count);
  for (HandPose& pose : poses) {
    pose.wrist.position = 0.1 * glm::dvec3(unit(rng), unit(rng), unit(rng));
    pose.wrist.orientation = glm::normalize(
        glm::dquat(unit(rng) - 0.5, unit(rng) - 0.5, unit(rng) - 0.5, unit(rng) - 0.5));
    for (int d = 0; d < kDigitCount; ++d) {
      const DigitModel& digit = hand.digits[d];
      pose.angles[d] =
          CoupledAngles(digit, {in(digit.flexion1), in(digit.abduction1), in(digit.flexion2)});
    }
  }
  return poses;
}

TEST(Skeleton, PathsFollowTheParents) {
  const HandModel hand = HandModel::Adult();
  const auto paths = JointPaths(hand);
  const auto names = JointNames(hand);
  const auto parents = JointParents();
  EXPECT_EQ(paths[0], "wrist");
  EXPECT_EQ(paths[JointIndex(kIndex, 3)], "wrist/index_mcp/index_pip/index_dip/index_tip");
  for (int j = 1; j < kJointCount; ++j) {
    EXPECT_EQ(paths[j], paths[parents[j]] + "/" + names[j]);
  }
}

// Composing the local translations and quaternions down the tree gives forward kinematics'
// world frames and pad points; quaternions stay on one hemisphere from frame to frame.
TEST(Skeleton, LocalTransformsComposeToForwardKinematics) {
  const HandModel hand = HandModel::Adult();
  std::mt19937_64 rng(11);
  const std::vector<HandPose> poses = RandomPoses(hand, 50, rng);
  SkeletonFrames frames;
  SkeletonFramesOf(hand, poses, frames);
  ASSERT_EQ(frames.local_translation.size(), poses.size() * kJointCount * 3);
  const auto parents = JointParents();
  HandData data;
  for (size_t f = 0; f < poses.size(); ++f) {
    ForwardKinematics(hand, poses[f], data);
    std::array<glm::dquat, kJointCount> rotation;
    std::array<glm::dvec3, kJointCount> origin;
    for (int j = 0; j < kJointCount; ++j) {
      const size_t k = f * kJointCount + j;
      const double* q = &frames.local_rotation[k * 4];
      const double* t = &frames.local_translation[k * 3];
      const glm::dquat local(q[0], q[1], q[2], q[3]);
      EXPECT_NEAR(glm::length(local), 1.0, 1e-12);
      const glm::dvec3 offset(t[0], t[1], t[2]);
      rotation[j] = parents[j] < 0 ? local : rotation[parents[j]] * local;
      origin[j] = parents[j] < 0 ? offset : origin[parents[j]] + rotation[parents[j]] * offset;
      EXPECT_LT(glm::length(origin[j] - data.joint_world[j].translation), 1e-12);
      const double* m = &frames.skeleton_transform[k * 16];
      for (int c = 0; c < 3; ++c)
        EXPECT_NEAR(m[c * 4 + 3], data.joint_world[j].translation[c], 1e-15);
      const glm::dmat3 r = glm::mat3_cast(rotation[j]);
      for (int row = 0; row < 3; ++row) {
        for (int col = 0; col < 3; ++col) EXPECT_NEAR(m[row * 4 + col], r[col][row], 1e-12);
      }
      if (f > 0) {
        const double* previous = &frames.local_rotation[(k - kJointCount) * 4];
        EXPECT_GE(previous[0] * q[0] + previous[1] * q[1] + previous[2] * q[2] + previous[3] * q[3],
                  0.0);
      }
    }
    for (int d = 0; d < kDigitCount; ++d) {
      EXPECT_LT(glm::length(origin[JointIndex(d, 3)] - data.pad_point[d]), 1e-12);
    }
  }
}

// Each digit's pad point lies on the end sphere of its distal segment, and every segment
// joins its neighbours: a phalanx starts where its joint is and ends at the next joint.
TEST(Skeleton, SegmentsCarryThePadPoints) {
  for (double size : {1.0, 0.8}) {
    const HandModel hand = HandModel::Adult(size);
    const std::vector<BoneSegment> segments = BoneSegments(hand);
    std::mt19937_64 rng(3);
    HandData data;
    ForwardKinematics(hand, RandomPoses(hand, 1, rng)[0], data);
    int distal = 0;
    for (const BoneSegment& s : segments) {
      EXPECT_GT(s.start_radius_m, 0.0);
      EXPECT_GT(s.end_radius_m, 0.0);
      EXPECT_GT(glm::length(s.end - s.start), s.start_radius_m - s.end_radius_m);
      for (int d = 0; d < kDigitCount; ++d) {
        if (s.joint != JointIndex(d, 2)) continue;
        ++distal;
        const RigidTransform& frame = data.joint_world[s.joint];
        const glm::dvec3 end = frame.rotation * s.end + frame.translation;
        EXPECT_NEAR(glm::length(data.pad_point[d] - end), s.end_radius_m, 1e-12);
        EXPECT_NEAR(s.end_radius_m, hand.digits[d].pad_radius_m, 1e-15);
      }
      if (s.joint > 0) {
        const int next = s.joint + 1;
        if (next % kJointsPerDigit == 0) continue;  // the distal segment ends in the pad
        const RigidTransform& frame = data.joint_world[s.joint];
        const glm::dvec3 end = frame.rotation * s.end + frame.translation;
        EXPECT_LT(glm::length(end - data.joint_world[next].translation), 1e-12);
      }
    }
    EXPECT_EQ(distal, kDigitCount);
  }
}

}  // namespace
}  // namespace violinhand
