#include <pybind11/stl.h>

#include <optional>

#include "bindings.hpp"
#include "violinhand/hand.hpp"
#include "violinhand/ik.hpp"

namespace violinhand::bindings {

namespace {

// One solve's answer.
struct IkResult {
  DoubleArray angles;  // (3,) free angles, radians
  IkSummary summary;
};

// A batch's answers, index-aligned with its problems.
struct IkBatchResult {
  DoubleArray angles;              // (N, 3) radians
  IntArray status;                 // (N,) IkStatus values
  DoubleArray residual_m;          // (N,)
  DoubleArray initial_residual_m;  // (N,)
  IntArray iterations;             // (N,)
};

IkOptions OptionsOr(const std::optional<IkOptions>& options) {
  const IkOptions o = options.value_or(IkOptions());
  o.Validate();
  return o;
}

IkResult SolveOne(const HandModel& hand, int digit, const DoubleArg& target,
                  const DoubleArg& wrist_position, const DoubleArg& wrist_orientation,
                  const std::optional<DoubleArg>& start, const std::optional<IkOptions>& options) {
  hand.Validate();
  const IkOptions o = OptionsOr(options);
  WristState wrist;
  wrist.position = ToVec3(wrist_position, "wrist_position");
  wrist.orientation = ToQuat(wrist_orientation, "wrist_orientation");
  const glm::dvec3 target_point = ToVec3(target, "target");
  if (digit < 0 || digit >= kDigitCount) {
    throw std::out_of_range("digit must be in 0..4, got " + std::to_string(digit));
  }
  std::array<double, 3> q = RelaxedAngles(hand.digits[digit]);
  if (start) {
    const glm::dvec3 s = ToVec3(*start, "start");
    q = {s.x, s.y, s.z};
  }
  IkResult result;
  result.summary = SolveFingerIk(hand, wrist, digit, target_point, o, q);
  result.angles = DoubleArray({3});
  std::copy(q.begin(), q.end(), result.angles.mutable_data());
  return result;
}

IkBatchResult SolveMany(const HandModel& hand, const IntArg& digits_arg,
                        const DoubleArg& targets_arg, const DoubleArg& wrist_positions_arg,
                        const DoubleArg& wrist_orientations_arg,
                        const std::optional<DoubleArg>& starts_arg,
                        const std::optional<IkOptions>& options) {
  hand.Validate();
  const IkOptions o = OptionsOr(options);
  const IntArray digits = Ints(digits_arg, "digits");
  const DoubleArray targets = Doubles(targets_arg, "targets");
  const DoubleArray wrist_positions = Doubles(wrist_positions_arg, "wrist_positions");
  const DoubleArray wrist_orientations = Doubles(wrist_orientations_arg, "wrist_orientations");
  std::optional<DoubleArray> starts;
  if (starts_arg) starts = Doubles(*starts_arg, "starts");
  RequireShape(targets, "targets", {-1, 3}, "(N, 3)");
  const py::ssize_t n = targets.shape(0);
  RequireShape(digits, "digits", {n}, "(N,) with N = len(targets)");
  const py::ssize_t n_position = BatchSize(wrist_positions, "wrist_positions", {3}, "(3,) or (N, 3)");
  const py::ssize_t n_orientation =
      BatchSize(wrist_orientations, "wrist_orientations", {4}, "(4,) or (N, 4)");
  SameBatch({{"targets", n}, {"wrist_positions", n_position}, {"wrist_orientations", n_orientation}});
  RequireFinite(targets, "targets");
  RequireFinite(wrist_positions, "wrist_positions");
  RequireFinite(wrist_orientations, "wrist_orientations");
  if (starts) {
    RequireShape(*starts, "starts", {n, 3}, "(N, 3) with N = len(targets)");
    RequireFinite(*starts, "starts");
  }
  std::vector<FingerIkProblem> problems(n);
  for (py::ssize_t i = 0; i < n; ++i) {
    FingerIkProblem& p = problems[i];
    p.digit = digits.data()[i];
    if (p.digit < 0 || p.digit >= kDigitCount) {
      throw std::out_of_range("digits must be in 0..4, got " + std::to_string(p.digit) +
                              " at index " + std::to_string(i));
    }
    const double* t = targets.data() + 3 * i;
    p.target = glm::dvec3(t[0], t[1], t[2]);
    const double* w = wrist_positions.data() + (n_position < 0 ? 0 : 3 * i);
    p.wrist.position = glm::dvec3(w[0], w[1], w[2]);
    p.wrist.orientation = UnitQuaternion(
        wrist_orientations.data() + (n_orientation < 0 ? 0 : 4 * i), "wrist_orientations", i);
    if (starts) {
      const double* s = starts->data() + 3 * i;
      p.start = {s[0], s[1], s[2]};
    } else {
      p.start = RelaxedAngles(hand.digits[p.digit]);
    }
  }
  std::vector<FingerIkResult> results;
  {
    py::gil_scoped_release release;
    SolveFingerIkBatch(hand, problems, o, results);
  }
  IkBatchResult out{DoubleArray({n, py::ssize_t{3}}), IntArray({n}), DoubleArray({n}),
                    DoubleArray({n}), IntArray({n})};
  for (py::ssize_t i = 0; i < n; ++i) {
    const FingerIkResult& r = results[i];
    std::copy(r.free_angles.begin(), r.free_angles.end(), out.angles.mutable_data() + 3 * i);
    out.status.mutable_data()[i] = static_cast<int>(r.summary.status);
    out.residual_m.mutable_data()[i] = r.summary.residual_m;
    out.initial_residual_m.mutable_data()[i] = r.summary.initial_residual_m;
    out.iterations.mutable_data()[i] = r.summary.iterations;
  }
  return out;
}

}  // namespace

void BindIk(py::module_& m) {
  py::enum_<IkStatus>(m, "IkStatus", "How a finger IK solve ended.")
      .value("CONVERGED", IkStatus::kConverged, "the pad is on the target (residual <= tolerance_m)")
      .value("UNREACHABLE", IkStatus::kUnreachable,
             "stationary inside the limits above tolerance: the closest pose found")
      .value("MAX_ITERATIONS", IkStatus::kMaxIterations, "max_iterations reached first");

  py::class_<IkOptions>(m, "IkOptions",
                        "Settings of the finger IK (damped Newton-Raphson with a projected "
                        "backtracking line search). Metres and radians.")
      .def(py::init<>())
      .def_readwrite("tolerance_m", &IkOptions::tolerance_m, "Converged when |pad - target| <= this.")
      .def_readwrite("max_iterations", &IkOptions::max_iterations, "Newton steps at most per descent.")
      .def_readwrite("damping", &IkOptions::damping,
                     "Levenberg damping lambda = damping |r|^2 of the Gauss-Newton steps (> 0).")
      .def_readwrite("second_order_ratio", &IkOptions::second_order_ratio,
                     "Switch to full-Hessian Newton steps once the linear model leaves more "
                     "than this fraction of |r|.")
      .def_readwrite("max_step_rad", &IkOptions::max_step_rad, "Longest step of any angle.")
      .def_readwrite("armijo", &IkOptions::armijo, "Sufficient-decrease constant of the line search.")
      .def_readwrite("backtrack", &IkOptions::backtrack, "Step factor after a rejected trial.")
      .def_readwrite("max_line_search_steps", &IkOptions::max_line_search_steps)
      .def_readwrite("step_tolerance_rad", &IkOptions::step_tolerance_rad)
      .def_readwrite("function_tolerance", &IkOptions::function_tolerance)
      .def_readwrite("restart_when_stationary", &IkOptions::restart_when_stationary,
                     "Descend again from the 8 corners of the limits when stuck above tolerance.")
      .def("validate", &IkOptions::Validate, "Raise ValueError naming the first setting out of range.");

  py::class_<IkSummary>(m, "IkSummary", "What one solve did.")
      .def_readonly("status", &IkSummary::status)
      .def_readonly("initial_residual_m", &IkSummary::initial_residual_m,
                    "|pad - target| at the start (projected into the limits), metres.")
      .def_readonly("residual_m", &IkSummary::residual_m, "|pad - target| at the answer, metres.")
      .def_readonly("iterations", &IkSummary::iterations, "Newton steps, restarts included.");

  py::class_<IkResult>(m, "IkResult", "One finger IK answer.")
      .def_readonly("angles", &IkResult::angles,
                    "Free angles (3,) [flexion 1, abduction 1, flexion 2], radians, inside the limits.")
      .def_readonly("summary", &IkResult::summary);

  py::class_<IkBatchResult>(m, "IkBatchResult", "Answers of solve_ik_batch, index-aligned with its targets.")
      .def_readonly("angles", &IkBatchResult::angles, "(N, 3) free angles, radians, inside the limits.")
      .def_readonly("status", &IkBatchResult::status, "(N,) int: IkStatus values.")
      .def_readonly("residual_m", &IkBatchResult::residual_m, "(N,) |pad - target| at the answer, metres.")
      .def_readonly("initial_residual_m", &IkBatchResult::initial_residual_m, "(N,) the same at the start.")
      .def_readonly("iterations", &IkBatchResult::iterations, "(N,) Newton steps, restarts included.");

  auto hand = py::reinterpret_borrow<py::class_<HandModel>>(m.attr("Hand"));
  hand.def("solve_ik", &SolveOne, py::arg("digit"), py::arg("target"), py::arg("wrist_position"),
           py::arg("wrist_orientation"), py::arg("start") = py::none(),
           py::arg("options") = py::none(),
           "Free angles of digit `digit` (0..4) that put its pad on `target` (3,), metres, violin "
           "frame, for the wrist at wrist_position (3,), metres, and wrist_orientation (4,), unit "
           "quaternion w, x, y, z (violin <- hand). start (3,) radians, default the relaxed "
           "pose. An unreachable target gives status UNREACHABLE and the closest pose found "
           "inside the limits. ValueError on a wrong shape or a non-finite value, IndexError "
           "for a digit outside 0..4.");
  hand.def("solve_ik_batch", &SolveMany, py::arg("digits"), py::arg("targets"),
           py::arg("wrist_positions"), py::arg("wrist_orientations"),
           py::arg("starts") = py::none(), py::arg("options") = py::none(),
           "solve_ik for N problems at once, without the GIL: digits (N,) int, targets (N, 3) "
           "metres, wrist_positions (N, 3) or (3,) for all, wrist_orientations (N, 4) or (4,) "
           "for all, starts (N, 3) radians or None (relaxed). Returns IkBatchResult.");
}

}  // namespace violinhand::bindings
