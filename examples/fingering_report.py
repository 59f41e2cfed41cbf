"""Finger the first-violin parts of the string quartets in music21's corpus and report how.

For every quartet movement music21 ships by Haydn, Mozart and Beethoven this loads the first
violin part, fingers it with `violinhand.finger` (adult hand, default weights) and prints one
row per part: notes, share of notes in first position, shifts and string crossings per 100
notes, and how many of the steps (a tone or a semitone) between two notes both in fifth
position or higher cross strings, per 100 (high passages should go up one string rather than
cross). `--show WORK START COUNT` prints the
fingering of a stretch of one part to look at by hand. Run from the repository:

    python examples/fingering_report.py [--markdown] [--summary]
    python examples/fingering_report.py --show mozart/k458/movement1 0 40
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import violinhand

QUARTETS = [
    *(f"haydn/opus1no1/movement{m}" for m in range(1, 6)),
    *(f"haydn/opus74no1/movement{m}" for m in range(1, 5)),
    *(f"mozart/k80/movement{m}" for m in range(1, 5)),
    *(f"mozart/k155/movement{m}" for m in range(1, 4)),
    *(f"mozart/k156/movement{m}" for m in range(1, 5)),
    *(f"mozart/k458/movement{m}" for m in range(1, 5)),
    *(f"beethoven/opus18no1/movement{m}" for m in range(1, 5)),
    "beethoven/opus18no3",
    "beethoven/opus18no4",
    "beethoven/opus18no5",
    *(f"beethoven/opus59no{n}/movement{m}" for n in range(1, 4) for m in range(1, 5)),
    "beethoven/opus74",
    "beethoven/opus132",
    "beethoven/opus133",
]
HIGH_POSITION = 5


def part_figures(fingering: violinhand.Fingering) -> dict[str, float]:
    """Per-part statistics of a fingering (counts per 100 notes)."""
    score = fingering.score
    n = len(fingering)
    step = np.diff(score.chord) != 0  # consecutive notes that do not sound together
    crossings = step & (np.diff(fingering.string) != 0)
    high = (fingering.position[1:] >= HIGH_POSITION) & (fingering.position[:-1] >= HIGH_POSITION)
    high &= np.abs(np.diff(score.pitch)) <= 2  # scale steps, not arpeggios
    high_steps = int(np.count_nonzero(step & high))
    return {
        "notes": n,
        "first_position": float(np.mean(fingering.position == 1)),
        "shifts_per_100": 100.0 * np.count_nonzero(np.diff(fingering.frame)) / n,
        "crossings_per_100": 100.0 * np.count_nonzero(crossings) / n,
        "high_crossings_per_100": (
            100.0 * np.count_nonzero(crossings & high) / high_steps if high_steps else float("nan")
        ),
        "high_steps": high_steps,
        "high_crossings": int(np.count_nonzero(crossings & high)),
    }


def summary_row(label: str, figures: list[dict[str, float]]) -> tuple[str, ...]:
    """One row for several parts: their notes, and their figures weighted by notes."""
    notes = sum(f["notes"] for f in figures)

    def mean(key: str) -> float:
        return sum(f[key] * f["notes"] for f in figures) / notes

    high_steps = sum(f["high_steps"] for f in figures)
    high = 100.0 * sum(f["high_crossings"] for f in figures) / high_steps if high_steps else 0.0
    return (
        label,
        f"{notes}",
        f"{100 * mean('first_position'):.0f} %",
        f"{mean('shifts_per_100'):.1f}",
        f"{mean('crossings_per_100'):.1f}",
        f"{high:.1f} of {high_steps}",
        "",
    )


def report(markdown: bool, summary_only: bool) -> None:
    header = (
        "part",
        "notes",
        "1st pos.",
        "shifts/100",
        "crossings/100",
        "high-step crossings/100",
        "ms",
    )
    rows = []
    by_composer: dict[str, list[dict[str, float]]] = {}
    for work in QUARTETS:
        score = violinhand.load_score(f"corpus:{work}")
        start = time.perf_counter()
        fingering = violinhand.finger(score)
        elapsed_ms = 1e3 * (time.perf_counter() - start)
        f = part_figures(fingering)
        by_composer.setdefault(work.split("/")[0], []).append(f)
        high = f["high_crossings_per_100"]
        rows.append(
            (
                f"{work} ({score.part_name})",
                f"{f['notes']}",
                f"{100 * f['first_position']:.0f} %",
                f"{f['shifts_per_100']:.1f}",
                f"{f['crossings_per_100']:.1f}",
                "-" if np.isnan(high) else f"{high:.1f}",
                f"{elapsed_ms:.0f}",
            )
        )
    if summary_only:
        rows = []
    for composer, figures in by_composer.items():
        rows.append(summary_row(f"{composer.capitalize()}, {len(figures)} parts", figures))
    everything = [f for figures in by_composer.values() for f in figures]
    rows.append(summary_row(f"all {len(everything)} parts", everything))
    if markdown:
        print("| " + " | ".join(header) + " |")
        print("|" + "|".join("---" for _ in header) + "|")
        for row in rows:
            print("| " + " | ".join(row) + " |")
        return
    widths = [max(len(r[c]) for r in [header, *rows]) for c in range(len(header))]
    for row in [header, *rows]:
        cells = zip(row, widths, strict=True)
        print("  ".join(cell.rjust(w) if c else cell.ljust(w) for c, (cell, w) in enumerate(cells)))


def show(work: str, start: int, count: int) -> None:
    fingering = violinhand.finger(violinhand.load_score(f"corpus:{work}"))
    lines = fingering.table().splitlines()
    print(lines[0])
    print("\n".join(lines[1 + start : 1 + start + count]))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--markdown", action="store_true", help="print the table as Markdown")
    parser.add_argument(
        "--summary", action="store_true", help="only the rows per composer and for all parts"
    )
    parser.add_argument(
        "--show", nargs=3, metavar=("WORK", "START", "COUNT"), help="print a stretch of one part"
    )
    args = parser.parse_args()
    if args.show:
        show(args.show[0], int(args.show[1]), int(args.show[2]))
    else:
        report(args.markdown, args.summary)


if __name__ == "__main__":
    main()
