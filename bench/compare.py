"""violinhand's hot parts side by side with what a user would pick instead.

Each comparison is a function taking the number of repeats and returning a Record; register
it with @comparison and it joins the run, the table and bench/results.json. Both sides get
the same inputs and must compute the same thing (`agree`); their times are medians over
repeats in which the two sides alternate, because these machines are noisy. A comparison
whose peer is not installed (PyTorch) raises Skipped and is left out with a notice. The end
to end lines hold the animation against the music itself: the peer's time is the music's
duration, so the ratio is seconds of music per second of computation.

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
clock_name = "wall"
clock = CLOCKS[clock_name]


@dataclass
class Record:
    name: str
    ours_s: float  # median seconds per call, ours
    peer_s: float  # the same for the peer
    ratio: float  # peer_s / ours_s: how many times faster ours is
    agree: bool  # both computed the same thing (same optimum or ours better, ...)
    details: dict[str, Any] = field(default_factory=dict)


class Skipped(Exception):
    """A comparison that cannot run here; the message says why."""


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


# The wrist solves on G below run both minimisers to these tolerances, tighter than the
# optimisation mode's (WristOptions' defaults), so that the two minima can be held against
# each other: G relative to 1e-8, each line to 1e-6 (scaled units for ours).
G_FTOL = 1e-8
G_LINE_TOLERANCE = 1e-6


def _tight_wrist_options() -> Any:
    import violinhand

    options = violinhand.WristOptions()
    options.powell_ftol = G_FTOL
    options.powell_xtol = G_LINE_TOLERANCE
    options.powell_line_tolerance = G_LINE_TOLERANCE
    options.powell_max_evaluations = 100000
    return options


def _scipy_powell_on_g(g: Any, x0: np.ndarray) -> Any:
    import scipy.optimize

    return scipy.optimize.minimize(
        g, x0, method="Powell", options={"ftol": G_FTOL, "xtol": G_LINE_TOLERANCE}
    )


def _equal_or_lower(ours_f: float, peer_f: float) -> bool:
    return ours_f <= peer_f + G_FTOL * (1.0 + abs(peer_f))


@comparison
def wrist_g_vs_scipy(repeats: int) -> Record:
    """One Powell wrist solve of the optimisation mode on G itself: the frame where the ring
    finger lands beside the middle finger held on the A string (first position), warm-started
    from the held frame's wrist. Ours entirely in C++; scipy's Powell calling the same G
    through the binding; the same tolerances."""
    import violinhand

    options = _tight_wrist_options()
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
        return _scipy_powell_on_g(g, x0)

    (ours_x, ours_summary), peer_result = ours(), peer()
    ours_s, peer_s = time_alternating(ours, peer, repeats)
    return Record(
        name="wrist G: powell vs scipy Powell",
        ours_s=ours_s,
        peer_s=peer_s,
        ratio=peer_s / ours_s,
        agree=_equal_or_lower(float(g(ours_x)), float(peer_result.fun)),
        details={
            "ours_evaluations": ours_summary["evaluations"],
            "peer_evaluations": int(peer_result.nfev),
            "ours_fun": float(g(ours_x)),
            "peer_fun": float(peer_result.fun),
            "ours_s_per_evaluation": ours_s / ours_summary["evaluations"],
            "peer_s_per_evaluation": peer_s / int(peer_result.nfev),
        },
    )


# The frames of wrist_g_frames_vs_scipy: the first ones with a stopped finger of this part.
G_FRAMES_PIECE = "corpus:mozart/k155/movement1"
G_FRAMES_FPS = 60.0
G_FRAMES = 120


def _frames_of_g(count: int) -> list[Any]:
    """G of the first `count` frames with a stopped finger of G_FRAMES_PIECE's first violin
    at G_FRAMES_FPS, each built from the pose the frame before left, the frames solved one
    after another by FrameSolver.solve (to these tolerances) as the optimisation mode goes
    through them."""
    import violinhand
    from violinhand import _core, training

    notes = violinhand.finger(violinhand.load_score(G_FRAMES_PIECE, part=0)).notes()
    violin = violinhand.Violin()
    # Enough of the timeline for `count` such frames: rests have none.
    frames = _core.constrained_frame_targets(
        notes, 4 * count, G_FRAMES_FPS, violinhand.Hand.adult(), violin
    )
    solver = violinhand.FrameSolver(violin=violin, options=_tight_wrist_options())
    dt_s = 1.0 / G_FRAMES_FPS
    pose = solver.rest_pose(float(frames["hand_position_x_m"][0]))
    objectives = []
    for k in range(min(count, len(frames["frame"]))):
        targets = training.frame_targets(frames, k)
        objectives.append(solver.objective(targets, pose, dt_s))
        pose = solver.solve(targets, pose, dt_s).pose
    return objectives


@comparison
def wrist_g_frames_vs_scipy(repeats: int) -> Record:
    """Powell on G frame after frame (_frames_of_g): each side minimises every frame's G from
    that frame's warm start, with wrist_g_vs_scipy's tolerances. The times are those of all
    the frames together. G has several valleys, and from the same start either local method
    may end in a lower one; agree: ours ends lower (beyond the tolerance) on at least as many
    frames as scipy's does. The details count both, and give both sides' median evaluations
    per frame and their sums of G."""
    objectives = _frames_of_g(G_FRAMES)

    def ours() -> list[Any]:
        return [g.minimize(g.start) for g in objectives]

    def peer() -> list[Any]:
        return [_scipy_powell_on_g(g, g.start) for g in objectives]

    ours_results, peer_results = ours(), peer()
    ours_f = [float(g(x)) for g, (x, _) in zip(objectives, ours_results, strict=True)]
    peer_f = [float(r.fun) for r in peer_results]
    pairs = list(zip(ours_f, peer_f, strict=True))
    peer_lower = sum(not _equal_or_lower(o, p) for o, p in pairs)
    ours_lower = sum(not _equal_or_lower(p, o) for o, p in pairs)
    ours_s, peer_s = time_alternating(ours, peer, repeats)
    return Record(
        name=f"wrist G, {len(objectives)} frames: powell vs scipy Powell",
        ours_s=ours_s,
        peer_s=peer_s,
        ratio=peer_s / ours_s,
        agree=ours_lower >= peer_lower,
        details={
            "piece": G_FRAMES_PIECE,
            "fps": G_FRAMES_FPS,
            "frames_ours_lower": ours_lower,
            "frames_peer_lower": peer_lower,
            "ours_median_evaluations": float(
                np.median([summary["evaluations"] for _, summary in ours_results])
            ),
            "peer_median_evaluations": float(np.median([r.nfev for r in peer_results])),
            "ours_g_sum": sum(ours_f),
            "peer_g_sum": sum(peer_f),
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


def numpy_tables(graph: Any) -> tuple[list[np.ndarray], list[np.ndarray]]:
    """The tables numpy_viterbi needs, from our cost: every note's unary efforts and every
    step's transition table, through the bindings."""
    unary = [graph.candidates(k)["unary"] for k in range(graph.note_count)]
    steps = [graph.transition_costs(k) for k in range(graph.note_count - 1)]
    return unary, steps


