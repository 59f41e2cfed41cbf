"""The committed typing stubs of violinhand._core are generated, never hand-written."""

import subprocess
import sys
from pathlib import Path

COMMITTED = Path(__file__).resolve().parents[1] / "python" / "violinhand" / "_core.pyi"
# The flags of the Makefile's `stubs` target.
STUBGEN_FLAGS = ["--numpy-array-wrap-with-annotated", "--exit-code"]


def test_committed_stub_equals_a_fresh_generation(tmp_path: Path) -> None:
    subprocess.run(
        [sys.executable, "-m", "pybind11_stubgen", "violinhand._core", "-o", str(tmp_path)]
        + STUBGEN_FLAGS,
        check=True,
        capture_output=True,
    )
    generated = (tmp_path / "violinhand" / "_core.pyi").read_text()
    assert generated == COMMITTED.read_text(), (
        "python/violinhand/_core.pyi is stale: run make stubs"
    )
