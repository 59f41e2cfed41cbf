// Powell's method against independent references: Ceres' L-BFGS with automatic derivatives
// on the same functions, and closed-form optima.
#include "violinhand/powell.hpp"

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Dense>
#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include "violinhand/wrist_like_problem.hpp"

// Counts calls of malloc, which Eigen and operator new both reach, to show that a solve with
// a sized workspace allocates nothing. glibc only, and not under AddressSanitizer, which
// supplies its own malloc.
#if defined(__GLIBC__) && !defined(__SANITIZE_ADDRESS__)
#define VIOLINHAND_COUNTS_MALLOC 1
namespace {
std::atomic<long> malloc_calls{0};
}  // namespace
extern "C" void* __libc_malloc(std::size_t size);
extern "C" void* malloc(std::size_t size) noexcept {
  malloc_calls.fetch_add(1, std::memory_order_relaxed);
  return __libc_malloc(size);
}
#endif

namespace violinhand {
namespace {

// Tight settings for the comparisons with Ceres: both run to the limits of double precision.
PowellOptions TightOptions() {
  PowellOptions options;
  options.ftol = 1e-14;
  options.xtol = 1e-10;
  options.line_tolerance = 1e-8;
  options.max_evaluations = 200000;
  options.max_iterations = 5000;
  return options;
}

// Ours may end above the reference by at most this: the rounding noise of f near its minimum.
double Slack(double reference) { return 1e-12 + 1e-9 * std::abs(reference); }

// Chained Rosenbrock function in N dimensions, minimum 0 at (1, ..., 1).
template <int N>
struct Rosenbrock {
  template <typename T>
  bool operator()(const T* x, T* cost) const {
    *cost = T(0);
    for (int i = 0; i + 1 < N; ++i) {
      const T a = x[i + 1] - x[i] * x[i], b = T(1) - x[i];
      *cost += T(100) * a * a + b * b;
    }
    return true;
  }
};

// A random rotation (QR of a seeded Gaussian matrix).
Eigen::MatrixXd Rotation(int n, unsigned seed) {
  std::srand(seed);
  const Eigen::MatrixXd g = Eigen::MatrixXd::Random(n, n);
  return Eigen::HouseholderQR<Eigen::MatrixXd>(g).householderQ();
}

// f = 1/2 (x - c)^T A (x - c), A = Q diag(d) Q^T with eigenvalues spread over `condition`.
template <int N>
struct RotatedQuadratic {
  explicit RotatedQuadratic(double condition, unsigned seed = 1) {
    const Eigen::MatrixXd q = Rotation(N, seed);
    Eigen::VectorXd d(N);
    for (int i = 0; i < N; ++i) d[i] = std::pow(condition, i / (N - 1.0));
    a = q * d.asDiagonal() * q.transpose();
    c = Eigen::VectorXd::LinSpaced(N, -1.0, 1.0);
  }
  template <typename T>
  bool operator()(const T* x, T* cost) const {
    *cost = T(0);
    for (int i = 0; i < N; ++i) {
      for (int j = 0; j < N; ++j) *cost += T(0.5 * a(i, j)) * (x[i] - c[i]) * (x[j] - c[j]);
    }
    return true;
  }
  Eigen::MatrixXd a;
  Eigen::VectorXd c;
};

// A quadratic plus one-sided penalties w max(0, g_j . x - h_j)^2 that the quadratic's own
// minimum violates: continuous gradient, jumping curvature, like the wrist objective's terms.
template <int N>
struct PenalisedQuadratic {
  PenalisedQuadratic() : quadratic(30.0, 7) {
    g = Rotation(N, 11).leftCols(2).transpose();
    h = g * quadratic.c - Eigen::Vector2d(0.5, 0.3);  // violated at the quadratic's minimum
  }
  template <typename T>
  bool operator()(const T* x, T* cost) const {
    quadratic(x, cost);
    for (int j = 0; j < 2; ++j) {
      T violation = T(-h[j]);
      for (int i = 0; i < N; ++i) violation += g(j, i) * x[i];
      if (violation > T(0)) *cost += T(kWeight) * violation * violation;
    }
    return true;
  }
  static constexpr double kWeight = 100.0;
  RotatedQuadratic<N> quadratic;
  Eigen::MatrixXd g;  // (2, N)
  Eigen::Vector2d h;
};

// Adapts the functors above (and the wrist-like problem) to MinimizePowell.
template <typename Functor>
auto AsObjective(const Functor& functor) {
  return [functor](const Eigen::VectorXd& x) {
    double cost;
    functor(x.data(), &cost);
    return cost;
  };
}

struct WristLikeFunctor {
  template <typename T>
  bool operator()(const T* x, T* cost) const {
    *cost = problem(x);
    return true;
  }
  WristLikeProblem problem;
};

// Ceres' L-BFGS with automatic derivatives from x; returns the final cost.
template <int N, typename Functor>
double CeresMinimize(const Functor& functor, Eigen::VectorXd& x) {
  ceres::GradientProblem problem(
      new ceres::AutoDiffFirstOrderFunction<Functor, N>(new Functor(functor)));
  ceres::GradientProblemSolver::Options options;
  options.max_num_iterations = 100000;
  options.function_tolerance = 1e-16;
  options.gradient_tolerance = 1e-16;
  options.parameter_tolerance = 1e-16;
  ceres::GradientProblemSolver::Summary summary;
  ceres::Solve(options, problem, x.data(), &summary);
  EXPECT_TRUE(summary.IsSolutionUsable()) << summary.FullReport();
  return summary.final_cost;
}

// Runs ours and Ceres from the same start and checks that ours is at least as low.
template <int N, typename Functor>
PowellSummary ExpectAtLeastAsLowAsCeres(const Functor& functor, const Eigen::VectorXd& x0,
                                        const PowellOptions& options, Eigen::VectorXd* ours_x) {
  Eigen::VectorXd ceres_x = x0;
  const double ceres_cost = CeresMinimize<N>(functor, ceres_x);
  *ours_x = x0;
  int calls = 0;
  auto objective = AsObjective(functor);
  const PowellSummary summary = MinimizePowell(
      [&](const Eigen::VectorXd& x) {
        ++calls;
        return objective(x);
      },
      *ours_x, options);
  EXPECT_EQ(summary.status, PowellStatus::kConverged);
  EXPECT_LE(summary.final_cost, ceres_cost + Slack(ceres_cost)) << "Ceres reached " << ceres_cost;
  // The summary describes the run.
  EXPECT_EQ(summary.evaluations, calls);
  EXPECT_EQ(summary.initial_cost, objective(x0));
  EXPECT_EQ(summary.final_cost, objective(*ours_x));
  EXPECT_LE(summary.final_cost, summary.initial_cost);
  EXPECT_GE(summary.iterations, 1);
  EXPECT_LE(summary.iterations, options.max_iterations);
  return summary;
}

TEST(Powell, Rosenbrock2DMatchesCeres) {
  const Eigen::Vector2d x0(-1.2, 1.0);
  Eigen::VectorXd x;
  ExpectAtLeastAsLowAsCeres<2>(Rosenbrock<2>(), x0, TightOptions(), &x);
  EXPECT_NEAR(x[0], 1.0, 1e-6);
  EXPECT_NEAR(x[1], 1.0, 1e-6);
}

TEST(Powell, Rosenbrock8DMatchesCeres) {
  Eigen::VectorXd x0(8);
  x0 << -1.2, 1.0, -1.2, 1.0, -1.2, 1.0, -1.2, 1.0;
  Eigen::VectorXd x;
  ExpectAtLeastAsLowAsCeres<8>(Rosenbrock<8>(), x0, TightOptions(), &x);
  EXPECT_LT((x - Eigen::VectorXd::Ones(8)).cwiseAbs().maxCoeff(), 1e-5);
}

TEST(Powell, IllConditionedRotatedQuadratic6DMatchesCeres) {
  const RotatedQuadratic<6> quadratic(1e4);
  Eigen::VectorXd x;
  ExpectAtLeastAsLowAsCeres<6>(quadratic, Eigen::VectorXd::Zero(6), TightOptions(), &x);
  EXPECT_LT((x - quadratic.c).norm(), 1e-6);
}

TEST(Powell, IllConditionedRotatedQuadratic12DMatchesCeres) {
  const RotatedQuadratic<12> quadratic(1e4, 3);
  Eigen::VectorXd x;
  ExpectAtLeastAsLowAsCeres<12>(quadratic, Eigen::VectorXd::Zero(12), TightOptions(), &x);
  EXPECT_LT((x - quadratic.c).norm(), 1e-6);
}

TEST(Powell, PenalisedQuadraticMatchesCeres) {
  const PenalisedQuadratic<6> problem;
  Eigen::VectorXd x;
  ExpectAtLeastAsLowAsCeres<6>(problem, Eigen::VectorXd::Zero(6), TightOptions(), &x);
  // Both penalties still act at the optimum: it sits in the kinks' curved side.
  for (int j = 0; j < 2; ++j) EXPECT_GT(problem.g.row(j).dot(x), problem.h[j]);
}

TEST(Powell, WristLikeProblemMatchesCeres) {
  const WristLikeFunctor functor{WristLikeProblem(1, WristLikeProblem::RestState())};
  PowellOptions options = TightOptions();
  options.scale = WristLikeProblem::Scale();
  Eigen::VectorXd x;
  ExpectAtLeastAsLowAsCeres<6>(functor, WristLikeProblem::RestState(), options, &x);
}

TEST(Powell, FrugalLinesMatchCeres) {
  // The same problems with the frugal line searches (PowellOptions::frugal_lines): as low as
  // Ceres, at the same optima.
  PowellOptions options = TightOptions();
  options.frugal_lines = true;
  Eigen::VectorXd x0(8), x;
  x0 << -1.2, 1.0, -1.2, 1.0, -1.2, 1.0, -1.2, 1.0;
  ExpectAtLeastAsLowAsCeres<8>(Rosenbrock<8>(), x0, options, &x);
  EXPECT_LT((x - Eigen::VectorXd::Ones(8)).cwiseAbs().maxCoeff(), 1e-5);
  const RotatedQuadratic<12> quadratic(1e4, 3);
  ExpectAtLeastAsLowAsCeres<12>(quadratic, Eigen::VectorXd::Zero(12), options, &x);
  EXPECT_LT((x - quadratic.c).norm(), 1e-6);
  const PenalisedQuadratic<6> penalised;
  ExpectAtLeastAsLowAsCeres<6>(penalised, Eigen::VectorXd::Zero(6), options, &x);
  for (int j = 0; j < 2; ++j) EXPECT_GT(penalised.g.row(j).dot(x), penalised.h[j]);
  const WristLikeFunctor wrist{WristLikeProblem(1, WristLikeProblem::RestState())};
  options.scale = WristLikeProblem::Scale();
  ExpectAtLeastAsLowAsCeres<6>(wrist, WristLikeProblem::RestState(), options, &x);
}

TEST(Powell, DefaultOptionsOnAWarmStartedWristFrame) {
  // The use it is built for: a frame warm-started from the previous one's optimum, default
  // tolerances. Within ftol of the tight optimum, in a few hundred evaluations.
  const WristLikeProblem problem(1, WristLikeProblem::RestState());
  PowellOptions options;
  options.scale = WristLikeProblem::Scale();
  Eigen::VectorXd x = WristLikeProblem::RestState();
  const PowellSummary summary = MinimizePowell(problem, x, options);
  Eigen::VectorXd ceres_x = WristLikeProblem::RestState();
  const double ceres_cost = CeresMinimize<6>(WristLikeFunctor{problem}, ceres_x);
  EXPECT_EQ(summary.status, PowellStatus::kConverged);
  EXPECT_LE(summary.final_cost - ceres_cost, options.ftol * ceres_cost);
  EXPECT_LT(summary.evaluations, 500);
  EXPECT_LT(((x - ceres_x).array() / WristLikeProblem::Scale().array()).abs().maxCoeff(), 1e-3);
}

// f = (x - c)^T A (x - c) in a box where two bounds hold at the optimum: x0 <= 0 (c0 > 0)
// and x3 >= 0.2 (c3 < 0.2). The optimum fixes those two and solves the rest in closed form.
TEST(Powell, BoxWithTheOptimumOnTwoBounds) {
  constexpr int kN = 6;
  const RotatedQuadratic<kN> quadratic(20.0, 5);
  Eigen::VectorXd c = quadratic.c;
  c[0] = 0.5;
  c[3] = -0.3;
  const Eigen::MatrixXd& a = quadratic.a;
  PowellOptions options = TightOptions();
  options.lower = Eigen::VectorXd::Constant(kN, -3.0);
  options.upper = Eigen::VectorXd::Constant(kN, 3.0);
  options.upper[0] = 0.0;
  options.lower[3] = 0.2;
  // Closed form: active coordinates fixed at their bounds, A_ff (x_f - c_f) = -A_fa (x_a - c_a).
  const std::vector<int> free_set = {1, 2, 4, 5}, active = {0, 3};
  Eigen::VectorXd expected = c;
  expected[0] = 0.0;
  expected[3] = 0.2;
  Eigen::MatrixXd a_ff(4, 4), a_fa(4, 2);
  Eigen::Vector2d active_offset(expected[0] - c[0], expected[3] - c[3]);
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 4; ++j) a_ff(i, j) = a(free_set[i], free_set[j]);
    for (int j = 0; j < 2; ++j) a_fa(i, j) = a(free_set[i], active[j]);
  }
  const Eigen::VectorXd free_offset = a_ff.ldlt().solve(-a_fa * active_offset);
  for (int i = 0; i < 4; ++i) expected[free_set[i]] = c[free_set[i]] + free_offset[i];
  // KKT: the gradient pushes each active coordinate outward, so the closed form is the optimum.
  const Eigen::VectorXd gradient = 2.0 * a * (expected - c);
  ASSERT_LT(gradient[0], 0.0);
  ASSERT_GT(gradient[3], 0.0);
  for (int i : free_set) ASSERT_LT(std::abs(expected[i]), 3.0);