@comparison
def fingering_vs_numpy_viterbi(repeats: int) -> Record:
    """The fingering search on the first violin of Beethoven op. 18 no. 1/iv (1,607 notes)
    against an exact Viterbi programme in numpy on the same cost. The search works the costs
    out as it goes; numpy needs every step's table of them. The ratio holds the search
    against numpy handed the tables ready made (built outside its timing), the stricter bar:
    it is numpy's dynamic programme alone, the part a numpy user would write. The details
    also time numpy with building those tables from our cost (through the bindings, note by
    note), which a user without our search would have to pay, and that ratio. Both sides
    must find the same optimum."""
    import violinhand

    graph = violinhand.finger(violinhand.load_score("corpus:beethoven/opus18no1/movement4")).graph
    unary, steps = numpy_tables(graph)

    def ours() -> Any:
        return graph.solve("best_first")

    def peer() -> float:
        return numpy_viterbi(unary, steps)

    def peer_with_tables() -> float:
        return numpy_viterbi(*numpy_tables(graph))

    (_, summary), optimum = ours(), peer()
    ours_s, peer_s = time_alternating(ours, peer, repeats)
    ours_again_s, peer_with_tables_s = time_alternating(ours, peer_with_tables, repeats)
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
            "peer_with_tables_s": peer_with_tables_s,
            "ratio_with_tables": peer_with_tables_s / ours_again_s,
        },
    )


