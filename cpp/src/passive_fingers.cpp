// Passive fingers (paper section 7): a spring-damper toward a relaxed pose hovering above the
// strings, and a per-finger optimisation of the three free angles only when a finger collides.
#include <algorithm>
#include <cmath>

#include "violinhand/motion/wrist.hpp"

namespace violinhand {

void StepSpringDamper(const PassiveFingerOptions& options, double rest_rad, double dt_s,
                      SpringState& state) {
  const double w = 2.0 * M_PI * options.natural_frequency_hz;
  const double zeta = options.damping_ratio;
  const double x = state.angle_rad - rest_rad;
  const double v = state.velocity_rad_s;
  double x1 = 0.0, v1 = 0.0;
  // Below this excess over critical damping the overdamped roots are too close to separate
  // in double precision (their difference 2 w sqrt(zeta^2 - 1) divides); the critical
  // solution is then exact to rounding.
  constexpr double kCriticalBand = 1e-8;
  if (zeta - 1.0 <= kCriticalBand) {
    // x(t) = (x0 + (v0 + w x0) t) e^{-w t}
    const double decay = std::exp(-w * dt_s);
    const double b = v + w * x;
    x1 = (x + b * dt_s) * decay;
    v1 = (v - w * b * dt_s) * decay;
  } else {
    // x(t) = c1 e^{r1 t} + c2 e^{r2 t}, r = -w (zeta -+ sqrt(zeta^2 - 1))
    const double root = w * std::sqrt(zeta * zeta - 1.0);
    const double r1 = -w * zeta + root, r2 = -w * zeta - root;
    const double c1 = (v - r2 * x) / (r1 - r2), c2 = (r1 * x - v) / (r1 - r2);
    const double e1 = std::exp(r1 * dt_s), e2 = std::exp(r2 * dt_s);
    x1 = c1 * e1 + c2 * e2;
    v1 = c1 * r1 * e1 + c2 * r2 * e2;
  }
  state.angle_rad = rest_rad + x1;
  state.velocity_rad_s = v1;
}

std::array<double, 3> FrameSolver::HoverAngles(const WristState& wrist, int finger) {
  // The string the finger belongs to: its own, else the nearest active finger's, else none
  // (midway between D and A).
  int string = targets_.string[finger];
  for (int distance = 1; (string < 0 || string >= kStringCount) && distance < kFingerCount;
       ++distance) {
    for (int f : {finger - distance, finger + distance}) {
      if (f >= 0 && f < kFingerCount && IsActive(targets_.state[f]) &&
          targets_.string[f] >= 0 && targets_.string[f] < kStringCount) {
        string = targets_.string[f];
        break;
      }
    }
  }
  const double x = FingerStopX(violin_, targets_.hand_position_x_m, finger);
  glm::dvec3 point;
  if (string >= 0 && string < kStringCount) {
    const glm::dvec3 centre = StringPoint(violin_, string, x);
    point = centre + (0.5 * violin_.string_diameter_m[string] + options_.passive.hover_height_m) *
                         FingerboardNormal(violin_, centre.y);
  } else {
    const glm::dvec3 d = StringPoint(violin_, kStringD, x), a = StringPoint(violin_, kStringA, x);
    point = 0.5 * (d + a) + glm::dvec3(0.0, 0.0, options_.passive.hover_height_m);
  }
  std::array<double, 3> angles{previous_.angles[finger][0], previous_.angles[finger][1],
                               previous_.angles[finger][2]};
  SolveFingerIk(hand_, wrist, finger, point, options_.ik, angles);
  return angles;
}

void FrameSolver::StepPassive(const WristState& wrist, bool commit) {
  for (int f = 0; f < kFingerCount; ++f) {
    if (IsActive(targets_.state[f])) continue;
    const std::array<double, 3> rest = HoverAngles(wrist, f);
    const DigitModel& digit = hand_.digits[f];
    const JointRange* ranges[3] = {&digit.flexion1, &digit.abduction1, &digit.flexion2};
    for (int k = 0; k < kFreeAnglesPerDigit; ++k) {
      SpringState s{previous_.angles[f][k], velocity_[f * kFreeAnglesPerDigit + k]};
      StepSpringDamper(options_.passive, rest[k], dt_s_, s);
      // The joint's end stop: the angle stays in its range and loses its velocity there.
      if (s.angle_rad < ranges[k]->min_rad || s.angle_rad > ranges[k]->max_rad) {
        s.angle_rad = std::clamp(s.angle_rad, ranges[k]->min_rad, ranges[k]->max_rad);
        s.velocity_rad_s = 0.0;
      }
      passive_[f][k] = s.angle_rad;
      if (commit) velocity_[f * kFreeAnglesPerDigit + k] = s.velocity_rad_s;
    }
  }
}

double FrameSolver::PassiveCollision(int finger) const {
  const double contact = 2.0 * options_.finger_radius_m;
  double sum = CollisionViolation(finger);
  if (finger > 0) sum += FingerFingerViolation(finger - 1, finger, contact);
  if (finger + 1 < kFingerCount) sum += FingerFingerViolation(finger, finger + 1, contact);
  return sum;
}

int FrameSolver::OptimisePassive(int finger) {
  const PassiveFingerOptions& po = options_.passive;
  const std::array<double, 3> spring = passive_[finger];
  const auto objective = [&](const Eigen::VectorXd& q) {
    std::array<double, 3> angles{q[0], q[1], q[2]};
    pose_.angles[finger] = CoupledAngles(hand_.digits[finger], angles);
    ForwardKinematics(hand_, pose_, data_);
    double crossing = 0.0, spread = 0.0;
    if (finger > 0) {
      crossing += CrossingViolation(finger - 1, finger);
      spread += SpreadViolation(finger - 1, finger);
    }
    if (finger + 1 < kFingerCount) {
      crossing += CrossingViolation(finger, finger + 1);
      spread += SpreadViolation(finger, finger + 1);
    }
    double deviation = 0.0;
    for (int k = 0; k < 3; ++k) {
      const double d = (q[k] - spring[k]) / po.deviation_scale_rad;
      deviation += d * d;
    }
    return options_.weight_collision * PassiveCollision(finger) +
           options_.weight_finger_crossing * crossing +
           options_.weight_joint_limits * LimitViolation(finger) +
           options_.weight_spread * spread + po.deviation_weight * deviation;
  };
  for (int k = 0; k < 3; ++k) passive_x_[k] = spring[k];
  PowellSummary summary =
      MinimizePowell(objective, passive_x_, passive_powell_[finger], passive_workspace_);
  for (int k = 0; k < 3; ++k) passive_[finger][k] = passive_x_[k];
  // A neighbour that swept past the finger (a stretching finger's abduction, with the wrist
  // moving under it) leaves it on the wrong side, held there by the contact the search would
  // have to cross: the search from where the finger would hover finds the way out.
  pose_.angles[finger] = CoupledAngles(hand_.digits[finger], passive_[finger]);
  ForwardKinematics(hand_, pose_, data_);
  if (PenetratesInstrument(finger) || (finger > 0 && PressesNeighbour(finger - 1)) ||
      (finger + 1 < kFingerCount && PressesNeighbour(finger))) {
    const std::array<double, 3> hover = HoverAngles(pose_.wrist, finger);
    for (int k = 0; k < 3; ++k) passive_x_[k] = hover[k];
    const PowellSummary from_hover =
        MinimizePowell(objective, passive_x_, passive_powell_[finger], passive_workspace_);
    summary.evaluations += from_hover.evaluations;
    if (from_hover.final_cost < summary.final_cost) {
      for (int k = 0; k < 3; ++k) passive_[finger][k] = passive_x_[k];
    }
  }
  pose_.angles[finger] = CoupledAngles(hand_.digits[finger], passive_[finger]);
  // The finger met an obstacle: an inelastic contact stops it.
  for (int k = 0; k < 3; ++k) velocity_[finger * kFreeAnglesPerDigit + k] = 0.0;
  return summary.evaluations;
}

}  // namespace violinhand
