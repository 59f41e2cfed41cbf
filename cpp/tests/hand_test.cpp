#include "violinhand/hand.hpp"

#include <cmath>
#include <random>

#include <glm/gtc/quaternion.hpp>
#include <gtest/gtest.h>

namespace violinhand {
namespace {

constexpr double kDegree = M_PI / 180.0;

HandPose RandomPose(const HandModel& hand, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const auto in = [&](const JointRange& r) { return r.min_rad + unit(rng) * (r.max_rad - r.min_rad); };
  HandPose pose;
  pose.wrist.position = glm::dvec3(unit(rng), unit(rng), unit(rng)) * 0.1;
  pose.wrist.orientation = glm::normalize(glm::dquat(unit(rng) - 0.5, unit(rng) - 0.5, unit(rng) - 0.5, unit(rng) - 0.5));
  for (int d = 0; d < kDigitCount; ++d) {
    const DigitModel& digit = hand.digits[d];
    pose.angles[d] = CoupledAngles(digit, {in(digit.flexion1), in(digit.abduction1), in(digit.flexion2)});
  }
  return pose;
}

glm::dvec3 Joint(const HandData& data, int j) { return data.joint_world[j].translation; }

TEST(Hand, AdultModelIsValidAndScales) {
  const HandModel adult = HandModel::Adult();
  EXPECT_NO_THROW(adult.Validate());
  EXPECT_DOUBLE_EQ(adult.digits[kMiddle].segment_length_m[0], 0.0446);
  const HandModel small = HandModel::Adult(0.8);
  for (int d = 0; d < kDigitCount; ++d) {
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(small.digits[d].segment_length_m[k], 0.8 * adult.digits[d].segment_length_m[k], 1e-15);
    }
    EXPECT_NEAR(glm::length(small.digits[d].base_position), 0.8 * glm::length(adult.digits[d].base_position), 1e-15);
  }
  EXPECT_THROW(HandModel::Adult(0.0), std::invalid_argument);
  EXPECT_THROW(HandModel::Adult(NAN), std::invalid_argument);
}

// The hand's length from the adult's published lengths: each finger's metacarpal (the wrist
// to the carpus, then the carpus to the MCP head) and phalanges, averaged over the fingers.
TEST(Hand, LengthIsTheMeanReachOfTheFingersAndScales) {
  const HandModel adult = HandModel::Adult();
  double sum = 0.0;
  for (int f = 0; f < kFingerCount; ++f) {
    const DigitModel& d = adult.digits[f];
    sum += std::sqrt(glm::dot(d.base_position, d.base_position)) + d.segment_length_m[0] +
           d.segment_length_m[1] + d.segment_length_m[2];
  }
  EXPECT_NEAR(HandLength(adult), sum / 4.0, 1e-15);
  EXPECT_GT(HandLength(adult), 0.15);  // a hand's length, wrist to fingertip: about 16-19 cm
  EXPECT_LT(HandLength(adult), 0.20);
  EXPECT_NEAR(HandLength(HandModel::Adult(0.8)), 0.8 * HandLength(adult), 1e-15);
}

TEST(Hand, MetacarpalsHaveTheirMeasuredLengths) {
  const HandModel hand = HandModel::Adult();
  const double metacarpal[4] = {0.0681, 0.0646, 0.0580, 0.0537};
  for (int d = 0; d < kFingerCount; ++d) {
    // The base lies on the carpus; the knuckle one metacarpal length away.
    const glm::dvec3 p = hand.digits[d].base_position;
    const double lateral = p.y - std::array<double, 4>{-0.011, -0.002, 0.007, 0.015}[d];
    EXPECT_NEAR(std::sqrt((p.x - 0.018) * (p.x - 0.018) + lateral * lateral + p.z * p.z), metacarpal[d], 1e-12);
  }
}

TEST(Hand, SegmentsKeepTheirLengthsInAnyPose) {
  const HandModel hand = HandModel::Adult();
  std::mt19937_64 rng(7);
  HandData data;
  for (int trial = 0; trial < 100; ++trial) {
    ForwardKinematics(hand, RandomPose(hand, rng), data);
    for (int d = 0; d < kDigitCount; ++d) {
      const auto& len = hand.digits[d].segment_length_m;
      EXPECT_NEAR(glm::distance(Joint(data, JointIndex(d, 0)), Joint(data, JointIndex(d, 1))), len[0], 1e-12);
      EXPECT_NEAR(glm::distance(Joint(data, JointIndex(d, 1)), Joint(data, JointIndex(d, 2))), len[1], 1e-12);
      // The pad lies on the fingertip sphere around the distal bone's end.
      const RigidTransform& dip = data.joint_world[JointIndex(d, 2)];
      const glm::dvec3 bone_end = dip.translation + dip.rotation * glm::dvec3(len[2], 0, 0);
      EXPECT_NEAR(glm::distance(bone_end, data.pad_point[d]), hand.digits[d].pad_radius_m, 1e-12);
      EXPECT_NEAR(glm::length(data.pad_normal[d]), 1.0, 1e-12);
      // The normal points from the sphere's centre through the pad.
      EXPECT_NEAR(glm::length(bone_end + hand.digits[d].pad_radius_m * data.pad_normal[d] - data.pad_point[d]), 0.0, 1e-12);
      for (int j = 0; j < kJointCount; ++j) {
        const glm::dmat3& r = data.joint_world[j].rotation;
        EXPECT_NEAR(glm::determinant(r), 1.0, 1e-9);
      }
    }
  }
}

TEST(Hand, ForwardKinematicsMatchesComposedRotations) {
  // The header's chain composed with glm's axis-angle rotations, joint by joint: the base
  // frame, abduction about +Z then flexion about +Y, two more flexions about +Y, segments
  // along +X, the pad on the fingertip sphere.
  const HandModel hand = HandModel::Adult();
  std::mt19937_64 rng(11);
  HandData data;
  const glm::dvec3 x(1, 0, 0), y(0, 1, 0), z(0, 0, 1);
  for (int trial = 0; trial < 200; ++trial) {
    const HandPose pose = RandomPose(hand, rng);
    ForwardKinematics(hand, pose, data);
    for (int d = 0; d < kDigitCount; ++d) {
      const DigitModel& digit = hand.digits[d];
      const auto& q = pose.angles[d];
      glm::dquat rotation = pose.wrist.orientation * digit.base_orientation *
                            glm::angleAxis(q[1], z) * glm::angleAxis(q[0], y);
      glm::dvec3 origin = pose.wrist.position + pose.wrist.orientation * digit.base_position;
      for (int k = 0; k < 3; ++k) {
        const RigidTransform& joint = data.joint_world[JointIndex(d, k)];
        EXPECT_NEAR(glm::distance(joint.translation, origin), 0.0, 1e-12);
        const glm::dmat3 expected = glm::mat3_cast(rotation);
        for (int col = 0; col < 3; ++col) EXPECT_NEAR(glm::distance(joint.rotation[col], expected[col]), 0.0, 1e-12);
        origin += rotation * (digit.segment_length_m[k] * x);
        if (k < 2) rotation = rotation * glm::angleAxis(q[k + 2], y);
      }
      const glm::dvec3 pad_direction(std::sin(digit.pad_angle_rad), 0.0, -std::cos(digit.pad_angle_rad));
      EXPECT_NEAR(glm::distance(data.pad_point[d], origin + digit.pad_radius_m * (rotation * pad_direction)), 0.0, 1e-12);
      EXPECT_NEAR(glm::distance(data.pad_normal[d], rotation * pad_direction), 0.0, 1e-12);
      // DigitPadInBase is the same pad without the wrist and the base frame.
      const glm::dvec3 in_base = DigitPadInBase(digit, {q[0], q[1], q[2]});
      const glm::dvec3 lifted = pose.wrist.position +
                                pose.wrist.orientation * (digit.base_position + digit.base_orientation * in_base);
      EXPECT_NEAR(glm::distance(lifted, data.pad_point[d]), 0.0, 1e-12);
    }
  }
}

TEST(Hand, StraightFingerAndFlexionTowardThePalm) {
  const HandModel hand = HandModel::Adult();
  const DigitModel& middle = hand.digits[kMiddle];
  const glm::dvec3 straight = DigitPadInBase(middle, {0.0, 0.0, 0.0});
  const double reach = middle.segment_length_m[0] + middle.segment_length_m[1] + middle.segment_length_m[2];
  EXPECT_NEAR(straight.x, reach + middle.pad_radius_m * std::sin(middle.pad_angle_rad), 1e-15);
  EXPECT_NEAR(straight.z, -middle.pad_radius_m * std::cos(middle.pad_angle_rad), 1e-15);
  const glm::dvec3 bent = DigitPadInBase(middle, {30 * kDegree, 0.0, 0.0});
  EXPECT_LT(bent.z, straight.z - 0.03) << "flexion turns the finger toward the palm (-Z)";
  const glm::dvec3 abducted = DigitPadInBase(middle, {0.0, 10 * kDegree, 0.0});
  EXPECT_GT(abducted.y, 0.01) << "positive abduction turns toward the little finger (+Y)";
  // Knuckles from index to little run toward +Y, as on a left hand seen with +Y ulnar.
  for (int d = 1; d < kFingerCount; ++d) EXPECT_GT(hand.digits[d].base_position.y, hand.digits[d - 1].base_position.y);
  EXPECT_LT(hand.digits[kThumb].base_position.y, hand.digits[kIndex].base_position.y);
}

TEST(Hand, CouplingAndLimits) {
  const HandModel hand = HandModel::Adult();
  const auto angles = CoupledAngles(hand.digits[kRing], {0.2, 0.1, 0.9});
  EXPECT_DOUBLE_EQ(angles[3], 0.6);
  EXPECT_TRUE(WithinLimits(hand.digits[kRing], {0.2, 0.1, 0.9}));
  EXPECT_FALSE(WithinLimits(hand.digits[kRing], {0.2, 0.5, 0.9}));
  EXPECT_FALSE(WithinLimits(hand.digits[kRing], {0.2, 0.1, -0.01}));
  EXPECT_TRUE(WithinLimits(hand.digits[kRing], {0.2, 0.1, -0.01}, 0.02));
  EXPECT_TRUE(WithinLimits(hand.digits[kLittle], {0.0, 0.5, 0.0})) << "the little finger abducts further";
  EXPECT_NEAR(hand.digits[kIndex].flexion2.max_rad, 110 * kDegree, 1e-15);
}

TEST(Hand, SkeletonNamesAndParents) {
  const auto names = JointNames(HandModel::Adult());
  const auto parents = JointParents();
  EXPECT_EQ(names[0], "wrist");
  EXPECT_EQ(names[JointIndex(kIndex, 3)], "index_tip");
  EXPECT_EQ(names[JointIndex(kLittle, 1)], "little_pip");
  EXPECT_EQ(names[JointIndex(kThumb, 0)], "thumb_cmc");
  EXPECT_EQ(parents[0], -1);
  for (int j = 1; j < kJointCount; ++j) EXPECT_LT(parents[j], j);
  EXPECT_EQ(parents[JointIndex(kRing, 0)], 0);
  EXPECT_EQ(parents[JointIndex(kRing, 3)], JointIndex(kRing, 2));
}

TEST(Hand, LocalTransformsAreTheJointsOwnMotions) {
  // Each joint's frame relative to its parent: the anatomy's fixed offset and the joint's own
  // rotation, built here from glm's axis-angle rotations.
  const HandModel hand = HandModel::Adult();
  std::mt19937_64 rng(3);
  const HandPose pose = RandomPose(hand, rng);
  HandData data;
  ForwardKinematics(hand, pose, data);
  const auto axis_angle = [](double angle, const glm::dvec3& axis) {
    return glm::mat3_cast(glm::angleAxis(angle, axis));
  };
  const auto expect_near = [](const RigidTransform& got, const glm::dmat3& rotation,
                              const glm::dvec3& translation) {
    EXPECT_NEAR(glm::distance(got.translation, translation), 0.0, 1e-12);
    for (int col = 0; col < 3; ++col) EXPECT_NEAR(glm::distance(got.rotation[col], rotation[col]), 0.0, 1e-12);
  };
  const glm::dvec3 y(0, 1, 0), z(0, 0, 1);
  expect_near(LocalJointTransform(data, 0), glm::mat3_cast(pose.wrist.orientation), pose.wrist.position);
  for (int d = 0; d < kDigitCount; ++d) {
    const DigitModel& digit = hand.digits[d];
    const auto& q = pose.angles[d];
    const auto& len = digit.segment_length_m;
    expect_near(LocalJointTransform(data, JointIndex(d, 0)),
                glm::mat3_cast(digit.base_orientation) * axis_angle(q[1], z) * axis_angle(q[0], y),
                digit.base_position);
    expect_near(LocalJointTransform(data, JointIndex(d, 1)), axis_angle(q[2], y), {len[0], 0, 0});
    expect_near(LocalJointTransform(data, JointIndex(d, 2)), axis_angle(q[3], y), {len[1], 0, 0});
    expect_near(LocalJointTransform(data, JointIndex(d, 3)), glm::dmat3(1.0),
                {len[2] + digit.pad_radius_m * std::sin(digit.pad_angle_rad), 0,
                 -digit.pad_radius_m * std::cos(digit.pad_angle_rad)});
  }
  EXPECT_THROW(LocalJointTransform(data, kJointCount), std::out_of_range);
}

TEST(Hand, BatchEqualsSinglePoses) {
  const HandModel hand = HandModel::Adult();
  std::mt19937_64 rng(5);
  std::vector<HandPose> poses;
  for (int i = 0; i < 20; ++i) poses.push_back(RandomPose(hand, rng));
  std::vector<double> pads;
  ForwardKinematicsBatch(hand, poses, pads);
  ASSERT_EQ(pads.size(), poses.size() * kDigitCount * 3);
  HandData data;
  for (size_t n = 0; n < poses.size(); ++n) {
    ForwardKinematics(hand, poses[n], data);
    for (int d = 0; d < kDigitCount; ++d)
      for (int c = 0; c < 3; ++c) EXPECT_EQ(pads[(n * kDigitCount + d) * 3 + c], data.pad_point[d][c]);
  }
}

TEST(Hand, ForwardKinematicsOfTheFirstDigitsLeavesTheOthers) {
  const HandModel hand = HandModel::Adult();
  std::mt19937_64 rng(11);
  for (int i = 0; i < 20; ++i) {
    const HandPose pose = RandomPose(hand, rng), other = RandomPose(hand, rng);
    HandData all, some;
    ForwardKinematics(hand, pose, all);
    ForwardKinematics(hand, other, some);
    const HandData before = some;
    ForwardKinematics(hand, pose, some, kFingerCount);
    for (int j = 0; j < kJointCount; ++j) {
      const bool posed = j < JointIndex(kThumb, 0);
      const HandData& expected = posed ? all : before;
      EXPECT_EQ(some.joint_world[j].translation, expected.joint_world[j].translation) << j;
      EXPECT_EQ(some.joint_world[j].rotation, expected.joint_world[j].rotation) << j;
    }
    EXPECT_EQ(some.pad_point[kThumb], before.pad_point[kThumb]);
    EXPECT_EQ(some.pad_normal[kIndex], all.pad_normal[kIndex]);
  }
  HandData data;
  EXPECT_THROW(ForwardKinematics(hand, HandPose(), data, 6), std::out_of_range);
  EXPECT_THROW(ForwardKinematics(hand, HandPose(), data, -1), std::out_of_range);
}

TEST(Hand, RotationVectorRoundTripMatchesAngleAxis) {
  const glm::dquat reference = glm::normalize(glm::dquat(0.9, 0.1, -0.3, 0.2));
  for (const glm::dvec3& v : {glm::dvec3(0.3, -0.2, 0.5), glm::dvec3(1e-14, 0, 0), glm::dvec3(0, 0, 3.0)}) {
    const glm::dquat q = OrientationFrom(reference, v);
    const double angle = glm::length(v);
    const glm::dquat expected = angle > 0 ? reference * glm::angleAxis(angle, v / angle) : reference;
    EXPECT_NEAR(std::abs(glm::dot(q, expected)), 1.0, 1e-12);
    const glm::dvec3 back = RotationVectorFrom(reference, q);
    EXPECT_NEAR(glm::distance(back, v), 0.0, 1e-9);
  }
}

}  // namespace
}  // namespace violinhand
