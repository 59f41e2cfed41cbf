#include <pybind11/stl.h>

#include <optional>

#include "bindings.hpp"
#include "violinhand/skeleton.hpp"

namespace violinhand::bindings {

namespace {

HandModel HandOrAdult(const std::optional<HandModel>& hand) {
  HandModel model = hand ? *hand : HandModel::Adult();
  model.Validate();
  return model;
}

// Poses from the Performance's arrays; quaternions must be unit length (within 1e-6) and are
// renormalised.
std::vector<HandPose> PosesOf(const DoubleArray& wrist_position,
                              const DoubleArray& wrist_orientation,
                              const DoubleArray& finger_angles, const DoubleArray& thumb_angles) {
  RequireShape(wrist_position, "wrist_position", {-1, 3}, "(N, 3)");
  const py::ssize_t n = wrist_position.shape(0);
  RequireShape(wrist_orientation, "wrist_orientation", {n, 4},
               "(N, 4) with N = len(wrist_position)");
  RequireShape(finger_angles, "finger_angles", {n, kFingerCount, kAnglesPerDigit},
               "(N, 4, 4) with N = len(wrist_position)");
  RequireShape(thumb_angles, "thumb_angles", {n, kAnglesPerDigit},
               "(N, 4) with N = len(wrist_position)");
  RequireFinite(wrist_position, "wrist_position");
  RequireFinite(wrist_orientation, "wrist_orientation");
  RequireFinite(finger_angles, "finger_angles");
  RequireFinite(thumb_angles, "thumb_angles");
  const auto p = wrist_position.unchecked<2>();
  const auto q = wrist_orientation.unchecked<2>();
  const auto a = finger_angles.unchecked<3>();
  const auto t = thumb_angles.unchecked<2>();
  std::vector<HandPose> poses(n);
  for (py::ssize_t f = 0; f < n; ++f) {
    HandPose& pose = poses[f];
    pose.wrist.position = glm::dvec3(p(f, 0), p(f, 1), p(f, 2));
    pose.wrist.orientation = UnitQuaternion(q.data(f, 0), "wrist_orientation", f);
    for (int d = 0; d < kFingerCount; ++d) {
      for (int k = 0; k < kAnglesPerDigit; ++k) pose.angles[d][k] = a(f, d, k);
    }
    for (int k = 0; k < kAnglesPerDigit; ++k) pose.angles[kThumb][k] = t(f, k);
  }
  return poses;
}

}  // namespace

void BindSkeleton(py::module_& m) {
  m.def(
      "skeleton_joint_paths",
      [](const std::optional<HandModel>& hand) {
        const auto paths = JointPaths(HandOrAdult(hand));
        return std::vector<std::string>(paths.begin(), paths.end());
      },
      py::arg("hand") = py::none(),
      "Joint paths in skeleton order ('wrist', 'wrist/index_mcp', ...), as UsdSkel's joints "
      "attribute takes them; hand None = the adult hand.");
  m.def(
      "skeleton_joint_parents",
      []() {
        const auto parents = JointParents();
        return std::vector<int>(parents.begin(), parents.end());
      },
      "Parent index of each joint in skeleton order (-1 for the wrist).");
  m.def(
      "skeleton_transforms",
      [](const DoubleArg& wrist_position, const DoubleArg& wrist_orientation,
         const DoubleArg& finger_angles, const DoubleArg& thumb_angles,
         const std::optional<HandModel>& hand) {
        const HandModel model = HandOrAdult(hand);
        const std::vector<HandPose> poses =
            PosesOf(Doubles(wrist_position, "wrist_position"),
                    Doubles(wrist_orientation, "wrist_orientation"),
                    Doubles(finger_angles, "finger_angles"), Doubles(thumb_angles, "thumb_angles"));
        SkeletonFrames frames;
        {
          py::gil_scoped_release release;
          SkeletonFramesOf(model, poses, frames);
        }
        const py::ssize_t n = static_cast<py::ssize_t>(poses.size());
        const auto copy = [](const std::vector<double>& values, std::vector<py::ssize_t> shape) {
          DoubleArray out(shape);
          std::copy(values.begin(), values.end(), out.mutable_data());
          return out;
        };
        py::dict out;
        out["translations"] = copy(frames.local_translation, {n, kJointCount, 3});
        out["rotations"] = copy(frames.local_rotation, {n, kJointCount, 4});
        out["skeleton_transforms"] = copy(frames.skeleton_transform, {n, kJointCount, 4, 4});
        return out;
      },
      py::arg("wrist_position"), py::arg("wrist_orientation"), py::arg("finger_angles"),
      py::arg("thumb_angles"), py::arg("hand") = py::none(),
      "Joint transforms of N poses by forward kinematics. In: wrist_position (N, 3) metres, "
      "violin frame; wrist_orientation (N, 4) unit quaternions w, x, y, z (violin <- hand); "
      "finger_angles (N, 4, 4) radians [MCP flexion, MCP abduction, PIP, DIP] per finger index.."
      "little; thumb_angles (N, 4) radians [CMC flexion, CMC abduction, MCP, IP]. Out, a dict: "
      "'translations' (N, 21, 3) joint origins in the parent frame, metres; 'rotations' "
      "(N, 21, 4) parent <- joint quaternions w, x, y, z, each on the previous frame's "
      "hemisphere; 'skeleton_transforms' (N, 21, 4, 4) violin frame <- joint, p' = M @ p.");
  m.def(
      "bone_segments",
      [](const std::optional<HandModel>& hand) {
        const std::vector<BoneSegment> segments = BoneSegments(HandOrAdult(hand));
        const py::ssize_t n = static_cast<py::ssize_t>(segments.size());
        IntArray joint({n});
        DoubleArray start({n, py::ssize_t{3}}), end({n, py::ssize_t{3}}),
            radius({n, py::ssize_t{2}});
        std::vector<std::string> names;
        for (py::ssize_t i = 0; i < n; ++i) {
          const BoneSegment& s = segments[i];
          names.push_back(s.name);
          joint.mutable_at(i) = s.joint;
          for (int c = 0; c < 3; ++c) {
            start.mutable_at(i, c) = s.start[c];
            end.mutable_at(i, c) = s.end[c];
          }
          radius.mutable_at(i, 0) = s.start_radius_m;
          radius.mutable_at(i, 1) = s.end_radius_m;
        }
        py::dict out;
        out["name"] = names;
        out["joint"] = joint;
        out["start"] = start;
        out["end"] = end;
        out["radius"] = radius;
        return out;
      },
      py::arg("hand") = py::none(),
      "The hand's visible body as rounded segments, each rigidly bound to one joint: a dict "
      "of 'name' (M names), 'joint' (M,) skeleton joint index, 'start' and 'end' (M, 3) in that "
      "joint's frame, metres, 'radius' (M, 2) radii at start and end, metres.");
}

}  // namespace violinhand::bindings
