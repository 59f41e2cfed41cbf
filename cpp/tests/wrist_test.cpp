#include "violinhand/motion/wrist.hpp"

#include <algorithm>
#include <cmath>
#include <random>

#include <ceres/gradient_problem.h>
#include <ceres/gradient_problem_solver.h>
#include <ceres/numeric_diff_first_order_function.h>
#include <gtest/gtest.h>

#include "violinhand/motion/wrist_networks.hpp"
#include "wrist_geometry.hpp"
#include "wrist_test_support.hpp"

namespace violinhand {
namespace {

constexpr double kDt60 = 1.0 / 60.0;
// Semitones of fingers 1-4 in first position: whole, whole, half step above the index's 2.
constexpr int kFirstPosition[kFingerCount] = {2, 4, 5, 7};

glm::dvec3 TipCentre(const HandModel& hand, const HandData& data, int f) {
  return data.pad_point[f] - hand.digits[f].pad_radius_m * data.pad_normal[f];
}

// Distance from a point to the centre line of a string, by sampling the line densely.
double DistanceToStringLine(const ViolinModel& violin, int s, const glm::dvec3& p) {
  double best = 1e9;
  for (int i = 0; i <= 4000; ++i) {
    const double x = violin.string_length_m * i / 4000.0;
    best = std::min(best, glm::distance(p, StringPoint(violin, s, x)));
  }
  return best;
}

// Checks a solved frame against the physical requirements, by forward kinematics of its pose.
void ExpectPhysical(const Fixture& fx, const FrameTargets& t, const FrameSolution& sol) {
  HandData data;
  ForwardKinematics(fx.hand, sol.pose, data);
  EXPECT_TRUE(sol.feasible) << "infeasible finger " << sol.infeasible_finger;
  for (int f = 0; f < kFingerCount; ++f) {
    const DigitModel& d = fx.hand.digits[f];
    const auto& a = sol.pose.angles[f];
    EXPECT_TRUE(WithinLimits(d, {a[0], a[1], a[2]}, 1e-12)) << "finger " << f;
    EXPECT_NEAR(a[3], d.flexion3_ratio * a[2], 1e-15);
    if (t.pad_constrained[f]) {
      EXPECT_LE(glm::distance(data.pad_point[f], t.target[f]), 0.0005) << "finger " << f;
    } else {
      const glm::dvec3 c = TipCentre(fx.hand, data, f);
      EXPECT_GE(SignedDistanceToInstrument(fx.violin, c), d.pad_radius_m - 1e-4) << "finger " << f;
      for (int s = 0; s < kStringCount; ++s) {
        EXPECT_GE(DistanceToStringLine(fx.violin, s, c),
                  d.pad_radius_m + 0.5 * fx.violin.string_diameter_m[s] - 1e-4)
            << "finger " << f << " string " << s;
      }
    }
  }
}

// Solves `frames` frames of the same targets from the rest pose, as the driver would.
FrameSolution Hold(FrameSolver& solver, const FrameTargets& t, int frames) {
  solver.Reset();
  HandPose pose = solver.RestPose(t.hand_position_x_m);
  FrameSolution sol;
  for (int i = 0; i < frames; ++i) {
    sol = solver.Solve(t, pose, kDt60);
    pose = sol.pose;
  }
  return sol;
}

// `pose` with its ring finger bent until its tip's sphere lies 3 mm inside the fingerboard
// or a string (or as far as it bends); `data` gets its forward kinematics, `depth` the
// sphere's signed clearance from the instrument (negative inside).
HandPose SinkRingTip(const Fixture& fx, const HandPose& pose, HandData& data, double& depth) {
  HandPose bent = pose;
  depth = 0.0;
  for (double flex = 0.0; flex <= 1.9 && depth > -0.003; flex += 0.01) {
    bent.angles[kRing] = CoupledAngles(fx.hand.digits[kRing], {0.3, 0.0, flex});
    ForwardKinematics(fx.hand, bent, data);
    const glm::dvec3 c = TipCentre(fx.hand, data, kRing);
    depth = SignedDistanceToInstrument(fx.violin, c) - fx.hand.digits[kRing].pad_radius_m;
  }
  return bent;
}

TEST(WristGeometry, SegmentDistanceEqualsDenseSampling) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-0.05, 0.05);
  const auto point = [&] { return glm::dvec3(u(rng), u(rng), u(rng)); };
  for (int trial = 0; trial < 200; ++trial) {
    const glm::dvec3 p0 = point(), p1 = trial % 7 == 0 ? p0 : point();
    const glm::dvec3 q0 = point(), q1 = trial % 5 == 0 ? q0 + 0.5 * (p1 - p0) : point();
    double sampled = 1e9;
    constexpr int kSamples = 400;
    for (int i = 0; i <= kSamples; ++i) {
      for (int j = 0; j <= kSamples; ++j) {
        const double s = double(i) / kSamples, t = double(j) / kSamples;
        sampled = std::min(sampled, glm::distance(p0 + s * (p1 - p0), q0 + t * (q1 - q0)));
      }
    }
    const double exact = internal::SegmentDistance(p0, p1, q0, q1);
    EXPECT_LE(exact, sampled + 1e-15);
    EXPECT_NEAR(exact, sampled, 2e-4);  // the sampling's resolution: 0.1 m / 400
  }
}

