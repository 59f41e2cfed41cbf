"""The console script: subcommand registry, exit statuses, one-line errors."""

import argparse
import subprocess
import sys
from pathlib import Path

import pytest

from violinhand import cli

ROOT = Path(__file__).resolve().parent.parent
OCTAVES = ROOT / "examples" / "g_major_broken_octaves.musicxml"


def test_score_prints_the_summary_and_the_notes(capsys: pytest.CaptureFixture[str]) -> None:
    assert cli.main(["score", str(OCTAVES), "--notes", "--tempo", "60"]) == cli.EXIT_OK
    out = capsys.readouterr().out.splitlines()
    assert out[0] == "Score(16 notes, 'Violin', measures 1-2, G3-G5, 8.0 s at quarter = 60)"
    assert len(out) == 2 + 16
    assert out[2].split()[:4] == ["0", "1", "1", "G3"]


def one_error_line(capsys: pytest.CaptureFixture[str]) -> str:
    captured = capsys.readouterr()
    lines = captured.err.splitlines()
    assert len(lines) == 1, captured.err
    return lines[0]


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (
            ["score", "missing.musicxml"],
            "violinhand: error: [Errno 2] no such score file: 'missing",
        ),
        (["score", str(OCTAVES), "--part", "Viola"], "no part named 'Viola'"),
        (["score", str(OCTAVES), "--part", "3"], "no part 3 in"),
        (["score", str(OCTAVES), "--tempo", "0"], "tempo must be between 10 and 1000"),
        (["score", str(OCTAVES), "--top-pitch", "70"], "the top pitch A#4"),
        (["score"], "the following arguments are required: score"),
        (["score", str(OCTAVES), "--tempo", "fast"], "invalid float value: 'fast'"),
        ([], "the following arguments are required: COMMAND"),
    ],
)
def test_bad_input_is_one_line_and_status_2(
    capsys: pytest.CaptureFixture[str], argv: list[str], message: str
) -> None:
    assert cli.main(argv) == cli.EXIT_BAD_INPUT
    line = one_error_line(capsys)
    assert line.startswith("violinhand: error: ")
    assert message in line


def test_help_exits_0(capsys: pytest.CaptureFixture[str]) -> None:
    assert cli.main(["score", "--help"]) == cli.EXIT_OK
    assert "--transpose-out-of-range" in capsys.readouterr().out


@pytest.fixture
def registry(monkeypatch: pytest.MonkeyPatch) -> None:
    """Commands registered by a test disappear after it."""
    monkeypatch.setattr(cli, "_COMMANDS", dict(cli._COMMANDS))


def no_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--flag", action="store_true")


def test_registered_commands_run_and_failures_map_to_statuses(
    registry: None, capsys: pytest.CaptureFixture[str]
) -> None:
    seen = []

    @cli.command("echo", "record the flag", no_arguments)
    def echo(args: argparse.Namespace) -> int:
        seen.append(args.flag)
        return 0

    @cli.command("broken", "fail inside", no_arguments)
    def broken(args: argparse.Namespace) -> int:
        raise RuntimeError("an index went wrong\nsecond line")

    @cli.command("interrupted", "as if Ctrl-C was pressed", no_arguments)
    def interrupted(args: argparse.Namespace) -> int:
        raise KeyboardInterrupt

    assert cli.main(["echo", "--flag"]) == 0 and seen == [True]
    assert cli.main(["broken"]) == cli.EXIT_INTERNAL_ERROR
    assert one_error_line(capsys) == (
        "violinhand: internal error: RuntimeError: an index went wrong second line"
    )

    @cli.command("unwritable", "as if the output directory were read-only", no_arguments)
    def unwritable(args: argparse.Namespace) -> int:
        raise PermissionError("output directory 'out' is not writable")

    assert cli.main(["unwritable"]) == cli.EXIT_BAD_INPUT
    assert one_error_line(capsys) == "violinhand: error: output directory 'out' is not writable"
    assert cli.main(["interrupted"]) == cli.EXIT_INTERRUPTED
    assert one_error_line(capsys) == "violinhand: interrupted"
    with pytest.raises(ValueError, match="registered twice"):
        cli.command("echo", "again", no_arguments)(echo)


def test_console_script_exits_2_without_a_traceback(tmp_path: Path) -> None:
    garbage = tmp_path / "scan.musicxml"
    garbage.write_bytes(b"\x00\xff not a score")
    script = Path(sys.executable).with_name("violinhand")
    done = subprocess.run(
        [str(script), "score", str(garbage)], capture_output=True, text=True, check=False
    )
    assert done.returncode == 2
    assert done.stderr.startswith(f"violinhand: error: could not read {garbage}: ")
    assert "Traceback" not in done.stderr and done.stderr.count("\n") == 1
