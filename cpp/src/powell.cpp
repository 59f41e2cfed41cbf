#include "violinhand/powell.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

namespace violinhand {

namespace {

// Golden ratio (1 + sqrt 5) / 2: how far bracketing steps beyond its last point
// (Press et al., `Bracketmethod`, GOLD).
constexpr double kGoldenRatio = 1.618033988749894848;
// (3 - sqrt 5) / 2: the golden-section fraction of Brent's method (Brent 1973, CGOLD).
constexpr double kGoldenSection = 0.381966011250105152;
// Parabolic extrapolation in bracketing goes at most this many times the last step
// (Press et al., `Bracketmethod`, GLIMIT).
constexpr double kMaxExtrapolation = 100.0;
// Floor on the parabola's denominator in bracketing (Press et al., `Bracketmethod`, TINY).
constexpr double kTinyDenominator = 1e-20;
constexpr double kInfinity = std::numeric_limits<double>::infinity();
// The smallest first step along a direction, in multiples of its line's absolute tolerance:
// a step that a bracket can still tell from 0.
constexpr double kMinStepTolerances = 10.0;

// Second divided difference through three points of a line: positive where the parabola
// through them opens upward.
double Curvature(double x, double fx, double w, double fw, double v, double fv) {
  return ((fw - fx) / (w - x) - (fv - fx) / (v - x)) / (w - v);
}

std::string Text(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.9g", value);
  return text;
}

std::string Describe(const char* name, int i, double value) {
  return std::string(name) + "[" + std::to_string(i) + "] = " + Text(value);
}

// Builds the message only on failure: validation runs on every call of the hot loop's
// caller and must not allocate.
template <typename Message>
void Require(bool ok, const Message& message) {
  if (!ok) throw std::invalid_argument(message());
}

void Validate(const Eigen::Ref<const Eigen::VectorXd>& x, const PowellOptions& options) {
  const int n = static_cast<int>(x.size());
  Require(n > 0, [] { return std::string("x0 must have at least one element, got none"); });
  for (int i = 0; i < n; ++i) {
    Require(std::isfinite(x[i]), [&] { return Describe("x0", i, x[i]) + " is not finite"; });
  }
  const auto value = [](const char* name, double v, const char* expected) {
    return [=] { return std::string(name) + " must be " + expected + ", got " + Text(v); };
  };
  Require(options.initial_step > 0 && std::isfinite(options.initial_step),
          value("initial_step", options.initial_step, "positive and finite"));
  Require(options.ftol >= 0, value("ftol", options.ftol, ">= 0"));
  Require(options.ftol_absolute >= 0, value("ftol_absolute", options.ftol_absolute, ">= 0"));
  Require(options.xtol > 0 && std::isfinite(options.xtol),
          value("xtol", options.xtol, "positive and finite"));
  Require(options.line_tolerance >= 0 && options.line_tolerance < 1,
          value("line_tolerance", options.line_tolerance, "in [0, 1)"));
  Require(options.max_iterations >= 0, value("max_iterations", options.max_iterations, ">= 0"));
  Require(options.max_evaluations >= 1, value("max_evaluations", options.max_evaluations, ">= 1"));
  const auto sized = [n](const char* name, const Eigen::VectorXd& v) {
    Require(v.size() == 0 || v.size() == n, [&] {
      return std::string(name) + " must be empty or have x0's size " + std::to_string(n) +
             ", got " + std::to_string(v.size());
    });
  };
  sized("scale", options.scale);
  sized("lower", options.lower);
  sized("upper", options.upper);
  for (int i = 0; i < options.scale.size(); ++i) {
    Require(options.scale[i] > 0 && std::isfinite(options.scale[i]), [&] {
      return Describe("scale", i, options.scale[i]) + " must be positive and finite";
    });
  }
  for (int i = 0; i < n; ++i) {
    const double lo = options.lower.size() ? options.lower[i] : -kInfinity;
    const double hi = options.upper.size() ? options.upper[i] : kInfinity;
    Require(!std::isnan(lo), [&] { return Describe("lower", i, lo) + " is NaN"; });
    Require(!std::isnan(hi), [&] { return Describe("upper", i, hi) + " is NaN"; });
    Require(lo <= hi,
            [&] { return Describe("lower", i, lo) + " exceeds " + Describe("upper", i, hi); });
    Require(lo <= x[i] && x[i] <= hi, [&] {
      return Describe("x0", i, x[i]) + " lies outside [lower, upper] = [" + Text(lo) + ", " +
             Text(hi) + "]";
    });
  }
}

// Why a line minimisation or the whole run stopped early.
enum class Stop { kNone, kMaxEvaluations, kNonFinite };

// One run of the method. The line under search is point + t * direction; every value of t
// it tries lies in [t_low, t_high], the part of the line inside the box.
class Minimizer {
 public:
  Minimizer(PowellObjective objective, const PowellOptions& options, PowellWorkspace& w)
      : objective_(objective),
        options_(options),
        w_(w),
        n_(static_cast<int>(w.point.size())),
        bounded_(options.lower.size() > 0 || options.upper.size() > 0),
        relative_tolerance_(
            std::max(options.line_tolerance, std::sqrt(std::numeric_limits<double>::epsilon()))) {}

