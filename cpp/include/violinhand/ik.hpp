// Finger inverse kinematics: the three free angles of one digit that put its pad point on a
// target, by damped Newton-Raphson with a backtracking line search inside the joint limits.
//
// The target is moved into the digit's base frame once (wrist, then the digit's base), and the
// iteration runs on the 3-vector residual r(q) = pad(q) - target, q = (flexion 1, abduction 1,
// flexion 2) in radians, with the Jacobian J = dr/dq in closed form: the flexion axes are
// parallel, so each column is an arm of the planar chain turned a right angle.
// Each step solves H_F d_F = -J_F^T r on the free angles F (angles not held at a limit),
// H = J^T J + lambda I (damped Gauss-Newton) or, once the residual stops shrinking fast, the
// full Hessian, projects q + alpha d onto the limits, and halves alpha until the squared
// residual decreases enough (Armijo). A target out of reach ends at a local minimum of
// the distance inside the limits: the status says Unreachable, the pose is the closest found.
#pragma once

#include <array>
#include <vector>

#include <glm/glm.hpp>

#include "violinhand/hand.hpp"

namespace violinhand {

/// Settings of the finger IK. Residuals in metres, angles in radians.
struct IkOptions {
  /// Converged when |r| <= tolerance_m. 1e-8 m lies far below the millimetre the pad yields
  /// when it presses a string and the micrometre the round-trip tests demand; near a reachable
  /// target each step squares the error, so the tight tolerance costs about one step.
  double tolerance_m = 1e-8;
  /// Newton steps at most per descent (each restart gets as many again); a step costs one
  /// evaluation of r and J, and one more per halving.
  int max_iterations = 100;
  /// Levenberg damping lambda = damping * |r|^2 of the Gauss-Newton steps (Yamashita and
  /// Fukushima 2001): it vanishes at a reachable target, so convergence stays quadratic, and
  /// keeps the step bounded near singular poses (a straight finger). Dimensionless, > 0.
  double damping = 1e-3;
  /// Gauss-Newton converges quadratically only toward a reachable target. Once the linear
  /// model of a step predicts a residual above this fraction of |r| (the target is out of
  /// reach, or held off by a limit), the solve switches to Newton steps with the full Hessian
  /// J^T J + sum_i r_i d2 r_i (its second term in closed form, like J), which converge fast
  /// to the closest pose too. Falls back to the damped
  /// Gauss-Newton step wherever that Hessian is not positive definite on the free angles.
  double second_order_ratio = 0.5;
  /// Longest step of any angle before the line search (radians): a Gauss-Newton step far from
  /// a target out of reach can be long, and would jump across the box to a corner.
  double max_step_rad = 0.5;
  /// Armijo constant c: a step is accepted when |r(q')|^2 <= |r(q)|^2 + 2 c g.(q' - q),
  /// g = J^T r (Nocedal and Wright, section 3.1).
  double armijo = 1e-4;
  /// Factor applied to the step length alpha after a rejected trial.
  double backtrack = 0.5;
  /// Trials per line search; when all are rejected no descent is left: a stationary point.
  int max_line_search_steps = 30;
  /// Stationary (and, above tolerance_m, Unreachable) when a step moves no angle by more than
  /// step_tolerance_rad, or lowers |r|^2 by no more than function_tolerance |r|^2.
  double step_tolerance_rad = 1e-12;
  double function_tolerance = 1e-15;
  /// A stationary point above tolerance_m can be a local minimum of the distance: with this
  /// set, the solve descends again from each of the 8 corners of the box of limits and keeps
  /// the closest pose (Unreachable only if none reaches the target). In the tests this finds
  /// the closest point of the reachable set for every target out of reach.
  bool restart_when_stationary = true;

