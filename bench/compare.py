"""violinhand's hot parts side by side with what a user would pick instead.

Each comparison is a function taking the number of repeats and returning a Record; register
it with @comparison and it joins the run, the table and bench/results.json. Both sides get
the same inputs and must compute the same thing (`agree`); their times are medians over
repeats in which the two sides alternate, because these machines are noisy.

    python bench/compare.py [--repeats 7] [--only powell] [--clock wall|cpu]
                            [--output bench/results.json]

--clock cpu times this process's CPU seconds instead of the wall clock, for a machine that
others are loading (it would overstate a peer that computes on several threads).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import sys
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

# A timed sample lasts at least this long; fast calls are repeated inside it.
MIN_SAMPLE_S = 0.05
CLOCKS = {"wall": time.perf_counter, "cpu": time.process_time}
clock = CLOCKS["wall"]


@dataclass
class Record:
    name: str
    ours_s: float  # median seconds per call, ours
    peer_s: float  # the same for the peer
    ratio: float  # peer_s / ours_s: how many times faster ours is
    agree: bool  # both computed the same thing (same optimum or ours better, ...)
    details: dict[str, Any] = field(default_factory=dict)


COMPARISONS: list[Callable[[int], Record]] = []


def comparison(function: Callable[[int], Record]) -> Callable[[int], Record]:
    """Registers a comparison: a function (repeats) -> Record."""
    COMPARISONS.append(function)
    return function


def _calls_per_sample(function: Callable[[], Any]) -> int:
    start = time.perf_counter()
    function()
    once = time.perf_counter() - start
    return max(1, int(MIN_SAMPLE_S / max(once, 1e-9)))


def _sample(function: Callable[[], Any], calls: int) -> float:
    start = clock()
    for _ in range(calls):
        function()
    return (clock() - start) / calls


def time_alternating(
    ours: Callable[[], Any], peer: Callable[[], Any], repeats: int
) -> tuple[float, float]:
    """Median seconds per call of each side, the sides alternating first and second."""
    ours_calls, peer_calls = _calls_per_sample(ours), _calls_per_sample(peer)
    ours_times: list[float] = []
    peer_times: list[float] = []
    for repeat in range(repeats):
        if repeat % 2 == 0:
            ours_times.append(_sample(ours, ours_calls))
            peer_times.append(_sample(peer, peer_calls))
        else:
            peer_times.append(_sample(peer, peer_calls))
            ours_times.append(_sample(ours, ours_calls))
    return statistics.median(ours_times), statistics.median(peer_times)


def _powell_line(name: str, objective: Callable[[np.ndarray], float], repeats: int) -> Record:
    """Ours (minimize_powell on `objective`) vs scipy's Powell on the wrist-like frame 1,
    warm-started from frame 0's optimum, same tolerance and initial directions."""
    import scipy.optimize

    from violinhand import _core

    x0 = _core.WristLikeProblem.rest_state()
    scale = _core.WristLikeProblem.scale()
    initial_step = 0.1
    ftol = 1e-8
    xtol = 1e-6  # ours: scaled units; scipy: its line searches' relative tolerance / 100

    def ours() -> Any:
        return _core.minimize_powell(
            objective, x0, initial_step=initial_step, scale=scale, ftol=ftol, xtol=xtol
        )

    def peer() -> Any:
        return scipy.optimize.minimize(
            objective,
            x0,
            method="Powell",
            options={"ftol": ftol, "xtol": xtol, "direc": np.diag(initial_step * scale)},
        )

    ours_result, peer_result = ours(), peer()
    ours_s, peer_s = time_alternating(ours, peer, repeats)
    return Record(
        name=name,
        ours_s=ours_s,
        peer_s=peer_s,
        ratio=peer_s / ours_s,
        # Equal or lower minimum, to the tolerance both were given.
        agree=bool(ours_result.fun <= peer_result.fun + ftol * abs(peer_result.fun)),
        details={
            "ours_evaluations": ours_result.evaluations,
            "peer_evaluations": int(peer_result.nfev),
            "ours_fun": ours_result.fun,
            "peer_fun": float(peer_result.fun),
        },
    )


@comparison
def powell_vs_scipy(repeats: int) -> Record:
    """One warm-started wrist-like solve: ours entirely in C++, scipy calling the same C++
    objective through Python."""
    from violinhand import _core

    return _powell_line("powell vs scipy Powell", _core.WristLikeProblem(frame=1), repeats)


@comparison
def powell_vs_scipy_python_objective(repeats: int) -> Record:
    """The same solve with both minimisers calling the objective as a Python function, so
    that only the method and its evaluation count differ."""
    from violinhand import _core

    problem = _core.WristLikeProblem(frame=1)
    return _powell_line("powell vs scipy Powell (Python objective)", lambda x: problem(x), repeats)


