"""Determinism: the same score and options give identical fingerings and byte-identical USD,
in one process and from another one (a fresh interpreter: other hash seeds, other
allocations)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import violinhand

ROOT = Path(__file__).resolve().parent.parent
THIRDS = ROOT / "examples" / "g_major_broken_thirds.musicxml"
FPS = 20


def test_fingerings_are_identical_run_to_run() -> None:
    first, second = violinhand.finger(THIRDS), violinhand.finger(THIRDS)
    for name in ("string", "finger", "position", "frame", "cost"):
        np.testing.assert_array_equal(getattr(first, name), getattr(second, name), name)
    assert first.total_cost == second.total_cost


@pytest.mark.parametrize("suffix", [".usda", ".usdc"])
def test_usd_is_byte_identical_run_to_run_and_process_to_process(
    tmp_path: Path, suffix: str
) -> None:
    here = [tmp_path / f"here{k}{suffix}" for k in range(2)]
    for path in here:
        violinhand.animate(THIRDS, output=path, fps=FPS, progress=False)
    there = tmp_path / f"there{suffix}"
    script = Path(sys.executable).with_name("violinhand")
    subprocess.run(
        [str(script), "animate", str(THIRDS), "-o", str(there), "--fps", str(FPS), "--quiet"],
        check=True,
        timeout=600,
    )
    data = here[0].read_bytes()
    assert len(data) > 0
    assert here[1].read_bytes() == data
    assert there.read_bytes() == data