TEST(Wrist, ReferenceOrientationHasTheDocumentedAxes) {
  Fixture fx;
  const glm::dmat3 r = glm::mat3_cast(ReferenceOrientation(fx.options));
  const double t = fx.options.reference_tilt_rad;
  const glm::dvec3 x(0, std::sin(t), std::cos(t)), y(1, 0, 0), z(0, std::cos(t), -std::sin(t));
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(r[0][i], x[i], 1e-12);
    EXPECT_NEAR(r[1][i], y[i], 1e-12);
    EXPECT_NEAR(r[2][i], z[i], 1e-12);
  }
  // The reference wrist puts the middle finger's pad on the fingerboard's crown at its stop.
  const double hand_x = StopDistance(fx.violin, 2);
  const WristState w = ReferenceWrist(fx.hand, fx.violin, fx.options, hand_x);
  HandPose pose;
  pose.wrist = w;
  pose.angles[kMiddle] = CoupledAngles(fx.hand.digits[kMiddle], fx.options.reference_angles);
  HandData data;
  ForwardKinematics(fx.hand, pose, data);
  EXPECT_NEAR(data.pad_point[kMiddle].x, StopDistance(fx.violin, 3.5), 1e-12);
  EXPECT_NEAR(data.pad_point[kMiddle].y, 0.0, 1e-12);
  // The reference curl presses the pad straight down: its normal along -z within the cone.
  EXPECT_LT(std::acos(-data.pad_normal[kMiddle].z), fx.options.friction_cone_half_angle_rad);
  // The hand is on the E side of the neck, below the fingerboard.
  EXPECT_GT(w.position.y, 0.0);
  EXPECT_LT(w.position.z, 0.0);
  EXPECT_THROW(ReferenceWrist(fx.hand, fx.violin, fx.options, -0.01), std::invalid_argument);
}

TEST(Wrist, ParametersRoundTrip) {
  Fixture fx;
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 100; ++trial) {
    WristParameters p;
    p << 0.05 * u(rng), 0.05 * u(rng), 0.05 * u(rng), u(rng), u(rng), u(rng);
    const WristState w = FromWristParameters(fx.options, p);
    EXPECT_NEAR((ToWristParameters(fx.options, w) - p).norm(), 0.0, 1e-12);
    // orientation = R0 exp(v): the rotation by |v| about v applied in the hand frame.
    const glm::dvec3 v(p[3], p[4], p[5]);
    const glm::dquat expected = ReferenceOrientation(fx.options) *
                                glm::angleAxis(glm::length(v), glm::normalize(v));
    EXPECT_NEAR(std::abs(glm::dot(expected, w.orientation)), 1.0, 1e-12);
  }
}

TEST(Wrist, OptionsAreValidated) {
  Fixture fx;
  WristOptions bad = fx.options;
  bad.weight_wrist_shift = -1.0;
  EXPECT_THROW(FrameSolver(fx.hand, fx.violin, bad), std::invalid_argument);
  bad = fx.options;
  bad.passive.damping_ratio = 0.5;
  EXPECT_THROW(FrameSolver(fx.hand, fx.violin, bad), std::invalid_argument);
  bad = fx.options;
  bad.powell.scale.resize(3);
  EXPECT_THROW(FrameSolver(fx.hand, fx.violin, bad), std::invalid_argument);
  FrameSolver solver(fx.hand, fx.violin, fx.options);
  const FrameTargets t = Stopped(fx.violin, StopDistance(fx.violin, 2), {{1, 2, 4}});
  const HandPose rest = solver.RestPose(t.hand_position_x_m);
  EXPECT_THROW(solver.Solve(t, rest, 0.0), std::invalid_argument);
  FrameTargets no_string = t;
  no_string.string[1] = 7;
  EXPECT_THROW(solver.Solve(no_string, rest, kDt60), std::invalid_argument);
  FrameTargets nan_target = t;
  nan_target.target[1].x = NAN;
  EXPECT_THROW(solver.Solve(nan_target, rest, kDt60), std::invalid_argument);
}

