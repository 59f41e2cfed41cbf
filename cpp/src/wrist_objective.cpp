// The evaluation function G of the wrist optimisation (paper section 5), its options, the
// reference playing pose and the wrist parametrisation.
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

#include "digit_chain.hpp"
#include "sincos.hpp"
#include "violinhand/motion/wrist.hpp"
#include "wrist_geometry.hpp"

namespace violinhand {
namespace {

void Require(bool ok, const char* owner, const char* field, double value, const char* expected) {
  if (!ok) {
    throw std::invalid_argument(std::string(owner) + "." + field + " must be " + expected +
                                ", got " + std::to_string(value));
  }
}

double Positive(double v) { return v > 0.0 ? v : 0.0; }

}  // namespace

namespace internal {

double SegmentDistance(const glm::dvec3& p0, const glm::dvec3& p1, const glm::dvec3& q0,
                       const glm::dvec3& q1) {
  const glm::dvec3 d1 = p1 - p0, d2 = q1 - q0, r = p0 - q0;
  const double a = glm::dot(d1, d1), e = glm::dot(d2, d2), f = glm::dot(d2, r);
  constexpr double kTiny = 1e-24;  // squared metres: a segment shorter than 1e-12 m is a point
  double s = 0.0, t = 0.0;
  if (a <= kTiny && e <= kTiny) return glm::length(r);
  if (a <= kTiny) {
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = glm::dot(d1, r);
    if (e <= kTiny) {
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double b = glm::dot(d1, d2);
      const double denominator = a * e - b * b;
      s = denominator > 0.0 ? std::clamp((b * f - c * e) / denominator, 0.0, 1.0) : 0.0;
      t = (b * s + f) / e;
      if (t < 0.0) {
        t = 0.0;
        s = std::clamp(-c / a, 0.0, 1.0);
      } else if (t > 1.0) {
        t = 1.0;
        s = std::clamp((b - c) / a, 0.0, 1.0);
      }
    }
  }
  return glm::length((p0 + s * d1) - (q0 + t * d2));
}

}  // namespace internal

IkOptions WristOptions::DefaultIk() {
  IkOptions ik;
  // 0.1 micrometre: a thousandth of G's residual scale, so that a pad within it adds at most
  // 4e-6 to G. G steps by that where the IK takes one more Newton step; a tighter tolerance
  // smooths G but costs more per evaluation and sent a sampled frame into the rescue
  // searches (README, Powell's goal).
  ik.tolerance_m = 1e-7;
  // A warm start from the previous frame converges in 2-4 steps; 20 bounds an unreachable
  // trial point of a line search, which only needs the closest pose roughly.
  ik.max_iterations = 20;
  // No restarts from the corners of the box: the wrist search wants the pose continuous in
  // the wrist (the local solution from the previous frame), and a trial point out of reach
  // only needs its closest pose roughly.
  ik.restart_when_stationary = false;
  return ik;
}

namespace {

// The stopping rules both per-frame solves share. G and the passive objective are about 1 at
// a typical optimum: a relative decrease of 1e-6 is far below what any term resolves. Points
// are resolved to 1e-3 scale units (10 micrometres, 1e-4 rad: a fiftieth of the feasibility
// tolerance on a pad), each line to 1 % of its step.
PowellOptions FrameRatePowell(Eigen::VectorXd scale, double initial_step, int max_iterations,
                              int max_evaluations) {
  PowellOptions powell;
  powell.scale = std::move(scale);
  powell.initial_step = initial_step;
  powell.ftol = 1e-6;
  powell.ftol_absolute = 1e-9;
  powell.xtol = 1e-3;
  powell.line_tolerance = 1e-2;
  powell.max_iterations = max_iterations;
  powell.max_evaluations = max_evaluations;
  return powell;
}

}  // namespace

PowellOptions WristOptions::DefaultPowell() {
  // The shift scales, 1 cm and 0.1 rad, are the wrist's typical frame-to-frame change; first
  // steps of 2 mm and 0.02 rad, what a warm-started wrist moves between frames.
  Eigen::VectorXd scale(kWristParameterCount);
  scale << 0.01, 0.01, 0.01, 0.1, 0.1, 0.1;
  PowellOptions powell = FrameRatePowell(std::move(scale), 0.2, 40, 3000);
  powell.frugal_lines = true;
  return powell;
}

PowellOptions PassiveFingerOptions::DefaultPowell() {
  // Radians, a tenth of a joint's range; first steps of 0.05 rad.
  PowellOptions powell = FrameRatePowell(Eigen::Vector3d::Constant(0.1), 0.5, 20, 500);
  powell.frugal_lines = true;
  return powell;
}

void PassiveFingerOptions::Validate() const {
  const char* o = "PassiveFingerOptions";
  Require(natural_frequency_hz > 0.0 && std::isfinite(natural_frequency_hz), o,
          "natural_frequency_hz", natural_frequency_hz, "> 0");
  Require(damping_ratio >= 1.0 && std::isfinite(damping_ratio), o, "damping_ratio",
          damping_ratio, ">= 1 (no overshoot)");
  Require(hover_height_m >= 0.0 && std::isfinite(hover_height_m), o, "hover_height_m",
          hover_height_m, ">= 0");
  Require(deviation_weight >= 0.0, o, "deviation_weight", deviation_weight, ">= 0");
  Require(deviation_scale_rad > 0.0, o, "deviation_scale_rad", deviation_scale_rad, "> 0");
}

void WristOptions::Validate() const {
  const char* o = "WristOptions";
  const std::pair<const char*, double> weights[] = {
      {"weight_wrist_shift", weight_wrist_shift},   {"weight_wrist_rest", weight_wrist_rest},
      {"weight_finger_crossing", weight_finger_crossing},
      {"weight_friction_cone", weight_friction_cone}, {"weight_collision", weight_collision},
      {"weight_joint_limits", weight_joint_limits}, {"weight_spread", weight_spread},
      {"weight_ik_residual", weight_ik_residual}};
  Require(flight_residual_ratio >= 0.0 && flight_residual_ratio <= 1.0, o,
          "flight_residual_ratio", flight_residual_ratio, "in [0, 1]");
  for (const auto& [name, value] : weights) {
    Require(value >= 0.0 && std::isfinite(value), o, name, value, ">= 0 and finite");
  }
  const std::pair<const char*, double> scales[] = {
      {"shift_along_scale_m", shift_along_scale_m},
      {"shift_across_scale_m", shift_across_scale_m},
      {"shift_rotation_scale_rad", shift_rotation_scale_rad},
      {"rest_position_scale_m", rest_position_scale_m},
      {"rest_rotation_scale_rad", rest_rotation_scale_rad},
      {"crossing_scale_m", crossing_scale_m},
      {"friction_scale_rad", friction_scale_rad},
      {"tip_clearance_m", tip_clearance_m},
      {"joint_clearance_m", joint_clearance_m},
      {"finger_radius_m", finger_radius_m},
      {"bone_radius_m", bone_radius_m},
      {"joint_limit_margin_rad", joint_limit_margin_rad},
      {"ik_residual_scale_m", ik_residual_scale_m},
      {"feasible_residual_m", feasible_residual_m},
      {"feasible_penetration_m", feasible_penetration_m},
      {"wrist_box_position_m", wrist_box_position_m},
      {"wrist_box_rotation_rad", wrist_box_rotation_rad},
      {"rescue_position_step_m", rescue_position_step_m},
      {"rescue_rotation_step_rad", rescue_rotation_step_rad}};
  for (const auto& [name, value] : scales) {
    Require(value > 0.0 && std::isfinite(value), o, name, value, "> 0 and finite");
  }
  Require(bone_radius_m <= finger_radius_m, o, "bone_radius_m", bone_radius_m,
          "<= finger_radius_m (the bone lies inside the finger)");
  Require(friction_cone_half_angle_rad > 0.0 && friction_cone_half_angle_rad < M_PI / 2, o,
          "friction_cone_half_angle_rad", friction_cone_half_angle_rad, "in (0, pi/2)");
  Require(std::abs(reference_tilt_rad) < M_PI / 2, o, "reference_tilt_rad", reference_tilt_rad,
          "in (-pi/2, pi/2)");
  for (double a : reference_angles) {
    Require(std::isfinite(a), o, "reference_angles", a, "finite");
  }
  Require(powell.scale.size() == kWristParameterCount, o, "powell.scale.size()",
          static_cast<double>(powell.scale.size()), "6");
  Require(passive.powell.scale.size() == kFreeAnglesPerDigit, o, "passive.powell.scale.size()",
          static_cast<double>(passive.powell.scale.size()), "3");
  ik.Validate();
  passive.Validate();
}

glm::dquat ReferenceOrientation(const WristOptions& options) {
  const double c = std::cos(options.reference_tilt_rad);
  const double s = std::sin(options.reference_tilt_rad);
  const glm::dmat3 rotation(glm::dvec3(0.0, s, c), glm::dvec3(1.0, 0.0, 0.0),
                            glm::dvec3(0.0, c, -s));
  return glm::normalize(glm::quat_cast(rotation));
}

double FingerStopX(const ViolinModel& violin, double hand_position_x_m, int finger) {
  if (finger < 0 || finger >= kFingerCount) {
    throw std::out_of_range("finger must be 0 (index) .. 3 (little), got " +
                            std::to_string(finger));
  }
  const double index_semitones = SemitonesAt(violin, hand_position_x_m);
  return StopDistance(violin, index_semitones + kFingerSemitoneOffset[finger]);
}

WristState ReferenceWrist(const HandModel& hand, const ViolinModel& violin,
                          const WristOptions& options, double hand_position_x_m) {
  if (!std::isfinite(hand_position_x_m) || hand_position_x_m < 0.0 ||
      hand_position_x_m >= violin.fingerboard_length_m) {
    throw std::invalid_argument("hand_position_x_m must lie on the fingerboard, in [0, " +
                                std::to_string(violin.fingerboard_length_m) + ") m, got " +
                                std::to_string(hand_position_x_m));
  }
  const DigitModel& middle = hand.digits[kMiddle];
  const glm::dvec3 pad_in_hand =
      middle.base_position +
      middle.base_orientation * DigitPadInBase(middle, options.reference_angles);
  // Midway between the D and A strings (y = 0), pressed onto the fingerboard's crown.
  const double x = FingerStopX(violin, hand_position_x_m, kMiddle);
  const double pressed_height =
      0.5 * (violin.string_diameter_m[kStringD] + violin.string_diameter_m[kStringA]);
  const glm::dvec3 target(x, 0.0, FingerboardSurfaceHeight(violin, 0.0) + pressed_height);
  WristState wrist;
  wrist.orientation = ReferenceOrientation(options);
  wrist.position = target - wrist.orientation * pad_in_hand;
  return wrist;
}

WristParameters ToWristParameters(const WristOptions& options, const WristState& wrist) {
  const glm::dvec3 v = RotationVectorFrom(ReferenceOrientation(options), wrist.orientation);
  WristParameters p;
  p << wrist.position.x, wrist.position.y, wrist.position.z, v.x, v.y, v.z;
  return p;
}

namespace {

// The wrist of parameters p about the reference orientation R0 (kept by the solver, which
// would otherwise work it out again at every evaluation of G).
WristState WristFrom(const glm::dquat& reference, const WristParameters& p) {
  WristState wrist;
  wrist.position = glm::dvec3(p[0], p[1], p[2]);
  wrist.orientation = OrientationFrom(reference, glm::dvec3(p[3], p[4], p[5]));
  return wrist;
}

}  // namespace

WristState FromWristParameters(const WristOptions& options, const WristParameters& p) {
  return WristFrom(ReferenceOrientation(options), p);
}

// ---- G's parts, measured on pose_ and data_ of the solver ----

double FrameSolver::StringClearance(const glm::dvec3& centre, double radius, int string) const {
  const StringLine& s = strings_[string];
  const double t = std::clamp(glm::dot(centre - s.origin, s.direction), 0.0, s.length);
  return glm::length(centre - (s.origin + t * s.direction)) - s.radius - radius;
}

double FrameSolver::InstrumentClearance(const glm::dvec3& centre, double radius) const {
  double distance = SignedDistanceToInstrument(violin_, centre) - radius;
  for (int s = 0; s < kStringCount; ++s) {
    distance = std::min(distance, StringClearance(centre, radius, s));
  }
  return distance;
}

namespace {

// What the early-outs of G's collision terms keep beyond their lower bounds: a nanometre, far
// above the rounding of the distances they stand for (about 1e-17 m at these sizes), so that
// a skipped term is one whose shortfall would have come out exactly 0.
constexpr double kBoundMargin_m = 1e-9;

// The axis-aligned box of a segment (violin frame, metres).
struct SegmentBox {
  glm::dvec3 low, high;
};

SegmentBox BoxOf(const glm::dvec3& p0, const glm::dvec3& p1) {
  return {glm::min(p0, p1), glm::max(p0, p1)};
}

// Squared distance between two segments' boxes: at most the squared distance between the
// segments.
double BoxGapSquared(const SegmentBox& a, const SegmentBox& b) {
  const glm::dvec3 gap = glm::max(glm::dvec3(0.0), glm::max(b.low - a.high, a.low - b.high));
  return glm::dot(gap, gap);
}

}  // namespace

FrameSolver::ClearanceTest FrameSolver::MakeClearanceTest(double radius, double clearance) const {
  ClearanceTest test;
  test.radius = radius;
  test.needed = clearance + kBoundMargin_m;
  const double strings_needed = clearance + kBoundMargin_m + radius + thickest_string_radius_;
  test.strings_needed = strings_needed;
  test.strings_needed_squared = strings_needed * strings_needed;
  return test;
}

namespace {

// glm::max's choice between two numbers (the second if the first is less).
double Larger(double a, double b) { return a < b ? b : a; }

}  // namespace

bool FrameSolver::ClearsInstrument(const glm::dvec3& centre, const ClearanceTest& test) const {
  if (instrument_bound_(centre) - test.radius < test.needed) return false;
  // Every string's clearance is at least the centre's height above the strings' plane, or its
  // distance to their box, less the thickest string's radius and the sphere's.
  const double height =
      ((centre.z - strings_plane_slope_ * centre.x) - strings_plane_offset_) * strings_plane_scale_;
  if (height >= test.strings_needed) return true;
  // The centre's distance to the strings' box, as glm::max(0, max(low - c, c - high)) would
  // give it.
  glm::dvec3 gap;
  for (int i = 0; i < 3; ++i) {
    gap[i] = Larger(0.0, Larger(strings_low_[i] - centre[i], centre[i] - strings_high_[i]));
  }
  return glm::dot(gap, gap) >= test.strings_needed_squared;
}

namespace {

glm::dvec3 TipCentre(const HandModel& hand, const HandData& data, int finger) {
  return data.pad_point[finger] - hand.digits[finger].pad_radius_m * data.pad_normal[finger];
}

}  // namespace

double FrameSolver::CollisionViolation(int finger) const {
  return CollisionViolation(finger, TipCentre(hand_, data_, finger));
}

double FrameSolver::CollisionViolation(int finger, const glm::dvec3& tip) const {
  const WristOptions& o = options_;
  double sum = 0.0;
  // Each term counts a shortfall of clearance; one that the bounds show cleared is 0.
  for (int k = 0; k <= 2; ++k) {  // MCP (the knuckle: the palm's edge), PIP and DIP
    const glm::dvec3& joint = data_.joint_world[JointIndex(finger, k)].translation;
    if (ClearsInstrument(joint, joint_test_)) continue;
    const double v = Positive(o.joint_clearance_m - InstrumentClearance(joint, o.finger_radius_m));
    sum += (v / o.joint_clearance_m) * (v / o.joint_clearance_m);
  }
  const double r = hand_.digits[finger].pad_radius_m;
  // A fingertip off the strings keeps clear of them, in flight as at rest: a flight's path
  // runs above the strings, but the pose that puts its pad point there may turn the pad up
  // and the tip's other side into a string.
  if (!targets_.pad_constrained[finger]) {
    if (ClearsInstrument(tip, tip_test_[finger])) return sum;
    const double d = InstrumentClearance(tip, r);
    const double v = Positive(o.tip_clearance_m - d) / o.tip_clearance_m;
    sum += v * v;
  } else if (targets_.pad_constrained[finger]) {
    // A pressing pad must not touch (mute) a string that sounds open beside its own.
    for (int s = 0; s < kStringCount; ++s) {
      if (!targets_.open_string_sounding[s] || s == targets_.string[finger]) continue;
      const double d = StringClearance(tip, r, s);
      const double v = Positive(o.tip_clearance_m - d) / o.tip_clearance_m;
      sum += v * v;
    }
  }
  return sum;
}

namespace {

// A finger's chain as the finger-finger contact reads it (violin frame, metres): its MCP, PIP
// and DIP joints and its tip's centre, the box of each segment between them and the box of
// the whole chain.
struct FingerChain {
  std::array<glm::dvec3, 4> points;
  std::array<SegmentBox, 3> boxes;
  SegmentBox whole;
};

void BuildChain(const HandModel& hand, const HandData& data, int finger, FingerChain& chain) {
  for (int k = 0; k < 3; ++k) {
    chain.points[k] = data.joint_world[JointIndex(finger, k)].translation;
  }
  chain.points[3] = TipCentre(hand, data, finger);
  for (int i = 0; i < 3; ++i) chain.boxes[i] = BoxOf(chain.points[i], chain.points[i + 1]);
  chain.whole = {glm::min(chain.boxes[0].low, glm::min(chain.boxes[1].low, chain.boxes[2].low)),
                 glm::max(chain.boxes[0].high, glm::max(chain.boxes[1].high, chain.boxes[2].high))};
}

// The crossing term of two neighbouring fingers from their tips' centres and the hand's +Y
// (index toward little finger) in the violin frame.
double Crossing(const glm::dvec3& tip_a, const glm::dvec3& tip_b, const glm::dvec3& across,
                double scale) {
  const double v = Positive(glm::dot(tip_a - tip_b, across)) / scale;
  return v * v;
}

// Sum over the segment pairs of two chains of (shortfall of their distance below `contact` /
// finger_radius)^2.
double ContactViolation(const FingerChain& a, const FingerChain& b, double contact,
                        double finger_radius) {
  // Two chains, or two segments, whose boxes lie farther apart than the contact distance add
  // exactly 0.
  const double apart = (contact + kBoundMargin_m) * (contact + kBoundMargin_m);
  if (contact > 0.0 && BoxGapSquared(a.whole, b.whole) >= apart) return 0.0;
  double sum = 0.0;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      if (contact > 0.0 && BoxGapSquared(a.boxes[i], b.boxes[j]) >= apart) continue;
      const double d =
          internal::SegmentDistance(a.points[i], a.points[i + 1], b.points[j], b.points[j + 1]);
      const double v = Positive(contact - d) / finger_radius;
      sum += v * v;
    }
  }
  return sum;
}

}  // namespace

