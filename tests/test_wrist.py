"""The wrist solve through the bindings: our Powell against scipy's on the same G."""

import numpy as np
import pytest
from scipy.optimize import minimize

import violinhand

# (finger, string, semitones) per stopped finger; first position: index on 2 semitones.
FRAMES = [
    (2, [(1, 2, 4)]),
    (2, [(1, 1, 4), (3, 0, 7)]),
    (9, [(0, 0, 9)]),
]


def targets_for(violin: violinhand.Violin, index_semitones: int, fingers: list) -> dict:
    state = np.zeros(4, dtype=np.int32)
    constrained = np.zeros(4, dtype=bool)
    target = np.zeros((4, 3))
    string = np.full(4, -1, dtype=np.int32)
    for finger, s, n in fingers:
        state[finger] = 3  # sound
        constrained[finger] = True
        string[finger] = s
        target[finger] = violin.stop_point(s, n).pad_target
    return {
        "state": state,
        "pad_constrained": constrained,
        "target": target,
        "string": string,
        "hand_position_x_m": violin.stop_distance(index_semitones),
    }


@pytest.mark.parametrize(("index_semitones", "fingers"), FRAMES)
def test_our_powell_reaches_scipys_value_or_lower(index_semitones: int, fingers: list) -> None:
    violin = violinhand.Violin()
    # Both minimisers run to scipy's tolerances, so that the comparison is of the methods.
    options = violinhand.WristOptions()
    options.powell_ftol = 1e-10
    options.powell_xtol = 1e-6
    options.powell_line_tolerance = 1e-6
    options.powell_max_evaluations = 100000
    solver = violinhand.FrameSolver(violin=violin, options=options)
    targets = targets_for(violin, index_semitones, fingers)
    rest = solver.rest_pose(targets["hand_position_x_m"])
    g = solver.objective(targets, rest, 1.0 / 60.0)
    start = g.start
    ours, summary = g.minimize(start)
    assert summary["status"] == "converged"
    assert summary["final_cost"] == pytest.approx(g(ours), abs=1e-12)
    assert summary["final_cost"] < summary["initial_cost"]
    theirs = minimize(g, start, method="Powell", options={"xtol": 1e-6, "ftol": 1e-10})
    assert theirs.success
    # Equal (to the tolerance both stop at) or lower.
    assert g(ours) <= theirs.fun + 1e-8 * (1.0 + abs(theirs.fun))
    # The terms add up to G.
    assert g.terms(ours).sum() == pytest.approx(g(ours), rel=1e-12)


def test_solve_puts_the_pad_on_its_stop() -> None:
    violin = violinhand.Violin()
    solver = violinhand.FrameSolver(violin=violin)
    targets = targets_for(violin, 2, [(0, 3, 2)])
    pose = solver.rest_pose(targets["hand_position_x_m"])
    for _ in range(3):
        solution = solver.solve(targets, pose, 1.0 / 60.0)
        pose = solution.pose
    assert solution.feasible
    assert solution.infeasible_finger == -1
    assert np.linalg.norm(solution.pad_points[0] - targets["target"][0]) <= 5e-4
    assert solution.g_terms.shape == (len(violinhand.G_TERM_NAMES),)
    assert solution.pose["angles"].shape == (5, 4)
    assert solution.pose["wrist_orientation"].shape == (4,)
    assert solution.g == pytest.approx(solution.g_terms.sum())


def test_bad_inputs_name_the_argument() -> None:
    violin = violinhand.Violin()
    solver = violinhand.FrameSolver(violin=violin)
    targets = targets_for(violin, 2, [(1, 2, 4)])
    rest = solver.rest_pose(targets["hand_position_x_m"])
    g = solver.objective(targets, rest, 1.0 / 60.0)
    with pytest.raises(ValueError, match=r"parameters must have shape \(6,\)"):
        g(np.zeros(5))
    with pytest.raises(ValueError, match="parameters"):
        g(np.full(6, np.nan))
    bad = dict(targets, target=np.zeros((3, 3)))
    with pytest.raises(ValueError, match=r"target must have shape \(4, 3\)"):
        solver.solve(bad, rest, 1.0 / 60.0)
    with pytest.raises(ValueError, match="dt_s"):
        solver.solve(targets, rest, 0.0)
    missing = {k: v for k, v in targets.items() if k != "state"}
    with pytest.raises(ValueError, match="'state'"):
        solver.solve(missing, rest, 1.0 / 60.0)
