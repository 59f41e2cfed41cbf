// The per-frame wrist solve: G for a wrist state and targets, the wrist's Powell solve, and
// FrameSolver.solve for one frame. Targets and poses cross as dicts of numpy arrays.
#include <pybind11/stl.h>

#include <optional>
#include <string>

#include "bindings.hpp"
#include "violinhand/motion/wrist.hpp"

namespace violinhand::bindings {

namespace {

double DictNumber(const py::dict& d, const char* dict_name, const char* key) {
  const py::object item = Item(d, dict_name, key);
  if (!py::isinstance<py::float_>(item) && !py::isinstance<py::int_>(item)) {
    throw std::invalid_argument(std::string(key) + " must be a number, got " +
                                std::string(py::str(py::type::of(item).attr("__name__"))));
  }
  return RequireFinite(item.cast<double>(), key);
}

// targets: state (4,) int 0..5, pad_constrained (4,) bool, target (4, 3) metres (violin
// frame), string (4,) int (-1 none), hand_position_x_m float, optional time_s float.
FrameTargets ToTargets(const py::dict& d) {
  FrameTargets t;
  const IntArray state = DictInts(d, "targets", "state", {kFingerCount}, "(4,)");
  const IntArray string = DictInts(d, "targets", "string", {kFingerCount}, "(4,)");
  const IntArray constrained = DictFlags(d, "targets", "pad_constrained", {kFingerCount}, "(4,)");
  const DoubleArray target = DictDoubles(d, "targets", "target", {kFingerCount, 3}, "(4, 3)");
  for (int f = 0; f < kFingerCount; ++f) {
    const int s = state.at(f);
    if (s < 0 || s >= kFingerStateCount) {
      throw std::invalid_argument("state[" + std::to_string(f) + "] must be 0 (idle) .. 5 " +
                                  "(post-fly), got " + std::to_string(s));
    }
    t.state[f] = static_cast<FingerState>(s);
    t.string[f] = string.at(f);
    t.pad_constrained[f] = constrained.at(f) == 1;
    t.target[f] = glm::dvec3(target.at(f, 0), target.at(f, 1), target.at(f, 2));
  }
  t.hand_position_x_m = DictNumber(d, "targets", "hand_position_x_m");
  if (d.contains("time_s")) t.time_s = DictNumber(d, "targets", "time_s");
  return t;
}

// pose: wrist_position (3,) metres, wrist_orientation (4,) quaternion w, x, y, z (violin
// frame <- hand frame), angles (5, 4) radians per digit (flexion 1, abduction 1, flexion 2,
// flexion 3).
HandPose ToPose(const py::dict& d) {
  HandPose pose;
  pose.wrist.position =
      ToVec3(DictDoubles(d, "pose", "wrist_position", {3}, "(3,)"), "wrist_position");
  const DoubleArray q = DictDoubles(d, "pose", "wrist_orientation", {4}, "(4,)");
  pose.wrist.orientation = glm::dquat(q.at(0), q.at(1), q.at(2), q.at(3));
  const double norm = glm::length(pose.wrist.orientation);
  if (!(norm > 0.5)) {
    throw std::invalid_argument("wrist_orientation must be a unit quaternion (w, x, y, z)");
  }
  pose.wrist.orientation /= norm;
  const DoubleArray a = DictDoubles(d, "pose", "angles", {kDigitCount, kAnglesPerDigit}, "(5, 4)");
  for (int i = 0; i < kDigitCount; ++i) {
    for (int k = 0; k < kAnglesPerDigit; ++k) pose.angles[i][k] = a.at(i, k);
  }
  return pose;
}

py::dict FromPose(const HandPose& pose) {
  py::dict d;
  d["wrist_position"] = ToArray(pose.wrist.position);
  const glm::dquat& q = pose.wrist.orientation;
  DoubleArray orientation({4});
  auto o = orientation.mutable_unchecked<1>();
  o(0) = q.w, o(1) = q.x, o(2) = q.y, o(3) = q.z;
  d["wrist_orientation"] = orientation;
  DoubleArray angles({kDigitCount, kAnglesPerDigit});
  auto a = angles.mutable_unchecked<2>();
  for (int i = 0; i < kDigitCount; ++i) {
    for (int k = 0; k < kAnglesPerDigit; ++k) a(i, k) = pose.angles[i][k];
  }
  d["angles"] = angles;
  return d;
}

WristParameters ToParameters(const DoubleArg& arg, const char* name) {
  const DoubleArray p = Doubles(arg, name);
  RequireShape(p, name, {kWristParameterCount}, "(6,)");
  RequireFinite(p, name);
  WristParameters out;
  for (int i = 0; i < kWristParameterCount; ++i) out[i] = p.at(i);
  return out;
}

DoubleArray FromParameters(const WristParameters& p) {
  DoubleArray out({kWristParameterCount});
  for (int i = 0; i < kWristParameterCount; ++i) out.mutable_at(i) = p[i];
  return out;
}

template <size_t N>
DoubleArray FromStdArray(const std::array<double, N>& values) {
  DoubleArray out({static_cast<py::ssize_t>(N)});
  for (size_t i = 0; i < N; ++i) out.mutable_at(i) = values[i];
  return out;
}

const char* StatusName(PowellStatus s) {
  switch (s) {
    case PowellStatus::kConverged: return "converged";
    case PowellStatus::kMaxIterations: return "max_iterations";
    case PowellStatus::kMaxEvaluations: return "max_evaluations";
    case PowellStatus::kFailed: return "failed";
  }
  return "failed";
}

py::dict FromSummary(const PowellSummary& s) {
  py::dict d;
  d["initial_cost"] = s.initial_cost;
  d["final_cost"] = s.final_cost;
  d["iterations"] = s.iterations;
  d["evaluations"] = s.evaluations;
  d["status"] = StatusName(s.status);
  return d;
}

// G of one frame as a function of the six wrist parameters: its own solver, the frame begun.
class WristObjective {
 public:
  WristObjective(const FrameSolver& solver, const FrameTargets& targets, const HandPose& previous,
                 double dt_s)
      : solver_(solver), start_(ToWristParameters(solver.options(), previous.wrist)) {
    solver_.BeginFrame(targets, previous, dt_s);
  }
  double Value(const WristParameters& p) { return solver_.EvaluateG(p); }
  std::array<double, kGTermCount> Terms(const WristParameters& p) {
    std::array<double, kGTermCount> terms;
    solver_.EvaluateG(p, &terms);
    return terms;
  }
  PowellSummary Minimize(WristParameters& p) { return solver_.MinimizeWrist(p); }
  const WristParameters& start() const { return start_; }

