#include "violinhand/ik.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <ceres/jet.h>

#include "digit_chain.hpp"

namespace violinhand {

void IkOptions::Validate() const {
  auto require = [](bool ok, const char* field, double value, const char* expected) {
    if (!ok) {
      throw std::invalid_argument(std::string("IkOptions.") + field + " must be " + expected +
                                  ", got " + std::to_string(value));
    }
  };
  require(tolerance_m > 0.0, "tolerance_m", tolerance_m, "> 0");
  require(max_iterations >= 0, "max_iterations", max_iterations, ">= 0");
  require(damping > 0.0, "damping", damping, "> 0");
  require(armijo > 0.0 && armijo < 0.5, "armijo", armijo, "in (0, 0.5)");
  require(backtrack > 0.0 && backtrack < 1.0, "backtrack", backtrack, "in (0, 1)");
  require(max_line_search_steps >= 1, "max_line_search_steps", max_line_search_steps, ">= 1");
  require(max_step_rad > 0.0, "max_step_rad", max_step_rad, "> 0");
  require(step_tolerance_rad >= 0.0, "step_tolerance_rad", step_tolerance_rad, ">= 0");
  require(function_tolerance >= 0.0 && function_tolerance < 1.0, "function_tolerance",
          function_tolerance, "in [0, 1)");
  require(second_order_ratio > 0.0 && second_order_ratio <= 1.0, "second_order_ratio",
          second_order_ratio, "in (0, 1]");
}

namespace {

using Jet = ceres::Jet<double, kFreeAnglesPerDigit>;
using Vector3 = Eigen::Vector3d;
using Matrix3 = Eigen::Matrix3d;

// The box of one digit's free angles, in the free order.
struct Limits {
  Vector3 lower;
  Vector3 upper;
};

Limits LimitsOf(const DigitModel& digit) {
  return {Vector3(digit.flexion1.min_rad, digit.abduction1.min_rad, digit.flexion2.min_rad),
          Vector3(digit.flexion1.max_rad, digit.abduction1.max_rad, digit.flexion2.max_rad)};
}

// The solver's state at one set of angles.
struct Point {
  Vector3 q;
  Vector3 r;           // pad(q) - target, metres
  Matrix3 jacobian;    // dr/dq, metres per radian
  double cost = 0.0;   // |r|^2
};

// Residual and Jacobian from one pass of the chain on jets.
void EvaluateFirstOrder(const DigitModel& digit, const Vector3& target, Point& p) {
  Jet pad[3];
  internal::DigitPadPoint(digit, Jet(p.q[0], 0), Jet(p.q[1], 1), Jet(p.q[2], 2), pad);
  for (int i = 0; i < 3; ++i) {
    p.r[i] = pad[i].a - target[i];
    p.jacobian.row(i) = pad[i].v.transpose();
  }
  p.cost = p.r.squaredNorm();
}

// Step of the central differences of the exact gradient (radians): truncation error
// ~ h^2 |d4 pad| ~ 1e-10 relative, round-off ~ 1e-16 / h.
constexpr double kCurvatureStep = 1e-5;

// The curvature sum_i r_i d2 pad_i / dq2 that turns Gauss-Newton into Newton: the Hessian of
// pad(q).r with r held, from central differences of its automatically differentiated
// gradient J(q)^T r.
Matrix3 Curvature(const DigitModel& digit, const Vector3& target, const Point& p) {
  Matrix3 curvature;
  Point shifted;
  for (int k = 0; k < 3; ++k) {
    Vector3 column = Vector3::Zero();
    for (const double sign : {1.0, -1.0}) {
      shifted.q = p.q;
      shifted.q[k] += sign * kCurvatureStep;
      EvaluateFirstOrder(digit, target, shifted);
      column += sign * shifted.jacobian.transpose() * p.r;
    }
    curvature.col(k) = column / (2.0 * kCurvatureStep);
  }
  return 0.5 * (curvature + curvature.transpose());
}

// The projected Newton direction: solves `hessian` d = -gradient on the free angles. An angle
// at a limit that the gradient pushes outward is held; so is one that the direction would
// push outward, after which the reduced system is solved again, so that every remaining free
// angle can move along the direction. False when the reduced matrix is not positive definite.
bool ReducedDirection(const Matrix3& hessian, const Vector3& gradient, const Vector3& q,
                      const Limits& limits, Vector3& direction) {
  Eigen::Array<bool, 3, 1> free;
  for (int i = 0; i < 3; ++i) {
    free[i] = !((q[i] <= limits.lower[i] && gradient[i] > 0.0) ||
                (q[i] >= limits.upper[i] && gradient[i] < 0.0));
  }
  direction.setZero();
  while (free.any()) {
    Matrix3 reduced = hessian;
    Vector3 rhs = -gradient;
    for (int i = 0; i < 3; ++i) {
      if (free[i]) continue;
      reduced.row(i).setZero();
      reduced.col(i).setZero();
      reduced(i, i) = 1.0;
      rhs[i] = 0.0;
    }
    const Eigen::LLT<Matrix3> factor(reduced);
    if (factor.info() != Eigen::Success) return false;
    direction = factor.solve(rhs);
    bool changed = false;
    for (int i = 0; i < 3; ++i) {
      if (free[i] && ((q[i] <= limits.lower[i] && direction[i] < 0.0) ||
                      (q[i] >= limits.upper[i] && direction[i] > 0.0))) {
        free[i] = false;
        changed = true;
      }
    }
    if (!changed) break;
    direction.setZero();
  }
  return true;
}

// One descent from `current` (q inside the limits, r, J and the cost evaluated there) to a
// converged or stationary point.
IkSummary DescendFrom(const DigitModel& digit, const Vector3& target, const Limits& limits,
                      const IkOptions& options, Point& current) {
  IkSummary summary;
  summary.initial_residual_m = std::sqrt(current.cost);
  summary.status = IkStatus::kMaxIterations;
  const double tolerance_squared = options.tolerance_m * options.tolerance_m;
  const double switch_squared = options.second_order_ratio * options.second_order_ratio;
  bool second_order = false;
  Point trial;
  for (;;) {
    if (current.cost <= tolerance_squared) {
      summary.status = IkStatus::kConverged;
      break;
    }
    if (summary.iterations >= options.max_iterations) break;

    const Vector3 gradient = current.jacobian.transpose() * current.r;
    const Matrix3 gauss_newton = current.jacobian.transpose() * current.jacobian;
    // Positive definite: lambda >= damping * tolerance_m^2 > 0 while not converged.
    const Matrix3 damped = gauss_newton + options.damping * current.cost * Matrix3::Identity();
    Vector3 direction;
    if (!second_order) {
      ReducedDirection(damped, gradient, current.q, limits, direction);
      // The linear model itself leaves a large residual: the target is out of reach (or held
      // off by a limit), where only the full Hessian converges fast.
      second_order = (current.r + current.jacobian * direction).squaredNorm() >
                     switch_squared * current.cost;
    }
    if (second_order &&
        !ReducedDirection(gauss_newton + Curvature(digit, target, current), gradient, current.q,
                          limits, direction)) {
      ReducedDirection(damped, gradient, current.q, limits, direction);
    }
    const double longest = direction.lpNorm<Eigen::Infinity>();
    if (longest <= options.step_tolerance_rad) {
      summary.status = IkStatus::kUnreachable;
      break;
    }
    if (longest > options.max_step_rad) direction *= options.max_step_rad / longest;

    // Backtracking along the projected path q(alpha) = clamp(q + alpha d).
    double alpha = 1.0;
    bool accepted = false;
    for (int step = 0; step < options.max_line_search_steps; ++step, alpha *= options.backtrack) {
      trial.q = (current.q + alpha * direction).cwiseMax(limits.lower).cwiseMin(limits.upper);
      EvaluateFirstOrder(digit, target, trial);
      if (trial.cost <= current.cost + 2.0 * options.armijo * gradient.dot(trial.q - current.q)) {
        accepted = true;
        break;
      }
    }
    if (!accepted) {
      summary.status = IkStatus::kUnreachable;
      break;
    }
    ++summary.iterations;
    const double moved = (trial.q - current.q).lpNorm<Eigen::Infinity>();
    const double previous_cost = current.cost;
    current = trial;
    if (current.cost > tolerance_squared &&
        (moved <= options.step_tolerance_rad ||
         previous_cost - current.cost <= options.function_tolerance * previous_cost)) {
      summary.status = IkStatus::kUnreachable;
      break;
    }
  }
  summary.residual_m = std::sqrt(current.cost);
  return summary;
}

// One descent from `current.q` (inside the limits).
IkSummary Descend(const DigitModel& digit, const Vector3& target, const Limits& limits,
                  const IkOptions& options, Point& current) {
  EvaluateFirstOrder(digit, target, current);
  return DescendFrom(digit, target, limits, options, current);
}

}  // namespace

void DigitPadJacobian(const DigitModel& digit, const std::array<double, 3>& free_angles,
                      glm::dvec3& pad, glm::dmat3& jacobian) {
  Point p;
  p.q = Vector3(free_angles[0], free_angles[1], free_angles[2]);
  EvaluateFirstOrder(digit, Vector3::Zero(), p);
  pad = glm::dvec3(p.r[0], p.r[1], p.r[2]);
  for (int angle = 0; angle < 3; ++angle) {
    for (int i = 0; i < 3; ++i) jacobian[angle][i] = p.jacobian(i, angle);
  }
}

IkSummary SolveDigitIkInBase(const DigitModel& digit, const glm::dvec3& target_in_base,
                             const IkOptions& options, std::array<double, 3>& free_angles) {
  const Limits limits = LimitsOf(digit);
  const Vector3 target(target_in_base.x, target_in_base.y, target_in_base.z);
  Point best;
  best.q = Vector3(free_angles[0], free_angles[1], free_angles[2])
               .cwiseMax(limits.lower)
               .cwiseMin(limits.upper);
  IkSummary summary = Descend(digit, target, limits, options, best);
  // A stationary point above tolerance may be a local minimum of the distance; the closest
  // pose of a target out of reach often lies at a corner of the box or on an edge from one,
  // so descend again from each corner and keep the closest pose.
  for (int corner = 0; options.restart_when_stationary && corner < 8 &&
                       summary.status == IkStatus::kUnreachable;
       ++corner) {
    Point start;
    for (int k = 0; k < 3; ++k) start.q[k] = (corner >> k) & 1 ? limits.upper[k] : limits.lower[k];
    const IkSummary again = Descend(digit, target, limits, options, start);
    summary.iterations += again.iterations;
    if (again.status != IkStatus::kMaxIterations && again.residual_m < summary.residual_m) {
      best = start;
      summary.status = again.status;
      summary.residual_m = again.residual_m;
    }
  }
  free_angles = {best.q[0], best.q[1], best.q[2]};
  return summary;
}

IkStart PrepareIkStart(const DigitModel& digit, const std::array<double, 3>& free_angles) {
  const Limits limits = LimitsOf(digit);
  const Vector3 q = Vector3(free_angles[0], free_angles[1], free_angles[2])
                        .cwiseMax(limits.lower)
                        .cwiseMin(limits.upper);
  IkStart start;
  start.free_angles = {q[0], q[1], q[2]};
  DigitPadJacobian(digit, start.free_angles, start.pad, start.jacobian);
  return start;
}

IkSummary SolveDigitIkInBase(const DigitModel& digit, const glm::dvec3& target_in_base,
                             const IkOptions& options, const IkStart& start,
                             std::array<double, 3>& free_angles) {
  const Limits limits = LimitsOf(digit);
  const Vector3 target(target_in_base.x, target_in_base.y, target_in_base.z);
  // What EvaluateFirstOrder gives at the start, from the parts that do not depend on the
  // target.
  Point current;
  current.q = Vector3(start.free_angles[0], start.free_angles[1], start.free_angles[2]);
  for (int i = 0; i < 3; ++i) {
    current.r[i] = start.pad[i] - target[i];
    for (int angle = 0; angle < 3; ++angle) current.jacobian(i, angle) = start.jacobian[angle][i];
  }
  current.cost = current.r.squaredNorm();
  const IkSummary summary = DescendFrom(digit, target, limits, options, current);
  free_angles = {current.q[0], current.q[1], current.q[2]};
  return summary;
}

glm::dvec3 TargetInDigitBase(const HandModel& hand, const WristState& wrist, int digit,
                             const glm::dvec3& target) {
  if (digit < 0 || digit >= kDigitCount) {
    throw std::out_of_range("digit must be in 0.." + std::to_string(kDigitCount - 1) + ", got " +
                            std::to_string(digit));
  }
  const DigitModel& d = hand.digits[digit];
  const glm::dvec3 in_hand = glm::inverse(wrist.orientation) * (target - wrist.position);
  return glm::inverse(d.base_orientation) * (in_hand - d.base_position);
}

IkSummary SolveFingerIk(const HandModel& hand, const WristState& wrist, int digit,
                        const glm::dvec3& target, const IkOptions& options,
                        std::array<double, 3>& free_angles) {
  options.Validate();
  const glm::dvec3 target_in_base = TargetInDigitBase(hand, wrist, digit, target);
  return SolveDigitIkInBase(hand.digits[digit], target_in_base, options, free_angles);
}

void SolveFingerIkBatch(const HandModel& hand, const std::vector<FingerIkProblem>& problems,
                        const IkOptions& options, std::vector<FingerIkResult>& results) {
  options.Validate();
  for (size_t i = 0; i < problems.size(); ++i) {
    if (problems[i].digit < 0 || problems[i].digit >= kDigitCount) {
      throw std::out_of_range("problem " + std::to_string(i) + ": digit must be in 0.." +
                              std::to_string(kDigitCount - 1) + ", got " +
                              std::to_string(problems[i].digit));
    }
  }
  results.resize(problems.size());
  for (size_t i = 0; i < problems.size(); ++i) {
    const FingerIkProblem& p = problems[i];
    FingerIkResult& out = results[i];
    out.free_angles = p.start;
    out.summary = SolveDigitIkInBase(hand.digits[p.digit],
                                     TargetInDigitBase(hand, p.wrist, p.digit, p.target), options,
                                     out.free_angles);
  }
}

}  // namespace violinhand
