"""`make demo`'s script runs from a fresh directory and writes what it says it writes (the
Blender renders are left to tests/test_blender.py)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

from matplotlib.image import imread
from pxr import Usd

DEMO = Path(__file__).resolve().parent.parent / "examples" / "demo.py"
STEM = "g_major_broken_octaves"


def test_the_demo_writes_the_stage_scores_and_pictures(tmp_path) -> None:
    run = subprocess.run(
        [sys.executable, str(DEMO), "--no-render", "--docs", "docs"],
        cwd=tmp_path,
        capture_output=True,
        text=True,
    )
    assert run.returncode == 0, run.stderr
    out = tmp_path / "out"
    expected = {
        out / f"{STEM}.usda",
        out / f"{STEM}.fingered.musicxml",
        out / f"{STEM}.fingered.svg",
        out / f"{STEM}_contact_sheet.png",
        out / f"{STEM}_fingertips.png",
    }
    assert set(out.iterdir()) == expected
    for path in [*expected, tmp_path / "docs" / f"{STEM}_contact_sheet.png"]:
        assert f": {path.relative_to(tmp_path)}\n" in run.stdout
    # The fingering table (the paper's Table 1 layout) and the performance's summary.
    assert "total effort" in run.stdout and "16 notes, " in run.stdout
    stage = Usd.Stage.Open(str(out / f"{STEM}.usda"))
    assert stage.GetTimeCodesPerSecond() == 60.0
    small = imread(tmp_path / "docs" / f"{STEM}_contact_sheet.png")
    assert small.shape[1] == 720
