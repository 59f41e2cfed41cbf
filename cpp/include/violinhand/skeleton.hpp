// The left hand as an animation skeleton: joint paths, per-frame joint transforms laid out as
// UsdSkel stores them, and the rounded segments that give each bone a visible body.
//
// Frames: a joint's local transform maps its frame into its parent's (the wrist's parent is
// the violin frame); its skeleton-space transform maps it into the violin frame. Units metres.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "violinhand/hand.hpp"

namespace violinhand {

/// Joint paths in skeleton order, each the chain of joint names from the wrist separated by
/// '/', as UsdSkel's `joints` attribute wants them: "wrist", "wrist/index_mcp",
/// "wrist/index_mcp/index_pip", ...
std::array<std::string, kJointCount> JointPaths(const HandModel& hand);

/// Joint transforms of many poses, row-major flat arrays with N = number of poses and
/// J = kJointCount:
/// - local_translation (N, J, 3): joint origin in the parent frame, metres;
/// - local_rotation (N, J, 4): parent <- joint as a unit quaternion (w, x, y, z), each
///   frame's quaternion on the same hemisphere as the previous frame's (q and -q are the same
///   rotation; interpolating between neighbours then takes the short way);
/// - skeleton_transform (N, J, 4, 4): violin frame <- joint, column-vector convention
///   (p' = M p), row-major.
struct SkeletonFrames {
  std::vector<double> local_translation;
  std::vector<double> local_rotation;
  std::vector<double> skeleton_transform;
};

/// Fills `frames` with the transforms of `poses` by forward kinematics.
void SkeletonFramesOf(const HandModel& hand, const std::vector<HandPose>& poses,
                      SkeletonFrames& frames);

/// A rounded segment (a cone between two spheres, the spheres' radii at its ends) in the frame
/// of the joint it moves with, metres.
struct BoneSegment {
  int joint = 0;  ///< skeleton joint the segment is rigidly bound to
  std::string name;
  glm::dvec3 start{0.0};
  glm::dvec3 end{0.0};
  double start_radius_m = 0.0;
  double end_radius_m = 0.0;
};

/// The visible body of the hand: per finger its metacarpal (bound to the wrist) and three
/// phalanges; the thumb's thenar eminence (wrist), metacarpal and two phalanges; two bars
/// across the palm. The distal segments end in the pad sphere, so each digit's pad point
/// lies on its surface. Radii are adult finger breadths (see skeleton.cpp) scaled with the
/// hand.
std::vector<BoneSegment> BoneSegments(const HandModel& hand);

}  // namespace violinhand