  PowellSummary Run();

 private:
  // Evaluates the objective at w_.trial; Stop::kNone unless the budget is spent (then the
  // objective is not called) or the value is not finite.
  Stop Evaluate(double* value) {
    if (evaluations_ >= options_.max_evaluations) return Stop::kMaxEvaluations;
    ++evaluations_;
    *value = objective_(w_.trial);
    return std::isfinite(*value) ? Stop::kNone : Stop::kNonFinite;
  }

  // Sets w_.trial to point + t * direction, projected onto the box (which only corrects
  // rounding: t lies in [t_low, t_high]).
  void SetTrial(double t) {
    if (bounded_) {
      for (int i = 0; i < n_; ++i) {
        w_.trial[i] = std::clamp(w_.point[i] + t * direction_[i], w_.lower[i], w_.upper[i]);
      }
    } else {
      for (int i = 0; i < n_; ++i) w_.trial[i] = w_.point[i] + t * direction_[i];
    }
  }

  // Evaluates the line at t and remembers the best step seen on it.
  Stop EvaluateAt(double t, double* value) {
    SetTrial(t);
    const Stop stop = Evaluate(value);
    if (stop == Stop::kNone && *value < best_f_) {
      best_f_ = *value;
      best_t_ = t;
    }
    return stop;
  }

  // Makes `direction` (n values) the current line through w_.point, where f = f_point:
  // computes the part of it inside the box and the resolution of its step.
  // Returns false if the line is empty (zero direction or a box of zero width along it).
  bool BeginLine(const double* direction, double f_point);

  // Minimises along the current line, first trying the step t = step > 0 (t = -step first
  // when the box leaves no room ahead, and never beyond the box). If `known_f` is not NaN,
  // it is f at t = min(step, t_high), already evaluated. Moves w_.point to the best point
  // found, also when stopped early.
  Stop MinimizeLine(double step, double known_f);

  // Brent's method on a bracket: x inside [a, b] with f(x) <= f at both ends, w and v the
  // two other known points (fw <= fv).
  Stop Brent(double a, double b, double x, double fx, double w, double fw, double v, double fv);

  // Whether the vertex u of a parabola through x and two other points ends the line: x is
  // the vertex of the parabola before, which opens upward, and u lies within tolerance.
  bool ParabolasAgree(double x, double u, double curvature) const {
    return options_.frugal_lines && x == last_vertex_ && curvature > 0.0 &&
           std::abs(u - x) < Tolerance(x);
  }

  // Moves the point to the best step seen on the current line.
  void AcceptBest() {
    if (best_t_ != 0.0) {
      SetTrial(best_t_);
      w_.point = w_.trial;
    }
  }

  double Tolerance(double t) const {
    return relative_tolerance_ * std::abs(t) + absolute_tolerance_;
  }

