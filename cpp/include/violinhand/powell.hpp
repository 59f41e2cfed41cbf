// Powell's direction-set method with Brent's line minimisation: a derivative-free minimiser
// of a smooth (or piecewise-smooth) function of a few variables, optionally inside a box.
//
// The method is that of Numerical Recipes (Press et al., 3rd ed., section 10.7, `Powell`
// with `Linemethod`): n line minimisations along a set of directions per iteration, then
// the iteration's net displacement replaces the direction of largest decrease unless that
// would make the set degenerate (Powell 1964's test as stated by Press et al.). Each line
// minimisation brackets the minimum (golden-ratio expansion with parabolic extrapolation)
// and then refines it by Brent's method (parabolic interpolation, golden-section fallback;
// Brent 1973, "Algorithms for Minimization without Derivatives", ch. 5). Two departures,
// with PowellOptions::frugal_lines, save evaluations. A line ends once the parabola through
// its three best points puts its vertex within the line's tolerance of the best point when
// that point is itself the vertex of the parabola before (two parabolas agree), instead of
// evaluating the function a tolerance away on either side. And the first iteration's lines start with a step of their
// direction's length, the later ones with the size of the last step taken along their
// direction (at most that length); since such small steps explore less, only an iteration
// of full steps may end the run: one of remembered steps that meets the stopping test is
// followed by one of full steps, which ends the run if it meets the test too.
//
// Written for the wrist optimisation, which minimises a 6-12 dimensional state many times a
// second, each time warm-started from the previous frame: the objective is called through a
// two-word reference (no std::function), all scratch lives in a reusable PowellWorkspace
// (no heap allocation once it has the right size), and known function values are reused
// (the value at the start of every line, the extrapolated point) so that the evaluation
// count stays low.
#pragma once

#include <memory>
#include <type_traits>

#include <Eigen/Core>

namespace violinhand {

/// Why MinimizePowell stopped.
enum class PowellStatus {
  kConverged,       ///< the function or x tolerance was met
  kMaxIterations,   ///< options.max_iterations iterations ran without convergence
  kMaxEvaluations,  ///< the next evaluation would have exceeded options.max_evaluations
  kFailed,          ///< the objective returned NaN or an infinity
};

/// Settings of MinimizePowell. Lengths are in scaled units: coordinate i measured in units
/// of scale[i], so a tolerance or step means the same for a position in metres and an
/// angle in radians once `scale` holds their typical sizes.
struct PowellOptions {
  /// Length of the initial search directions, scaled units: direction i starts as
  /// initial_step * scale[i] * e_i. About the distance to the optimum (for a warm start,
  /// the expected change between two solves); a poor guess costs evaluations, not accuracy.
  double initial_step = 0.1;
  /// Typical size of each coordinate, (n,) in the coordinate's own unit, all > 0; empty
  /// means 1 for every coordinate.
  Eigen::VectorXd scale;
  /// Converged when an iteration (n line minimisations; of full steps with frugal_lines)
  /// lowers f from f0 to f1 with
  ///   2 |f0 - f1| <= ftol (|f0| + |f1|) + ftol_absolute.
  double ftol = 1e-8;
  /// The absolute term of the ftol test, so that a minimum value of 0 can be met
  /// (1e-20 as in scipy.optimize's Powell).
  double ftol_absolute = 1e-20;
  /// Converged when an iteration (of full steps with frugal_lines) moves every coordinate
  /// by at most xtol * scale[i]. Also the absolute resolution of each line minimisation, in
  /// scaled units. Must be > 0.
  double xtol = 1e-6;
  /// Relative resolution of each line minimisation: the minimum along a line at step t is
  /// located to within line_tolerance |t| + xtol (scaled units). Values below the square
  /// root of the machine epsilon are raised to it (Brent 1973, ch. 5: finer is noise).
  double line_tolerance = 1e-3;
  /// Start from the directions the workspace kept from its previous call, if that call had
  /// the same dimension and converged, instead of the scaled axes (initial_step is then not
  /// used). For a sequence of similar problems, such as the wrist frame after frame, the
  /// previous set is already nearly conjugate and the method needs fewer iterations.
  bool warm_start_directions = false;
  /// The two departures from Press et al. described at the top of this file: lines that end
  /// when two parabolas agree and, after the first iteration, start from the last step along
  /// their direction, a run ending only after an iteration of full steps. Fewer evaluations
  /// (the wrist objective's 620 -> 303 on bench/compare.py's frame), but another path through
  /// a function with many valleys, so off by default.
  bool frugal_lines = false;
  /// Upper bound on iterations (each n line minimisations and at most one more).
  int max_iterations = 200;
  /// Upper bound on objective evaluations, including the one at the starting point; >= 1.
  int max_evaluations = 10000;
  /// Optional box, (n,) each, or empty for none; entries may be -/+infinity. The objective
  /// is never evaluated outside it: each line minimisation searches only the part of its
  /// line that lies inside the box. The starting point must lie inside.
  Eigen::VectorXd lower;
  Eigen::VectorXd upper;
};

/// What MinimizePowell did.
struct PowellSummary {
  double initial_cost = 0.0;  ///< f at the starting point
  double final_cost = 0.0;    ///< f at the returned point, the lowest value seen
  int iterations = 0;         ///< completed iterations
  int evaluations = 0;        ///< objective evaluations, the first included
  PowellStatus status = PowellStatus::kFailed;
};

/// Scratch space for MinimizePowell. Reuse one across calls of the same dimension and no
/// call allocates; a call of another dimension resizes it. Between calls it keeps the last
/// direction set (see PowellOptions::warm_start_directions); the rest is scratch.
struct PowellWorkspace {
  /// Sizes every buffer for an n-dimensional problem; allocates only when n changes.
  void Resize(int n);