TEST(WristG, MovingTheWristAlongTheFingerboardCosts) {
  Fixture fx;
  FrameSolver solver(fx.hand, fx.violin, fx.options);
  const FrameTargets t = Stopped(fx.violin, StopDistance(fx.violin, 2), {{1, 2, 4}});
  const FrameSolution held = Hold(solver, t, 3);
  solver.BeginFrame(t, held.pose, kDt60);
  const WristParameters p = ToWristParameters(fx.options, held.pose.wrist);
  std::array<double, kGTermCount> at_rest, moved;
  solver.EvaluateG(p, &at_rest);
  EXPECT_NEAR(at_rest[kGWristShift], 0.0, 1e-20);
  for (double dx : {0.001, -0.003, 0.01}) {
    WristParameters q = p;
    q[0] += dx;
    const double g = solver.EvaluateG(q, &moved);
    // The shift term is exactly the documented weight * (dx / scale)^2 ...
    EXPECT_NEAR(moved[kGWristShift],
                fx.options.weight_wrist_shift * std::pow(dx / fx.options.shift_along_scale_m, 2),
                1e-12);
    // ... and G as a whole rises: the held pose was the optimum.
    EXPECT_GT(g, held.g);
  }
}

TEST(WristG, PadNormalOutsideTheFrictionConeCosts) {
  Fixture fx;
  FrameSolver solver(fx.hand, fx.violin, fx.options);
  const FrameTargets t = Stopped(fx.violin, StopDistance(fx.violin, 2), {{1, 1, 4}});
  const FrameSolution held = Hold(solver, t, 2);
  const double half = fx.options.friction_cone_half_angle_rad;
  int outside = 0;
  // Roll the hand about the string's direction: the pad stays on the stop, its normal turns.
  for (double roll : {0.0, 0.2, 0.4, 0.6, -0.4}) {
    WristState w = held.pose.wrist;
    const glm::dvec3 stop = t.target[1];
    const glm::dquat turn = glm::angleAxis(roll, glm::dvec3(1, 0, 0));
    w.position = stop + turn * (w.position - stop);
    w.orientation = turn * w.orientation;
    const FrameSolution sol = solver.SolveWithWrist(t, held.pose, kDt60, w);
    HandData data;
    ForwardKinematics(fx.hand, sol.pose, data);
    ASSERT_LE(glm::distance(data.pad_point[1], stop), 1e-6) << "roll " << roll;
    const double angle =
        std::acos(-glm::dot(data.pad_normal[1], FingerboardNormal(fx.violin, stop.y)));
    const double excess = std::max(0.0, angle - half) / fx.options.friction_scale_rad;
    EXPECT_NEAR(sol.g_terms[kGFrictionCone], fx.options.weight_friction_cone * excess * excess,
                1e-9);
    if (angle > half) {
      ++outside;
      EXPECT_GT(sol.g_terms[kGFrictionCone], 0.0);
    }
  }
  EXPECT_GE(outside, 2);
}

TEST(WristG, PassiveTipInTheFingerboardCosts) {
  Fixture fx;
  FrameSolver solver(fx.hand, fx.violin, fx.options);
  const FrameTargets t = Stopped(fx.violin, StopDistance(fx.violin, 2), {{0, 2, 2}});
  const FrameSolution held = Hold(solver, t, 2);
  // Bend the passive ring finger until its tip sphere sinks into the fingerboard or a string.
  HandData data;
  double depth = 0.0;
  const HandPose bent = SinkRingTip(fx, held.pose, data, depth);
  ASSERT_LE(depth, -0.003);
  // A tiny step keeps the spring where it starts: G sees the bent finger.
  solver.BeginFrame(t, bent, 1e-9);
  std::array<double, kGTermCount> terms;
  solver.EvaluateG(ToWristParameters(fx.options, bent.wrist), &terms);
  const double v = (fx.options.tip_clearance_m - depth) / fx.options.tip_clearance_m;
  EXPECT_GE(terms[kGCollision], fx.options.weight_collision * v * v * (1 - 1e-6));
  solver.BeginFrame(t, held.pose, 1e-9);
  solver.EvaluateG(ToWristParameters(fx.options, held.pose.wrist), &terms);
  EXPECT_LT(terms[kGCollision], 1e-3 * fx.options.weight_collision * v * v);
  // The solve lifts the finger out of the wood.
  const FrameSolution sol = solver.Solve(t, bent, kDt60);
  EXPECT_GE(sol.passive_optimised, 1);
  ExpectPhysical(fx, t, sol);
}