  PowellObjective objective_;
  const PowellOptions& options_;
  PowellWorkspace& w_;
  const int n_;
  const bool bounded_;
  const double relative_tolerance_;
  int evaluations_ = 0;
  // Current line.
  const double* direction_ = nullptr;
  double t_low_ = 0.0, t_high_ = 0.0;
  double absolute_tolerance_ = 0.0;
  double best_t_ = 0.0, best_f_ = 0.0;
  // The last parabola vertex evaluated on the current line (NaN for none).
  double last_vertex_ = std::numeric_limits<double>::quiet_NaN();
};

bool Minimizer::BeginLine(const double* direction, double f_point) {
  direction_ = direction;
  best_t_ = 0.0;
  last_vertex_ = std::numeric_limits<double>::quiet_NaN();
  best_f_ = f_point;
  double length = 0.0;  // scaled infinity norm
  t_low_ = -kInfinity;
  t_high_ = kInfinity;
  for (int i = 0; i < n_; ++i) {
    const double d = direction[i];
    length = std::max(length, std::abs(d) / w_.scale[i]);
    if (d > 0) {
      t_high_ = std::min(t_high_, (w_.upper[i] - w_.point[i]) / d);
      t_low_ = std::max(t_low_, (w_.lower[i] - w_.point[i]) / d);
    } else if (d < 0) {
      t_high_ = std::min(t_high_, (w_.lower[i] - w_.point[i]) / d);
      t_low_ = std::max(t_low_, (w_.upper[i] - w_.point[i]) / d);
    }
  }
  if (!(length > 0) || !(t_high_ > t_low_)) return false;
  absolute_tolerance_ = options_.xtol / length;
  return true;
}

Stop Minimizer::MinimizeLine(double step, double known_f) {
  // Bracketing (after Press et al., `Bracketmethod`): a, b, c along one direction with
  // f(a) >= f(b); it ends with f(b) <= f(c) (a bracket) or with c on the box (then the
  // minimum lies at c or between b and c).
  Stop stop = Stop::kNone;
  const auto finish = [&](Stop s) {
    AcceptBest();
    return s;
  };
  double a = 0.0, fa = best_f_;
  double b = t_high_ > 0 ? std::min(step, t_high_) : std::max(-step, t_low_);
  double fb = known_f;
  if (std::isnan(fb) || t_high_ <= 0) {
    if ((stop = EvaluateAt(b, &fb)) != Stop::kNone) return finish(stop);
  }
  if (fb > fa) {
    std::swap(a, b);
    std::swap(fa, fb);
  }
  // Clamps a step beyond b onto the side's end of the line.
  const auto clamp_ahead = [&](double t) { return std::clamp(t, t_low_, t_high_); };
  double c = clamp_ahead(b + kGoldenRatio * (b - a)), fc;
  if (c == b) {
    fc = fb;  // b lies on the box: no room ahead
  } else if ((stop = EvaluateAt(c, &fc)) != Stop::kNone) {
    return finish(stop);
  }
  while (fc < fb) {
    const bool c_on_box = c == t_low_ || c == t_high_;
    if (c_on_box) break;
    const double r = (b - a) * (fb - fc);
    const double q = (b - c) * (fb - fa);
    const double denominator =
        2.0 * std::copysign(std::max(std::abs(q - r), kTinyDenominator), q - r);
    double u = b - ((b - c) * q - (b - a) * r) / denominator;
    if (ParabolasAgree(c, u, Curvature(c, fc, b, fb, a, fa))) return finish(Stop::kNone);
    const double u_limit = clamp_ahead(b + kMaxExtrapolation * (c - b));
    double fu;
    if ((b - u) * (u - c) > 0) {  // parabola's vertex between b and c
      last_vertex_ = u;
      if ((stop = EvaluateAt(u, &fu)) != Stop::kNone) return finish(stop);
      if (fu < fc) {  // bracket b, u, c
        a = b, fa = fb;
        b = u, fb = fu;
        break;
      }
      if (fu > fb) {  // bracket a, b, u
        c = u, fc = fu;
        break;
      }
      u = clamp_ahead(c + kGoldenRatio * (c - b));
    } else if ((c - u) * (u - u_limit) > 0) {  // vertex beyond c, within the limit
      last_vertex_ = u;
    } else if ((u - u_limit) * (u_limit - c) >= 0) {  // vertex beyond the limit
      u = u_limit;
    } else {  // parabola opens downward: step by the golden ratio
      u = clamp_ahead(c + kGoldenRatio * (c - b));
    }
    if ((stop = EvaluateAt(u, &fu)) != Stop::kNone) return finish(stop);
    a = b, fa = fb;
    b = c, fb = fc;
    c = u, fc = fu;
  }
  if (fc < fb || c == b) {
    // The lowest point found lies on the box, at p (= c, or b when there was no room).
    // It is the minimum unless f is lower just inside; else that point makes a bracket.
    const double p = fc < fb ? c : b, fp = fc < fb ? fc : fb;
    const double inner = fc < fb ? b : a, f_inner = fc < fb ? fb : fa;
    const double tolerance = Tolerance(p);
    if (std::abs(p - inner) <= 2.0 * tolerance) return finish(Stop::kNone);
    const double u = p + std::copysign(tolerance, inner - p);
    double fu;
    if ((stop = EvaluateAt(u, &fu)) != Stop::kNone) return finish(stop);
    if (fu >= fp) return finish(Stop::kNone);
    a = inner, fa = f_inner;
    b = u, fb = fu;
    c = p, fc = fp;
  }
  const bool a_lower = fa <= fc;
  return finish(Brent(std::min(a, c), std::max(a, c), b, fb, a_lower ? a : c, a_lower ? fa : fc,
                      a_lower ? c : a, a_lower ? fc : fa));
}

Stop Minimizer::Brent(double a, double b, double x, double fx, double w, double fw, double v,
                      double fv) {
  // Brent 1973 ch. 5 as in Press et al. `Brent`, seeded with the bracket's three points.
  // e is the step before last, d the last: seeding both with the bracket's width lets the
  // first parabolic steps through the size test |p / q| < e / 2.
  double d = b - a, e = b - a;
  for (;;) {
    const double xm = 0.5 * (a + b);
    const double tol1 = Tolerance(x), tol2 = 2.0 * tol1;
    if (std::abs(x - xm) <= tol2 - 0.5 * (b - a)) return Stop::kNone;
    bool golden = true;
    if (std::abs(e) > tol1) {
      const double r = (x - w) * (fx - fv);
      double q = (x - v) * (fx - fw);
      double p = (x - v) * q - (x - w) * r;
      q = 2.0 * (q - r);
      if (q > 0) {
        p = -p;
      } else {
        q = -q;
      }
      const double e_before = e;
      e = d;
      if (std::abs(p) < std::abs(0.5 * q * e_before) && p > q * (a - x) && p < q * (b - x)) {
        d = p / q;
        const double u = x + d;
        if (ParabolasAgree(x, u, Curvature(x, fx, w, fw, v, fv))) return Stop::kNone;
        if (u - a < tol2 || b - u < tol2) {
          d = std::copysign(tol1, xm - x);
        } else if (std::abs(d) >= tol1) {
          last_vertex_ = u;
        }
        golden = false;
      }
    }
    if (golden) {
      e = x >= xm ? a - x : b - x;
      d = kGoldenSection * e;
    }
    const double u = std::abs(d) >= tol1 ? x + d : x + std::copysign(tol1, d);
    double fu;
    if (const Stop stop = EvaluateAt(u, &fu); stop != Stop::kNone) return stop;
    if (fu <= fx) {
      (u >= x ? a : b) = x;
      v = w, fv = fw;
      w = x, fw = fx;
      x = u, fx = fu;
    } else {
      (u < x ? a : b) = u;
      if (fu <= fw || w == x) {
        v = w, fv = fw;
        w = u, fw = fu;
      } else if (fu <= fv || v == x || v == w) {
        v = u, fv = fu;
      }
    }
  }
}

PowellSummary Minimizer::Run() {
  PowellSummary summary;
  w_.trial = w_.point;
  double f = 0.0;
  Stop stop = Evaluate(&f);
  summary.initial_cost = f;
  const auto finish = [&](PowellStatus status) {
    summary.final_cost = f;
    summary.evaluations = evaluations_;
    summary.status = status;
    return summary;
  };
  // After a stop inside a line the point has moved to the line's best value.
  const auto stopped = [&](Stop s) {
    f = std::min(f, best_f_);
    return s == Stop::kMaxEvaluations ? PowellStatus::kMaxEvaluations : PowellStatus::kFailed;
  };
  if (stop != Stop::kNone) return finish(PowellStatus::kFailed);

  if (!options_.warm_start_directions || !w_.has_directions) {
    w_.directions.setZero();
    for (int i = 0; i < n_; ++i) w_.directions(i, i) = options_.initial_step * w_.scale[i];
  }
  w_.steps.setOnes();
  // A run that did not converge may leave a poor set; the next warm start begins afresh.
  w_.has_directions = false;

  // Whether this iteration's lines start with their direction's full length (t = 1) rather
  // than their last step: the first, and the one that confirms a stop.
  bool full = true;
  while (summary.iterations < options_.max_iterations) {
    w_.start = w_.point;
    const double f_start = f;
    double largest_drop = 0.0;
    int largest = 0;
    for (int i = 0; i < n_; ++i) {
      if (!BeginLine(w_.directions.col(i).data(), f)) continue;
      stop = MinimizeLine(full ? 1.0 : w_.steps[i], std::numeric_limits<double>::quiet_NaN());
      if (stop != Stop::kNone) return finish(stopped(stop));
      w_.steps[i] =
          std::min(1.0, std::max(std::abs(best_t_), kMinStepTolerances * absolute_tolerance_));
      if (f - best_f_ > largest_drop) {
        largest_drop = f - best_f_;
        largest = i;
      }
      f = best_f_;
    }
    ++summary.iterations;
    w_.displacement = w_.point - w_.start;
    if (2.0 * std::abs(f_start - f) <=
            options_.ftol * (std::abs(f_start) + std::abs(f)) + options_.ftol_absolute ||
        (w_.displacement.array() / w_.scale.array()).abs().maxCoeff() <= options_.xtol) {
      if (full || !options_.frugal_lines) {
        w_.has_directions = true;
        return finish(PowellStatus::kConverged);
      }
      // Steps as small as the last ones may have stalled short of a lower valley farther
      // along a line: confirm with full steps.
      full = true;
      continue;
    }
    full = !options_.frugal_lines;
    // Extrapolate along the net displacement, as far as the box allows, to decide whether
    // it should join the directions (Press et al., `Powell`).
    if (!BeginLine(w_.displacement.data(), f) || !(t_high_ > 0)) continue;
    const double t_extrapolated = std::min(1.0, t_high_);
    double f_extrapolated;
    if ((stop = EvaluateAt(t_extrapolated, &f_extrapolated)) != Stop::kNone) {
      return finish(stopped(stop));
    }
    if (f_extrapolated >= f_start) continue;
    const double gain = f_start - f - largest_drop;
    const double loss = f_start - f_extrapolated;
    const double test =
        2.0 * (f_start - 2.0 * f + f_extrapolated) * gain * gain - largest_drop * loss * loss;
    if (test < 0.0) {
      stop = MinimizeLine(1.0, f_extrapolated);
      f = best_f_;
      if (stop != Stop::kNone) return finish(stopped(stop));
      w_.directions.col(largest) = w_.directions.col(n_ - 1);
      w_.directions.col(n_ - 1) = w_.displacement;
      w_.steps[largest] = w_.steps[n_ - 1];
      w_.steps[n_ - 1] = 1.0;
    } else if (f_extrapolated < f) {
      AcceptBest();  // keep the better extrapolated point even without the new direction
      f = best_f_;
    }
  }
  return finish(PowellStatus::kMaxIterations);
}

}  // namespace

void PowellWorkspace::Resize(int n) {
  if (point.size() == n) return;
  has_directions = false;
  directions.resize(n, n);
  steps.resize(n);
  point.resize(n);
  trial.resize(n);
  start.resize(n);
  displacement.resize(n);
  lower.resize(n);
  upper.resize(n);
  scale.resize(n);
}

PowellSummary MinimizePowell(PowellObjective objective, Eigen::Ref<Eigen::VectorXd> x,
                             const PowellOptions& options, PowellWorkspace& workspace) {
  Validate(x, options);
  const int n = static_cast<int>(x.size());
  workspace.Resize(n);
  workspace.point = x;
  if (options.lower.size()) {
    workspace.lower = options.lower;
  } else {
    workspace.lower.setConstant(-kInfinity);
  }
  if (options.upper.size()) {
    workspace.upper = options.upper;
  } else {
    workspace.upper.setConstant(kInfinity);
  }
  if (options.scale.size()) {
    workspace.scale = options.scale;
  } else {
    workspace.scale.setOnes();
  }
  try {
    const PowellSummary summary = Minimizer(objective, options, workspace).Run();
    x = workspace.point;
    return summary;
  } catch (...) {
    x = workspace.point;
    throw;
  }
}

PowellSummary MinimizePowell(PowellObjective objective, Eigen::Ref<Eigen::VectorXd> x,
                             const PowellOptions& options) {
  PowellWorkspace workspace;
  return MinimizePowell(objective, x, options, workspace);
}

}  // namespace violinhand
