#include "violinhand/ik.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

#include <Eigen/Core>

#include "digit_chain.hpp"
#include "sincos.hpp"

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
  // The chain in the digit's plane (digit_chain.hpp), for the second derivatives: the pad
  // point (u, w), which is also its arm about joint 1 (at the base's origin); its arm about
  // flexion 2, arm_2 = (pad - joint 2) + k (pad - joint 3) with k the coupling ratio (flexion 2
  // turns joint 2, and joint 3 k times as far); the distal arm pad - joint 3; the abduction's
  // cosine and sine.
  double pad_u = 0.0, pad_w = 0.0;
  double arm2_u = 0.0, arm2_w = 0.0;
  double distal_u = 0.0, distal_w = 0.0;
  double cos_abduction = 1.0, sin_abduction = 0.0;
  // The cosines and sines of the chain's angles at q (digit_chain.hpp's ChainAngles); not
  // set at a prepared start.
  double cosines[internal::kChainAngleCount], sines[internal::kChainAngleCount];
};

// Residual and Jacobian from one pass of the planar chain, its cosines and sines in one
// vectorised call (the forward kinematics' own). Turning a flexion angle by dq moves a point
// of the plane beyond its joint by dq times its arm (the vector from the joint to it) turned
// a right angle toward the palm, (u, w) -> (w, -u): flexion 1 turns the whole chain about the
// base's origin, flexion 2 turns joint 2 onward and, through the coupling, joint 3 onward k
// times as fast. The abduction turns the plane about the base's +Z. The values of automatic
// differentiation of the chain (the tests hold them against it) from one sine and cosine per
// angle.
void EvaluateFirstOrder(const DigitModel& digit, const Vector3& target, Point& p) {
  double angles[internal::kChainAngleCount];
  internal::ChainAngles(digit, p.q[0], p.q[1], p.q[2], digit.flexion3_ratio * p.q[2], angles);
  internal::SinCosMany(internal::kChainAngleCount, angles, p.cosines, p.sines);
  internal::PlanarDigit<double> c;
  internal::EvaluatePlanarDigit(digit, p.cosines, p.sines, c);
  const double k = digit.flexion3_ratio;
  p.pad_u = c.pad_u;
  p.pad_w = c.pad_w;
  p.distal_u = c.pad_u - c.u[1];
  p.distal_w = c.pad_w - c.w[1];
  p.arm2_u = (c.pad_u - c.u[0]) + k * p.distal_u;
  p.arm2_w = (c.pad_w - c.w[0]) + k * p.distal_w;
  p.cos_abduction = c.cos_abduction;
  p.sin_abduction = c.sin_abduction;
  // In-plane velocities (du, dw) per radian of flexion 1 and flexion 2.
  const double du0 = c.pad_w, dw0 = -c.pad_u;
  const double du2 = p.arm2_w, dw2 = -p.arm2_u;
  const double ca = c.cos_abduction, sa = c.sin_abduction;
  p.r = Vector3(c.pad_u * ca, c.pad_u * sa, c.pad_w) - target;
  p.jacobian << du0 * ca, -c.pad_u * sa, du2 * ca,  //
      du0 * sa, c.pad_u * ca, du2 * sa,             //
      dw0, 0.0, dw2;
  p.cost = p.r.squaredNorm();
}

// The curvature sum_i r_i d2 pad_i / dq2 that turns Gauss-Newton into Newton: the Hessian of
// pad(q).r with r held. Turning twice by a right angle reverses an arm, so the second
// derivative of the in-plane pad by two flexion angles is minus the arm they share: the whole
// chain for (1, 1), arm_2 for (1, 2), and arm_2 + k (1 + k) (pad - joint 3) for (2, 2). With
// r = (r_x, r_y, r_z) and the plane's in-plane part of r along its +X, r_x cos a + r_y sin a,
// and across it, -r_x sin a + r_y cos a: the abduction's own second derivative turns the pad
// back along -u.
Matrix3 Curvature(const DigitModel& digit, const Point& p) {
  const double k = digit.flexion3_ratio;
  const double ca = p.cos_abduction, sa = p.sin_abduction;
  const double along = p.r[0] * ca + p.r[1] * sa;
  const double across = -p.r[0] * sa + p.r[1] * ca;
  const double r_w = p.r[2];
  const auto turned_twice = [&](double u, double w) { return -(along * u + r_w * w); };
  Matrix3 curvature;
  curvature(0, 0) = turned_twice(p.pad_u, p.pad_w);
  curvature(0, 2) = turned_twice(p.arm2_u, p.arm2_w);
  curvature(2, 2) =
      turned_twice(p.arm2_u + k * (1.0 + k) * p.distal_u, p.arm2_w + k * (1.0 + k) * p.distal_w);
  curvature(1, 1) = -along * p.pad_u;
  // d/da of the in-plane velocity du along the turned +X: du times the turned +Y.
  curvature(0, 1) = across * p.pad_w;
  curvature(1, 2) = across * p.arm2_w;
  curvature(1, 0) = curvature(0, 1);
  curvature(2, 0) = curvature(0, 2);
  curvature(2, 1) = curvature(1, 2);
  return curvature;
}