TEST(WristG, AFlyingTipInTheFingerboardCostsAndYields) {
  // The ring finger in flight to a point on its path that its pose reaches only with its
  // tip's sphere sunk into the fingerboard or a string (its pad point above them): G counts
  // it as it counts a passive tip, and the solve moves the finger off its path, clear.
  Fixture fx;
  FrameSolver solver(fx.hand, fx.violin, fx.options);
  FrameTargets t = Stopped(fx.violin, StopDistance(fx.violin, 2), {{0, 2, 2}});
  const FrameSolution held = Hold(solver, t, 2);
  HandData data;
  double depth = 0.0;
  const HandPose bent = SinkRingTip(fx, held.pose, data, depth);
  ASSERT_LE(depth, -0.003);
  t.state[kRing] = FingerState::kPreFly;
  t.string[kRing] = kStringA;
  t.target[kRing] = data.pad_point[kRing];
  solver.BeginFrame(t, bent, kDt60);
  std::array<double, kGTermCount> terms;
  solver.EvaluateG(ToWristParameters(fx.options, bent.wrist), &terms);
  const double v = (fx.options.tip_clearance_m - depth) / fx.options.tip_clearance_m;
  EXPECT_GE(terms[kGCollision], fx.options.weight_collision * v * v * (1 - 1e-3));
  const FrameSolution sol = solver.Solve(t, bent, kDt60);
  EXPECT_GE(sol.passive_optimised, 1);
  ExpectPhysical(fx, t, sol);
}

TEST(FrameSolver, OneFingerInFirstPositionOnEachString) {
  Fixture fx;
  FrameSolver solver(fx.hand, fx.violin, fx.options);
  const double hand_x = StopDistance(fx.violin, 2);
  for (int f = 0; f < kFingerCount; ++f) {
    for (int s = 0; s < kStringCount; ++s) {
      SCOPED_TRACE(testing::Message() << "finger " << f << " string " << s);
      const FrameTargets t = Stopped(fx.violin, hand_x, {{f, s, kFirstPosition[f]}});
      const FrameSolution sol = Hold(solver, t, 3);
      ExpectPhysical(fx, t, sol);
      EXPECT_EQ(sol.wrist_summary.status, PowellStatus::kConverged);
    }
  }
}

TEST(FrameSolver, TwoFingersAndFourthPosition) {
  Fixture fx;
  FrameSolver solver(fx.hand, fx.violin, fx.options);
  const double first = StopDistance(fx.violin, 2), fourth = StopDistance(fx.violin, 9);
  const FrameTargets frames[] = {
      Stopped(fx.violin, first, {{0, 2, 2}, {2, 2, 5}}),  // index and ring on A (kept down)
      Stopped(fx.violin, first, {{0, 1, 2}, {2, 2, 5}}),  // index on D, ring on A
      Stopped(fx.violin, first, {{0, 2, 2}, {1, 2, 4}}),  // index and middle on A
      Stopped(fx.violin, first, {{0, 3, 2}, {1, 2, 4}}),  // index on E, middle on A
      Stopped(fx.violin, first, {{1, 1, 4}, {3, 0, 7}}),  // middle on D, little on G
      Stopped(fx.violin, fourth, {{0, 2, 9}}),            // fourth position, index on A
      Stopped(fx.violin, fourth, {{1, 1, 11}, {2, 1, 12}}),
  };
  for (const FrameTargets& t : frames) {
    SCOPED_TRACE(testing::Message() << "hand at " << t.hand_position_x_m);
    const FrameSolution sol = Hold(solver, t, 3);
    ExpectPhysical(fx, t, sol);
  }
}