  Eigen::MatrixXd directions;    ///< (n, n), search directions as columns
  /// (n,), the first trial step along each direction, in units of its column: the size of
  /// the last step its line minimisation took in this call (1, the column's length, before
  /// the first).
  Eigen::VectorXd steps;
  Eigen::VectorXd point;         ///< (n,), current best point
  Eigen::VectorXd trial;         ///< (n,), the point handed to the objective
  Eigen::VectorXd start;         ///< (n,), point at the start of the iteration
  Eigen::VectorXd displacement;  ///< (n,), the iteration's net move
  Eigen::VectorXd lower;         ///< (n,), box, -infinity where unbounded
  Eigen::VectorXd upper;         ///< (n,), box, +infinity where unbounded
  Eigen::VectorXd scale;         ///< (n,), options.scale or ones
  /// Whether `directions` holds the set a converged call left (for warm_start_directions).
  bool has_directions = false;
};

/// A non-owning reference to an objective `double f(const Eigen::VectorXd& x)`: two words,
/// one indirect call per evaluation, no allocation (unlike std::function). The referenced
/// callable must outlive the reference; passing a lambda straight to MinimizePowell is safe.
class PowellObjective {
 public:
  template <typename F, typename = std::enable_if_t<
                            !std::is_same_v<std::remove_cv_t<std::remove_reference_t<F>>,
                                            PowellObjective>>>
  PowellObjective(F&& f)  // NOLINT(google-explicit-constructor): converts like a callable
      : object_(const_cast<void*>(static_cast<const void*>(std::addressof(f)))),
        call_(&Call<std::remove_reference_t<F>>) {}

  double operator()(const Eigen::VectorXd& x) const { return call_(object_, x); }

 private:
  template <typename F>
  static double Call(void* object, const Eigen::VectorXd& x) {
    return (*static_cast<F*>(object))(x);
  }

  void* object_;
  double (*call_)(void*, const Eigen::VectorXd&);
};

/// Minimises `objective` over x, starting from x's value (x0) and leaving the best point
/// found in x. Never throws for a failure to converge (see the summary's status); throws
/// std::invalid_argument for invalid input: empty or non-finite x0, options out of range,
/// scale or bounds of the wrong size, a NaN bound, lower > upper, or x0 outside the box.
/// Exceptions thrown by the objective propagate unchanged; x then holds the best point
/// found so far.
PowellSummary MinimizePowell(PowellObjective objective, Eigen::Ref<Eigen::VectorXd> x,
                             const PowellOptions& options, PowellWorkspace& workspace);

/// The same with a workspace of its own (allocates; for one-off calls).
PowellSummary MinimizePowell(PowellObjective objective, Eigen::Ref<Eigen::VectorXd> x,
                             const PowellOptions& options = PowellOptions());

}  // namespace violinhand
