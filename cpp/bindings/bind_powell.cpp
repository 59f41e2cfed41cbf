#include <pybind11/stl.h>

#include <optional>
#include <sstream>
#include <string>

#include "bindings.hpp"
#include "violinhand/powell.hpp"
#include "violinhand/wrist_like_problem.hpp"

namespace violinhand::bindings {

namespace {

// What minimize_powell returns: the summary and the point, x owning its buffer.
struct PowellResult {
  DoubleArray x;
  double fun = 0.0;
  double initial_fun = 0.0;
  int iterations = 0;
  int evaluations = 0;
  PowellStatus status = PowellStatus::kFailed;
};

Eigen::VectorXd ToVector(const DoubleArray& array) {
  return Eigen::Map<const Eigen::VectorXd>(array.data(), array.size());
}

DoubleArray ToArray(const Eigen::VectorXd& v) {
  DoubleArray out({v.size()});
  Eigen::Map<Eigen::VectorXd>(out.mutable_data(), v.size()) = v;
  return out;
}

// Reads an optional (n,) argument; empty when None.
Eigen::VectorXd OptionalVector(const std::optional<DoubleArg>& arg, const char* name,
                               py::ssize_t n) {
  if (!arg) return Eigen::VectorXd();
  const DoubleArray array = Doubles(*arg, name);
  const std::string expected = "(" + std::to_string(n) + ",), like x0";
  RequireShape(array, name, {n}, expected.c_str());
  return ToVector(array);
}

PowellResult MinimizePowellPy(const py::object& fun, const DoubleArg& x0_arg,
                              const std::optional<DoubleArg>& lower,
                              const std::optional<DoubleArg>& upper, double initial_step,
                              const std::optional<DoubleArg>& scale, double ftol,
                              double ftol_absolute, double xtol, double line_tolerance,
                              int max_iterations, int max_evaluations) {
  const DoubleArray x0 = Doubles(x0_arg, "x0");
  RequireShape(x0, "x0", {-1}, "(n,)");
  RequireFinite(x0, "x0");
  const py::ssize_t n = x0.shape(0);
  PowellOptions options;
  options.lower = OptionalVector(lower, "lower", n);
  options.upper = OptionalVector(upper, "upper", n);
  options.scale = OptionalVector(scale, "scale", n);
  options.initial_step = initial_step;
  options.ftol = ftol;
  options.ftol_absolute = ftol_absolute;
  options.xtol = xtol;
  options.line_tolerance = line_tolerance;
  options.max_iterations = max_iterations;
  options.max_evaluations = max_evaluations;
  Eigen::VectorXd x = ToVector(x0);
  PowellSummary summary;
  if (py::isinstance<WristLikeProblem>(fun)) {
    // A C++ objective: no interpreter in the loop.
    const WristLikeProblem& problem = fun.cast<const WristLikeProblem&>();
    if (n != WristLikeProblem::kSize) {
      throw std::invalid_argument("x0 must have shape (6,) for a WristLikeProblem, got " +
                                  ShapeText(x0));
    }
    py::gil_scoped_release release;
    summary = MinimizePowell(problem, x, options);
  } else {
    if (!PyCallable_Check(fun.ptr())) {
      throw py::type_error("fun must be callable as fun(x) -> float, got " +
                           std::string(py::str(py::type::of(fun))));
    }
    // A fresh array per call: the callable may keep the points it was given.
    const auto objective = [&fun](const Eigen::VectorXd& point) {
      const py::object value = fun(ToArray(point));
      const double f = PyFloat_AsDouble(value.ptr());
      if (f == -1.0 && PyErr_Occurred()) throw py::error_already_set();
      return f;
    };
    summary = MinimizePowell(objective, x, options);
  }
  PowellResult result;
  result.x = ToArray(x);
  result.fun = summary.final_cost;
  result.initial_fun = summary.initial_cost;
  result.iterations = summary.iterations;
  result.evaluations = summary.evaluations;
  result.status = summary.status;
  return result;
}

}  // namespace

void BindPowell(py::module_& m) {
  py::enum_<PowellStatus>(m, "PowellStatus", "Why minimize_powell stopped.")
      .value("CONVERGED", PowellStatus::kConverged, "the function or x tolerance was met")
      .value("MAX_ITERATIONS", PowellStatus::kMaxIterations, "max_iterations ran out")
      .value("MAX_EVALUATIONS", PowellStatus::kMaxEvaluations, "max_evaluations ran out")
      .value("FAILED", PowellStatus::kFailed, "the objective returned NaN or an infinity");

  py::class_<PowellResult>(m, "PowellResult", "What minimize_powell found.")
      .def_readonly("x", &PowellResult::x, "Best point found, (n,).")
      .def_readonly("fun", &PowellResult::fun, "Objective at x, the lowest value seen.")
      .def_readonly("initial_fun", &PowellResult::initial_fun, "Objective at x0.")
      .def_readonly("iterations", &PowellResult::iterations, "Completed iterations.")
      .def_readonly("evaluations", &PowellResult::evaluations,
                    "Objective evaluations, the one at x0 included.")
      .def_readonly("status", &PowellResult::status)
      .def("__repr__", [](const PowellResult& r) {
        std::ostringstream text;
        text << "PowellResult(fun=" << r.fun << ", iterations=" << r.iterations
             << ", evaluations=" << r.evaluations
             << ", status=" << std::string(py::str(py::cast(r.status))) << ")";
        return text.str();
      });

  const PowellOptions defaults;
  m.def("minimize_powell", &MinimizePowellPy, py::arg("fun"), py::arg("x0"),
        py::arg("lower") = py::none(), py::arg("upper") = py::none(), py::kw_only(),
        py::arg("initial_step") = defaults.initial_step, py::arg("scale") = py::none(),
        py::arg("ftol") = defaults.ftol, py::arg("ftol_absolute") = defaults.ftol_absolute,
        py::arg("xtol") = defaults.xtol, py::arg("line_tolerance") = defaults.line_tolerance,
        py::arg("max_iterations") = defaults.max_iterations,
        py::arg("max_evaluations") = defaults.max_evaluations,
        "Minimise fun(x) -> float from x0 (n,) by Powell's direction-set method with Brent "
        "line searches, inside the box lower <= x <= upper ((n,) each, infinities allowed) "
        "if given; fun is never evaluated outside it. Lengths are in units of scale (n,), "
        "default ones. Converged when an iteration lowers f from f0 to f1 with "
        "2|f0 - f1| <= ftol (|f0| + |f1|) + ftol_absolute, or moves every x[i] by at most "
        "xtol * scale[i]. A WristLikeProblem as fun runs without the interpreter (GIL "
        "released). Exceptions raised by fun propagate; NaN or infinite values end the run "
        "with status FAILED. ValueError for bad x0, bounds or options.");

  py::class_<WristLikeProblem>(m, "WristLikeProblem",
                               "A stand-in for the wrist objective with its shape: x (6,) = "
                               "wrist position (m) and rotation vector (rad), violin frame.")
      .def(py::init([](int frame, const std::optional<DoubleArg>& previous_state_arg,
                       double frames_per_second) {
             WristLikeProblem::State previous = WristLikeProblem::RestState();
             if (previous_state_arg) {
               const DoubleArray previous_state = Doubles(*previous_state_arg, "previous_state");
               RequireShape(previous_state, "previous_state", {WristLikeProblem::kSize}, "(6,)");
               RequireFinite(previous_state, "previous_state");
               previous = Eigen::Map<const WristLikeProblem::State>(previous_state.data());
             }
             return WristLikeProblem(frame, previous, frames_per_second);
           }),
           py::arg("frame") = 1, py::arg("previous_state") = py::none(),
           py::arg("frames_per_second") = 60.0,
           "The problem of `frame`, measuring movement from `previous_state` (6,), by default "
           "the rest state (frame 0's optimum).")
      .def(
          "__call__",
          [](const WristLikeProblem& problem, const DoubleArg& x_arg) {
            const DoubleArray x = Doubles(x_arg, "x");
            RequireShape(x, "x", {WristLikeProblem::kSize}, "(6,)");
            RequireFinite(x, "x");
            return problem(x.data());
          },
          py::arg("x"), "The objective at x (6,).")
      .def_static(
          "rest_state", [] { return ToArray(Eigen::VectorXd(WristLikeProblem::RestState())); },
          "Frame 0's optimum, (6,).")
      .def_static(
          "scale", [] { return ToArray(Eigen::VectorXd(WristLikeProblem::Scale())); },
          "Typical size of each coordinate, (6,): 0.01 m, 0.1 rad.");
}

}  // namespace violinhand::bindings