TEST(FrameSolver, PressingPadKeepsOffAStringSoundingOpen) {
  Fixture fx;
  FrameSolver solver(fx.hand, fx.violin, fx.options);
  const double first = StopDistance(fx.violin, 2);
  for (const auto& [finger, string, open] : {std::array<int, 3>{0, kStringD, kStringA},
                                             std::array<int, 3>{1, kStringA, kStringD},
                                             std::array<int, 3>{2, kStringE, kStringA}}) {
    FrameTargets t = Stopped(fx.violin, first, {{finger, string, kFirstPosition[finger]}});
    t.open_string_sounding[open] = true;
    const FrameSolution sol = Hold(solver, t, 3);
    ExpectPhysical(fx, t, sol);
    HandData data;
    ForwardKinematics(fx.hand, sol.pose, data);
    EXPECT_GE(DistanceToStringLine(fx.violin, open, TipCentre(fx.hand, data, finger)),
              fx.hand.digits[finger].pad_radius_m + 0.5 * fx.violin.string_diameter_m[open])
        << "finger " << finger << " mutes string " << open;
  }
}

TEST(FrameSolver, ReportsTheFingerThatCannotReach) {
  Fixture fx;
  FrameSolver solver(fx.hand, fx.violin, fx.options);
  // Index in first position and little finger at the fingerboard's end: 22 cm apart.
  const FrameTargets t = Stopped(fx.violin, StopDistance(fx.violin, 2),
                                 {{0, 1, 2}, {3, 1, HighestSemitone(fx.violin)}});
  const FrameSolution sol = Hold(solver, t, 2);
  EXPECT_FALSE(sol.feasible);
  ASSERT_TRUE(sol.infeasible_finger == 0 || sol.infeasible_finger == 3);
  HandData data;
  ForwardKinematics(fx.hand, sol.pose, data);
  const int f = sol.infeasible_finger;
  EXPECT_GT(glm::distance(data.pad_point[f], t.target[f]), fx.options.feasible_residual_m);
}

// Whether a pose puts a finger into the instrument or presses neighbours together, worked out
// from the forward kinematics alone: joints (spheres of finger_radius_m) and passive pads
// against the instrument's signed distance, neighbouring fingers' bones densely sampled.
bool CollidesBySampling(const Fixture& fx, const FrameTargets& t, const HandPose& pose) {
  HandData data;
  ForwardKinematics(fx.hand, pose, data);
  const double depth = fx.options.feasible_penetration_m;
  std::array<std::vector<glm::dvec3>, kFingerCount> bones;
  for (int f = 0; f < kFingerCount; ++f) {
    for (int k = 0; k <= 2; ++k) {
      const glm::dvec3 joint = data.joint_world[JointIndex(f, k)].translation;
      if (SignedDistanceToInstrument(fx.violin, joint) - fx.options.finger_radius_m < -depth) {
        return true;
      }
    }
    const double r = fx.hand.digits[f].pad_radius_m;
    const glm::dvec3 centre = data.pad_point[f] - r * data.pad_normal[f];
    if (!t.pad_constrained[f] && SignedDistanceToInstrument(fx.violin, centre) - r < -depth) {
      return true;
    }
    const glm::dvec3 ends[4] = {data.joint_world[JointIndex(f, 0)].translation,
                                data.joint_world[JointIndex(f, 1)].translation,
                                data.joint_world[JointIndex(f, 2)].translation, centre};
    for (int b = 0; b < 3; ++b) {
      for (int i = 0; i <= 100; ++i) bones[f].push_back(glm::mix(ends[b], ends[b + 1], i / 100.0));
    }
  }
  for (int f = 0; f + 1 < kFingerCount; ++f) {
    const bool both = t.pad_constrained[f] && t.pad_constrained[f + 1];
    const double contact = both ? 2.0 * fx.options.bone_radius_m
                                : 2.0 * fx.options.finger_radius_m - depth;
    for (const glm::dvec3& a : bones[f]) {
      for (const glm::dvec3& b : bones[f + 1]) {
        if (glm::distance(a, b) < contact - 1e-4) return true;
      }
    }
  }
  return false;
}

