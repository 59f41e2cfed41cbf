"""How good the wrist networks are, side by side with the optimiser, on held-out frames.

The networks learn from fingertip configurations sampled by `violinhand train`; none of the
pieces below was among them. Each piece is animated in the optimisation mode, and every
frame with a finger on the string is compared (violinhand._core.compare_network_wrists) for
each kind of network in the weights (the paper's set and the single network):

- wrist position error (mm) and orientation error (degrees, the angle between the two
  orientations) of the networks' wrist against the optimisation mode's wrist in that frame,
  and against the training-mode optimiser on that frame's example, what the networks see
  and learn: its constrained fingers alone, without the frames before (on which the
  optimisation mode's wrist also depends) and without the fingers flying to or from their
  stops and the open strings sounding (which G follows and no example has). That reference
  is made as the labels were: from four starts, then relabelled by the weights' labellers
  (training.load_labellers); also from the four starts alone, and, relabelled, on the
  frame's whole targets (flights and open strings included);
- the share of frames in which IK from the frame before reaches every stop (within 0.5 mm)
  at the networks' wrist, before any repair, and after NN mode's reach steps (no polish);
- G of the optimisation mode at the networks' wrist and at the optimised one;
- each kind's NN-mode performance of the same piece: frames the reach steps moved onto the
  stops, frames the optimiser had to polish,
  infeasible frames, and how much faster than the music it is computed (CPU time of
  animate(), fingering included, beside the optimisation mode's).

    python bench/nn_quality.py [--weights FILE] [--fps 60]

prints a Markdown table (the README quotes it) and writes the figures to
bench/nn_quality.json.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path
from typing import Any

import numpy as np
from music21 import corpus

import violinhand
from violinhand import _core, training

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
# Held-out pieces: the paper's two (Table 1's scales) and string-quartet violin parts from
# music21's corpus, each (label, source, part index, bars).
PIECES = (
    ("paper piece 1", EXAMPLES / "g_major_broken_octaves.musicxml", None, None),
    ("paper piece 2", EXAMPLES / "g_major_broken_thirds.musicxml", None, None),
    ("Mozart K. 155/i, violin I", "mozart/k155/movement1", 0, (1, 16)),
    ("Mozart K. 458/i, violin I", "mozart/k458/movement1", 0, (1, 24)),
    ("Mozart K. 80/i, violin II", "mozart/k80/movement1", 1, (1, 16)),
)


def load(source: Any, part: int | None, bars: tuple[int, int] | None) -> violinhand.Score:
    if bars is None:
        return violinhand.load_score(source)
    excerpt = corpus.parse(source).measures(*bars)
    return violinhand.load_score(excerpt, part=part)


def rotation_quaternions(rotation_vectors: np.ndarray) -> np.ndarray:
    """(N, 4) unit quaternions w, x, y, z of (N, 3) rotation vectors."""
    angle = np.linalg.norm(rotation_vectors, axis=1)
    half = 0.5 * angle
    axis_scale = np.where(angle > 0.0, np.sin(half) / np.where(angle > 0.0, angle, 1.0), 0.5)
    return np.concatenate([np.cos(half)[:, None], rotation_vectors * axis_scale[:, None]], axis=1)


def errors(a: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Position error (mm) and orientation error (degrees) between wrist parameters (N, 6).
    Both rotation vectors turn the same reference orientation R0, so the angle between
    R0 exp(u) and R0 exp(v) is that between exp(u) and exp(v)."""
    position = 1000.0 * np.linalg.norm(a[:, :3] - b[:, :3], axis=1)
    cosine = np.abs(np.sum(rotation_quaternions(a[:, 3:]) * rotation_quaternions(b[:, 3:]), 1))
    return position, np.degrees(2.0 * np.arccos(np.minimum(cosine, 1.0)))


def timed(
    score: violinhand.Score, fps: float, mode: str, networks: _core.WristNetworks | None
) -> tuple[violinhand.Performance, float]:
    """The performance and the CPU seconds it took (fingering included): these machines are
    shared, and the synthesis runs on one thread."""
    start = time.process_time()
    performance = violinhand.animate(score, fps=fps, mode=mode, networks=networks, progress=False)
    return performance, time.process_time() - start