@comparison
def wrist_g_vs_scipy(repeats: int) -> Record:
    """One Powell wrist solve of the optimisation mode on G itself: the frame where the ring
    finger lands beside the middle finger held on the A string (first position), warm-started
    from the held frame's wrist. Ours entirely in C++; scipy's Powell calling the same G
    through the binding; the same tolerances."""
    import scipy.optimize

    import violinhand

    ftol = 1e-8
    options = violinhand.WristOptions()
    options.powell_ftol = ftol
    options.powell_xtol = 1e-6
    options.powell_line_tolerance = 1e-6
    options.powell_max_evaluations = 100000
    violin = violinhand.Violin()
    solver = violinhand.FrameSolver(violin=violin, options=options)
    hand_x = violin.stop_distance(2)

    def targets(fingers: list[tuple[int, int, int]]) -> dict[str, Any]:
        t: dict[str, Any] = {
            "state": np.zeros(4, dtype=np.int32),
            "pad_constrained": np.zeros(4, dtype=bool),
            "target": np.zeros((4, 3)),
            "string": np.full(4, -1, dtype=np.int32),
            "hand_position_x_m": hand_x,
        }
        for finger, string, semitones in fingers:
            t["state"][finger] = 3  # sound
            t["pad_constrained"][finger] = True
            t["string"][finger] = string
            t["target"][finger] = violin.stop_point(string, semitones).pad_target
        return t

    held = targets([(1, 2, 4)])
    pose = solver.rest_pose(hand_x)
    for _ in range(5):
        pose = solver.solve(held, pose, 1.0 / 60.0).pose
    g = solver.objective(targets([(1, 2, 4), (2, 2, 5)]), pose, 1.0 / 60.0)
    x0 = g.start

    def ours() -> Any:
        return g.minimize(x0)

    def peer() -> Any:
        return scipy.optimize.minimize(g, x0, method="Powell", options={"ftol": ftol, "xtol": 1e-6})

    (ours_x, ours_summary), peer_result = ours(), peer()
    ours_s, peer_s = time_alternating(ours, peer, repeats)
    return Record(
        name="wrist G: powell vs scipy Powell",
        ours_s=ours_s,
        peer_s=peer_s,
        ratio=peer_s / ours_s,
        agree=bool(g(ours_x) <= peer_result.fun + ftol * (1.0 + abs(peer_result.fun))),
        details={
            "ours_evaluations": ours_summary["evaluations"],
            "peer_evaluations": int(peer_result.nfev),
            "ours_fun": float(g(ours_x)),
            "peer_fun": float(peer_result.fun),
        },
    )


@comparison
def usd_write_vs_set_transforms(repeats: int) -> Record:
    """Ten seconds of music at 60 fps to a .usda: our whole stage (hand, violin, bow, notes)
    against the hand's animation alone written the way the UsdSkel docs show, one
    SkelAnimation.SetTransforms(local matrices) per frame; both must play the same joints."""
    import tempfile

    from pxr import Gf, Usd, UsdSkel, Vt

    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
    from fk_performance import G_MAJOR, fk_performance
    from violinhand import _core, usd

    performance = fk_performance(fps=60.0, notes=G_MAJOR * 4, note_s=0.25, lead_s=0.0)
    frames = _core.skeleton_transforms(
        performance.wrist_position,
        performance.wrist_orientation,
        performance.finger_angles,
        performance.thumb_angles,
    )
    skeleton_space = frames["skeleton_transforms"]
    parents = _core.skeleton_joint_parents()
    joints = _core.skeleton_joint_paths()
    scratch = tempfile.TemporaryDirectory()
    ours_path, peer_path = Path(scratch.name) / "ours.usda", Path(scratch.name) / "peer.usda"

    def ours() -> Any:
        return usd.write_usd(performance, ours_path)

    def peer() -> Any:
        stage = Usd.Stage.CreateNew(str(peer_path))
        skeleton = UsdSkel.Skeleton.Define(stage, "/Hand")
        skeleton.CreateJointsAttr(joints)
        animation = UsdSkel.Animation.Define(stage, "/Hand/Motion")
        animation.CreateJointsAttr(joints)
        UsdSkel.BindingAPI.Apply(skeleton.GetPrim()).CreateAnimationSourceRel().SetTargets(
            [animation.GetPath()]
        )
        for frame, world in enumerate(skeleton_space):
            local = Vt.Matrix4dArray(
                [
                    Gf.Matrix4d(
                        (np.linalg.inv(world[p]) @ world[j] if p >= 0 else world[j]).T.tolist()
                    )
                    for j, p in enumerate(parents)
                ]
            )
            if frame == 0:
                skeleton.CreateRestTransformsAttr(local)
                skeleton.CreateBindTransformsAttr(
                    Vt.Matrix4dArray([Gf.Matrix4d(m.T.tolist()) for m in world])
                )
            animation.SetTransforms(local, float(frame))
        stage.Save()

    ours(), peer()
    ours_s, peer_s = time_alternating(ours, peer, repeats)
    worst = 0.0
    stages = [Usd.Stage.Open(str(path)) for path in (ours_path, peer_path)]
    queries = []
    for stage in stages:
        skeleton = next(p for p in stage.Traverse() if p.IsA(UsdSkel.Skeleton))
        queries.append(UsdSkel.Cache().GetSkelQuery(UsdSkel.Skeleton(skeleton)))
    for frame in range(0, len(performance.time), 37):
        a, b = (np.array(q.ComputeJointSkelTransforms(frame)) for q in queries)
        worst = max(worst, float(np.abs(a - b).max()))
    del queries, stages
    scratch.cleanup()
    return Record(
        name="usd write (10 s at 60 fps) vs SetTransforms",
        ours_s=ours_s,
        peer_s=peer_s,
        ratio=peer_s / ours_s,
        agree=worst < 1e-6,
        details={"frames": len(performance.time), "max_joint_difference_m": worst},
    )