TEST(FrameSolver, TheCollisionFlagAgreesWithTheGeometry) {
  Fixture fx;
  FrameSolver solver(fx.hand, fx.violin, fx.options);
  const FrameTargets held = Stopped(fx.violin, StopDistance(fx.violin, 2), {{1, 2, 4}});
  const FrameSolution fine = Hold(solver, held, 2);
  ASSERT_TRUE(fine.feasible);
  EXPECT_FALSE(fine.collision);
  EXPECT_FALSE(CollidesBySampling(fx, held, fine.pose));
  // Index in first position and little finger at the fingerboard's end: stretched so far
  // that fingers end in the instrument or on each other.
  solver.Reset();
  const FrameTargets far = Stopped(fx.violin, StopDistance(fx.violin, 2),
                                   {{0, 1, 2}, {3, 1, HighestSemitone(fx.violin)}});
  const FrameSolution stretched = Hold(solver, far, 2);
  ASSERT_FALSE(stretched.feasible);
  EXPECT_EQ(stretched.collision, CollidesBySampling(fx, far, stretched.pose));
}

TEST(FrameSolver, RescuesAFrameOnceWhileItsTargetsStayTheSame) {
  Fixture fx;
  FrameSolver solver(fx.hand, fx.violin, fx.options);
  FrameTargets t = Stopped(fx.violin, StopDistance(fx.violin, 2),
                           {{0, 1, 2}, {3, 1, HighestSemitone(fx.violin)}});
  solver.Reset();
  const HandPose rest = solver.RestPose(t.hand_position_x_m);
  const FrameSolution first = solver.Solve(t, rest, kDt60);
  ASSERT_FALSE(first.feasible);
  // The next frame asks the same: it is solved without the rescue's thousands of evaluations.
  t.time_s += kDt60;
  const FrameSolution next = solver.Solve(t, first.pose, kDt60);
  EXPECT_FALSE(next.feasible);
  EXPECT_LT(4 * next.evaluations, first.evaluations);
  // A reset solver rescues it again, and so does one that saw other stops in between or
  // skipped a frame.
  solver.Reset();
  EXPECT_GT(solver.Solve(t, first.pose, kDt60).evaluations, 4 * next.evaluations);
  FrameTargets other = t;
  other.time_s += kDt60;
  other.target[3].x -= 0.01;
  solver.Solve(other, first.pose, kDt60);
  t.time_s = other.time_s + kDt60;
  EXPECT_GT(solver.Solve(t, first.pose, kDt60).evaluations, 4 * next.evaluations);
  t.time_s += 2.0 * kDt60;
  EXPECT_GT(solver.Solve(t, first.pose, kDt60).evaluations, 4 * next.evaluations);
}

TEST(FrameSolver, RestoreDropsTheFramesSolvedOnTrial) {
  // Two solvers solve the same frames, one with a trial frame in between that it drops: it
  // then solves the next frame as the other, which saw no trial (the passive fingers' springs
  // and the skipped rescue of a hopeless frame included).
  Fixture fx;
  FrameSolver solver(fx.hand, fx.violin, fx.options), untried(fx.hand, fx.violin, fx.options);
  FrameTargets t = Stopped(fx.violin, StopDistance(fx.violin, 2),
                           {{0, 1, 2}, {3, 1, HighestSemitone(fx.violin)}});
  solver.Reset();
  untried.Reset();
  const HandPose rest = solver.RestPose(t.hand_position_x_m);
  const FrameSolution first = solver.Solve(t, rest, kDt60);
  untried.Solve(t, rest, kDt60);
  ASSERT_FALSE(first.feasible);
  const FrameSolver::Carried carried = solver.carried();
  FrameTargets other = t;
  other.time_s += kDt60;
  other.target[3].x -= 0.01;
  solver.Solve(other, first.pose, kDt60);
  solver.Restore(carried);
  t.time_s += kDt60;
  const FrameSolution next = solver.Solve(t, first.pose, kDt60);
  const FrameSolution expected = untried.Solve(t, first.pose, kDt60);
  EXPECT_LT(4 * next.evaluations, first.evaluations);  // the rescue skipped
  EXPECT_EQ(next.evaluations, expected.evaluations);
  EXPECT_EQ(next.pose.wrist.position, expected.pose.wrist.position);
  EXPECT_EQ(next.pose.wrist.orientation, expected.pose.wrist.orientation);
  for (int d = 0; d < kDigitCount; ++d) EXPECT_EQ(next.pose.angles[d], expected.pose.angles[d]);
}