def notes_of(performance: violinhand.Performance) -> dict[str, np.ndarray]:
    """The notes as played (the performance's final fingering), as the C++ reads them."""
    n = performance.notes
    notes = {
        name: getattr(n, name)
        for name in ("onset_s", "duration_s", "pitch", "string", "finger", "position")
    }
    notes["hand_frame"] = n.hand_frame
    return notes


def compare(
    networks: _core.WristNetworks,
    performance: violinhand.Performance,
    labellers: list[_core.WristNetworks],
) -> dict[str, np.ndarray]:
    return _core.compare_network_wrists(
        networks,
        notes_of(performance),
        performance.wrist_position,
        performance.wrist_orientation,
        performance.finger_angles,
        performance.thumb_angles,
        performance.fps,
        violinhand.Hand.adult(),
        violinhand.Violin(),
        violinhand.WristExampleOptions(),
        labellers,
    )


def mean_and_p95(values: np.ndarray) -> list[float]:
    return [float(values.mean()), float(np.percentile(values, 95))]


def summarise(rows: list[dict[str, np.ndarray]], runs: list[dict[str, float]]) -> dict[str, Any]:
    c = {key: np.concatenate([r[key] for r in rows]) for key in rows[0]}
    # Each reference with the frames where it is feasible: (wrists, frames) by name.
    references = {
        "": (c["optimised"], np.ones(len(c["frame"]), dtype=bool)),
        "_vs_training": (c["relabelled"], c["training_feasible"]),
        "_vs_four_starts": (c["training"], c["training_feasible"]),
        "_vs_whole_frame": (c["relabelled_whole_frame"], c["whole_frame_feasible"]),
    }
    report: dict[str, Any] = {"frames": len(c["frame"])}
    for name, (reference, frames) in references.items():
        position, orientation = errors(c["predicted"][frames], reference[frames])
        report[f"position{name}_mm"] = mean_and_p95(position)
        report[f"orientation{name}_deg"] = mean_and_p95(orientation)
    music = sum(r["music_s"] for r in runs)
    return {
        **report,
        "reaches_share": float(c["reaches"].mean()),
        "reaches_after_steps_share": float(c["reaches_after_steps"].mean()),
        "feasible_share": float(c["feasible"].mean()),
        "g_optimised_median": float(np.median(c["g_optimised"])),
        "g_networks_median": float(np.median(c["g_predicted"])),
        "g_optimised_mean": float(np.mean(c["g_optimised"])),
        "g_networks_mean": float(np.mean(c["g_predicted"])),
        "polished_share": sum(r["polished"] for r in runs) / sum(r["frames"] for r in runs),
        "reached_share": sum(r["reached"] for r in runs) / sum(r["frames"] for r in runs),
        "infeasible_frames": int(sum(r["infeasible"] for r in runs)),
        "times_real_time": music / sum(r["compute_s"] for r in runs),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--weights", type=Path, default=training.DEFAULT_WEIGHTS)
    parser.add_argument("--fps", type=float, default=60.0)
    parser.add_argument("--output", type=Path, default=Path(__file__).with_name("nn_quality.json"))
    args = parser.parse_args()

    kinds = {
        kind: training.load_wrist_networks(args.weights, kind) for kind in training.NETWORK_KINDS
    }
    labellers = training.load_labellers(args.weights)
    rows: dict[str, list] = {kind: [] for kind in kinds}
    runs: dict[str, list] = {kind: [] for kind in (*kinds, "optimize")}
    polished = violinhand.WRIST_SOURCES.index("polished")
    reached = violinhand.WRIST_SOURCES.index("reached")
    scores = [load(source, part, bars) for _, source, part, bars in PIECES]
    for (label, *_), score in zip(PIECES, scores, strict=True):
        optimised, cpu_s = timed(score, args.fps, "optimize", None)
        music_s = optimised.duration_s
        runs["optimize"].append(
            {
                "music_s": music_s,
                "compute_s": cpu_s,
                "frames": len(optimised),
                "polished": 0,
                "reached": 0,
                "infeasible": optimised.infeasible_frames,
            }
        )
        for kind, networks in kinds.items():
            rows[kind].append(compare(networks, optimised, labellers))
            nn, cpu_s = timed(score, args.fps, "nn", networks)
            runs[kind].append(
                {
                    "music_s": music_s,
                    "compute_s": cpu_s,
                    "frames": len(nn),
                    "polished": int(np.count_nonzero(nn.wrist_source == polished)),
                    "reached": int(np.count_nonzero(nn.wrist_source == reached)),
                    "infeasible": nn.infeasible_frames,
                }
            )
        print(f"{label}: {len(score)} notes, {music_s:.1f} s of music", flush=True)

    report: dict[str, Any] = {
        "fps": args.fps,
        "pieces": [p[0] for p in PIECES],
        "labellers": len(labellers),
        "kinds": {},
    }
    for kind, networks in kinds.items():
        report["kinds"][kind] = {
            "weights": networks.parameter_count,
            **summarise(rows[kind], runs[kind]),
        }
    opt = runs["optimize"]
    report["optimize_times_real_time"] = sum(r["music_s"] for r in opt) / sum(
        r["compute_s"] for r in opt
    )
    report["optimize_infeasible_frames"] = int(sum(r["infeasible"] for r in opt))
    args.output.write_text(json.dumps(report, indent=2) + "\n")

    print()
    print("| | " + " | ".join(kinds) + " |")
    print("|---|" + "---|" * len(kinds))
    lines = [
        ("weights", lambda k: f"{k['weights']:,}"),
        (
            "position error vs optimisation mode, mean / p95",
            lambda k: "{:.1f} / {:.1f} mm".format(*k["position_mm"]),
        ),
        (
            "orientation error vs optimisation mode, mean / p95",
            lambda k: "{:.1f} / {:.1f} deg".format(*k["orientation_deg"]),
        ),
        (
            "position error vs training-mode optimiser (example, as the labels), mean / p95",
            lambda k: "{:.1f} / {:.1f} mm".format(*k["position_vs_training_mm"]),
        ),
        (
            "orientation error vs training-mode optimiser (example, as the labels), mean / p95",
            lambda k: "{:.1f} / {:.1f} deg".format(*k["orientation_vs_training_deg"]),
        ),
        (
            "position error vs training-mode optimiser (example, 4 starts alone), mean / p95",
            lambda k: "{:.1f} / {:.1f} mm".format(*k["position_vs_four_starts_mm"]),
        ),
        (
            "orientation error vs training-mode optimiser (example, 4 starts alone), mean / p95",
            lambda k: "{:.1f} / {:.1f} deg".format(*k["orientation_vs_four_starts_deg"]),
        ),
        (
            "position error vs training-mode optimiser (whole frame), mean / p95",
            lambda k: "{:.1f} / {:.1f} mm".format(*k["position_vs_whole_frame_mm"]),
        ),
        (
            "orientation error vs training-mode optimiser (whole frame), mean / p95",
            lambda k: "{:.1f} / {:.1f} deg".format(*k["orientation_vs_whole_frame_deg"]),
        ),
        (
            "IK reaches every stop at the networks' wrist",
            lambda k: f"{100 * k['reaches_share']:.1f} %",
        ),
        (
            "IK reaches every stop after NN mode's reach steps",
            lambda k: f"{100 * k['reaches_after_steps_share']:.1f} %",
        ),
        (
            "G median: networks' wrist / optimised",
            lambda k: f"{k['g_networks_median']:.3g} / {k['g_optimised_median']:.3g}",
        ),
        (
            "NN mode: frames moved onto the stops by the reach steps",
            lambda k: f"{100 * k['reached_share']:.1f} %",
        ),
        (
            "NN mode: frames polished by the optimiser",
            lambda k: f"{100 * k['polished_share']:.1f} %",
        ),
        ("NN mode: infeasible frames", lambda k: f"{k['infeasible_frames']}"),
        ("NN mode: times faster than the music (CPU)", lambda k: f"{k['times_real_time']:.1f}"),
    ]
    for name, cell in lines:
        print(f"| {name} | " + " | ".join(cell(report["kinds"][k]) for k in kinds) + " |")
    first = report["kinds"][next(iter(kinds))]
    print(
        f"\n{len(PIECES)} pieces, {first['frames']} frames with a finger on the string; the "
        f"optimisation mode {report['optimize_times_real_time']:.1f} times faster than the "
        f"music (CPU), {report['optimize_infeasible_frames']} infeasible frames"
    )


if __name__ == "__main__":
    main()