# ---- finger IK ----

# A wrist over the fingerboard (the C++ benchmark's typical wrist).
IK_WRIST_POSITION = np.array([0.06, -0.08, 0.03])
IK_WRIST_AXIS = np.array([0.3, 0.2, 1.0]) / np.linalg.norm([0.3, 0.2, 1.0])
IK_WRIST_ORIENTATION = np.concatenate([[np.cos(0.6)], np.sin(0.6) * IK_WRIST_AXIS])
IK_REACHED_M = 1e-6  # a pad within a micrometre of its target counts as on it


def reachable_ik_targets(hand: Any, count: int, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """Fingers in turn, each target the pad of a pose drawn uniformly inside the limits."""
    rng = np.random.default_rng(seed)
    digits = np.arange(count) % 4
    angles = np.tile(hand.relaxed_angles(), (count, 1, 1))
    for i, d in enumerate(digits):
        model = hand.digits[d]
        angles[i, d] = model.coupled_angles(rng.uniform(model.lower_limits, model.upper_limits))
    pads = hand.forward_kinematics(IK_WRIST_POSITION, IK_WRIST_ORIENTATION, angles).pad_points
    return digits, pads[np.arange(count), digits]


def scipy_ik(hand: Any, digit: int, target: np.ndarray) -> float:
    """least_squares (trust region reflective, bounded) from the relaxed pose on our forward
    kinematics; the residual, metres."""
    from scipy.optimize import least_squares

    model = hand.digits[digit]
    angles = hand.relaxed_angles()

    def residual(q: np.ndarray) -> np.ndarray:
        angles[digit] = model.coupled_angles(q)
        fk = hand.forward_kinematics(IK_WRIST_POSITION, IK_WRIST_ORIENTATION, angles)
        return fk.pad_points[digit] - target

    result = least_squares(
        residual,
        model.relaxed_angles,
        bounds=(model.lower_limits, model.upper_limits),
        xtol=1e-15,
        ftol=1e-15,
        gtol=1e-15,
    )
    return float(np.linalg.norm(result.fun))


@comparison
def ik_vs_scipy_least_squares(repeats: int) -> Record:
    """200 finger IK solves, reachable targets, started from the relaxed pose, inside the joint
    limits: our batch IK against scipy.optimize.least_squares (bounded) on the same forward
    kinematics. Both must put every pad on its target."""
    import violinhand

    count = 200
    hand = violinhand.Hand.adult()
    digits, targets = reachable_ik_targets(hand, count)

    def ours() -> Any:
        return hand.solve_ik_batch(digits, targets, IK_WRIST_POSITION, IK_WRIST_ORIENTATION)

    def peer() -> np.ndarray:
        return np.array([scipy_ik(hand, int(d), t) for d, t in zip(digits, targets, strict=True)])

    ours_result, peer_residual = ours(), peer()
    ours_s, peer_s = time_alternating(ours, peer, repeats)
    converged = ours_result.status == int(violinhand.IkStatus.CONVERGED)
    return Record(
        name=f"finger IK x{count} vs scipy least_squares",
        ours_s=ours_s,
        peer_s=peer_s,
        ratio=peer_s / ours_s,
        agree=bool(
            np.all(converged)
            and ours_result.residual_m.max() <= IK_REACHED_M
            and peer_residual.max() <= IK_REACHED_M
        ),
        details={
            "ours_max_residual_m": float(ours_result.residual_m.max()),
            "peer_max_residual_m": float(peer_residual.max()),
        },
    )


# ---- MLP training ----

MLP_LEARNING_RATE = 0.04  # the paper's (section 6.2)


def twist_examples(count: int, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """Inputs uniform in [-1, 1]^3 and a smooth 3-D map of them (rotation about z by an angle
    growing with z, and a sine): the shape of a fingertip-to-wrist-orientation map."""
    x = np.random.default_rng(seed).uniform(-1.0, 1.0, (count, 3))
    angle = 0.8 * x[:, 2]
    y = np.stack(
        [
            np.cos(angle) * x[:, 0] - np.sin(angle) * x[:, 1],
            np.sin(angle) * x[:, 0] + np.cos(angle) * x[:, 1],
            np.sin(2.0 * x[:, 2]),
        ],
        axis=1,
    )
    return x, y


def _mlp_training_line(
    layer_sizes: list[int], count: int, epochs: int, batch_size: int, repeats: int
) -> Record:
    """`epochs` epochs of SGD on `count` twist examples, ours against PyTorch on the CPU: the
    same topology, initial weights, example order, learning rate and batch size, in float64,
    so both must end with the same weights."""
    try:
        import torch
    except ImportError as error:
        raise Skipped("torch is not installed (pip install torch==2.13.0)") from error
    import violinhand

    x, y = twist_examples(count)
    net = violinhand.Mlp(layer_sizes, ["binary_sigmoid"] * (len(layer_sizes) - 1), seed=1)
    net.fit_scaling(x, y)
    arrays = net.to_arrays()
    inputs = torch.from_numpy(arrays["input_scale"] * x + arrays["input_offset"])
    targets = torch.from_numpy(arrays["output_scale"] * y + arrays["output_offset"])
    start = net.parameters

    def ours() -> Any:
        net.parameters = start
        return net.train(
            x,
            y,
            epochs=epochs,
            learning_rate=MLP_LEARNING_RATE,
            batch_size=batch_size,
            shuffle=False,
        )

    def peer() -> Any:
        layers: list[torch.nn.Module] = []
        for layer in range(len(arrays["activations"])):
            weights = arrays[f"layer{layer}/weights"]
            linear = torch.nn.Linear(weights.shape[1], weights.shape[0], dtype=torch.float64)
            with torch.no_grad():
                linear.weight.copy_(torch.from_numpy(weights))
                linear.bias.copy_(torch.from_numpy(arrays[f"layer{layer}/biases"]))
            layers += [linear, torch.nn.Sigmoid()]
        model = torch.nn.Sequential(*layers)
        optimizer = torch.optim.SGD(model.parameters(), lr=MLP_LEARNING_RATE)
        for _ in range(epochs):
            for first in range(0, count, batch_size):
                batch = slice(first, first + batch_size)
                optimizer.zero_grad()
                error = model(inputs[batch]) - targets[batch]
                (0.5 * (error**2).sum(dim=1).mean()).backward()
                optimizer.step()
            with torch.no_grad():  # the epoch-end cost that ours reports too
                cost = float(0.5 * ((model(inputs) - targets) ** 2).sum(dim=1).mean())
        return model, cost

    summary, (model, peer_cost) = ours(), peer()
    peer_parameters = np.concatenate(
        [
            np.concatenate([m.weight.detach().numpy().ravel(), m.bias.detach().numpy()])
            for m in model
            if isinstance(m, torch.nn.Linear)
        ]
    )
    weight_difference = float(np.abs(peer_parameters - net.parameters).max())
    ours_s, peer_s = time_alternating(ours, peer, repeats)
    topology = "-".join(map(str, layer_sizes))
    return Record(
        name=f"MLP {topology} {count // 1000}k x{epochs} batch {batch_size} vs torch",
        ours_s=ours_s,
        peer_s=peer_s,
        ratio=peer_s / ours_s,
        agree=weight_difference < 1e-9,
        details={
            "max_weight_difference": weight_difference,
            "ours_cost": summary.final_cost,
            "peer_cost": peer_cost,
            "torch": torch.__version__,
            "torch_threads": torch.get_num_threads(),
        },
    )


@comparison
def mlp_online_vs_torch(repeats: int) -> Record:
    """One epoch of online training (one example per update, the paper's) of the 3-6-3
    orientation network on 10,000 examples."""
    return _mlp_training_line([3, 6, 3], 10_000, 1, 1, repeats)


@comparison
def mlp_batch_vs_torch(repeats: int) -> Record:
    """Three epochs of mini-batch training (32 examples per update) of the 3-6-3 network on
    50,000 examples."""
    return _mlp_training_line([3, 6, 3], 50_000, 3, 32, repeats)


# ---- end to end ----

# The whole first violin part of Mozart's quartet K. 155, first movement (music21's corpus).
END_TO_END_PIECE = "mozart/k155/movement1"
END_TO_END_PART = "violin i"
END_TO_END_FPS = 60.0


def _animate_child(mode: str, clock_name: str) -> None:
    """Runs in a fresh process: animates the piece once and prints, as JSON, the computation's
    seconds, the music's, the frames, the process's memory before and at its peak (bytes), and
    what the motion reports about itself."""
    from music21 import corpus

    import violinhand

    def memory(field: str) -> int:
        # /proc/self/status, not getrusage: a child's ru_maxrss starts from the parent's
        # resident size at the fork, while VmHWM (the peak) starts afresh at the exec.
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith(field + ":"):
                return int(line.split()[1]) * 1024
        raise RuntimeError(f"/proc/self/status has no {field}")

    score = violinhand.load_score(corpus.parse(END_TO_END_PIECE), part=END_TO_END_PART)
    before = memory("VmRSS")
    timer = CLOCKS[clock_name]
    start = timer()
    performance = violinhand.animate(score, fps=END_TO_END_FPS, mode=mode, progress=False)
    compute_s = timer() - start
    peak = memory("VmHWM")
    music_s = float(np.max(score.onset_s + score.duration_s))
    finite = all(
        np.all(np.isfinite(a))
        for a in (
            performance.wrist_position,
            performance.wrist_orientation,
            performance.finger_angles,
            performance.fingertip_positions,
        )
    )
    print(
        json.dumps(
            {
                "compute_s": compute_s,
                "music_s": music_s,
                "frames": len(performance.time),
                "notes": len(score),
                "rss_before_bytes": before,
                "peak_rss_bytes": peak,
                "finite": bool(finite),
                "infeasible_frames": performance.infeasible_frames,
                "refingerings": performance.refingerings,
                "evaluations_per_frame": float(np.mean(performance.evaluations)),
            }
        )
    )


def _end_to_end_line(mode: str, repeats: int) -> Record:
    """Seconds of music per second of computation for violinhand.animate(mode=mode) at 60 fps
    on the whole part, each run in a fresh process (so that its peak memory is its own); the
    median of the runs. Agreement: a finite pose in every one of the piece's frames."""
    import subprocess

    from violinhand import api

    if mode not in api.MODES:
        raise Skipped(f"animate(mode={mode!r}) is not available (modes: {', '.join(api.MODES)})")
    runs = []
    for _ in range(max(1, repeats // 3)):  # a run is the whole piece: fewer repeats suffice
        child = subprocess.run(
            [sys.executable, __file__, "--animate-child", mode, "--clock", clock_name],
            check=True,
            capture_output=True,
            text=True,
        )
        runs.append(json.loads(child.stdout.splitlines()[-1]))
    compute_s = statistics.median(r["compute_s"] for r in runs)
    last = runs[-1]
    expected_frames = int(np.ceil(last["music_s"] * END_TO_END_FPS))
    return Record(
        name=f"end to end, {mode} mode, 60 fps (music s)",
        ours_s=compute_s,
        peer_s=last["music_s"],
        ratio=last["music_s"] / compute_s,
        agree=bool(all(r["finite"] for r in runs) and last["frames"] >= expected_frames),
        details={
            "piece": f"{END_TO_END_PIECE} {END_TO_END_PART}",
            "notes": last["notes"],
            "frames": last["frames"],
            "runs": len(runs),
            "peak_rss_mb": max(r["peak_rss_bytes"] for r in runs) / 1e6,
            "rss_before_mb": last["rss_before_bytes"] / 1e6,
            "infeasible_frames": last["infeasible_frames"],
            "refingerings": last["refingerings"],
            "evaluations_per_frame": last["evaluations_per_frame"],
        },
    )


@comparison
def end_to_end_optimize(repeats: int) -> Record:
    """The optimisation mode: Powell on G in every frame."""
    return _end_to_end_line("optimize", repeats)


@comparison
def end_to_end_nn(repeats: int) -> Record:
    """The NN mode: the wrist from the networks."""
    return _end_to_end_line("nn", repeats)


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


def duration(seconds: float) -> str:
    """A time in the unit that reads best: ns, us, ms or s."""
    for unit, scale in (("s", 1.0), ("ms", 1e-3), ("us", 1e-6)):
        if seconds >= scale:
            return f"{seconds / scale:.3g} {unit}"
    return f"{seconds / 1e-9:.3g} ns"


def details_text(details: dict[str, Any], digits: int = 10) -> str:
    return ", ".join(
        f"{k}={v:.{digits}g}" if isinstance(v, float) else f"{k}={v}" for k, v in details.items()
    )


def print_table(records: list[Record]) -> None:
    header = f"{'comparison':<44} {'ours':>10} {'peer':>10} {'ratio':>8}  agree  details"
    print(header)
    print("-" * len(header))
    for r in records:
        print(
            f"{r.name:<44} {duration(r.ours_s):>10} {duration(r.peer_s):>10} "
            f"{r.ratio:>7.1f}x  {'yes' if r.agree else 'NO':<5}  {details_text(r.details)}"
        )


def print_markdown(results: dict[str, Any]) -> None:
    """The table of a results.json in Markdown, for the README."""
    machine = results["machine"]
    print(
        f"{machine['cpu']}, {machine['cores']} cores; Python {machine['python']}, numpy "
        f"{machine['numpy']}, scipy {machine['scipy']}; {results['clock']} time, medians\n"
    )
    print("| comparison | ours | peer | ratio | agree | evidence |")
    print("|---|---:|---:|---:|:---:|---|")
    for r in results["records"]:
        print(
            f"| {r['name']} | {duration(r['ours_s'])} | {duration(r['peer_s'])} | "
            f"{r['ratio']:.3g}x | {'yes' if r['agree'] else 'NO'} | "
            f"{details_text(r['details'], 6)} |"
        )


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=7, help="timed samples per side")
    parser.add_argument("--only", default="", help="run comparisons whose name contains this")
    parser.add_argument("--clock", choices=sorted(CLOCKS), default="wall", help="what to time")
    parser.add_argument(
        "--output", type=Path, default=Path(__file__).with_name("results.json"), help="JSON out"
    )
    parser.add_argument(
        "--markdown", action="store_true", help="print --output's table as Markdown; run nothing"
    )
    parser.add_argument("--animate-child", metavar="MODE", help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.markdown:
        print_markdown(json.loads(args.output.read_text()))
        return 0
    global clock, clock_name
    clock_name = args.clock
    clock = CLOCKS[clock_name]
    if args.animate_child:
        _animate_child(args.animate_child, clock_name)
        return 0
    records = []
    for run in COMPARISONS:
        if args.only not in run.__name__:
            continue
        try:
            records.append(run(args.repeats))
        except Skipped as reason:
            print(f"{run.__name__}: skipped, {reason}")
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