def numpy_viterbi(unary: list[np.ndarray], steps: list[np.ndarray]) -> float:
    """Least total effort over all paths of a layered graph: unary[k] (K_k,) the notes' own
    efforts, steps[k] (K_k, K_k+1) the transition efforts (inf = impossible)."""
    cost = unary[0]
    for k, step in enumerate(steps):
        cost = np.min(cost[:, None] + step, axis=0) + unary[k + 1]
    return float(np.min(cost))


@comparison
def fingering_vs_numpy_viterbi(repeats: int) -> Record:
    """The fingering search on the first violin of Beethoven op. 18 no. 1/iv (1,607 notes)
    against an exact Viterbi programme in numpy on the same cost: the search works the costs
    out as it goes, numpy is handed every step's cost table from the bindings (built once,
    outside its timing; `tables_s` says how long that took). Both must find the same optimum."""
    import violinhand

    graph = violinhand.finger(violinhand.load_score("corpus:beethoven/opus18no1/movement4")).graph
    start = time.perf_counter()
    unary = [graph.candidates(k)["unary"] for k in range(graph.note_count)]
    steps = [graph.transition_costs(k) for k in range(graph.note_count - 1)]
    tables_s = time.perf_counter() - start

    def ours() -> Any:
        return graph.solve("best_first")

    def peer() -> float:
        return numpy_viterbi(unary, steps)

    (_, summary), optimum = ours(), peer()
    ours_s, peer_s = time_alternating(ours, peer, repeats)
    return Record(
        name="fingering search vs numpy Viterbi DP",
        ours_s=ours_s,
        peer_s=peer_s,
        ratio=peer_s / ours_s,
        agree=bool(abs(summary["total_cost"] - optimum) <= 1e-9 * max(1.0, abs(optimum))),
        details={
            "notes": graph.note_count,
            "candidates": summary["candidates"],
            "nodes_expanded": summary["nodes_expanded"],
            "ours_total_cost": summary["total_cost"],
            "peer_total_cost": optimum,
            "tables_s": tables_s,
        },
    )


def machine() -> dict[str, Any]:
    cpu = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    import scipy

    return {
        "cpu": cpu,
        "cores": os.cpu_count(),
        "python": platform.python_version(),
        "numpy": np.__version__,
        "scipy": scipy.__version__,
    }


def print_table(records: list[Record]) -> None:
    header = f"{'comparison':<44} {'ours':>11} {'peer':>11} {'ratio':>8}  agree  details"
    print(header)
    print("-" * len(header))
    for r in records:
        details = ", ".join(
            f"{k}={v:.10g}" if isinstance(v, float) else f"{k}={v}" for k, v in r.details.items()
        )
        print(
            f"{r.name:<44} {r.ours_s * 1e6:>9.1f}us {r.peer_s * 1e6:>9.1f}us "
            f"{r.ratio:>7.1f}x  {'yes' if r.agree else 'NO':<5}  {details}"
        )


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=7, help="timed samples per side")
    parser.add_argument("--only", default="", help="run comparisons whose name contains this")
    parser.add_argument("--clock", choices=sorted(CLOCKS), default="wall", help="what to time")
    parser.add_argument(
        "--output", type=Path, default=Path(__file__).with_name("results.json"), help="JSON out"
    )
    args = parser.parse_args(argv)
    global clock
    clock = CLOCKS[args.clock]
    records = [run(args.repeats) for run in COMPARISONS if args.only in run.__name__]
    print_table(records)
    args.output.write_text(
        json.dumps(
            {"machine": machine(), "clock": args.clock, "records": [asdict(r) for r in records]},
            indent=2,
        )
        + "\n"
    )
    return 0 if all(r.agree for r in records) else 1


if __name__ == "__main__":
    sys.exit(main())