double FrameSolver::FingerFingerViolation(int a, int b, double contact) const {
  FingerChain chain_a, chain_b;
  BuildChain(hand_, data_, a, chain_a);
  BuildChain(hand_, data_, b, chain_b);
  return ContactViolation(chain_a, chain_b, contact, options_.finger_radius_m);
}

double FrameSolver::CrossingViolation(int a, int b) const {
  return Crossing(TipCentre(hand_, data_, a), TipCentre(hand_, data_, b),
                  data_.joint_world[0].rotation[1], options_.crossing_scale_m);
}

double FrameSolver::LimitViolation(int finger) const {
  const DigitModel& digit = hand_.digits[finger];
  const JointRange* ranges[3] = {&digit.flexion1, &digit.abduction1, &digit.flexion2};
  const double m = options_.joint_limit_margin_rad;
  double sum = 0.0;
  for (int k = 0; k < 3; ++k) {
    const double a = pose_.angles[finger][k];
    const double low = Positive(m - (a - ranges[k]->min_rad)) / m;
    const double high = Positive(m - (ranges[k]->max_rad - a)) / m;
    sum += low * low + high * high;
  }
  return sum;
}

double FrameSolver::SpreadViolation(int a, int b) const {
  // Positive abduction turns a finger toward the little finger, so b - a is the spread.
  const double spread = pose_.angles[b][1] - pose_.angles[a][1];
  const double v = Positive(spread - hand_.max_spread_rad[a]) / options_.joint_limit_margin_rad;
  return v * v;
}

