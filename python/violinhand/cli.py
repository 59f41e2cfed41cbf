"""The `violinhand` console script.

Each subcommand is a function registered with `@command(name, help, configure)`, where
`configure` adds its arguments to its parser. Bad input (ValueError; a missing file or
directory, an output path that cannot be written) prints one line `violinhand: error: ...`
and exits 2; any other failure prints one line and exits 1; Ctrl-C exits 130. Files are
only ever written atomically, so an interrupted run leaves none half-written.
"""

from __future__ import annotations

import argparse
import inspect
import sys
import time
from collections.abc import Callable, Sequence
from typing import NoReturn

from violinhand._core import Hand
from violinhand.api import MODES, animate, finger
from violinhand.files import check_output_path
from violinhand.score import DEFAULT_TOP_PITCH, Score, load_score

EXIT_OK = 0
EXIT_INTERNAL_ERROR = 1
EXIT_BAD_INPUT = 2
EXIT_INTERRUPTED = 130  # 128 + SIGINT, as shells report it

# What the user can fix: bad values and files, missing or unwritable paths.
BAD_INPUT = (ValueError, FileNotFoundError, IsADirectoryError, NotADirectoryError, PermissionError)

Configure = Callable[[argparse.ArgumentParser], None]
Run = Callable[[argparse.Namespace], int]

# name -> (one-line help, configure, run), in registration order.
_COMMANDS: dict[str, tuple[str, Configure, Run]] = {}


def command(name: str, help: str, configure: Configure) -> Callable[[Run], Run]:
    """Register the decorated function as subcommand `name`; it returns the exit status."""

    def register(run: Run) -> Run:
        if name in _COMMANDS:
            raise ValueError(f"subcommand {name!r} is registered twice")
        _COMMANDS[name] = (help, configure, run)
        return run

    return register


class _Parser(argparse.ArgumentParser):
    """argparse, with usage errors as the one line every other error gets."""

    def error(self, message: str) -> NoReturn:
        _print_error(f"{message} (see '{self.prog} --help')")
        raise SystemExit(EXIT_BAD_INPUT)


def add_score_arguments(parser: argparse.ArgumentParser) -> None:
    """The arguments of `load_score`, for every subcommand that reads a score."""
    parser.add_argument("score", help="MusicXML, MIDI or ABC file, or corpus:<name> (music21)")
    parser.add_argument(
        "--part", help="part name (e.g. 'Violin I') or index; default: the first violin part"
    )
    parser.add_argument(
        "--tempo", type=float, help="quarter notes per minute, overriding the score's marks"
    )
    parser.add_argument(
        "--top-pitch",
        type=int,
        default=DEFAULT_TOP_PITCH,
        help=f"highest MIDI pitch accepted (default {DEFAULT_TOP_PITCH}, E7)",
    )
    parser.add_argument(
        "--transpose-out-of-range",
        action="store_true",
        help="move notes out of the violin's range by octaves instead of stopping",
    )


def score_from_arguments(args: argparse.Namespace) -> Score:
    """Load the score named by the arguments of `add_score_arguments`."""
    part: str | int | None = args.part
    if isinstance(part, str) and part.strip().lstrip("-").isdigit():
        part = int(part)
    return load_score(
        args.score,
        part=part,
        tempo=args.tempo,
        top_pitch=args.top_pitch,
        transpose_out_of_range=args.transpose_out_of_range,
    )


def _add_hand_size(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--hand-size", type=float, default=1.0, help="the adult hand scaled (default 1)"
    )


def _configure_score(parser: argparse.ArgumentParser) -> None:
    add_score_arguments(parser)
    parser.add_argument("--notes", action="store_true", help="also print every note")


@command("score", "read a score and print what violinhand makes of it", _configure_score)
def _run_score(args: argparse.Namespace) -> int:
    score = score_from_arguments(args)
    print(score)
    if args.notes:
        print(score.table())
    return EXIT_OK


def _configure_finger(parser: argparse.ArgumentParser) -> None:
    add_score_arguments(parser)
    parser.add_argument(
        "-o", "--output", help="write the fingered score as MusicXML (.musicxml, .xml, .mxl)"
    )
    parser.add_argument("--svg", help="engrave the fingered score as SVG (verovio)")
    parser.add_argument(
        "--alternatives",
        type=int,
        default=0,
        metavar="K",
        help="also print each note's K next best placements, with the total effort of the"
        " best fingering through each",
    )
    _add_hand_size(parser)