  const auto f = [&](const Eigen::VectorXd& x) { return (x - c).dot(a * (x - c)); };
  int outside = 0;
  const auto recording = [&](const Eigen::VectorXd& x) {
    for (int i = 0; i < kN; ++i) outside += x[i] < options.lower[i] || x[i] > options.upper[i];
    return f(x);
  };
  Eigen::VectorXd x = Eigen::VectorXd::Zero(kN);
  x[3] = 1.0;
  const PowellSummary summary = MinimizePowell(recording, x, options);
  EXPECT_EQ(outside, 0) << "evaluations outside the box";
  EXPECT_EQ(summary.status, PowellStatus::kConverged);
  EXPECT_LT((x - expected).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_LE(summary.final_cost, f(expected) + Slack(f(expected)));
  EXPECT_EQ(x[0], 0.0);  // exactly on the bound, not beyond
  EXPECT_EQ(x[3], 0.2);
}

TEST(Powell, EvaluationsStayInTheBoxOnRosenbrock) {
  // The box cuts the valley off before (1, 1); start on a corner.
  PowellOptions options;
  options.lower = Eigen::Vector2d(-1.5, -0.5);
  options.upper = Eigen::Vector2d(0.8, 0.5);
  int outside = 0;
  const auto f = [&](const Eigen::VectorXd& x) {
    for (int i = 0; i < 2; ++i) outside += x[i] < options.lower[i] || x[i] > options.upper[i];
    double cost;
    Rosenbrock<2>()(x.data(), &cost);
    return cost;
  };
  Eigen::VectorXd x = options.lower;
  const PowellSummary summary = MinimizePowell(f, x, options);
  EXPECT_EQ(outside, 0);
  EXPECT_EQ(summary.status, PowellStatus::kConverged);
  // The only stationary point is (1, 1), outside, so the minimum lies on the box's edge, and
  // on its top (y = 0.5) or right (x = 0.8) side, where f is smallest: scan both densely.
  double best = std::numeric_limits<double>::infinity();
  for (int k = 0; k <= 100000; ++k) {
    const double s = k / 100000.0;
    double cost;
    const Eigen::Vector2d on_top(-1.5 + 2.3 * s, 0.5), on_right(0.8, -0.5 + s);
    Rosenbrock<2>()(on_top.data(), &cost);
    best = std::min(best, cost);
    Rosenbrock<2>()(on_right.data(), &cost);
    best = std::min(best, cost);
  }
  EXPECT_LE(summary.final_cost, best + 1e-9);
}

TEST(Powell, NonFiniteObjectiveFails) {
  // NaN beyond x0 = 0.5 on the way to the minimum at 1: the run stops, keeping the best
  // finite point.
  const auto f = [](const Eigen::VectorXd& x) {
    return x[0] > 0.5 ? std::numeric_limits<double>::quiet_NaN()
                      : (x[0] - 1) * (x[0] - 1) + x[1] * x[1];
  };
  Eigen::VectorXd x = Eigen::Vector2d(0.0, 0.3);
  const PowellSummary summary = MinimizePowell(f, x, PowellOptions());
  EXPECT_EQ(summary.status, PowellStatus::kFailed);
  EXPECT_TRUE(std::isfinite(summary.final_cost));
  EXPECT_EQ(summary.final_cost, f(x));
  EXPECT_LE(summary.final_cost, summary.initial_cost);

  const auto infinite_at_start = [](const Eigen::VectorXd&) {
    return std::numeric_limits<double>::infinity();
  };
  x = Eigen::Vector2d(0.0, 0.0);
  const PowellSummary at_start = MinimizePowell(infinite_at_start, x, PowellOptions());
  EXPECT_EQ(at_start.status, PowellStatus::kFailed);
  EXPECT_EQ(at_start.evaluations, 1);
  EXPECT_EQ(at_start.iterations, 0);
  EXPECT_EQ(x, Eigen::VectorXd(Eigen::Vector2d(0.0, 0.0)));
}

TEST(Powell, MaxEvaluationsIsNeverExceeded) {
  for (int budget : {1, 2, 7, 50, 333}) {
    int calls = 0;
    const auto f = [&](const Eigen::VectorXd& x) {
      ++calls;
      double cost;
      Rosenbrock<4>()(x.data(), &cost);
      return cost;
    };
    PowellOptions options;
    options.max_evaluations = budget;
    Eigen::VectorXd x = Eigen::Vector4d(-1.2, 1.0, -1.2, 1.0);
    const PowellSummary summary = MinimizePowell(f, x, options);
    EXPECT_EQ(summary.status, PowellStatus::kMaxEvaluations) << budget;
    EXPECT_EQ(calls, budget);
    EXPECT_EQ(summary.evaluations, budget);
    double cost;
    Rosenbrock<4>()(x.data(), &cost);
    EXPECT_EQ(summary.final_cost, cost);
    EXPECT_LE(summary.final_cost, summary.initial_cost);
  }
}

TEST(Powell, MaxIterations) {
  PowellOptions options;
  options.max_iterations = 2;
  Eigen::VectorXd x = Eigen::Vector2d(-1.2, 1.0);
  const PowellSummary summary = MinimizePowell(AsObjective(Rosenbrock<2>()), x, options);
  EXPECT_EQ(summary.status, PowellStatus::kMaxIterations);
  EXPECT_EQ(summary.iterations, 2);
  EXPECT_LT(summary.final_cost, summary.initial_cost);
}

TEST(Powell, ObjectiveExceptionsPropagate) {
  int calls = 0;
  const auto f = [&](const Eigen::VectorXd& x) {
    if (++calls == 20) throw std::runtime_error("objective failed");
    return x.squaredNorm();
  };
  Eigen::VectorXd x = Eigen::Vector3d(1.0, 2.0, 3.0);
  EXPECT_THROW(MinimizePowell(f, x, PowellOptions()), std::runtime_error);
  EXPECT_TRUE(x.allFinite());
  EXPECT_LE(x.squaredNorm(), 14.0);
}

TEST(Powell, InvalidInputThrowsNamingTheArgument) {
  const auto f = [](const Eigen::VectorXd& x) { return x.squaredNorm(); };
  const auto message = [&](Eigen::VectorXd x, const PowellOptions& options) -> std::string {
    try {
      MinimizePowell(f, x, options);
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "no exception";
  };
  const Eigen::VectorXd x0 = Eigen::Vector2d(0.5, 0.5);
  EXPECT_NE(message(Eigen::VectorXd(), PowellOptions()).find("x0"), std::string::npos);
  EXPECT_NE(message(Eigen::Vector2d(0.0, NAN), PowellOptions()).find("x0[1]"), std::string::npos);
  PowellOptions options;
  options.lower = Eigen::Vector3d::Zero();
  EXPECT_NE(message(x0, options).find("lower"), std::string::npos);
  options.lower = Eigen::Vector2d(0.0, 1.0);
  options.upper = Eigen::Vector2d(1.0, 0.9);
  EXPECT_NE(message(x0, options).find("lower[1]"), std::string::npos);
  options.upper = Eigen::Vector2d(1.0, 2.0);
  EXPECT_NE(message(x0, options).find("x0[1]"), std::string::npos);
  options = PowellOptions();
  options.upper = Eigen::Vector2d(NAN, 1.0);
  EXPECT_NE(message(x0, options).find("upper[0]"), std::string::npos);
  options = PowellOptions();
  options.scale = Eigen::Vector2d(1.0, 0.0);
  EXPECT_NE(message(x0, options).find("scale[1]"), std::string::npos);
  options = PowellOptions();
  options.xtol = 0.0;
  EXPECT_NE(message(x0, options).find("xtol"), std::string::npos);
  options = PowellOptions();
  options.max_evaluations = 0;
  EXPECT_NE(message(x0, options).find("max_evaluations"), std::string::npos);
}

TEST(Powell, WarmStartedDirectionsSaveEvaluationsOverAFrameSequence) {
  // Sixty frames warm-started from the previous solution, with and without keeping the
  // direction set; both end at the same optima (within the tolerance), the kept set sooner.
  PowellOptions cold;
  cold.scale = WristLikeProblem::Scale();
  PowellOptions warm = cold;
  warm.warm_start_directions = true;
  PowellWorkspace cold_workspace, warm_workspace;
  Eigen::VectorXd cold_x = WristLikeProblem::RestState(), warm_x = cold_x;
  int cold_evaluations = 0, warm_evaluations = 0;
  for (int frame = 1; frame <= 60; ++frame) {
    const WristLikeProblem cold_problem(frame, cold_x), warm_problem(frame, warm_x);
    const PowellSummary c = MinimizePowell(cold_problem, cold_x, cold, cold_workspace);
    const PowellSummary w = MinimizePowell(warm_problem, warm_x, warm, warm_workspace);
    ASSERT_EQ(c.status, PowellStatus::kConverged);
    ASSERT_EQ(w.status, PowellStatus::kConverged);
    EXPECT_LT(((cold_x - warm_x).array() / cold.scale.array()).abs().maxCoeff(), 1e-3) << frame;
    cold_evaluations += c.evaluations;
    warm_evaluations += w.evaluations;
  }
  EXPECT_LT(warm_evaluations, cold_evaluations);
}

TEST(Powell, SolvesWithASizedWorkspaceDoNotAllocate) {
#ifndef VIOLINHAND_COUNTS_MALLOC
  GTEST_SKIP() << "malloc is not counted in this build";
#else
  const WristLikeProblem problem(1, WristLikeProblem::RestState());
  PowellOptions options;
  options.scale = WristLikeProblem::Scale();
  options.lower = WristLikeProblem::RestState().array() - 1.0;
  options.upper = WristLikeProblem::RestState().array() + 1.0;
  options.warm_start_directions = true;
  PowellWorkspace workspace;
  Eigen::VectorXd x = WristLikeProblem::RestState();
  MinimizePowell(problem, x, options, workspace);  // sizes the workspace
  x = WristLikeProblem::RestState();
  const long before = malloc_calls.load();
  const PowellSummary summary = MinimizePowell(problem, x, options, workspace);
  const long after = malloc_calls.load();
  EXPECT_EQ(after - before, 0);
  EXPECT_EQ(summary.status, PowellStatus::kConverged);
  EXPECT_GT(summary.evaluations, 10);
#endif
}

}  // namespace
}  // namespace violinhand