// Solves the system of the N free rows and columns (index[] lists them) of `hessian` d =
// -gradient into those entries of `direction` by a Cholesky factor L, in place of a general
// solver: the system has at most three unknowns, and its size known when compiled unrolls
// the loops. False when the reduced matrix is not positive definite.
template <int N>
bool SolveFree(const Matrix3& hessian, const Vector3& gradient, const int index[3],
               Vector3& direction) {
  double l[N][N], y[N];
  for (int j = 0; j < N; ++j) {
    double pivot = hessian(index[j], index[j]);
    for (int k = 0; k < j; ++k) pivot -= l[j][k] * l[j][k];
    if (!(pivot > 0.0)) return false;
    l[j][j] = std::sqrt(pivot);
    for (int i = j + 1; i < N; ++i) {
      double v = hessian(index[i], index[j]);
      for (int k = 0; k < j; ++k) v -= l[i][k] * l[j][k];
      l[i][j] = v / l[j][j];
    }
  }
  for (int i = 0; i < N; ++i) {  // L y = -gradient
    double v = -gradient[index[i]];
    for (int k = 0; k < i; ++k) v -= l[i][k] * y[k];
    y[i] = v / l[i][i];
  }
  for (int i = N - 1; i >= 0; --i) {  // L^T d = y
    double v = y[i];
    for (int k = i + 1; k < N; ++k) v -= l[k][i] * direction[index[k]];
    direction[index[i]] = v / l[i][i];
  }
  return true;
}

// The projected Newton direction: solves `hessian` d = -gradient on the free angles. An angle
// at a limit that the gradient pushes outward is held; so is one that the direction would
// push outward, after which the reduced system is solved again, so that every remaining free
// angle can move along the direction. False when the reduced matrix is not positive definite.
bool ReducedDirection(const Matrix3& hessian, const Vector3& gradient, const Vector3& q,
                      const Limits& limits, Vector3& direction) {
  bool free[3];
  for (int i = 0; i < 3; ++i) {
    free[i] = !((q[i] <= limits.lower[i] && gradient[i] > 0.0) ||
                (q[i] >= limits.upper[i] && gradient[i] < 0.0));
  }
  direction.setZero();
  for (;;) {
    int index[3], n = 0;
    for (int i = 0; i < 3; ++i) {
      if (free[i]) index[n++] = i;
    }
    if (n == 0) break;
    const bool positive = n == 3   ? SolveFree<3>(hessian, gradient, index, direction)
                          : n == 2 ? SolveFree<2>(hessian, gradient, index, direction)
                                   : SolveFree<1>(hessian, gradient, index, direction);
    if (!positive) return false;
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

// One descent from `start` (q inside the limits, r, J and the cost evaluated there) to a
// converged or stationary point, which it returns in `start`.
IkSummary DescendFrom(const DigitModel& digit, const Vector3& target, const Limits& limits,
                      const IkOptions& options, Point& start) {
  IkSummary summary;
  summary.initial_residual_m = std::sqrt(start.cost);
  summary.status = IkStatus::kMaxIterations;
  const double tolerance_squared = options.tolerance_m * options.tolerance_m;
  const double switch_squared = options.second_order_ratio * options.second_order_ratio;
  bool second_order = false;
  // The point the step starts from and the trial point, swapped when a step is accepted.
  Point other;
  Point* here = &start;
  Point* there = &other;
  for (;;) {
    const Point& current = *here;
    Point& trial = *there;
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
        !ReducedDirection(gauss_newton + Curvature(digit, current), gradient, current.q,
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
    std::swap(here, there);
    if (trial.cost > tolerance_squared &&
        (moved <= options.step_tolerance_rad ||
         previous_cost - trial.cost <= options.function_tolerance * previous_cost)) {
      summary.status = IkStatus::kUnreachable;
      break;
    }
  }
  if (here != &start) start = *here;
  summary.residual_m = std::sqrt(start.cost);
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
  return internal::SolveDigitIkInBase(digit, target_in_base, options, start, free_angles,
                                      nullptr, nullptr);
}

IkSummary internal::SolveDigitIkInBase(const DigitModel& digit, const glm::dvec3& target_in_base,
                                       const IkOptions& options, const IkStart& start,
                                       std::array<double, 3>& free_angles, double* cosines,
                                       double* sines) {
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
  // Every accepted step evaluated the chain at its point; without one the solution is the
  // start, whose values the caller keeps.
  if (cosines != nullptr && summary.iterations > 0) {
    std::copy(current.cosines, current.cosines + kChainAngleCount, cosines);
    std::copy(current.sines, current.sines + kChainAngleCount, sines);
  }
  return summary;
}

glm::dvec3 TargetInDigitBase(const HandModel& hand, const WristState& wrist, int digit,
                             const glm::dvec3& target) {
  if (digit < 0 || digit >= kDigitCount) {
    throw std::out_of_range("digit must be in 0.." + std::to_string(kDigitCount - 1) + ", got " +
                            std::to_string(digit));
  }
  const DigitModel& d = hand.digits[digit];
  return internal::TargetInDigitBase(glm::inverse(wrist.orientation), wrist.position,
                                     glm::inverse(d.base_orientation), d.base_position, target);
}

glm::dvec3 internal::TargetInDigitBase(const glm::dquat& hand_from_violin,
                                       const glm::dvec3& wrist_position,
                                       const glm::dquat& base_from_hand,
                                       const glm::dvec3& base_position, const glm::dvec3& target) {
  return base_from_hand * (hand_from_violin * (target - wrist_position) - base_position);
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