double FrameSolver::FrictionViolation(int finger) const {
  const double c = std::clamp(-glm::dot(data_.pad_normal[finger], target_normal_[finger]), -1.0, 1.0);
  // Well inside the cone (c above its cosine by far more than acos's rounding) the excess
  // angle is negative and the term exactly 0.
  if (c > inside_cone_cosine_) return 0.0;
  const double v = Positive(std::acos(c) - options_.friction_cone_half_angle_rad) /
                   options_.friction_scale_rad;
  return v * v;
}

void FrameSolver::Terms(const WristState& wrist, std::array<double, kGTermCount>& terms) const {
  const WristOptions& o = options_;
  terms.fill(0.0);

  const glm::dvec3 shift = wrist.position - previous_.wrist.position;
  const double along = shift.x / o.shift_along_scale_m;
  const double across = std::sqrt(shift.y * shift.y + shift.z * shift.z) / o.shift_across_scale_m;
  const double turn = glm::length(RotationVectorFrom(previous_.wrist.orientation,
                                                     wrist.orientation)) /
                      o.shift_rotation_scale_rad;
  terms[kGWristShift] = o.weight_wrist_shift * (along * along + across * across + turn * turn);

  const double rest_position =
      glm::length(wrist.position - reference_.position) / o.rest_position_scale_m;
  const double rest_turn =
      glm::length(RotationVectorFrom(reference_.orientation, wrist.orientation)) /
      o.rest_rotation_scale_rad;
  terms[kGWristRest] =
      o.weight_wrist_rest * (rest_position * rest_position + rest_turn * rest_turn);

  double crossing = 0.0, friction = 0.0, collision = 0.0, limits = 0.0, spread = 0.0;
  double residual = 0.0;
  // Each finger's chain once, for the contacts with both its neighbours, the crossings and
  // its tip's clearance.
  std::array<FingerChain, kFingerCount> chains;
  for (int f = 0; f < kFingerCount; ++f) BuildChain(hand_, data_, f, chains[f]);
  const glm::dvec3& hand_across = data_.joint_world[0].rotation[1];
  for (int f = 0; f < kFingerCount; ++f) {
    if (f + 1 < kFingerCount) {
      crossing += Crossing(chains[f].points[3], chains[f + 1].points[3], hand_across,
                           o.crossing_scale_m);
      collision +=
          ContactViolation(chains[f], chains[f + 1], 2.0 * o.finger_radius_m, o.finger_radius_m);
      spread += SpreadViolation(f, f + 1);
    }
    collision += CollisionViolation(f, chains[f].points[3]);
    if (targets_.pad_constrained[f]) friction += FrictionViolation(f);
    if (IsActive(targets_.state[f])) {
      // A passive finger's comfort is its spring's rest pose, fixed during the wrist solve.
      limits += LimitViolation(f);
      const double r = residual_m_[f] / o.ik_residual_scale_m;
      residual += (targets_.pad_constrained[f] ? 1.0 : o.flight_residual_ratio) * r * r;
    }
  }
  terms[kGFingerCrossing] = o.weight_finger_crossing * crossing;
  terms[kGFrictionCone] = o.weight_friction_cone * friction;
  terms[kGCollision] = o.weight_collision * collision;
  terms[kGJointLimits] = o.weight_joint_limits * limits + o.weight_spread * spread;
  terms[kGIkResidual] = o.weight_ik_residual * residual;
}

