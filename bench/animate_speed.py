"""violinhand.animate() end to end, the USD stage included, against the time the music lasts
(goal: at least 50 times faster than the music plays, in NN mode).

For each wrist mode animate() knows and each piece, the median of a few runs of
`animate(score, output=...usda)` from a loaded Score (fingering, motion, the .usda written),
split into the motion (Performance.compute_s) and the rest (fingering and writing), and how
much faster than real time the whole is. The pieces: the paper's piece 1 (6.75 s) and the
first 25 bars of the first violin of Mozart's quartet K. 155 (one minute, music21's corpus).
"""

from __future__ import annotations

import statistics
import tempfile
import time
from pathlib import Path

from music21 import corpus

import violinhand
from violinhand.api import MODES

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
FPS = 60.0
GOAL_TIMES_REAL_TIME = 50.0
REPEATS = 3


def pieces() -> dict[str, violinhand.Score]:
    excerpt = corpus.parse("mozart/k155/movement1").measures(1, 25)
    return {
        "piece 1 (broken octaves)": violinhand.load_score(
            EXAMPLES / "g_major_broken_octaves.musicxml"
        ),
        "K. 155 i, bars 1-25": violinhand.load_score(excerpt, part="violin i"),
    }


def main() -> None:
    print(f"animate() end to end at {FPS:g} fps, .usda written, median of {REPEATS} runs")
    with tempfile.TemporaryDirectory() as directory:
        output = Path(directory) / "piece.usda"
        for name, score in pieces().items():
            for mode in MODES:
                totals, motions = [], []
                for _ in range(REPEATS):
                    start = time.perf_counter()
                    performance = violinhand.animate(
                        score, output=output, fps=FPS, mode=mode, progress=False
                    )
                    totals.append(time.perf_counter() - start)
                    motions.append(performance.compute_s)
                total, motion = statistics.median(totals), statistics.median(motions)
                music_s = performance.duration_s
                speed = music_s / total
                goal = (
                    ""
                    if mode != "nn"
                    else (
                        f", goal >= {GOAL_TIMES_REAL_TIME:g}x: "
                        f"{'met' if speed >= GOAL_TIMES_REAL_TIME else 'MISSED'}"
                    )
                )
                print(
                    f"{name:26} {mode:9} {music_s:6.2f} s of music, {len(performance):6} frames:"
                    f" {total:6.3f} s ({motion:6.3f} s motion, {total - motion:5.3f} s fingering"
                    f" and USD), {speed:6.1f}x real time{goal}"
                )


if __name__ == "__main__":
    main()
