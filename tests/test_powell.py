"""minimize_powell against scipy.optimize.minimize(method="Powell") on the same objectives."""

from collections.abc import Callable

import numpy as np
import pytest
import scipy.optimize

import violinhand
from violinhand import PowellStatus, _core

# Both minimisers run to the limits of double precision in the comparisons.
TIGHT = {"ftol": 1e-13, "xtol": 1e-10}
SCIPY_TIGHT = {"ftol": 1e-13, "xtol": 1e-10, "maxfev": 200_000}


def no_worse_than(ours: float, reference: float) -> bool:
    """Equal or lower, up to the rounding noise of f near its minimum."""
    return ours <= reference + 1e-12 + 1e-9 * abs(reference)


def rotated_quadratic(n: int, condition: float, seed: int) -> Callable[[np.ndarray], float]:
    rng = np.random.default_rng(seed)
    q, _ = np.linalg.qr(rng.standard_normal((n, n)))
    a = q @ np.diag(condition ** (np.arange(n) / (n - 1))) @ q.T
    c = np.linspace(-1.0, 1.0, n)
    return lambda x: float(0.5 * (x - c) @ a @ (x - c))


def penalised_quadratic(x: np.ndarray) -> float:
    """A quadratic whose minimum violates two one-sided penalties max(0, g.x - h)^2."""
    base = rotated_quadratic(6, 30.0, 7)(x)
    g = np.array([[1.0, 0.5, 0.0, -0.5, 0.2, 0.0], [0.0, 0.3, 1.0, 0.0, -0.4, 0.6]])
    violation = np.maximum(0.0, g @ x - np.array([-0.2, 0.1]))
    return float(base + 100.0 * violation @ violation)


OBJECTIVES = {
    "rosenbrock 2-D": (scipy.optimize.rosen, np.array([-1.2, 1.0])),
    "rosenbrock 5-D": (scipy.optimize.rosen, np.array([-1.2, 1.0, -1.2, 1.0, -1.2])),
    "rotated quadratic 6-D": (rotated_quadratic(6, 1e4, 1), np.zeros(6)),
    "rotated quadratic 12-D": (rotated_quadratic(12, 1e3, 2), np.zeros(12)),
    "penalised quadratic": (penalised_quadratic, np.zeros(6)),
}


@pytest.mark.parametrize("name", OBJECTIVES)
def test_as_low_as_scipy(name: str) -> None:
    fun, x0 = OBJECTIVES[name]
    ours = violinhand.minimize_powell(fun, x0, max_evaluations=200_000, **TIGHT)
    theirs = scipy.optimize.minimize(fun, x0, method="Powell", options=SCIPY_TIGHT)
    assert ours.status == PowellStatus.CONVERGED
    assert no_worse_than(ours.fun, theirs.fun), (ours.fun, theirs.fun)
    assert ours.fun == pytest.approx(fun(ours.x), abs=0)
    assert ours.initial_fun == fun(x0)
    assert ours.x.shape == x0.shape
    assert ours.x.dtype == np.float64


def test_wrist_like_problem_runs_in_cpp_with_the_same_result() -> None:
    problem = _core.WristLikeProblem(frame=1)
    x0, scale = problem.rest_state(), problem.scale()
    in_cpp = violinhand.minimize_powell(problem, x0, scale=scale)
    through_python = violinhand.minimize_powell(lambda x: problem(x), x0, scale=scale)
    np.testing.assert_array_equal(in_cpp.x, through_python.x)
    assert in_cpp.evaluations == through_python.evaluations
    theirs = scipy.optimize.minimize(problem, x0, method="Powell", options=SCIPY_TIGHT)
    assert in_cpp.status == PowellStatus.CONVERGED
    # Default tolerances against scipy's tight optimum: within ftol.
    assert in_cpp.fun <= theirs.fun * (1 + 1e-8)
    # Frame 0's optimum is the rest state, where every term is 0.
    assert _core.WristLikeProblem(frame=0)(x0) == pytest.approx(0.0, abs=1e-20)