@command(
    "finger", "finger a score: the string, finger and position of every note", _configure_finger
)
def _run_finger(args: argparse.Namespace) -> int:
    if args.alternatives < 0:
        raise ValueError(f"--alternatives must be >= 0, got {args.alternatives}")
    # Every output is checked before the work.
    if args.output:
        check_output_path(args.output, (".musicxml", ".xml", ".mxl"))
    if args.svg:
        check_output_path(args.svg, (".svg",))
    fingering = finger(score_from_arguments(args), hand=args.hand_size)
    print(fingering.table(alternatives=args.alternatives))
    if args.output:
        print(f"wrote {fingering.write_musicxml(args.output)}")
    if args.svg:
        print(f"wrote {fingering.render_svg(args.svg)}")
    return EXIT_OK


def _configure_animate(parser: argparse.ArgumentParser) -> None:
    add_score_arguments(parser)
    parser.add_argument(
        "-o", "--output", required=True, help="the USD stage to write: .usda, .usdc or .usdz"
    )
    parser.add_argument("--fps", type=float, default=60.0, help="frames per second (default 60)")
    default_mode = inspect.signature(animate).parameters["mode"].default
    parser.add_argument(
        "--mode",
        choices=MODES,
        default=default_mode,
        help=f"how the wrist is found in each frame (default {default_mode})",
    )
    _add_hand_size(parser)
    parser.add_argument(
        "--weights", help="NN mode's network file (`violinhand train -o`; default: the shipped)"
    )
    parser.add_argument(
        "--preview", help="also draw a contact sheet of the hand at every note group (.png)"
    )
    parser.add_argument("--quiet", action="store_true", help="no progress bar and no summary")


@command("animate", "animate a score: the left hand and bow as a USD stage", _configure_animate)
def _run_animate(args: argparse.Namespace) -> int:
    from violinhand import preview, usd

    started = time.perf_counter()
    # Every output is checked before the work.
    usd.check_output_path(args.output)
    if args.preview:
        check_output_path(args.preview, preview.IMAGE_EXTENSIONS)
    hand = Hand.adult(args.hand_size)
    performance = animate(
        score_from_arguments(args),
        output=args.output,
        fps=args.fps,
        hand=hand,
        mode=args.mode,
        networks=args.weights,
        progress=not args.quiet,
    )
    written = [args.output]
    if args.preview:
        written.append(str(preview.contact_sheet(performance, args.preview, hand=hand)))
    if not args.quiet:
        print(
            f"{performance.summary()}; wrote {' and '.join(written)}"
            f" ({time.perf_counter() - started:.2f} s in all)"
        )
    return EXIT_OK


def _resolution(text: str) -> tuple[int, int]:
    width, separator, height = text.lower().partition("x")
    if not (separator and width.isdigit() and height.isdigit()):
        raise argparse.ArgumentTypeError(f"resolution must look like 640x360, got {text!r}")
    return int(width), int(height)


def _configure_render(parser: argparse.ArgumentParser) -> None:
    from violinhand.render import CAMERAS

    parser.add_argument("stage", help="a stage written by violinhand (.usda, .usdc, .usdz)")
    parser.add_argument(
        "-o", "--output", required=True, help="an .mp4 or .gif clip, or a .png still"
    )
    parser.add_argument("--frames", help="A:B or A:B:STEP in time codes (default: every frame)")
    parser.add_argument("--camera", choices=sorted(CAMERAS), default="player")
    parser.add_argument("--samples", type=int, default=16, help="Cycles samples per pixel")
    parser.add_argument("--resolution", type=_resolution, default=(640, 360), help="WxH")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")


@command(
    "render", "render a stage with Blender (Cycles, CPU) to a clip or a still", _configure_render
)
def _run_render(args: argparse.Namespace) -> int:
    from violinhand.render import render

    written = render(
        args.stage,
        args.output,
        frames=args.frames,
        camera=args.camera,
        samples=args.samples,
        resolution=args.resolution,
        progress=not args.quiet,
    )
    print(f"wrote {written}")
    return EXIT_OK


