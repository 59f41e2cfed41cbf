"""`violinhand animate`: the files it writes, its summary line, its options reaching the
performance, and outputs checked before any work."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from matplotlib.image import imread
from pxr import Usd

from violinhand import cli, usd

ROOT = Path(__file__).resolve().parent.parent
OCTAVES = ROOT / "examples" / "g_major_broken_octaves.musicxml"
# The piece is written in even eighth notes.
NOTES = 16


def _notes(stage: Usd.Stage, name: str) -> np.ndarray:
    return np.array(stage.GetDefaultPrim().GetAttribute(usd.NOTES_NAMESPACE + name).Get())


def test_animate_writes_the_stage_and_the_preview(tmp_path, capsys) -> None:
    stage_path, sheet = tmp_path / "octaves.usda", tmp_path / "octaves.png"
    argv = ["animate", str(OCTAVES), "-o", str(stage_path), "--fps", "24", "--tempo", "90"]
    assert cli.main([*argv, "--preview", str(sheet), "--mode", "optimize"]) == cli.EXIT_OK
    captured = capsys.readouterr()
    summary = captured.out.strip().splitlines()
    assert len(summary) == 1
    assert summary[0].startswith(f"{NOTES} notes, ") and " shifts, " in summary[0]
    assert f"; wrote {stage_path} and {sheet} (" in summary[0]
    assert "animate" in captured.err  # the progress bar
    image = imread(sheet)
    assert image.ndim == 3 and image[..., :3].std() > 0.05
    stage = Usd.Stage.Open(str(stage_path))
    assert stage.GetTimeCodesPerSecond() == stage.GetFramesPerSecond() == 24.0
    # --tempo 90: an eighth note lasts a third of a second.
    np.testing.assert_allclose(_notes(stage, "onset"), np.arange(NOTES) / 3.0, atol=1e-9)
    np.testing.assert_allclose(_notes(stage, "duration"), np.full(NOTES, 1.0 / 3.0), atol=1e-9)
    assert stage.GetEndTimeCode() >= 24.0 * NOTES / 3.0 - 1.0


def test_quiet_prints_nothing_and_writes_binary_usd(tmp_path, capsys) -> None:
    output = tmp_path / "q.usdc"
    argv = ["animate", str(OCTAVES), "-o", str(output), "--fps", "10", "--quiet"]
    assert cli.main(argv) == cli.EXIT_OK
    captured = capsys.readouterr()
    assert captured.out == "" and captured.err == ""
    stage = Usd.Stage.Open(str(output))
    assert stage.GetRootLayer().GetFileFormat().formatId == "usdc"
    assert len(_notes(stage, "pitch")) == NOTES


def test_a_smaller_hand_is_the_one_written(tmp_path, capsys) -> None:
    small, adult = tmp_path / "small.usda", tmp_path / "adult.usda"
    argv = ["animate", str(OCTAVES), "--fps", "10", "--quiet"]
    # NN mode's shipped networks learned the adult hand: it says so, and plays.
    with pytest.warns(UserWarning, match="learned a hand"):
        assert cli.main([*argv, "-o", str(small), "--hand-size", "0.8"]) == cli.EXIT_OK
    assert cli.main([*argv, "-o", str(adult)]) == cli.EXIT_OK

    def rest_lengths(path: Path) -> np.ndarray:
        stage = Usd.Stage.Open(str(path))
        rest = np.array(stage.GetPrimAtPath(usd.SKELETON_PATH).GetAttribute("restTransforms").Get())
        return np.linalg.norm(rest[1:, 3, :3], axis=1)  # every joint below the wrist

    np.testing.assert_allclose(rest_lengths(small), 0.8 * rest_lengths(adult), rtol=1e-6)


def test_networks_trained_for_the_hand_play_it_without_a_warning(tmp_path) -> None:
    weights = tmp_path / "small.npz"
    train = ["train", "--samples", "6", "--epochs", "5", "--hand-size", "0.8", "--quiet"]
    assert cli.main([*train, "-o", str(weights)]) == cli.EXIT_OK
    argv = ["animate", str(OCTAVES), "--fps", "10", "--quiet", "--weights", str(weights)]
    # Any warning fails the test (pyproject: filterwarnings = error).
    assert (
        cli.main([*argv, "-o", str(tmp_path / "small.usda"), "--hand-size", "0.8"]) == cli.EXIT_OK
    )
    with pytest.warns(UserWarning, match="learned a hand 128.0 mm long"):
        assert cli.main([*argv, "-o", str(tmp_path / "adult.usda")]) == cli.EXIT_OK


@pytest.mark.parametrize(
    ("output", "preview", "message"),
    [
        ("missing/out.usda", None, "does not exist"),
        ("out.fbx", None, ".usda, .usdc, .usdz"),
        ("out.usda", "missing/sheet.png", "does not exist"),
        ("out.usda", "sheet.gif", ".png"),
    ],
)
def test_bad_outputs_fail_before_any_work(tmp_path, capsys, output, preview, message) -> None:
    argv = ["animate", str(OCTAVES), "-o", str(tmp_path / output)]
    if preview:
        argv += ["--preview", str(tmp_path / preview)]
    assert cli.main(argv) == cli.EXIT_BAD_INPUT
    error = capsys.readouterr().err.splitlines()
    assert len(error) == 1 and error[0].startswith("violinhand: error:") and message in error[0]
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize(
    "extra",
    [
        ["--mode", "guess"],
        ["--fps", "0"],
        ["--hand-size", "-1"],
        ["--fps", "fast"],
        ["--weights", "missing.npz"],
    ],
)
def test_bad_options_are_one_line_errors(tmp_path, capsys, extra) -> None:
    argv = ["animate", str(OCTAVES), "-o", str(tmp_path / "out.usda"), *extra]
    assert cli.main(argv) == cli.EXIT_BAD_INPUT
    error = capsys.readouterr().err.splitlines()
    assert len(error) == 1 and error[0].startswith("violinhand: error:")
    assert list(tmp_path.iterdir()) == []