TEST(FrameSolver, AFailedPolishIsRescuedOnlyWhenAsked) {
  // A stop beyond the little finger's reach: neither the polish nor any search makes the
  // frame feasible; the rescue's twelve searches find a lower G at many more evaluations.
  Fixture fx;
  FrameSolver solver(fx.hand, fx.violin, fx.options);
  const FrameTargets t = Stopped(fx.violin, StopDistance(fx.violin, 2),
                                 {{0, 1, 2}, {3, 1, HighestSemitone(fx.violin)}});
  const HandPose rest = solver.RestPose(t.hand_position_x_m);
  WristRepair repair = NetworkWristOptions::DefaultRepair();
  ASSERT_FALSE(repair.rescue_polished);
  solver.Reset();
  const FrameSolution quick = solver.SolveWithWrist(t, rest, kDt60, rest.wrist, repair);
  repair.rescue_polished = true;
  solver.Reset();
  const FrameSolution searched = solver.SolveWithWrist(t, rest, kDt60, rest.wrist, repair);
  EXPECT_FALSE(quick.feasible);
  EXPECT_FALSE(searched.feasible);
  EXPECT_GT(searched.evaluations, 4 * quick.evaluations);
  EXPECT_LE(searched.g, quick.g);
}

// G as a Ceres first-order function (numeric central differences) of the six parameters.
struct GFunctor {
  FrameSolver* solver;
  bool operator()(const double* p, double* cost) const {
    *cost = solver->EvaluateG(Eigen::Map<const WristParameters>(p));
    return std::isfinite(*cost);
  }
};

TEST(FrameSolver, PowellIsAtLeastAsGoodAsCeresAndMultiStart) {
  Fixture fx;
  // Converged as far as double precision allows on both sides, so that "equal or lower"
  // compares the minimisers, not their stopping rules.
  fx.options.powell.ftol = 1e-12;
  fx.options.powell.xtol = 1e-7;
  fx.options.powell.line_tolerance = 1e-6;
  fx.options.powell.max_iterations = 500;
  fx.options.powell.max_evaluations = 100000;
  FrameSolver solver(fx.hand, fx.violin, fx.options);
  const double first = StopDistance(fx.violin, 2);
  const FrameTargets frames[] = {
      Stopped(fx.violin, first, {{1, 2, 4}}),
      Stopped(fx.violin, first, {{1, 1, 4}, {3, 0, 7}}),
      Stopped(fx.violin, StopDistance(fx.violin, 9), {{0, 0, 9}}),
  };
  std::mt19937_64 rng(11);
  for (const FrameTargets& t : frames) {
    const HandPose rest = solver.RestPose(t.hand_position_x_m);
    solver.Reset();
    solver.BeginFrame(t, rest, kDt60);
    const WristParameters start = ToWristParameters(fx.options, rest.wrist);
    WristParameters ours = start;
    const PowellSummary summary = solver.MinimizeWrist(ours);
    const double g_ours = solver.EvaluateG(ours);
    EXPECT_NEAR(g_ours, summary.final_cost, 1e-12);
    EXPECT_LT(g_ours, summary.initial_cost);

    ceres::GradientProblem problem(
        new ceres::NumericDiffFirstOrderFunction<GFunctor, ceres::CENTRAL, kWristParameterCount>(
            new GFunctor{&solver}));
    ceres::GradientProblemSolver::Options options;
    options.max_num_iterations = 500;
    options.function_tolerance = 1e-14;
    options.gradient_tolerance = 1e-14;
    ceres::GradientProblemSolver::Summary ceres_summary;
    WristParameters theirs = start;
    ceres::Solve(options, problem, theirs.data(), &ceres_summary);
    const double g_ceres = solver.EvaluateG(theirs);
    EXPECT_LE(g_ours, g_ceres + 1e-6 * (1.0 + g_ceres)) << ceres_summary.BriefReport();

    // Dense multi-start: short Powell runs from points scattered around the start.
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    double g_best_multi = 1e300;
    for (int k = 0; k < 20; ++k) {
      WristParameters q = start;
      for (int i = 0; i < 3; ++i) q[i] += 0.01 * u(rng);
      for (int i = 3; i < 6; ++i) q[i] += 0.1 * u(rng);
      solver.MinimizeWrist(q);
      g_best_multi = std::min(g_best_multi, solver.EvaluateG(q));
    }
    EXPECT_LE(g_ours, g_best_multi + 0.05 * (1.0 + g_best_multi));
  }
}

