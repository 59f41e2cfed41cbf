#include <pybind11/stl.h>

#include <algorithm>
#include <utility>

#include "bindings.hpp"
#include "violinhand/hand.hpp"

namespace violinhand::bindings {

namespace {

using Range = std::pair<double, double>;

Range ToPair(const JointRange& r) { return {r.min_rad, r.max_rad}; }
JointRange ToRange(const Range& r) { return {r.first, r.second}; }

DoubleArray ToArray3(const std::array<double, 3>& values) {
  DoubleArray out({3});
  std::copy(values.begin(), values.end(), out.mutable_data());
  return out;
}

std::array<double, 3> ToTriple(const DoubleArg& array, const char* name) {
  const glm::dvec3 v = ToVec3(array, name);
  return {v.x, v.y, v.z};
}

// Row-major 4x4 (m[i, j] = row i) of a rigid transform, column-vector convention.
void WriteTransform(const RigidTransform& t, double* out) {
  for (int row = 0; row < 3; ++row) {
    for (int col = 0; col < 3; ++col) out[row * 4 + col] = t.rotation[col][row];  // column-major
    out[row * 4 + 3] = t.translation[row];
  }
  out[12] = out[13] = out[14] = 0.0;
  out[15] = 1.0;
}

// Results of forward kinematics, as numpy arrays (leading N only for batched input).
struct HandKinematics {
  DoubleArray joint_world;  // (N, 21, 4, 4)
  DoubleArray pad_points;   // (N, 5, 3)
  DoubleArray pad_normals;  // (N, 5, 3)
};

std::vector<py::ssize_t> WithBatch(py::ssize_t n, std::vector<py::ssize_t> item) {
  if (n >= 0) item.insert(item.begin(), n);
  return item;
}

// The digit, once it has passed its checks (Python can set any field between calls).
const DigitModel& Valid(const DigitModel& digit) {
  digit.Validate();
  return digit;
}

HandKinematics ForwardKinematicsOf(const HandModel& hand, const DoubleArg& wrist_position_arg,
                                   const DoubleArg& wrist_orientation_arg,
                                   const DoubleArg& angles_arg) {
  const DoubleArray wrist_position = Doubles(wrist_position_arg, "wrist_position");
  const DoubleArray wrist_orientation = Doubles(wrist_orientation_arg, "wrist_orientation");
  const DoubleArray angles = Doubles(angles_arg, "angles");
  const py::ssize_t n_position = BatchSize(wrist_position, "wrist_position", {3}, "(3,) or (N, 3)");
  const py::ssize_t n_orientation =
      BatchSize(wrist_orientation, "wrist_orientation", {4}, "(4,) or (N, 4)");
  const py::ssize_t n_angles = BatchSize(angles, "angles", {kDigitCount, kAnglesPerDigit}, "(5, 4) or (N, 5, 4)");
  const py::ssize_t n = SameBatch({{"wrist_position", n_position},
                                   {"wrist_orientation", n_orientation},
                                   {"angles", n_angles}});
  RequireFinite(wrist_position, "wrist_position");
  RequireFinite(wrist_orientation, "wrist_orientation");
  RequireFinite(angles, "angles");
  const py::ssize_t count = std::max<py::ssize_t>(n, 1);
  std::vector<HandPose> poses(count);
  for (py::ssize_t i = 0; i < count; ++i) {
    HandPose& pose = poses[i];
    const double* p = wrist_position.data() + (n_position < 0 ? 0 : 3 * i);
    pose.wrist.position = glm::dvec3(p[0], p[1], p[2]);
    pose.wrist.orientation = UnitQuaternion(
        wrist_orientation.data() + (n_orientation < 0 ? 0 : 4 * i), "wrist_orientation", i);
    const double* a = angles.data() + (n_angles < 0 ? 0 : kDigitCount * kAnglesPerDigit * i);
    for (int d = 0; d < kDigitCount; ++d) {
      for (int k = 0; k < kAnglesPerDigit; ++k) pose.angles[d][k] = a[d * kAnglesPerDigit + k];
    }
  }
  HandKinematics out{DoubleArray(WithBatch(n, {kJointCount, 4, 4})),
                     DoubleArray(WithBatch(n, {kDigitCount, 3})),
                     DoubleArray(WithBatch(n, {kDigitCount, 3}))};
  double* joints = out.joint_world.mutable_data();
  double* pads = out.pad_points.mutable_data();
  double* normals = out.pad_normals.mutable_data();
  {
    py::gil_scoped_release release;
    HandData data;
    for (py::ssize_t i = 0; i < count; ++i) {
      ForwardKinematics(hand, poses[i], data);
      for (int j = 0; j < kJointCount; ++j) WriteTransform(data.joint_world[j], joints + (i * kJointCount + j) * 16);
      for (int d = 0; d < kDigitCount; ++d) {
        for (int c = 0; c < 3; ++c) {
          pads[(i * kDigitCount + d) * 3 + c] = data.pad_point[d][c];
          normals[(i * kDigitCount + d) * 3 + c] = data.pad_normal[d][c];
        }
      }
    }
  }
  return out;
}

DigitModel& DigitOf(HandModel& hand, int index) {
  if (index < 0 || index >= kDigitCount) {
    throw std::out_of_range("digit must be in 0..4 (index, middle, ring, little, thumb), got " +
                            std::to_string(index));
  }
  return hand.digits[index];
}

}  // namespace

void BindHand(py::module_& m) {
  py::class_<DigitModel>(m, "Digit",
                         "One digit of the hand: base frame, bone lengths, joint ranges, pad. "
                         "Lengths in metres, angles in radians. Free angles, in order: flexion 1 "
                         "(MCP; thumb CMC), abduction 1, flexion 2 (PIP; thumb MCP); flexion 3 "
                         "(DIP; thumb IP) = flexion3_ratio x flexion 2.")
      .def_readonly("name", &DigitModel::name)
      .def_property(
          "base_position", [](const DigitModel& d) { return ToArray(d.base_position); },
          [](DigitModel& d, const DoubleArg& v) { d.base_position = ToVec3(v, "base_position"); },
          "MCP head (fingers) or CMC joint (thumb) in the hand frame, (3,), metres.")
      .def_property(
          "base_orientation", [](const DigitModel& d) { return ToArray(d.base_orientation); },
          [](DigitModel& d, const DoubleArg& v) {
            d.base_orientation = ToQuat(v, "base_orientation");
          },
          "Hand frame <- digit base frame, unit quaternion (4,) w, x, y, z.")
      .def_property(
          "segment_length_m", [](const DigitModel& d) { return ToArray3(d.segment_length_m); },
          [](DigitModel& d, const DoubleArg& v) {
            d.segment_length_m = ToTriple(v, "segment_length_m");
          },
          "Proximal, middle, distal phalanx (thumb: metacarpal, proximal, distal), (3,), metres.")
      .def_property(
          "flexion1_range", [](const DigitModel& d) { return ToPair(d.flexion1); },
          [](DigitModel& d, const Range& r) { d.flexion1 = ToRange(r); },
          "(min_rad, max_rad) of flexion 1.")
      .def_property(
          "abduction1_range", [](const DigitModel& d) { return ToPair(d.abduction1); },
          [](DigitModel& d, const Range& r) { d.abduction1 = ToRange(r); },
          "(min_rad, max_rad) of abduction 1; positive toward the little finger.")
      .def_property(
          "flexion2_range", [](const DigitModel& d) { return ToPair(d.flexion2); },
          [](DigitModel& d, const Range& r) { d.flexion2 = ToRange(r); },
          "(min_rad, max_rad) of flexion 2.")
      .def_readwrite("flexion3_ratio", &DigitModel::flexion3_ratio,
                     "flexion 3 = ratio x flexion 2.")
      .def_readwrite("pad_radius_m", &DigitModel::pad_radius_m,
                     "Fingertip sphere around the distal bone's end, metres.")
      .def_readwrite("pad_angle_rad", &DigitModel::pad_angle_rad,
                     "Where on the sphere the pad touches: from palmar (-Z) toward the tip (+X).")
      .def_property_readonly(
          "lower_limits",
          [](const DigitModel& d) {
            Valid(d);
            return ToArray3({d.flexion1.min_rad, d.abduction1.min_rad, d.flexion2.min_rad});
          },
          "Lower limits of the free angles, (3,), radians.")
      .def_property_readonly(
          "upper_limits",
          [](const DigitModel& d) {
            Valid(d);
            return ToArray3({d.flexion1.max_rad, d.abduction1.max_rad, d.flexion2.max_rad});
          },
          "Upper limits of the free angles, (3,), radians.")
      .def_property_readonly(
          "relaxed_angles", [](const DigitModel& d) { return ToArray3(RelaxedAngles(Valid(d))); },
          "Relaxed free angles (3,): mid-range curl, no abduction; radians.")
      .def(
          "coupled_angles",
          [](const DigitModel& d, const DoubleArg& free_angles) {
            const auto full = CoupledAngles(Valid(d), ToTriple(free_angles, "free_angles"));
            DoubleArray out({kAnglesPerDigit});
            std::copy(full.begin(), full.end(), out.mutable_data());
            return out;
          },
          py::arg("free_angles"),
          "The four stored angles (4,) from the three free ones (3,), radians.")
      .def(
          "pad_in_base",
          [](const DigitModel& d, const DoubleArg& free_angles) {
            return ToArray(DigitPadInBase(Valid(d), ToTriple(free_angles, "free_angles")));
          },
          py::arg("free_angles"),
          "Pad point (3,) in the digit's base frame, metres, for free angles (3,), radians.");

  py::class_<HandKinematics>(m, "HandKinematics",
                             "Forward kinematics of one pose or of N poses (leading N only for "
                             "batched input). Violin frame, metres.")
      .def_readonly("joint_world", &HandKinematics::joint_world,
                    "(N, 21, 4, 4) violin frame <- joint, row-major, p' = M @ p; joints in "
                    "Hand.joint_names order.")
      .def_readonly("pad_points", &HandKinematics::pad_points, "(N, 5, 3) pad points, metres.")
      .def_readonly("pad_normals", &HandKinematics::pad_normals, "(N, 5, 3) outward unit pad normals.");

  py::class_<HandModel>(
      m, "Hand",
      "The violinist's left hand. Hand frame: origin at the wrist joint, +X along "
      "the middle metacarpal, +Y toward the little finger, +Z out of the back of "
      "the hand. Digits 0..4: index, middle, ring, little, thumb.")
      .def_static("adult", &HandModel::Adult, py::arg("size") = 1.0,
                  "The adult hand (Buryanov and Kotiuk 2010), every length times `size`.")
      .def("__copy__", [](const HandModel& h) { return HandModel(h); })
      .def(
          "__deepcopy__", [](const HandModel& h, const py::dict&) { return HandModel(h); },
          py::arg("memo"))
      .def_property_readonly(
          "digits",
          [](HandModel& hand) {
            std::vector<DigitModel*> digits;
            for (DigitModel& d : hand.digits) digits.push_back(&d);
            return digits;
          },
          py::return_value_policy::reference_internal,
          "The five digits (index, middle, ring, little, thumb), live views: setting a field "
          "of one changes this hand.")
      .def("digit", &DigitOf, py::arg("index"), py::return_value_policy::reference_internal,
           "Digit `index` (0..4), a live view; IndexError outside 0..4.")
      .def_property(
          "max_spread_rad", [](const HandModel& h) { return ToArray3(h.max_spread_rad); },
          [](HandModel& h, const DoubleArg& v) {
            h.max_spread_rad = ToTriple(v, "max_spread_rad");
          },
          "Largest abduction spread index-middle, middle-ring, ring-little, (3,), radians.")
      .def_readwrite("fingertip_top_speed_mps", &HandModel::fingertip_top_speed_mps)
      .def_readwrite("wrist_top_speed_mps", &HandModel::wrist_top_speed_mps)
      .def_property_readonly("length_m", &HandLength,
                             "The mean over the four fingers of the wrist's distance to the MCP "
                             "head plus the phalanges, metres (adult(size): size times the "
                             "adult's).")
      .def("validate", &HandModel::Validate, "Raise ValueError naming the first unphysical field.")
      .def_property_readonly(
          "joint_names",
          [](const HandModel& h) {
            const auto names = JointNames(h);
            return std::vector<std::string>(names.begin(), names.end());
          },
          "The 21 joint names in skeleton order: 'wrist', then per digit mcp, pip, dip, tip "
          "(thumb: cmc, mcp, ip, tip).")
      .def_property_readonly_static(
          "joint_parents",
          [](const py::object&) {
            const auto parents = JointParents();
            IntArray out({kJointCount});
            std::copy(parents.begin(), parents.end(), out.mutable_data());
            return out;
          },
          "Parent of each joint, (21,) int, -1 for the wrist.")
      .def(
          "relaxed_angles",
          [](const HandModel& h) {
            h.Validate();
            DoubleArray out({kDigitCount, kAnglesPerDigit});
            double* o = out.mutable_data();
            for (int d = 0; d < kDigitCount; ++d) {
              const auto full = CoupledAngles(h.digits[d], RelaxedAngles(h.digits[d]));
              std::copy(full.begin(), full.end(), o + d * kAnglesPerDigit);
            }
            return out;
          },
          "All digits relaxed, (5, 4) radians, the layout forward_kinematics takes.")
      .def(
          "forward_kinematics",
          [](const HandModel& h, const DoubleArg& wrist_position,
             const DoubleArg& wrist_orientation, const DoubleArg& angles) {
            h.Validate();
            return ForwardKinematicsOf(h, wrist_position, wrist_orientation, angles);
          },
          py::arg("wrist_position"), py::arg("wrist_orientation"), py::arg("angles"),
          "Forward kinematics of one pose or of N. wrist_position (3,) or (N, 3), metres, violin "
          "frame; wrist_orientation (4,) or (N, 4), unit quaternions w, x, y, z (violin <- hand); "
          "angles (5, 4) or (N, 5, 4), radians, per digit [flexion 1, abduction 1, flexion 2, "
          "flexion 3]. A single input applies to every pose of the batched ones. Returns "
          "HandKinematics; ValueError on a wrong shape, a non-finite value or a quaternion not "
          "of unit length (within 1e-6).");
}

}  // namespace violinhand::bindings