void FrameSolver::SetIkStart(int finger, const std::array<double, 3>& free_angles) {
  static_assert(kChainAngles == internal::kChainAngleCount);
  const DigitModel& digit = hand_.digits[finger];
  ik_start_[finger] = PrepareIkStart(digit, free_angles);
  ChainTrig& start = start_chain_[finger];
  start.angles = CoupledAngles(digit, ik_start_[finger].free_angles);
  const auto& q = start.angles;
  double angles[kChainAngles];
  internal::ChainAngles(digit, q[0], q[1], q[2], q[3], angles);
  internal::SinCosMany(kChainAngles, angles, start.cosines.data(), start.sines.data());
}

void FrameSolver::PoseFingers(const WristState& wrist) {
  pose_.wrist = wrist;
  const glm::dquat hand_from_violin = glm::inverse(wrist.orientation);
  for (int f = 0; f < kFingerCount; ++f) {
    if (!IsActive(targets_.state[f])) {
      pose_.angles[f] = CoupledAngles(hand_.digits[f], passive_[f]);
      continue;
    }
    // SolveFingerIk from the frame's prepared start (the options were validated with the
    // solver's).
    std::array<double, 3> angles;
    ChainTrig& solved = solved_chain_[f];
    const DigitModel& digit = hand_.digits[f];
    const glm::dvec3 target = internal::TargetInDigitBase(
        hand_from_violin, wrist.position, base_from_hand_[f], digit.base_position,
        targets_.target[f]);
    ik_summary_[f] = internal::SolveDigitIkInBase(digit, target, options_.ik, ik_start_[f], angles,
                                                  solved.cosines.data(), solved.sines.data());
    residual_m_[f] = ik_summary_[f].residual_m;
    pose_.angles[f] = CoupledAngles(hand_.digits[f], angles);
    if (ik_summary_[f].iterations > 0) {
      solved.angles = pose_.angles[f];
    } else {
      solved = start_chain_[f];
    }
  }
}

