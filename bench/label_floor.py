"""How well the wrist networks' labels are defined: the training-mode optimiser on held-out
frames from other starts.

The networks learn the training-mode optimiser's wrist (violinhand._core.solve_training_frames:
Powell on G from the reference wrist and starts-1 random starts around it, the feasible result
of lowest G). Where G has several minima of nearly the same value, which one a solve ends in
depends on its starts, not on the targets alone, and no learner of the targets can follow that
choice. On every `--stride`-th frame with a finger on the string of bench/nn_quality.py's
held-out pieces (optimisation mode, `--fps`), this solves each frame's example (its
constrained fingers alone) as the labels are made (4 starts, the draw nn_quality.py's
reference uses) and again from 4 other starts, from the
reference wrist alone and from 16 starts; with `--weights` whose file holds labellers
(training.load_labellers), also both sets of 4 starts relabelled by them, as train() makes its
labels. It reports

- how far each answer lies from the labels' (position mm, orientation degrees: mean, median,
  p95, share beyond 3 mm; relabelled answers from the relabelled labels), overall and for one
  finger and for two or more;
- their G: the median difference from the labels' G, and for answers more than 3 mm apart
  the G of both ends and at the midpoint of their parameters (a flat valley between them, or
  a ridge).

    python bench/label_floor.py [--stride 12] [--fps 60] [--threads 2] [--weights FILE]

prints Markdown tables (the README quotes them) and writes bench/label_floor.json.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

import numpy as np

import violinhand
from nn_quality import PIECES, errors, load, notes_of
from violinhand import _core, training

# Answers farther apart than this count as a different minimum: the accuracy goal's 3 mm.
APART_MM = 3.0
# The frame interval the training-mode solve steps the passive fingers by (as the C++'s).
TRAINING_DT_S = 1.0 / 60.0


LABELS = "labels (4 starts)"
RELABELLED = "labels, relabelled"


def variants(relabel: bool) -> dict[str, tuple[int, int, bool, str]]:
    """Solves: name -> (starts, seed, relabelled, the solve it is compared with)."""
    plain = {
        LABELS: (4, 0, False, LABELS),
        "4 other starts": (4, 1, False, LABELS),
        "reference wrist only": (1, 0, False, LABELS),
        "16 starts": (16, 0, False, LABELS),
    }
    if not relabel:
        return plain
    return {
        **plain,
        RELABELLED: (4, 0, True, LABELS),
        "4 other starts, relabelled": (4, 1, True, RELABELLED),
    }


def held_out_frames(fps: float, stride: int) -> dict[str, np.ndarray]:
    """Every stride-th frame with a constrained finger of the held-out pieces, with the
    frame index (the seed index of nn_quality.py's reference) and its piece."""
    hand, violin = violinhand.Hand.adult(), violinhand.Violin()
    parts: list[dict[str, np.ndarray]] = []
    for piece, (_, source, part, bars) in enumerate(PIECES):
        performance = violinhand.animate(
            load(source, part, bars), fps=fps, mode="optimize", progress=False
        )
        frames = _core.constrained_frame_targets(
            notes_of(performance), len(performance), fps, hand, violin
        )
        keep = np.arange(0, len(frames["frame"]), stride)
        chosen = {key: value[keep] for key, value in frames.items()}
        chosen["piece"] = np.full(len(keep), piece)
        parts.append(chosen)
    return {key: np.concatenate([p[key] for p in parts]) for key in parts[0]}


def solve(
    frames: dict[str, np.ndarray],
    starts: int,
    seed: int,
    threads: int,
    labellers: list[_core.WristNetworks],
) -> dict:
    options = violinhand.WristExampleOptions()
    options.starts = starts
    options.seed = seed
    options.threads = threads
    return _core.solve_training_frames(
        frames, frames["frame"], violinhand.Hand.adult(), violinhand.Violin(), options, labellers
    )


def g_along(frames: dict[str, np.ndarray], rows: np.ndarray, a: dict, b: dict) -> np.ndarray:
    """Training-mode G at a's answer, at the midpoint of a's and b's parameters and at b's,
    (len(rows), 3), of the frame's example as solve_training_frames solved it (the
    constrained fingers alone, no open string sounding)."""
    options = violinhand.WristExampleOptions()
    solver = violinhand.FrameSolver(options=options.wrist)
    examples = _core.example_frames(frames, violinhand.Violin())
    out = []
    for k in rows:
        targets = training.frame_targets(examples, k)
        g = solver.objective(targets, solver.rest_pose(targets["hand_position_x_m"]), TRAINING_DT_S)
        wa, wb = a["wrist"][k], b["wrist"][k]
        out.append([g(wa), g(0.5 * (wa + wb)), g(wb)])
    return np.array(out)


def spread(
    frames: dict[str, np.ndarray], labels: dict, other: dict, mask: np.ndarray
) -> dict[str, Any]:
    both = mask & labels["feasible"] & other["feasible"]
    position, orientation = errors(other["wrist"][both], labels["wrist"][both])
    apart = position > APART_MM
    g_labels, g_other = labels["g"][both], other["g"][both]
    report: dict[str, Any] = {
        "frames": int(both.sum()),
        "position_mm": [
            float(position.mean()),
            float(np.median(position)),
            float(np.percentile(position, 95)),
        ],
        "orientation_deg": [
            float(orientation.mean()),
            float(np.median(orientation)),
            float(np.percentile(orientation, 95)),
        ],
        "apart_share": float(apart.mean()),
        "g_difference_median": float(np.median(g_other - g_labels)),
        "g_labels_median": float(np.median(g_labels)),
        "lower_g_share": float(np.mean(g_other < g_labels - 1e-9)),
    }
    if apart.any():
        along = g_along(frames, np.flatnonzero(both)[apart], labels, other)
        ends = np.maximum(along[:, 0], along[:, 2])
        report["apart"] = {
            "frames": int(apart.sum()),
            "g_labels_median": float(np.median(g_labels[apart])),
            "g_other_median": float(np.median(g_other[apart])),
            "relative_g_difference_median": float(
                np.median(np.abs(g_other[apart] - g_labels[apart]) / g_labels[apart])
            ),
            "midpoint_g_median": float(np.median(along[:, 1])),
            "midpoint_rise_over_ends_median": float(np.median(along[:, 1] / ends)),
            "midpoint_above_both_share": float(np.mean(along[:, 1] > ends)),
        }
    return report


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--stride", type=int, default=12)
    parser.add_argument("--fps", type=float, default=60.0)
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--weights", type=Path, help="a network file with labellers")
    parser.add_argument("--output", type=Path, default=Path(__file__).with_name("label_floor.json"))
    args = parser.parse_args()

    frames = held_out_frames(args.fps, args.stride)
    pairs = frames["constrained"].sum(axis=1) >= 2
    labellers = [] if args.weights is None else training.load_labellers(args.weights)
    chosen = variants(bool(labellers))
    solves = {
        name: solve(frames, starts, seed, args.threads, labellers if relabelled else [])
        for name, (starts, seed, relabelled, _) in chosen.items()
    }
    labels = solves[LABELS]
    groups = {"all": np.ones(len(pairs), bool), "one finger": ~pairs, "two or more": pairs}
    report: dict[str, Any] = {
        "fps": args.fps,
        "stride": args.stride,
        "frames": int(len(pairs)),
        "labels_feasible_share": float(labels["feasible"].mean()),
        "evaluations_per_frame": {
            name: float(s["evaluations"].mean()) for name, s in solves.items()
        },
        "labellers": len(labellers),
        "variants": {
            f"{name} vs {chosen[name][3]}": {
                group: spread(frames, solves[chosen[name][3]], s, mask)
                for group, mask in groups.items()
            }
            for name, s in solves.items()
            if name != LABELS
        },
    }
    args.output.write_text(json.dumps(report, indent=2) + "\n")
    print_report(report)


def print_table(header: str, rows: list[str]) -> None:
    """A Markdown table: `header` (its cells between bars) and one line per row."""
    print(f"| {header} |")
    print("|---" * header.count("|") + "|---|")
    for row in rows:
        print(f"| {row} |")


def print_report(report: dict[str, Any]) -> None:
    """The report as main() wrote it, as two Markdown tables."""
    print(
        f"{report['frames']} held-out frames (every {report['stride']}th), labels feasible in "
        f"{100 * report['labels_feasible_share']:.1f} %"
    )
    print()
    rows = [
        (f"{name}, {group}", r)
        for name, by in report["variants"].items()
        for group, r in by.items()
    ]
    spread_rows = []
    for label, r in rows:
        position = " / ".join(f"{v:.1f}" for v in r["position_mm"])
        orientation = " / ".join(f"{v:.1f}" for v in r["orientation_deg"])
        spread_rows.append(
            f"{label} | {r['frames']} | {position} mm | {orientation} deg | "
            f"{100 * r['apart_share']:.1f} % | {r['g_difference_median']:.2g} "
            f"(labels' {r['g_labels_median']:.3g}) | {100 * r['lower_g_share']:.0f} %"
        )
    print_table(
        "answers vs answers | frames | position mean / median / p95 | orientation mean / "
        "median / p95 | > 3 mm apart | G - labels' G, median | lower G",
        spread_rows,
    )
    print()
    print_table(
        "more than 3 mm apart | frames | G labels / other, median | relative difference | "
        "G at the midpoint, median | midpoint / higher end, median | midpoint above both",
        [
            f"{label} | {a['frames']} | "
            f"{a['g_labels_median']:.3g} / {a['g_other_median']:.3g} | "
            f"{100 * a['relative_g_difference_median']:.1f} % | "
            f"{a['midpoint_g_median']:.3g} | {a['midpoint_rise_over_ends_median']:.2f} | "
            f"{100 * a['midpoint_above_both_share']:.0f} %"
            for label, r in rows
            if (a := r.get("apart")) is not None
        ],
    )
    print(
        "\nevaluations of G per frame: "
        + ", ".join(f"{name} {v:.0f}" for name, v in report["evaluations_per_frame"].items())
    )


if __name__ == "__main__":
    main()