// x'' = -w^2 (x - rest) - 2 zeta w x' by classical Runge-Kutta with tiny steps.
SpringState Rk4(const PassiveFingerOptions& o, double rest, double dt, SpringState s) {
  const double w = 2 * M_PI * o.natural_frequency_hz, z = o.damping_ratio;
  const auto acc = [&](double x, double v) { return -w * w * (x - rest) - 2 * z * w * v; };
  constexpr int kSteps = 20000;
  const double h = dt / kSteps;
  for (int i = 0; i < kSteps; ++i) {
    const double x = s.angle_rad, v = s.velocity_rad_s;
    const double k1x = v, k1v = acc(x, v);
    const double k2x = v + 0.5 * h * k1v, k2v = acc(x + 0.5 * h * k1x, v + 0.5 * h * k1v);
    const double k3x = v + 0.5 * h * k2v, k3v = acc(x + 0.5 * h * k2x, v + 0.5 * h * k2v);
    const double k4x = v + h * k3v, k4v = acc(x + h * k3x, v + h * k3v);
    s.angle_rad += h / 6 * (k1x + 2 * k2x + 2 * k3x + k4x);
    s.velocity_rad_s += h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
  }
  return s;
}

TEST(PassiveFingers, SpringStepEqualsTheOdeSolution) {
  for (double zeta : {1.0, 1.0 + 1e-10, 1.3, 3.0}) {
    PassiveFingerOptions o;
    o.damping_ratio = zeta;
    for (const SpringState start : {SpringState{0.7, 0.0}, SpringState{-0.2, 3.0}}) {
      SpringState exact = start;
      StepSpringDamper(o, 0.25, 1.0 / 24.0, exact);
      const SpringState reference = Rk4(o, 0.25, 1.0 / 24.0, start);
      EXPECT_NEAR(exact.angle_rad, reference.angle_rad, 1e-10) << "zeta " << zeta;
      EXPECT_NEAR(exact.velocity_rad_s, reference.velocity_rad_s, 1e-8) << "zeta " << zeta;
    }
  }
}

TEST(PassiveFingers, SpringSettlesWithoutOvershootAndIsStableAt24Fps) {
  for (double frequency : {4.0, 60.0}) {  // 60 Hz: w dt = 16 at 24 fps, far past explicit limits
    PassiveFingerOptions o;
    o.natural_frequency_hz = frequency;
    SpringState s{1.0, 0.0};
    double previous = 1.0;
    for (int frame = 0; frame < 48; ++frame) {
      StepSpringDamper(o, 0.0, 1.0 / 24.0, s);
      EXPECT_GE(s.angle_rad, -1e-12) << "overshoot at frame " << frame;  // the bound: none
      EXPECT_LE(s.angle_rad, previous + 1e-15);                          // monotone approach
      previous = s.angle_rad;
    }
    EXPECT_LT(s.angle_rad, 1e-6);
  }
}

TEST(PassiveFingers, ReleasedFingerSettlesToItsHoverAt24Fps) {
  Fixture fx;
  FrameSolver solver(fx.hand, fx.violin, fx.options);
  FrameTargets idle;
  idle.hand_position_x_m = StopDistance(fx.violin, 2);
  const HandPose rest = solver.RestPose(idle.hand_position_x_m);
  HandPose pose = rest;
  pose.angles[kMiddle] = CoupledAngles(
      fx.hand.digits[kMiddle], {rest.angles[kMiddle][0] - 0.4, rest.angles[kMiddle][1],
                                rest.angles[kMiddle][2] - 0.4});
  const double start = pose.angles[kMiddle][0] - rest.angles[kMiddle][0];
  solver.Reset();
  double previous = std::abs(start);
  for (int frame = 0; frame < 48; ++frame) {
    const FrameSolution sol = solver.SolveWithWrist(idle, pose, 1.0 / 24.0, rest.wrist);
    pose = sol.pose;
    const double offset = pose.angles[kMiddle][0] - rest.angles[kMiddle][0];
    EXPECT_LE(std::abs(offset), previous + 1e-6) << "frame " << frame;  // IK's resolution
    EXPECT_GE(offset * start, -1e-6) << "overshoot at frame " << frame;
    previous = std::abs(offset);
  }
  EXPECT_LT(previous, 1e-4);
}

}  // namespace
}  // namespace violinhand
