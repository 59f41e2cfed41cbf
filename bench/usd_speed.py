"""Time to write one minute of music at 60 fps as USD (goal: at most 1 s).

Prints the median of several writes of each format, the frames per second of writing and
the file sizes. The performance comes from forward kinematics (tests/fk_performance.py):
the writer's cost depends on the frame count, not on how the motion was made.
"""

from __future__ import annotations

import statistics
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

from fk_performance import G_MAJOR, fk_performance  # noqa: E402
from violinhand import usd  # noqa: E402

MUSIC_S = 60.0
FPS = 60.0
NOTE_S = 0.25
REPEATS = 5


def main() -> None:
    notes = (G_MAJOR * int(MUSIC_S / NOTE_S / len(G_MAJOR) + 1))[: int(MUSIC_S / NOTE_S)]
    performance = fk_performance(fps=FPS, notes=notes, note_s=NOTE_S, lead_s=0.0)
    frames = len(performance.time)
    print(f"one minute of music: {len(notes)} notes, {frames} frames at {FPS:g} fps")
    with tempfile.TemporaryDirectory() as directory:
        for extension in usd.SUPPORTED_EXTENSIONS:
            path = Path(directory) / f"minute{extension}"
            times = []
            for _ in range(REPEATS):
                start = time.perf_counter()
                usd.write_usd(performance, path)
                times.append(time.perf_counter() - start)
            median = statistics.median(times)
            size_mb = path.stat().st_size / 1e6
            print(
                f"write {extension:6} median {median:6.3f} s  ({frames / median:7.0f} frames/s, "
                f"{size_mb:5.1f} MB, goal <= 1 s: {'met' if median <= 1.0 else 'MISSED'})"
            )


if __name__ == "__main__":
    main()