def _configure_train(parser: argparse.ArgumentParser) -> None:
    from violinhand import training

    parser.add_argument(
        "-o", "--output", required=True, help="network file to write (.npz, load_networks reads it)"
    )
    parser.add_argument(
        "--samples", type=int, default=20000, help="fingertip configurations (default 20000)"
    )
    parser.add_argument(
        "--epochs", type=int, default=2000, help="most epochs per network (default 2000)"
    )
    parser.add_argument(
        "--piece-frames",
        type=int,
        default=training.DEFAULT_PIECE_FRAMES,
        help="frames of violin parts from music21's corpus added as examples "
        f"(training.TRAINING_WORKS; default {training.DEFAULT_PIECE_FRAMES}, 0 none)",
    )
    parser.add_argument("--seed", type=int, default=0, help="seed of examples and weights")
    _add_hand_size(parser)
    parser.add_argument(
        "--networks",
        choices=(*training.NETWORK_KINDS, "both"),
        default="both",
        help="the paper's set, the single network, or both (default)",
    )
    parser.add_argument(
        "--relabel-rounds",
        type=int,
        default=training.RELABEL_ROUNDS,
        help=f"relabelling rounds before training (default {training.RELABEL_ROUNDS})",
    )
    parser.add_argument("--threads", type=int, help="worker threads (default: every core)")
    parser.add_argument("--loss-curve", help="loss-curve PNG (default: beside the output)")
    parser.add_argument("--save-examples", help="also write the examples as sampled (.npz)")
    parser.add_argument("--examples", help="train on saved examples instead of sampling")
    parser.add_argument("--quiet", action="store_true", help="no progress bars")


@command("train", "train the wrist networks from the wrist optimiser", _configure_train)
def _run_train(args: argparse.Namespace) -> int:
    from pathlib import Path

    from violinhand import training

    output = Path(args.output)
    loss_curve = args.loss_curve or output.with_name(output.stem + "-loss.png")
    kinds = training.NETWORK_KINDS if args.networks == "both" else (args.networks,)
    examples = None if args.examples is None else training.load_examples(args.examples)
    result = training.train(
        samples=args.samples,
        epochs=args.epochs,
        seed=args.seed,
        output=output,
        kinds=kinds,
        relabel_rounds=args.relabel_rounds,
        threads=args.threads,
        loss_curve=loss_curve,
        examples=examples,
        hand=Hand.adult(args.hand_size),
        piece_frames=args.piece_frames,
        progress=not args.quiet,
    )
    if args.save_examples and examples is None:
        training.save_examples(args.save_examples, result.sampled_examples)
    print(
        f"{result.examples} examples ({result.infeasible} of {result.sampled} sampled and "
        f"{result.piece_infeasible} of {result.piece_frames} piece frames infeasible) in "
        f"{result.generation_s:.1f} s"
    )
    if result.labellers:
        print(
            f"relabelled {', '.join(f'{n:,}' for n in result.relabelled)} examples in "
            f"{len(result.labellers)} round(s), {result.relabelling_s:.1f} s"
        )
    for kind, networks in result.networks.items():
        costs = result.summaries[kind]["final_cost"]
        print(
            f"{kind}: {networks.parameter_count} weights, trained in "
            f"{result.training_s[kind]:.1f} s, mean training cost {sum(costs) / len(costs):.2e}"
        )
    print(f"wrote {result.output} and {result.loss_curve}")
    return EXIT_OK


def _parser() -> _Parser:
    parser = _Parser(
        prog="violinhand",
        description="A musical score in; a violinist's left hand and bow playing it out.",
    )
    subcommands = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name, (help_text, configure, run) in _COMMANDS.items():
        sub = subcommands.add_parser(name, help=help_text, description=help_text)
        configure(sub)
        sub.set_defaults(run=run)
    return parser


def _print_error(message: str) -> None:
    print(f"violinhand: error: {' '.join(message.split())}", file=sys.stderr)


def main(argv: Sequence[str] | None = None) -> int:
    """Run the console script; returns the exit status."""
    try:
        args = _parser().parse_args(argv)
    except SystemExit as stop:  # --help, or a usage error already printed
        return stop.code if isinstance(stop.code, int) else EXIT_BAD_INPUT
    try:
        return args.run(args)
    except BAD_INPUT as error:
        _print_error(str(error))
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        print("violinhand: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except Exception as error:  # anything else is a fault of ours: one line, not a traceback
        text = " ".join(str(error).split())
        print(f"violinhand: internal error: {type(error).__name__}: {text}", file=sys.stderr)
        return EXIT_INTERNAL_ERROR


if __name__ == "__main__":
    sys.exit(main())
