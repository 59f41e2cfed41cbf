// Finger IK against independent references: central finite differences for the Jacobian, the
// forward kinematics for round trips, and Ceres' own bounded trust-region solver for the
// answers and for the closest reachable point of targets out of reach.
#include "violinhand/ik.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include <Eigen/SVD>
#include <ceres/ceres.h>
#include <glm/gtc/quaternion.hpp>
#include <gtest/gtest.h>

#include "digit_chain.hpp"

namespace violinhand {
namespace {

using FreeAngles = std::array<double, 3>;

const JointRange& RangeOf(const DigitModel& digit, int angle) {
  const JointRange* ranges[3] = {&digit.flexion1, &digit.abduction1, &digit.flexion2};
  return *ranges[angle];
}

FreeAngles UniformAngles(const DigitModel& digit, std::mt19937_64& rng) {
  FreeAngles q;
  for (int k = 0; k < 3; ++k) {
    const JointRange& range = RangeOf(digit, k);
    q[k] = std::uniform_real_distribution<double>(range.min_rad, range.max_rad)(rng);
  }
  return q;
}

WristState RandomWrist(std::mt19937_64& rng) {
  std::normal_distribution<double> normal(0.0, 1.0);
  WristState wrist;
  wrist.position = 0.1 * glm::dvec3(normal(rng), normal(rng), normal(rng));
  wrist.orientation = glm::normalize(glm::dquat(normal(rng), normal(rng), normal(rng), normal(rng)));
  return wrist;
}

// The pad residual for Ceres: the same chain, solved by Ceres' own machinery.
struct PadResidual {
  const DigitModel* digit;
  glm::dvec3 target;
  template <typename T>
  bool operator()(const T* q, T* residual) const {
    T pad[3];
    internal::DigitPadPoint(*digit, q[0], q[1], q[2], pad);
    for (int i = 0; i < 3; ++i) residual[i] = pad[i] - T(target[i]);
    return true;
  }
};

// Ceres' Levenberg-Marquardt from `q`, inside the limits, the angles listed in `fixed` held
// where they are; returns the residual norm, the angles in `q`.
double CeresSolve(const DigitModel& digit, const glm::dvec3& target_in_base, FreeAngles& q,
                  const std::vector<int>& fixed = {}) {
  ceres::Problem problem;
  problem.AddResidualBlock(
      new ceres::AutoDiffCostFunction<PadResidual, 3, 3>(new PadResidual{&digit, target_in_base}),
      nullptr, q.data());
  if (fixed.size() == 3) {
    PadResidual residual{&digit, target_in_base};
    double r[3];
    residual(q.data(), r);
    return std::sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
  }
  if (!fixed.empty()) problem.SetManifold(q.data(), new ceres::SubsetManifold(3, fixed));
  for (int k = 0; k < 3; ++k) {
    problem.SetParameterLowerBound(q.data(), k, RangeOf(digit, k).min_rad);
    problem.SetParameterUpperBound(q.data(), k, RangeOf(digit, k).max_rad);
  }
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_QR;
  options.max_num_iterations = 500;
  options.function_tolerance = 1e-20;
  options.gradient_tolerance = 1e-20;
  options.parameter_tolerance = 1e-16;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  return std::sqrt(2.0 * summary.final_cost);
}

// The distance from the target to the closest point of the digit's reachable set. The
// closest pose lies in the relative interior of one face of the box of limits (the interior,
// a side, an edge or a corner), where it is an unconstrained minimum of the angles free on
// that face; Ceres solves every face from a grid of starts, and the smallest residual wins.
double CeresClosestDistance(const DigitModel& digit, const glm::dvec3& target_in_base) {
  double best = INFINITY;
  for (int face = 0; face < 27; ++face) {
    int where[3];  // 0 free, 1 at the lower limit, 2 at the upper limit
    std::vector<int> fixed;
    for (int k = 0, code = face; k < 3; ++k, code /= 3) {
      where[k] = code % 3;
      if (where[k] != 0) fixed.push_back(k);
    }
    const int starts = fixed.size() == 3 ? 1 : (fixed.size() == 2 ? 3 : (fixed.size() == 1 ? 9 : 27));
    for (int s = 0; s < starts; ++s) {
      FreeAngles q;
      for (int k = 0, code = s; k < 3; ++k) {
        const JointRange& range = RangeOf(digit, k);
        if (where[k] == 0) {
          q[k] = range.min_rad + (code % 3 + 0.5) / 3.0 * (range.max_rad - range.min_rad);
          code /= 3;
        } else {
          q[k] = where[k] == 1 ? range.min_rad : range.max_rad;
        }
      }
      best = std::min(best, CeresSolve(digit, target_in_base, q, fixed));
    }
  }
  return best;
}

// The closed-form Jacobian against central differences of the pad point, and against Ceres'
// automatic differentiation of the same chain, which is exact to rounding: those two agree far
// below the central differences' truncation.
TEST(Ik, JacobianMatchesCentralDifferencesAndAutomaticDifferentiation) {
  using Jet = ceres::Jet<double, 3>;
  const HandModel hand = HandModel::Adult();
  std::mt19937_64 rng(1);
  constexpr double kStep = 1e-6;  // rad: truncation ~ step^2, round-off ~ 1e-16 / step
  for (int d = 0; d < kDigitCount; ++d) {
    const DigitModel& digit = hand.digits[d];
    for (int trial = 0; trial < 200; ++trial) {
      const FreeAngles q = UniformAngles(digit, rng);
      glm::dvec3 pad;
      glm::dmat3 jacobian;
      DigitPadJacobian(digit, q, pad, jacobian);
      EXPECT_NEAR(glm::distance(pad, DigitPadInBase(digit, q)), 0.0, 1e-15);
      double error = 0.0, norm = 0.0;
      for (int k = 0; k < 3; ++k) {
        FreeAngles plus = q, minus = q;
        plus[k] += kStep;
        minus[k] -= kStep;
        const glm::dvec3 column =
            (DigitPadInBase(digit, plus) - DigitPadInBase(digit, minus)) / (2.0 * kStep);
        error += glm::dot(jacobian[k] - column, jacobian[k] - column);
        norm += glm::dot(column, column);
      }
      EXPECT_LT(std::sqrt(error / norm), 1e-6) << digit.name << " trial " << trial;
      Jet jet_pad[3];
      internal::DigitPadPoint(digit, Jet(q[0], 0), Jet(q[1], 1), Jet(q[2], 2), jet_pad);
      for (int i = 0; i < 3; ++i) {
        EXPECT_NEAR(pad[i], jet_pad[i].a, 1e-16) << digit.name << " trial " << trial;
        for (int k = 0; k < 3; ++k) {
          EXPECT_NEAR(jacobian[k][i], jet_pad[i].v[k], 1e-15) << digit.name << " trial " << trial;
        }
      }
    }
  }
}

HandPose PoseWith(const HandModel& hand, const WristState& wrist, int digit,
                  const FreeAngles& free_angles) {
  HandPose pose;
  pose.wrist = wrist;
  for (int d = 0; d < kDigitCount; ++d) {
    pose.angles[d] = CoupledAngles(hand.digits[d], RelaxedAngles(hand.digits[d]));
  }
  pose.angles[digit] = CoupledAngles(hand.digits[digit], free_angles);
  return pose;
}

struct RoundTripCase {
  WristState wrist;
  int digit;
  FreeAngles start;
  glm::dvec3 target;  // violin frame
};

// Random poses inside the limits, every digit in turn, through the whole hand's forward
// kinematics; each comes with another random start inside the limits.
std::vector<RoundTripCase> RoundTripCases(const HandModel& hand, int count) {
  std::mt19937_64 rng(2);
  std::vector<RoundTripCase> cases;
  HandData data;
  for (int n = 0; n < count; ++n) {
    RoundTripCase c;
    c.wrist = RandomWrist(rng);
    c.digit = n % kDigitCount;
    const FreeAngles truth = UniformAngles(hand.digits[c.digit], rng);
    c.start = UniformAngles(hand.digits[c.digit], rng);
    ForwardKinematics(hand, PoseWith(hand, c.wrist, c.digit, truth), data);
    c.target = data.pad_point[c.digit];
    cases.push_back(c);
  }
  return cases;
}

constexpr int kRoundTrips = 10000;
constexpr double kMicrometre = 1e-6;

TEST(Ik, RoundTripThroughForwardKinematics) {
  const HandModel hand = HandModel::Adult();
  const IkOptions options;
  for (const bool relaxed_start : {false, true}) {
    int converged = 0;
    HandData data;
    for (const RoundTripCase& c : RoundTripCases(hand, kRoundTrips)) {
      const DigitModel& digit = hand.digits[c.digit];
      FreeAngles q = relaxed_start ? RelaxedAngles(digit) : c.start;
      const IkSummary summary = SolveFingerIk(hand, c.wrist, c.digit, c.target, options, q);
      ASSERT_TRUE(WithinLimits(digit, q)) << "the solution left the limits";
      // The reported residual is the forward kinematics' distance from the target.
      ForwardKinematics(hand, PoseWith(hand, c.wrist, c.digit, q), data);
      EXPECT_NEAR(glm::distance(data.pad_point[c.digit], c.target), summary.residual_m, 1e-12);
      if (summary.status == IkStatus::kConverged && summary.residual_m <= kMicrometre) ++converged;
    }
    EXPECT_GE(converged, kRoundTrips * 999 / 1000) << (relaxed_start ? "relaxed" : "random") << " start";
  }
}

TEST(Ik, AgreesWithCeresOnTheSameTargets) {
  const HandModel hand = HandModel::Adult();
  int well_conditioned = 0;
  for (const RoundTripCase& c : RoundTripCases(hand, kRoundTrips)) {
    const DigitModel& digit = hand.digits[c.digit];
    const glm::dvec3 target = TargetInDigitBase(hand, c.wrist, c.digit, c.target);
    FreeAngles ours = c.start, theirs = c.start;
    const IkSummary summary = SolveDigitIkInBase(digit, target, IkOptions(), ours);
    const double ceres_residual = CeresSolve(digit, target, theirs);
    ASSERT_EQ(summary.status, IkStatus::kConverged);
    ASSERT_LE(ceres_residual, kMicrometre);
    EXPECT_NEAR(summary.residual_m, ceres_residual, IkOptions().tolerance_m);
    // Two exact solutions differ by at most (|r1| + |r2|) / sigma_min(J) to first order; a
    // well-conditioned Jacobian makes the solution locally unique, and the angles must agree.
    glm::dvec3 pad;
    glm::dmat3 jacobian;
    DigitPadJacobian(digit, ours, pad, jacobian);
    Eigen::Matrix3d j;
    for (int row = 0; row < 3; ++row)
      for (int col = 0; col < 3; ++col) j(row, col) = jacobian[col][row];
    const double sigma_min = Eigen::JacobiSVD<Eigen::Matrix3d>(j).singularValues()[2];
    if (sigma_min < 1e-3) continue;  // metres per radian: a nearly straight or folded digit
    ++well_conditioned;
    double difference = 0.0;
    for (int k = 0; k < 3; ++k) difference = std::max(difference, std::abs(ours[k] - theirs[k]));
    EXPECT_LE(difference, 2.0 * (summary.residual_m + ceres_residual) / sigma_min + 1e-12);
  }
  EXPECT_GE(well_conditioned, kRoundTrips * 9 / 10);
}

TEST(Ik, UnreachableTargetsEndAtTheClosestPoseInsideTheLimits) {
  const HandModel hand = HandModel::Adult();
  std::mt19937_64 rng(5);
  std::normal_distribution<double> normal(0.0, 1.0);
  int checked = 0;
  for (int n = 0; n < 200; ++n) {
    const DigitModel& digit = hand.digits[n % kDigitCount];
    const double reach = digit.segment_length_m[0] + digit.segment_length_m[1] +
                         digit.segment_length_m[2] + digit.pad_radius_m;
    // Half beyond the longest reach, half inside it but behind the limits (a target that
    // needs the finger bent backwards or sideways too far).
    const double scale = std::uniform_real_distribution<double>(n % 2 ? 1.05 : 0.2, n % 2 ? 2.0 : 1.0)(rng);
    const glm::dvec3 target =
        scale * reach * glm::normalize(glm::dvec3(normal(rng), normal(rng), normal(rng)));
    const double closest = CeresClosestDistance(digit, target);
    if (closest < 1e-4) continue;  // reachable after all
    ++checked;
    FreeAngles q = RelaxedAngles(digit);
    const IkSummary summary = SolveDigitIkInBase(digit, target, IkOptions(), q);
    EXPECT_EQ(summary.status, IkStatus::kUnreachable);
    for (double angle : q) EXPECT_TRUE(std::isfinite(angle));
    EXPECT_TRUE(WithinLimits(digit, q));
    EXPECT_NEAR(summary.residual_m, closest, 1e-9) << "target " << n;
    EXPECT_NEAR(glm::distance(DigitPadInBase(digit, q), target), summary.residual_m, 1e-15);
  }
  EXPECT_GE(checked, 150);
}

TEST(Ik, StartOutsideTheLimitsIsProjected) {
  const HandModel hand = HandModel::Adult();
  const DigitModel& digit = hand.digits[kRing];
  const glm::dvec3 target = DigitPadInBase(digit, {0.4, 0.1, 0.8});
  FreeAngles q{-3.0, 2.0, 5.0};
  const IkSummary summary = SolveDigitIkInBase(digit, target, IkOptions(), q);
  EXPECT_EQ(summary.status, IkStatus::kConverged);
  EXPECT_TRUE(WithinLimits(digit, q));
  FreeAngles corner{digit.flexion1.min_rad, digit.abduction1.max_rad, digit.flexion2.max_rad};
  EXPECT_NEAR(summary.initial_residual_m, glm::distance(DigitPadInBase(digit, corner), target), 1e-15);
}

TEST(Ik, IterationLimitIsAStatus) {
  const HandModel hand = HandModel::Adult();
  const DigitModel& digit = hand.digits[kIndex];
  const glm::dvec3 target = DigitPadInBase(digit, {1.2, -0.2, 1.5});
  FreeAngles q = RelaxedAngles(digit);
  IkOptions options;
  options.max_iterations = 1;
  const IkSummary summary = SolveDigitIkInBase(digit, target, options, q);
  EXPECT_EQ(summary.status, IkStatus::kMaxIterations);
  EXPECT_EQ(summary.iterations, 1);
  EXPECT_LT(summary.residual_m, summary.initial_residual_m);
}

TEST(Ik, BadArgumentsThrow) {
  const HandModel hand = HandModel::Adult();
  FreeAngles q{};
  EXPECT_THROW(SolveFingerIk(hand, WristState(), 5, glm::dvec3(0.1), IkOptions(), q), std::out_of_range);
  EXPECT_THROW(SolveFingerIk(hand, WristState(), -1, glm::dvec3(0.1), IkOptions(), q), std::out_of_range);
  IkOptions options;
  options.backtrack = 1.0;
  EXPECT_THROW(SolveFingerIk(hand, WristState(), 0, glm::dvec3(0.1), options, q), std::invalid_argument);
  std::vector<FingerIkProblem> problems(3);
  problems[2].digit = 7;
  std::vector<FingerIkResult> results;
  EXPECT_THROW(SolveFingerIkBatch(hand, problems, IkOptions(), results), std::out_of_range);
}

TEST(Ik, BatchMatchesSingleSolves) {
  const HandModel hand = HandModel::Adult();
  std::vector<FingerIkProblem> problems;
  for (const RoundTripCase& c : RoundTripCases(hand, 50)) {
    problems.push_back({c.wrist, c.digit, c.target, c.start});
  }
  problems[7].target += glm::dvec3(0.5, 0.0, 0.0);  // out of reach
  std::vector<FingerIkResult> results;
  SolveFingerIkBatch(hand, problems, IkOptions(), results);
  ASSERT_EQ(results.size(), problems.size());
  for (size_t i = 0; i < problems.size(); ++i) {
    FreeAngles q = problems[i].start;
    const IkSummary single = SolveFingerIk(hand, problems[i].wrist, problems[i].digit, problems[i].target, IkOptions(), q);
    EXPECT_EQ(results[i].free_angles, q);
    EXPECT_EQ(results[i].summary.status, single.status);
    EXPECT_EQ(results[i].summary.residual_m, single.residual_m);
  }
  EXPECT_EQ(results[7].summary.status, IkStatus::kUnreachable);
}

}  // namespace
}  // namespace violinhand
