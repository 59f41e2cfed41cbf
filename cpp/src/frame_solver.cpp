// FrameSolver: one frame of the optimisation mode (wrist by Powell, then the fingers), and
// the same completion for a wrist from elsewhere.
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include <Eigen/Dense>

#include "violinhand/motion/wrist.hpp"

namespace violinhand {
namespace {

bool Finite(const glm::dvec3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

// Whether two frames hold the same stops: the same finger states and, for the fingers on
// the strings, the same targets (the fingers in the air may be further along their paths).
bool SameStops(const FrameTargets& a, const FrameTargets& b) {
  if (a.state != b.state || a.pad_constrained != b.pad_constrained || a.note != b.note ||
      a.hand_position_x_m != b.hand_position_x_m ||
      a.open_string_sounding != b.open_string_sounding) {
    return false;
  }
  for (int f = 0; f < kFingerCount; ++f) {
    if (a.pad_constrained[f] && (a.target[f] != b.target[f] || a.string[f] != b.string[f])) {
      return false;
    }
  }
  return true;
}

// How many times stiffer the last resort makes G's collision penalty, in turn, for a frame
// whose every search ends in a collision (FrameSolver::Optimise): on seven frames of such a
// run in a random melody (tests/test_properties.py), each solved from the optimisation
// mode's frame before, ten times made four feasible and a hundred times all seven.
constexpr std::array<double, 3> kCollisionStiffening = {10.0, 100.0, 1000.0};

// The weights of G's terms, in GTerm order: what a solve on a differently weighed G sets and
// puts back.
std::array<double*, kGTermCount> TermWeights(WristOptions& o) {
  return {&o.weight_wrist_shift,   &o.weight_wrist_rest, &o.weight_finger_crossing,
          &o.weight_friction_cone, &o.weight_collision,  &o.weight_joint_limits,
          &o.weight_ik_residual};
}

}  // namespace

FrameSolver::FrameSolver(const HandModel& hand, const ViolinModel& violin,
                         const WristOptions& options)
    : hand_(hand),
      violin_(violin),
      options_(options),
      instrument_bound_(violin) {
  hand_.Validate();
  violin_.Validate();
  options_.Validate();
  reference_orientation_ = ReferenceOrientation(options_);
  // 1e-9 above the cosine: acos's rounding is about 1e-16 rad.
  inside_cone_cosine_ = std::cos(options_.friction_cone_half_angle_rad) + 1e-9;
  strings_low_ = glm::dvec3(std::numeric_limits<double>::infinity());
  strings_high_ = -strings_low_;
  for (int s = 0; s < kStringCount; ++s) {
    StringLine& line = strings_[s];
    line.origin = StringPoint(violin_, s, 0.0);
    const glm::dvec3 bridge = StringPoint(violin_, s, violin_.string_length_m);
    line.length = glm::length(bridge - line.origin);
    line.direction = (bridge - line.origin) / line.length;
    line.radius = 0.5 * violin_.string_diameter_m[s];
    // The segment StringClearance measures to runs from the origin to origin + length *
    // direction, which rounds to within an ulp of the bridge point.
    for (const glm::dvec3& end : {line.origin, line.origin + line.length * line.direction}) {
      strings_low_ = glm::min(strings_low_, end);
      strings_high_ = glm::max(strings_high_, end);
    }
    thickest_string_radius_ = std::max(thickest_string_radius_, line.radius);
  }
  // The plane's slope from the highest string ends at the nut and at the bridge; its offset
  // puts every end on or below it, and with them the straight strings between.
  double nut_x = 0.0, nut_z = -std::numeric_limits<double>::infinity();
  double bridge_x = 0.0, bridge_z = -std::numeric_limits<double>::infinity();
  for (const StringLine& line : strings_) {
    const glm::dvec3 bridge = line.origin + line.length * line.direction;
    if (line.origin.z > nut_z) nut_x = line.origin.x, nut_z = line.origin.z;
    if (bridge.z > bridge_z) bridge_x = bridge.x, bridge_z = bridge.z;
  }
  strings_plane_slope_ = (bridge_z - nut_z) / (bridge_x - nut_x);
  strings_plane_offset_ = -std::numeric_limits<double>::infinity();
  for (const StringLine& line : strings_) {
    for (const glm::dvec3& end : {line.origin, line.origin + line.length * line.direction}) {
      strings_plane_offset_ =
          std::max(strings_plane_offset_, end.z - strings_plane_slope_ * end.x);
    }
  }
  strings_plane_scale_ = 1.0 / std::sqrt(1.0 + strings_plane_slope_ * strings_plane_slope_);
  wrist_powell_ = options_.powell;
  wrist_powell_.lower.resize(kWristParameterCount);
  wrist_powell_.upper.resize(kWristParameterCount);
  wrist_workspace_.Resize(kWristParameterCount);
  for (int f = 0; f < kFingerCount; ++f) {
    const DigitModel& d = hand_.digits[f];
    PowellOptions& p = passive_powell_[f];
    p = options_.passive.powell;
    p.lower = Eigen::Vector3d(d.flexion1.min_rad, d.abduction1.min_rad, d.flexion2.min_rad);
    p.upper = Eigen::Vector3d(d.flexion1.max_rad, d.abduction1.max_rad, d.flexion2.max_rad);
  }
  joint_test_ = MakeClearanceTest(options_.finger_radius_m, options_.joint_clearance_m);
  for (int f = 0; f < kFingerCount; ++f) {
    base_rotation_[f] = glm::mat3_cast(hand_.digits[f].base_orientation);
    base_from_hand_[f] = glm::inverse(hand_.digits[f].base_orientation);
    tip_test_[f] = MakeClearanceTest(hand_.digits[f].pad_radius_m, options_.tip_clearance_m);
  }
  passive_workspace_.Resize(kFreeAnglesPerDigit);
  passive_x_.resize(kFreeAnglesPerDigit);
}

void FrameSolver::Reset() {
  velocity_.fill(0.0);
  rescue_failed_ = false;
}

FrameSolver::Carried FrameSolver::carried() const {
  return {velocity_, begun_frames_, rescue_failed_, rescue_failed_begun_, rescue_failed_targets_};
}

void FrameSolver::Restore(const Carried& carried) {
  velocity_ = carried.velocity;
  begun_frames_ = carried.begun_frames;
  rescue_failed_ = carried.rescue_failed;
  rescue_failed_begun_ = carried.rescue_failed_begun;
  rescue_failed_targets_ = carried.rescue_failed_targets;
}

void FrameSolver::BeginFrame(const FrameTargets& targets, const HandPose& previous, double dt_s) {
  if (!(dt_s > 0.0) || !std::isfinite(dt_s)) {
    throw std::invalid_argument("dt_s must be a positive frame interval in seconds, got " +
                                std::to_string(dt_s));
  }
  for (int f = 0; f < kFingerCount; ++f) {
    if (IsActive(targets.state[f]) && !Finite(targets.target[f])) {
      throw std::invalid_argument("target[" + std::to_string(f) +
                                  "] of an active finger must be finite");
    }
    if (targets.pad_constrained[f] &&
        (targets.string[f] < 0 || targets.string[f] >= kStringCount)) {
      throw std::invalid_argument("string[" + std::to_string(f) +
                                  "] of a constrained finger must be 0 (G) .. 3 (E), got " +
                                  std::to_string(targets.string[f]));
    }
    if (targets.pad_constrained[f] && !IsActive(targets.state[f])) {
      throw std::invalid_argument("finger " + std::to_string(f) +
                                  " is pad_constrained but idle: a constrained pad needs a state");
    }
  }
  reference_ = ReferenceWrist(hand_, violin_, options_, targets.hand_position_x_m);
  ++begun_frames_;
  targets_ = targets;
  previous_ = previous;
  dt_s_ = dt_s;
  evaluations_ = 0;
  for (int f = 0; f < kFingerCount; ++f) {
    residual_m_[f] = 0.0;
    ik_summary_[f] = IkSummary();
    if (targets.pad_constrained[f]) {
      target_normal_[f] = FingerboardNormal(violin_, targets.target[f].y);
    }
    // Every evaluation of G solves the IK at a trial wrist near the previous one: start them
    // from the solution at the previous wrist (the local one that the previous angles lead
    // to), so that each needs a step or two even for a finger that lands on its stop.
    if (IsActive(targets.state[f])) {
      std::array<double, 3> start{previous.angles[f][0], previous.angles[f][1],
                                  previous.angles[f][2]};
      SolveFingerIk(hand_, previous.wrist, f, targets.target[f], options_.ik, start);
      SetIkStart(f, start);
    }
  }
  pose_.angles[kThumb] = previous.angles[kThumb];
  // The passive fingers G sees: one spring step toward their hover at the previous wrist.
  StepPassive(previous.wrist, false);
}

PowellSummary FrameSolver::MinimizeWrist(WristParameters& p) {
  const double box_p = options_.wrist_box_position_m, box_r = options_.wrist_box_rotation_rad;
  for (int i = 0; i < 3; ++i) {
    wrist_powell_.lower[i] = reference_.position[i] - box_p;
    wrist_powell_.upper[i] = reference_.position[i] + box_p;
    wrist_powell_.lower[3 + i] = -box_r;
    wrist_powell_.upper[3 + i] = box_r;
  }
  for (int i = 0; i < kWristParameterCount; ++i) {
    p[i] = std::clamp(p[i], wrist_powell_.lower[i], wrist_powell_.upper[i]);
  }
  return MinimizePowell([this](const Eigen::VectorXd& x) { return EvaluateG(x); }, p,
                        wrist_powell_, wrist_workspace_);
}

bool FrameSolver::FollowsHopelessFrame() {
  // The frame before, solved just before (a sound phase holds the same stops frame after
  // frame), ended infeasible after its rescue search: neither would this one's find a pose.
  if (!rescue_failed_ || begun_frames_ != rescue_failed_begun_ + 1 ||
      std::abs(targets_.time_s - dt_s_ - rescue_failed_targets_.time_s) >= 1e-9 ||
      !SameStops(targets_, rescue_failed_targets_)) {
    return false;
  }
  rescue_failed_begun_ = begun_frames_;
  rescue_failed_targets_.time_s = targets_.time_s;
  return true;
}

FrameSolution FrameSolver::Solve(const FrameTargets& targets, const HandPose& previous,
                                 double dt_s) {
  return Optimise(targets, previous, dt_s, options_.rescue_infeasible);
}

FrameSolution FrameSolver::Optimise(const FrameTargets& targets, const HandPose& previous,
                                    double dt_s, bool rescue) {
  BeginFrame(targets, previous, dt_s);
  WristParameters p = ToWristParameters(options_, previous.wrist);
  PowellSummary summary = MinimizeWrist(p);
  // A warm start far from this frame's pose (a shift, a new string) can leave a stop out of
  // reach in a local minimum: then search once more from the hand position's reference.
  EvaluateG(p);
  bool out_of_reach = false;
  for (int f = 0; f < kFingerCount; ++f) {
    out_of_reach |= targets_.pad_constrained[f] && residual_m_[f] > options_.feasible_residual_m;
  }
  if (out_of_reach) {
    WristParameters q = ToWristParameters(options_, reference_);
    const PowellSummary again = MinimizeWrist(q);
    if (again.final_cost < summary.final_cost) {
      p = q;
      summary.final_cost = again.final_cost;
      summary.status = again.status;
    }
    summary.iterations += again.iterations;
    summary.evaluations += again.evaluations;
  }
  const auto velocity_before = velocity_;
  FrameSolution out = Complete(FromWristParameters(options_, p), summary);
  if (out.feasible || !rescue) return out;
  if (FollowsHopelessFrame()) return out;

  // Infeasible: a local minimum, or no pose at all. Search from the reference stepped along
  // each parameter both ways (12 starts) and keep the lowest G.
  const auto velocity_after = velocity_;
  velocity_ = velocity_before;
  const WristParameters reference = ToWristParameters(options_, reference_);
  WristParameters best = p;
  double best_g = EvaluateG(p);
  for (int i = 0; i < kWristParameterCount; ++i) {
    for (double sign : {-1.0, 1.0}) {
      WristParameters q = reference;
      q[i] += sign * (i < 3 ? options_.rescue_position_step_m : options_.rescue_rotation_step_rad);
      const PowellSummary rescue = MinimizeWrist(q);
      summary.iterations += rescue.iterations;
      summary.evaluations += rescue.evaluations;
      if (rescue.final_cost < best_g) {
        best_g = rescue.final_cost;
        best = q;
        summary.status = rescue.status;
      }
    }
  }
  summary.final_cost = best_g;
  if (best == p) {
    velocity_ = velocity_after;
    out.wrist_summary = summary;
    out.evaluations = evaluations_;
  } else {
    out = Complete(FromWristParameters(options_, best), summary);
  }
  WristRepair tight;
  tight.polish_infeasible = true;
  tight.polish_ftol = options_.powell.ftol;
  tight.polish_xtol = options_.powell.xtol;
  if (!out.feasible) {
    // The last resort, from the reference wrist: moved onto the stops and polished, and
    // if that is infeasible too, Powell to the optimisation mode's own tolerances.
    const Carried kept = carried();
    for (const WristRepair& repair : {WristRepair::ReachAndPolish(), tight}) {
      velocity_ = velocity_before;
      const FrameSolution unshifted =
          SolveWithoutShift(targets, previous, dt_s, reference_, repair);
      if (unshifted.feasible) {
        out = unshifted;
        break;
      }
      Restore(kept);
    }
  }
  if (!out.feasible && out.collision) {
    // Every search ends where a finger presses into the instrument or a neighbour: G's
    // collision term is a penalty, which the other terms can outweigh. Search on from that
    // wrist with the penalty ever stiffer (a penalty continuation), and take the first
    // feasible answer, its G weighed as the frame's own.
    const Carried kept = carried();
    const WristState colliding = out.pose.wrist;
    for (const double stiffening : kCollisionStiffening) {
      velocity_ = velocity_before;
      const FrameSolution stiffer = SolveReweighted(
          targets, previous, dt_s, colliding, tight,
          [stiffening](WristOptions& o) { o.weight_collision *= stiffening; });
      if (stiffer.feasible) {
        out = stiffer;
        break;
      }
      Restore(kept);
    }
  }
  rescue_failed_ = !out.feasible;
  rescue_failed_begun_ = begun_frames_;
  rescue_failed_targets_ = targets_;
  return out;
}

FrameSolution FrameSolver::SolveWithoutShift(const FrameTargets& targets,
                                             const HandPose& previous, double dt_s,
                                             const WristState& start, const WristRepair& repair) {
  return SolveReweighted(targets, previous, dt_s, start, repair, [](WristOptions& o) {
    o.weight_wrist_shift = kTrainingWristShiftWeight;
    o.weight_wrist_rest = kTrainingWristRestWeight;
  });
}

template <typename Weigh>
FrameSolution FrameSolver::SolveReweighted(const FrameTargets& targets, const HandPose& previous,
                                           double dt_s, const WristState& start,
                                           const WristRepair& repair, Weigh weigh) {
  const Carried before = carried();
  FrameSolution found;
  {
    // The weights `weigh` sets hold for this solve only, also when it throws.
    struct Kept {
      explicit Kept(WristOptions& options) : weights(TermWeights(options)) {
        for (int t = 0; t < kGTermCount; ++t) values[t] = *weights[t];
      }
      ~Kept() {
        for (int t = 0; t < kGTermCount; ++t) *weights[t] = values[t];
      }
      std::array<double*, kGTermCount> weights;
      std::array<double, kGTermCount> values{};
    } kept(options_);
    weigh(options_);
    found = SolveWithWrist(targets, previous, dt_s, start, repair);
  }
  Restore(before);
  FrameSolution out =
      SolveWithWrist(targets, previous, dt_s, found.pose.wrist, repair.ReachOnly());
  out.wrist_summary.iterations += found.wrist_summary.iterations;
  out.wrist_summary.evaluations += found.wrist_summary.evaluations;
  out.evaluations += found.evaluations;
  return out;
}

WristRepair WristRepair::ReachAndPolish() {
  WristRepair repair;
  repair.reach_iterations = 8;
  repair.polish_infeasible = true;
  return repair;
}

void WristRepair::Validate() const {
  if (reach_iterations < 0) {
    throw std::invalid_argument("WristRepair.reach_iterations must be >= 0, got " +
                                std::to_string(reach_iterations));
  }
  if (!(reach_tolerance_m > 0.0) || !std::isfinite(reach_tolerance_m)) {
    throw std::invalid_argument("WristRepair.reach_tolerance_m must be > 0, got " +
                                std::to_string(reach_tolerance_m));
  }
  if (!(polish_ftol > 0.0) || !std::isfinite(polish_ftol) || !(polish_xtol > 0.0) ||
      !std::isfinite(polish_xtol)) {
    throw std::invalid_argument("WristRepair.polish_ftol and polish_xtol must be > 0, got " +
                                std::to_string(polish_ftol) + " and " +
                                std::to_string(polish_xtol));
  }
}

int FrameSolver::ReachStops(const WristRepair& repair, WristState& wrist) {
  // Damped Gauss-Newton on the hand's pose: the wrist (translation / shift_across_scale_m,
  // rotation vector / shift_rotation_scale_rad, turning about the wrist) and the free
  // angles of every constrained finger, minimising the pads' distances to their stops.
  // The wrist's damping is a thousand times the angles' (per unit of pad travel): the
  // fingers reach what they can and the wrist moves, the least in G's shift metric, only
  // for what they cannot. An angle at a limit that the step would push past is held there.
  constexpr double kWristDamping = 1e-3, kAngleDamping = 1e-6, kHeld = 1e12;
  constexpr int kUnknowns = 6 + 3 * kFingerCount;
  const double s_p = options_.shift_across_scale_m, s_r = options_.shift_rotation_scale_rad;
  const double pad_travel = s_p * s_p;  // m^2: the damping's unit, one scaled wrist unit
  std::array<std::array<double, 3>, kFingerCount> angles{};
  std::array<int, kFingerCount> column{};  // first unknown of each constrained finger
  int unknowns = 6;
  for (int f = 0; f < kFingerCount; ++f) {
    if (!targets_.pad_constrained[f]) continue;
    column[f] = unknowns;
    unknowns += 3;
    SolveDigitIkInBase(hand_.digits[f], TargetInDigitBase(hand_, wrist, f, targets_.target[f]),
                       options_.ik, ik_start_[f], angles[f]);
  }
  // Fixed-size storage: the steps allocate nothing, as the rest of the solver.
  using Square = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kUnknowns, kUnknowns>;
  Square normal, damped;
  Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kUnknowns, 1> rhs, damping, x;
  int step = 0;
  for (; step < repair.reach_iterations; ++step) {
    normal.setZero(unknowns, unknowns);
    rhs.setZero(unknowns);
    double worst = 0.0;
    for (int f = 0; f < kFingerCount; ++f) {
      if (!targets_.pad_constrained[f]) continue;
      const DigitModel& digit = hand_.digits[f];
      glm::dvec3 pad_in_base;
      glm::dmat3 jacobian;
      DigitPadJacobian(digit, angles[f], pad_in_base, jacobian);
      const glm::dquat to_world = wrist.orientation * digit.base_orientation;
      const glm::dvec3 pad =
          wrist.position + wrist.orientation * digit.base_position + to_world * pad_in_base;
      const glm::dvec3 r = pad - targets_.target[f];
      const glm::dvec3 d = pad - wrist.position;
      worst = std::max(worst, glm::length(r));
      Eigen::Matrix<double, 3, 9> m;
      m.leftCols<6>() << s_p, 0.0, 0.0, 0.0, s_r * d.z, -s_r * d.y,  //
          0.0, s_p, 0.0, -s_r * d.z, 0.0, s_r * d.x,                 //
          0.0, 0.0, s_p, s_r * d.y, -s_r * d.x, 0.0;
      for (int j = 0; j < 3; ++j) {
        const glm::dvec3 dj = to_world * jacobian[j];
        m.col(6 + j) << dj.x, dj.y, dj.z;
      }
      int cols[9] = {0, 1, 2, 3, 4, 5, column[f], column[f] + 1, column[f] + 2};
      for (int a = 0; a < 9; ++a) {
        rhs[cols[a]] -= m.col(a).dot(Eigen::Vector3d(r.x, r.y, r.z));
        for (int b = 0; b < 9; ++b) normal(cols[a], cols[b]) += m.col(a).dot(m.col(b));
      }
    }
    if (worst <= repair.reach_tolerance_m) break;
    damping.setConstant(unknowns, kAngleDamping * pad_travel);
    damping.head<6>().setConstant(kWristDamping * pad_travel);
    for (int pass = 0; pass < 2; ++pass) {
      damped = normal;
      damped.diagonal() += damping;
      x = damped.ldlt().solve(rhs);
      bool held_more = false;
      for (int f = 0; f < kFingerCount; ++f) {
        if (!targets_.pad_constrained[f]) continue;
        const DigitModel& digit = hand_.digits[f];
        const JointRange* range[3] = {&digit.flexion1, &digit.abduction1, &digit.flexion2};
        for (int j = 0; j < 3; ++j) {
          const int k = column[f] + j;
          const double next = angles[f][j] + x[k];
          const bool past = next < range[j]->min_rad - 1e-12 || next > range[j]->max_rad + 1e-12;
          if (past && damping[k] < kHeld) {
            damping[k] = kHeld;
            held_more = true;
          }
        }
      }
      if (!held_more) break;
    }
    wrist.position += s_p * glm::dvec3(x[0], x[1], x[2]);
    const glm::dvec3 turn = s_r * glm::dvec3(x[3], x[4], x[5]);
    const double angle = glm::length(turn);
    if (angle > 0.0) {
      wrist.orientation = glm::normalize(glm::angleAxis(angle, turn / angle) * wrist.orientation);
    }
    for (int f = 0; f < kFingerCount; ++f) {
      if (!targets_.pad_constrained[f]) continue;
      const DigitModel& digit = hand_.digits[f];
      const JointRange* range[3] = {&digit.flexion1, &digit.abduction1, &digit.flexion2};
      for (int j = 0; j < 3; ++j) {
        angles[f][j] = std::clamp(angles[f][j] + x[column[f] + j], range[j]->min_rad,
                                  range[j]->max_rad);
      }
    }
  }
  // The completion's IK starts where the steps left each constrained finger.
  for (int f = 0; f < kFingerCount; ++f) {
    if (targets_.pad_constrained[f]) SetIkStart(f, angles[f]);
  }
  return step;
}

FrameSolution FrameSolver::SolveWithWrist(const FrameTargets& targets, const HandPose& previous,
                                          double dt_s, const WristState& wrist,
                                          const WristRepair& repair, int* reach_steps) {
  if (!Finite(wrist.position) || !std::isfinite(glm::length(wrist.orientation)) ||
      glm::length(wrist.orientation) < 0.5) {
    throw std::invalid_argument("wrist must have a finite position and a unit orientation");
  }
  repair.Validate();
  BeginFrame(targets, previous, dt_s);
  WristState unit = wrist;
  unit.orientation = glm::normalize(wrist.orientation);
  const int steps = ReachStops(repair, unit);
  if (reach_steps) *reach_steps = steps;
  const auto velocity_before = velocity_;
  FrameSolution out = Complete(unit, PowellSummary());
  if (out.feasible || !repair.polish_infeasible) return out;
  // The completion advanced the passive fingers' springs: start the frame again from before.
  velocity_ = velocity_before;
  if (FollowsHopelessFrame()) {
    // As hopeless as the frame before: keep its wrist, the best any search found for these
    // stops.
    BeginFrame(targets, previous, dt_s);
    rescue_failed_begun_ = begun_frames_;
    return Complete(previous.wrist, PowellSummary());
  }
  BeginFrame(targets, previous, dt_s);
  WristParameters p = ToWristParameters(options_, unit);
  wrist_powell_.ftol = repair.polish_ftol;
  wrist_powell_.xtol = repair.polish_xtol;
  // The polish and its rescue search by Press et al.'s lines as they are: frugal lines left a
  // pad of one frame of K. 155/i 7 mm off its stop in NN mode, where these found it.
  wrist_powell_.frugal_lines = false;
  const PowellSummary polish = MinimizeWrist(p);
  wrist_powell_.ftol = options_.powell.ftol;
  wrist_powell_.xtol = options_.powell.xtol;
  out = Complete(FromWristParameters(options_, p), polish);
  if (out.feasible) {
    wrist_powell_.frugal_lines = options_.powell.frugal_lines;
    return out;
  }
  // Still infeasible: the wrist lies in another valley than the one Powell went down. Solve
  // the frame as the optimisation mode does, from the previous wrist (with its restarts).
  velocity_ = velocity_before;
  out = Optimise(targets, previous, dt_s, options_.rescue_infeasible && repair.rescue_polished);
  wrist_powell_.frugal_lines = options_.powell.frugal_lines;
  out.wrist_summary.iterations += polish.iterations;
  out.wrist_summary.evaluations += polish.evaluations;
  out.evaluations += polish.evaluations;
  return out;
}

bool FrameSolver::PenetratesInstrument(int finger) const {
  const double depth = options_.feasible_penetration_m;
  for (int k = 0; k <= 2; ++k) {
    const glm::dvec3& joint = data_.joint_world[JointIndex(finger, k)].translation;
    if (InstrumentClearance(joint, options_.finger_radius_m) < -depth) return true;
  }
  if (targets_.pad_constrained[finger]) return false;
  const double r = hand_.digits[finger].pad_radius_m;
  return InstrumentClearance(data_.pad_point[finger] - r * data_.pad_normal[finger], r) < -depth;
}

bool FrameSolver::PressesNeighbour(int finger) const {
  // Two constrained fingers on neighbouring stops may press their soft tissue together
  // (high on the fingerboard a semitone is narrower than a finger), not their bones; a
  // passive finger must keep out of its neighbours' soft tissue.
  const bool both_constrained =
      targets_.pad_constrained[finger] && targets_.pad_constrained[finger + 1];
  // Soft tissue yields by the penetration tolerance; bone does not.
  const double contact = both_constrained
                             ? 2.0 * options_.bone_radius_m
                             : 2.0 * options_.finger_radius_m - options_.feasible_penetration_m;
  return FingerFingerViolation(finger, finger + 1, contact) > 0.0;
}

FrameSolution FrameSolver::Complete(const WristState& wrist, const PowellSummary& summary) {
  FrameSolution out;
  out.wrist_summary = summary;
  PoseFingers(wrist);
  StepPassive(wrist, true);
  for (int f = 0; f < kFingerCount; ++f) {
    if (!IsActive(targets_.state[f])) pose_.angles[f] = CoupledAngles(hand_.digits[f], passive_[f]);
  }
  ForwardKinematics(hand_, pose_, data_);
  // A finger off the strings that touches the instrument or a neighbour yields: an idle one
  // from its spring's pose, one in flight from its pose on its path (a soft target), which it
  // then misses by what the flight residual counts.
  for (int f = 0; f < kFingerCount; ++f) {
    if (targets_.pad_constrained[f] || PassiveCollision(f) <= 0.0) continue;
    if (IsActive(targets_.state[f])) {
      passive_[f] = {pose_.angles[f][0], pose_.angles[f][1], pose_.angles[f][2]};
    }
    evaluations_ += OptimisePassive(f);
    ++out.passive_optimised;
    ForwardKinematics(hand_, pose_, data_);
    if (IsActive(targets_.state[f])) {
      residual_m_[f] = glm::length(data_.pad_point[f] - targets_.target[f]);
    }
  }
  Terms(wrist, out.g_terms);
  for (double t : out.g_terms) out.g += t;

  // An active finger leaves with its actual angular velocity, which its spring inherits
  // once it turns passive.
  for (int f = 0; f < kFingerCount; ++f) {
    if (!IsActive(targets_.state[f])) continue;
    for (int k = 0; k < kFreeAnglesPerDigit; ++k) {
      velocity_[f * kFreeAnglesPerDigit + k] =
          (pose_.angles[f][k] - previous_.angles[f][k]) / dt_s_;
    }
  }

  // Feasibility: a constrained pad off its target, or a penetration no pose avoided.
  const auto infeasible = [&](int f) {
    if (out.feasible) {
      out.feasible = false;
      out.infeasible_finger = f;
    }
  };
  const auto collides = [&](int f) {
    out.collision = true;
    infeasible(f);
  };
  for (int f = 0; f < kFingerCount; ++f) {
    if (targets_.pad_constrained[f] && residual_m_[f] > options_.feasible_residual_m) infeasible(f);
  }
  for (int f = 0; f < kFingerCount; ++f) {
    if (PenetratesInstrument(f)) collides(f);
    if (f + 1 < kFingerCount && PressesNeighbour(f)) {
      collides(IsActive(targets_.state[f]) ? f + 1 : f);
    }
  }

  out.pose = pose_;
  out.ik = ik_summary_;
  for (int f = 0; f < kFingerCount; ++f) out.pad_point[f] = data_.pad_point[f];
  out.evaluations = evaluations_;
  return out;
}

HandPose FrameSolver::RestPose(double hand_position_x_m) {
  HandPose pose;
  pose.wrist = ReferenceWrist(hand_, violin_, options_, hand_position_x_m);
  targets_ = FrameTargets();
  targets_.hand_position_x_m = hand_position_x_m;
  targets_.string.fill(-1);
  for (int d = 0; d < kDigitCount; ++d) {
    previous_.angles[d] = CoupledAngles(hand_.digits[d], RelaxedAngles(hand_.digits[d]));
  }
  pose.angles[kThumb] = previous_.angles[kThumb];
  for (int f = 0; f < kFingerCount; ++f) {
    pose.angles[f] = CoupledAngles(hand_.digits[f], HoverAngles(pose.wrist, f));
  }
  return pose;
}

}  // namespace violinhand