void FrameSolver::PoseForG() {
  // The fingers whose angles changed, their cosines and sines in one vectorised call, but
  // an active finger's from its IK, which worked them out for the same angles: SinCosMany's
  // values do not depend on the other angles of its call while every angle of the call lies
  // in its reduced range (beyond it the whole call goes to libm, so that the IK's values
  // stand in for this call's only where the rest of it is in range).
  constexpr int kAngles = internal::kChainAngleCount;
  double angles[kFingerCount * kAngles], cosines[kFingerCount * kAngles],
      sines[kFingerCount * kAngles];
  int changed[kFingerCount], n = 0, m = 0;
  const double* finger_cosines[kFingerCount];
  const double* finger_sines[kFingerCount];
  bool in_range = true;
  for (int f = 0; f < kFingerCount; ++f) {
    FingerInHand& in_hand = in_hand_[f];
    const auto& q = pose_.angles[f];
    if (in_hand.posed && in_hand.angles == q) continue;
    in_hand.posed = true;
    in_hand.angles = q;
    changed[n++] = f;
    double* a = angles + m * kAngles;
    internal::ChainAngles(hand_.digits[f], q[0], q[1], q[2], q[3], a);
    for (int k = 0; k < kAngles; ++k) in_range &= std::abs(a[k]) <= internal::kSinCosReducedLimit;
    const ChainTrig& solved = solved_chain_[f];
    if (IsActive(targets_.state[f]) && solved.angles == q) {
      finger_cosines[f] = solved.cosines.data();
      finger_sines[f] = solved.sines.data();
    } else {
      finger_cosines[f] = cosines + m * kAngles;
      finger_sines[f] = sines + m * kAngles;
      ++m;
    }
  }
  if (!in_range) {  // every changed finger's in one call, as the forward kinematics would
    m = n;
    for (int i = 0; i < n; ++i) {
      const int f = changed[i];
      const auto& q = pose_.angles[f];
      internal::ChainAngles(hand_.digits[f], q[0], q[1], q[2], q[3], angles + i * kAngles);
      finger_cosines[f] = cosines + i * kAngles;
      finger_sines[f] = sines + i * kAngles;
    }
  }
  internal::SinCosMany(m * kAngles, angles, cosines, sines);
  for (int i = 0; i < n; ++i) {
    const DigitModel& digit = hand_.digits[changed[i]];
    FingerInHand& in_hand = in_hand_[changed[i]];
    internal::PlanarDigit<double> c;
    internal::EvaluatePlanarDigit(digit, finger_cosines[changed[i]], finger_sines[changed[i]], c);
    // The digit's plane in the hand frame: the abducted base +X and the base's +Z.
    const glm::dmat3& base = base_rotation_[changed[i]];
    const glm::dvec3 along = c.cos_abduction * base[0] + c.sin_abduction * base[1];
    const glm::dvec3& dorsal = base[2];
    in_hand.points[0] = digit.base_position;
    for (int k = 1; k < 3; ++k) {
      in_hand.points[k] = digit.base_position + c.u[k - 1] * along + c.w[k - 1] * dorsal;
    }
    in_hand.points[3] = digit.base_position + c.pad_u * along + c.pad_w * dorsal;
    in_hand.pad_normal = c.normal_u * along + c.normal_w * dorsal;
  }
  const glm::dmat3 rotation = glm::mat3_cast(pose_.wrist.orientation);
  data_.joint_world[0] = {rotation, pose_.wrist.position};
  for (int f = 0; f < kFingerCount; ++f) {
    const FingerInHand& in_hand = in_hand_[f];
    for (int k = 0; k < kJointsPerDigit; ++k) {
      data_.joint_world[JointIndex(f, k)].translation =
          pose_.wrist.position + rotation * in_hand.points[k];
    }
    data_.pad_point[f] = data_.joint_world[JointIndex(f, 3)].translation;
    data_.pad_normal[f] = rotation * in_hand.pad_normal;
  }
}

double FrameSolver::EvaluateG(const WristParameters& p, std::array<double, kGTermCount>* terms) {
  ++evaluations_;
  std::array<double, kGTermCount> local;
  std::array<double, kGTermCount>& out = terms ? *terms : local;
  const WristState wrist = WristFrom(reference_orientation_, p);
  PoseFingers(wrist);
  PoseForG();
  Terms(wrist, out);
  double g = 0.0;
  for (double t : out) g += t;
  return g;
}

}  // namespace violinhand