  /// Throws std::invalid_argument naming the first setting out of its range.
  void Validate() const;
};

enum class IkStatus : int {
  kConverged = 0,      ///< |r| <= tolerance_m
  kUnreachable = 1,    ///< stationary inside the limits with |r| > tolerance_m
  kMaxIterations = 2,  ///< max_iterations reached before either
};

/// Outcome of one solve.
struct IkSummary {
  IkStatus status = IkStatus::kMaxIterations;
  double initial_residual_m = 0.0;  ///< |r| at the start (after projecting it into the limits)
  double residual_m = 0.0;          ///< |r| at the returned angles
  int iterations = 0;               ///< Newton steps taken, restarts included
};

/// Pad point of `digit` in its base frame (metres) and its Jacobian with respect to the free
/// angles (flexion 1, abduction 1, flexion 2), jacobian[j][i] = d pad_i / d angle_j (glm is
/// column-major: column j belongs to angle j), metres per radian. The closed form the solver
/// iterates on.
void DigitPadJacobian(const DigitModel& digit, const std::array<double, 3>& free_angles,
                      glm::dvec3& pad, glm::dmat3& jacobian);

/// Solves in the digit's base frame: `target_in_base` in metres, `free_angles` the start on
/// entry (projected into the limits) and the solution on return, always inside the limits.
IkSummary SolveDigitIkInBase(const DigitModel& digit, const glm::dvec3& target_in_base,
                             const IkOptions& options, std::array<double, 3>& free_angles);

/// A start shared by many solves of one digit toward different targets (the wrist search
/// solves the same fingers from the same angles at every trial wrist): the start projected
/// into the limits, with the pad point and Jacobian there, which do not depend on the target.
struct IkStart {
  std::array<double, 3> free_angles{};  ///< radians, inside the limits
  glm::dvec3 pad{0.0};                  ///< pad point in the digit's base frame, metres
  glm::dmat3 jacobian{0.0};             ///< as DigitPadJacobian, metres per radian
};

/// The IkStart of `digit` from `free_angles` (radians; projected into the limits).
IkStart PrepareIkStart(const DigitModel& digit, const std::array<double, 3>& free_angles);

/// SolveDigitIkInBase from a prepared start (of the same digit): the same result as from
/// start.free_angles, one evaluation of the chain fewer. `free_angles` is the solution on
/// return. Does not validate `options`.
IkSummary SolveDigitIkInBase(const DigitModel& digit, const glm::dvec3& target_in_base,
                             const IkOptions& options, const IkStart& start,
                             std::array<double, 3>& free_angles);

/// The target point (violin frame, metres) expressed in the base frame of `digit` for the
/// wrist state: base^-1 (wrist^-1 target). std::out_of_range for a digit outside 0..4.
glm::dvec3 TargetInDigitBase(const HandModel& hand, const WristState& wrist, int digit,
                             const glm::dvec3& target);

/// Solves digit `digit` (0..4) of `hand` at `wrist` so that its pad point reaches `target`
/// (violin frame, metres). `free_angles`: start on entry, solution on return (flexion 1,
/// abduction 1, flexion 2; radians; joint 3 follows the coupling). std::out_of_range for a
/// digit outside 0..4.
IkSummary SolveFingerIk(const HandModel& hand, const WristState& wrist, int digit,
                        const glm::dvec3& target, const IkOptions& options,
                        std::array<double, 3>& free_angles);

/// One solve of a batch.
struct FingerIkProblem {
  WristState wrist;
  int digit = kIndex;
  glm::dvec3 target{0.0};              ///< violin frame, metres
  std::array<double, 3> start{};       ///< free angles to start from, radians
};

/// One answer of a batch.
struct FingerIkResult {
  std::array<double, 3> free_angles{};  ///< radians, inside the limits
  IkSummary summary;
};

/// Solves every problem in order into `results` (resized to match). Checks every digit index
/// first (std::out_of_range naming the problem), then solves without allocation per problem.
void SolveFingerIkBatch(const HandModel& hand, const std::vector<FingerIkProblem>& problems,
                        const IkOptions& options, std::vector<FingerIkResult>& results);

}  // namespace violinhand