@pytest.mark.parametrize(
    ("fun", "x0", "lower", "upper"),
    [
        # Rosenbrock's valley cut off before (1, 1).
        (scipy.optimize.rosen, [-1.5, -0.5], [-1.5, -0.5], [0.8, 0.5]),
        # A quadratic whose minimum lies outside; one side unbounded.
        (
            rotated_quadratic(4, 50.0, 3),
            [0.0, 0.0, 0.0, 0.5],
            [-2, -0.5, -2, 0.2],
            [0, 2, np.inf, 2],
        ),
    ],
    ids=["rosenbrock", "quadratic"],
)
def test_bounds_hold_at_every_evaluation(
    fun: Callable[[np.ndarray], float], x0: list[float], lower: list[float], upper: list[float]
) -> None:
    lo, hi = np.array(lower, dtype=float), np.array(upper, dtype=float)
    seen: list[np.ndarray] = []

    def recording(x: np.ndarray) -> float:
        seen.append(x)
        return fun(x)

    ours = violinhand.minimize_powell(recording, np.array(x0, dtype=float), lo, hi, **TIGHT)
    assert len(seen) == ours.evaluations
    points = np.array(seen)
    assert np.all(points >= lo) and np.all(points <= hi)
    assert len({p.tobytes() for p in seen}) > len(seen) // 2, "each call gets its own array"
    bounds = scipy.optimize.Bounds(lo, hi)
    theirs = scipy.optimize.minimize(
        fun, np.array(x0, dtype=float), method="Powell", bounds=bounds, options=SCIPY_TIGHT
    )
    assert no_worse_than(ours.fun, theirs.fun), (ours.fun, theirs.fun)


def test_max_evaluations_is_respected() -> None:
    calls = 0

    def counting(x: np.ndarray) -> float:
        nonlocal calls
        calls += 1
        return scipy.optimize.rosen(x)

    result = violinhand.minimize_powell(counting, np.array([-1.2, 1.0, -1.2]), max_evaluations=40)
    assert result.status == PowellStatus.MAX_EVALUATIONS
    assert calls == result.evaluations == 40
    assert result.fun == scipy.optimize.rosen(result.x)


def test_non_finite_value_fails_without_raising() -> None:
    def nan_beyond_half(x: np.ndarray) -> float:
        return float("nan") if x[0] > 0.5 else (x[0] - 1) ** 2 + x[1] ** 2

    result = violinhand.minimize_powell(nan_beyond_half, np.array([0.0, 0.3]))
    assert result.status == PowellStatus.FAILED
    assert np.isfinite(result.fun) and result.fun == nan_beyond_half(result.x)


class ObjectiveError(Exception):
    pass


def test_exception_in_the_objective_propagates_unchanged() -> None:
    def failing(x: np.ndarray) -> float:
        raise ObjectiveError("no value here")

    with pytest.raises(ObjectiveError, match="no value here"):
        violinhand.minimize_powell(failing, np.zeros(3))


def test_objective_returning_no_number_is_a_type_error() -> None:
    with pytest.raises(TypeError):
        violinhand.minimize_powell(lambda x: None, np.zeros(2))
    with pytest.raises(TypeError, match="fun must be callable"):
        violinhand.minimize_powell(3.0, np.zeros(2))


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"x0": np.zeros((2, 2))}, r"x0 must have shape \(n,\), got \(2, 2\)"),
        ({"x0": np.array([0.0, np.nan])}, "x0 must be finite"),
        ({"x0": np.zeros(0)}, "x0 must have at least one element"),
        ({"lower": np.zeros(3)}, r"lower must have shape \(2,\), like x0, got \(3,\)"),
        ({"upper": np.zeros((2, 1))}, "upper must have shape"),
        ({"lower": np.array([0.0, 1.0]), "upper": np.array([1.0, 0.5])}, r"lower\[1\]"),
        ({"lower": np.array([0.5, 0.5])}, r"x0\[0\] = 0 lies outside .* = \[0.5, inf\]"),
        ({"lower": np.array([np.nan, 0.0])}, r"lower\[0\] = nan is NaN"),
        ({"scale": np.array([1.0, -1.0])}, r"scale\[1\]"),
        ({"xtol": 0.0}, "xtol"),
        ({"ftol": -1.0}, "ftol"),
        ({"initial_step": 0.0}, "initial_step"),
        ({"max_evaluations": 0}, "max_evaluations"),
        ({"max_iterations": -1}, "max_iterations"),
    ],
)
def test_bad_input_names_the_argument(kwargs: dict, message: str) -> None:
    arguments = {"fun": lambda x: float(x @ x), "x0": np.zeros(2), **kwargs}
    with pytest.raises(ValueError, match=message):
        violinhand.minimize_powell(**arguments)


def test_wrist_like_problem_checks_its_input() -> None:
    problem = _core.WristLikeProblem(frame=3)
    with pytest.raises(ValueError, match=r"x must have shape \(6,\)"):
        problem(np.zeros(5))
    with pytest.raises(ValueError, match=r"x0 must have shape \(6,\)"):
        violinhand.minimize_powell(problem, np.zeros(4))
    with pytest.raises(ValueError, match="frame"):
        _core.WristLikeProblem(frame=-1)