 private:
  FrameSolver solver_;
  WristParameters start_;
};

}  // namespace

void BindWrist(py::module_& m) {
  py::list names;
  for (std::string_view n : kGTermNames) names.append(std::string(n));
  m.attr("G_TERM_NAMES") = py::tuple(names);

  py::class_<WristOptions>(m, "WristOptions",
                           "Weights and scales of the wrist objective G (see wrist.hpp for "
                           "each default's source); a violation v counts weight * (v/scale)^2.")
      .def(py::init<>())
      .def_readwrite("weight_wrist_shift", &WristOptions::weight_wrist_shift)
      .def_readwrite("shift_along_scale_m", &WristOptions::shift_along_scale_m)
      .def_readwrite("shift_across_scale_m", &WristOptions::shift_across_scale_m)
      .def_readwrite("shift_rotation_scale_rad", &WristOptions::shift_rotation_scale_rad)
      .def_readwrite("weight_wrist_rest", &WristOptions::weight_wrist_rest)
      .def_readwrite("weight_finger_crossing", &WristOptions::weight_finger_crossing)
      .def_readwrite("weight_friction_cone", &WristOptions::weight_friction_cone)
      .def_readwrite("friction_cone_half_angle_rad", &WristOptions::friction_cone_half_angle_rad)
      .def_readwrite("weight_collision", &WristOptions::weight_collision)
      .def_readwrite("tip_clearance_m", &WristOptions::tip_clearance_m)
      .def_readwrite("joint_clearance_m", &WristOptions::joint_clearance_m)
      .def_readwrite("finger_radius_m", &WristOptions::finger_radius_m)
      .def_readwrite("bone_radius_m", &WristOptions::bone_radius_m)
      .def_readwrite("weight_joint_limits", &WristOptions::weight_joint_limits)
      .def_readwrite("weight_ik_residual", &WristOptions::weight_ik_residual)
      .def_readwrite("feasible_residual_m", &WristOptions::feasible_residual_m)
      .def_readwrite("reference_tilt_rad", &WristOptions::reference_tilt_rad)
      .def_property(
          "powell_ftol", [](const WristOptions& o) { return o.powell.ftol; },
          [](WristOptions& o, double v) { o.powell.ftol = v; },
          "Wrist Powell: relative decrease of G per iteration below which it stops.")
      .def_property(
          "powell_xtol", [](const WristOptions& o) { return o.powell.xtol; },
          [](WristOptions& o, double v) { o.powell.xtol = v; },
          "Wrist Powell: move per iteration (units of 1 cm and 0.1 rad) below which it stops.")
      .def_property(
          "powell_line_tolerance", [](const WristOptions& o) { return o.powell.line_tolerance; },
          [](WristOptions& o, double v) { o.powell.line_tolerance = v; },
          "Wrist Powell: relative resolution of each line minimisation.")
      .def_property(
          "powell_max_evaluations", [](const WristOptions& o) { return o.powell.max_evaluations; },
          [](WristOptions& o, int v) { o.powell.max_evaluations = v; },
          "Wrist Powell: most evaluations of G per solve.")
      .def("validate", &WristOptions::Validate, "Raise ValueError naming the first bad setting.");

  py::class_<FrameSolution>(m, "FrameSolution", "One solved frame (violin frame, metres, radians).")
      .def_property_readonly("pose", [](const FrameSolution& s) { return FromPose(s.pose); },
                             "dict: wrist_position (3,), wrist_orientation (4,) w,x,y,z, "
                             "angles (5, 4).")
      .def_property_readonly("g_terms",
                             [](const FrameSolution& s) { return FromStdArray(s.g_terms); },
                             "G's terms at the final pose, (7,), in G_TERM_NAMES order.")
      .def_readonly("g", &FrameSolution::g)
      .def_property_readonly("pad_points",
                             [](const FrameSolution& s) {
                               DoubleArray out({kFingerCount, 3});
                               auto o = out.mutable_unchecked<2>();
                               for (int f = 0; f < kFingerCount; ++f) {
                                 for (int c = 0; c < 3; ++c) o(f, c) = s.pad_point[f][c];
                               }
                               return out;
                             },
                             "Pad points of the four fingers, (4, 3), metres, violin frame.")
      .def_property_readonly(
          "wrist_summary", [](const FrameSolution& s) { return FromSummary(s.wrist_summary); },
          "dict: initial_cost, final_cost, iterations, evaluations, status of the wrist solve.")
      .def_readonly("evaluations", &FrameSolution::evaluations)
      .def_readonly("passive_optimised", &FrameSolution::passive_optimised)
      .def_readonly("feasible", &FrameSolution::feasible)
      .def_readonly("infeasible_finger", &FrameSolution::infeasible_finger);

  py::class_<WristObjective>(m, "WristObjective",
                             "G of one frame as a function of the wrist parameters (6,): "
                             "position (m, violin frame), rotation vector (rad) about the "
                             "reference playing orientation.")
      .def(
          "__call__",
          [](WristObjective& o, const DoubleArg& p) {
            return o.Value(ToParameters(p, "parameters"));
          },
          py::arg("parameters"), "G at the parameters (6,).")
      .def(
          "terms",
          [](WristObjective& o, const DoubleArg& p) {
            return FromStdArray(o.Terms(ToParameters(p, "parameters")));
          },
          py::arg("parameters"), "G's terms (7,) at the parameters (6,).")
      .def_property_readonly("start",
                             [](const WristObjective& o) { return FromParameters(o.start()); },
                             "The previous wrist's parameters (6,): the warm start.")
      .def(
          "minimize",
          [](WristObjective& o, const DoubleArg& start) {
            WristParameters p = ToParameters(start, "start");
            PowellSummary summary;
            {
              py::gil_scoped_release release;
              summary = o.Minimize(p);
            }
            return py::make_tuple(FromParameters(p), FromSummary(summary));
          },
          py::arg("start"),
          "Our Powell from `start` (6,): (parameters (6,), summary dict with initial_cost, "
          "final_cost, iterations, evaluations, status).");

  py::class_<FrameSolver>(m, "FrameSolver",
                          "The per-frame solve of the optimisation mode: the wrist by Powell on "
                          "G, the active fingers by IK, the passive fingers by a spring-damper. "
                          "Targets are dicts: state (4,) int, pad_constrained (4,) bool, target "
                          "(4, 3) m, string (4,) int, hand_position_x_m. Poses are dicts: "
                          "wrist_position (3,), wrist_orientation (4,) w,x,y,z, angles (5, 4).")
      .def(py::init([](const std::optional<HandModel>& hand,
                       const std::optional<ViolinModel>& violin,
                       const std::optional<WristOptions>& options) {
             return FrameSolver(hand.value_or(HandModel::Adult()), violin.value_or(ViolinModel()),
                                options.value_or(WristOptions()));
           }),
           py::arg("hand") = py::none(), py::arg("violin") = py::none(),
           py::arg("options") = py::none(),
           "Defaults: the adult hand, a 4/4 violin, WristOptions(). ValueError naming the "
           "first unphysical field of hand, violin or options.")
      .def(
          "rest_pose",
          [](FrameSolver& s, double x) {
            return FromPose(s.RestPose(RequireFinite(x, "hand_position_x_m")));
          },
          py::arg("hand_position_x_m"),
          "The rest pose (a pose dict) for the hand position: the index's stop, metres.")
      .def("objective",
           [](const FrameSolver& s, const py::dict& targets, const py::dict& previous,
              double dt_s) {
             return WristObjective(s, ToTargets(targets), ToPose(previous), dt_s);
           },
           py::arg("targets"), py::arg("previous"), py::arg("dt_s"),
           "G of this frame as a callable of the wrist parameters (a copy of the solver).")
      .def("solve",
           [](FrameSolver& s, const py::dict& targets, const py::dict& previous, double dt_s) {
             const FrameTargets t = ToTargets(targets);
             const HandPose p = ToPose(previous);
             py::gil_scoped_release release;
             return s.Solve(t, p, dt_s);
           },
           py::arg("targets"), py::arg("previous"), py::arg("dt_s"), "Solve one frame.")
      .def("reset", &FrameSolver::Reset, "Zero the passive fingers' velocities.");
}

}  // namespace violinhand::bindings
