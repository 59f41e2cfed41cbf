"""Training the wrist networks (paper section 6) from the wrist optimiser.

`train()` samples fingertip configurations over every string, positions 1 to 10 and every
finger combination the fingering can produce, solves each with the wrist optimisation in
training mode (C++: violinhand._core.generate_wrist_examples), adds frames of violin parts
from music21's corpus (TRAINING_WORKS, fingered by the search; each frame's constrained
fingers alone, solved the same way), and trains the paper's network
set (online backpropagation, learning rate 0.04) and, beyond the paper, one single network
(tanh hidden layers, Adam) on the same examples (violinhand._core.train_wrist_networks).
Before that the examples are relabelled (violinhand._core.relabel_wrist_examples): a single
network trained on them as first made predicts each, and the optimiser started there
replaces the example where it ends feasible and lower in G, so that among G's nearly equal
minima the labels follow one smooth choice (README, "How good"). It writes the networks
into one network file (violinhand.save_networks: the set's networks position_<m> and
orientation_<m>, m = 1..4, 12..34, "single", and the relabelling's networks labeller_<r>,
r = 1, 2, ..., which bench/nn_quality.py relabels its reference with) and a loss-curve PNG.
The same arguments give the same weights, bit for bit, on any thread count.

The weights inside the package (DEFAULT_WEIGHTS) were made by the command recorded in the
README; `load_wrist_networks()` reads them.
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, replace
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np
from tqdm import tqdm

from violinhand import _core, files
from violinhand._core import Mlp
from violinhand.mlp_io import load_networks_and_attributes, save_networks

__all__ = [
    "DEFAULT_KIND",
    "DEFAULT_PIECE_FRAMES",
    "DEFAULT_WEIGHTS",
    "NETWORK_KINDS",
    "TRAINING_WORKS",
    "TrainingResult",
    "frame_targets",
    "frames_of_works",
    "load_examples",
    "load_labellers",
    "load_wrist_networks",
    "save_examples",
    "train",
]

NETWORK_KINDS = ("paper_set", "single")
# The kind animate() uses by default: the paper's set, which meets every goal of the wrist
# networks. The single network lies nearer the training-mode optimiser on bench/nn_quality.py's
# held-out frames (README, "How good": 1.2 mm and 0.8 degree against 2.6 mm and 1.0 degree for
# the shipped weights) with as many infeasible frames in NN mode, but its inference takes
# 14 us a frame, over the goal of 1 us, and NN mode with it runs the slower.
DEFAULT_KIND = "paper_set"
# Hidden layers of the single network: three of 128 tanh units (beyond the paper, sections
# 6.3 and 11; depth mattered more than width, WristTrainOptions::SingleNetworkTrainOptions).
SINGLE_HIDDEN = (128, 128, 128)
SINGLE_ACTIVATION = "tanh"
# Early stopping: epochs without a better validation cost before training stops (10 % of
# each network's examples are held out for it).
PATIENCE_EPOCHS = 100
SINGLE_PATIENCE_EPOCHS = 30
# Relabelling rounds (wrist_networks.hpp, RelabelTrainingFrame), each with a single network
# trained on the examples of the round before.
RELABEL_ROUNDS = 2
LABELLER_PREFIX = "labeller_"
# Works of music21's corpus whose two violin parts (parts 0 and 1) give training frames:
# quartets by Beethoven, Haydn, Schumann and Mozart's K. 156. None is a work of
# bench/nn_quality.py's held-out pieces (the paper's two, Mozart's K. 155, K. 458 and K. 80),
# so that those stay other pieces and other notes. The sampled configurations cover every
# string and position evenly; music dwells in the lower positions, on neighbouring strings,
# with fingers kept down, where the paper set's linear position networks then fit best
# (README, "How good").
TRAINING_WORKS = (
    "beethoven/opus18no1/movement1",
    "beethoven/opus18no1/movement2",
    "beethoven/opus18no1/movement4",
    "beethoven/opus59no1/movement1",
    "beethoven/opus59no2/movement1",
    "beethoven/opus59no3/movement4",
    "haydn/opus1no1/movement1",
    "haydn/opus74no1/movement1",
    "haydn/opus74no1/movement4",
    "mozart/k156/movement1",
    "mozart/k156/movement3",
    "schumann_robert/opus41no1/movement2",
)
# Frames with a constrained finger taken from those parts (drawn without replacement from
# all of them), and the frame rate of the timelines they are taken from: 10 fps keeps
# neighbouring frames apart while every note of a tenth of a second or longer gets one.
DEFAULT_PIECE_FRAMES = 15000
PIECE_FRAME_FPS = 10.0
# The network file attribute that says how the position outputs are read, and its value for
# outputs measured from the mean of the pad targets a network reads
# (WristNetworks::PositionAnchor). Files without it predict the position itself, an older
# convention this version no longer reads.
WRIST_POSITION_ATTRIBUTE = "wrist_position"
WRIST_POSITION_FROM_PADS = "offset_from_pad_mean"
# The network file attribute that records the length (Hand.length_m, metres) of the hand whose
# examples the networks learned: their wrist suits that hand alone. Files without it were made
# before it, all from the adult hand.
TRAINED_HAND_ATTRIBUTE = "trained_hand_length_m"


def _default_weights() -> Path:
    return Path(str(resources.files("violinhand") / "data" / "wrist_networks.npz"))


DEFAULT_WEIGHTS = _default_weights()


@dataclass(frozen=True)
class TrainingResult:
    """What train() made: the networks, how they were made, and the files written."""

    networks: dict[str, _core.WristNetworks]  # by kind: "paper_set", "single"
    example_set: _core.WristExampleSet  # what they were trained on (relabelled)
    # The examples as made, before relabelling: the sampled ones, then the pieces' frames.
    sampled_examples: _core.WristExampleSet
    labellers: list[_core.WristNetworks]  # the relabelling's single networks, in order
    relabelled: list[int]  # examples each relabelling round replaced
    examples: int  # feasible examples trained on
    sampled: int  # configurations drawn
    infeasible: int  # dropped: the optimiser found no feasible wrist
    piece_frames: int  # frames of the pieces solved (their feasible ones are examples)
    piece_infeasible: int  # of those, dropped: no feasible wrist
    evaluations: int  # evaluations of G while making the examples
    generation_s: float
    relabelling_s: float  # training the labellers and relabelling
    training_s: dict[str, float]  # by kind
    summaries: dict[str, dict[str, Any]]  # by kind: per network curves, epochs, costs
    output: Path | None
    loss_curve: Path | None


def load_wrist_networks(
    path: str | os.PathLike[str] | None = None, kind: str = DEFAULT_KIND
) -> _core.WristNetworks:
    """The wrist networks of kind `kind` ("paper_set" or "single"; DEFAULT_KIND, the one NN
    mode uses, by default) from a network file written by train(); the package's default
    weights without `path`."""
    if kind not in NETWORK_KINDS:
        raise ValueError(f"kind must be one of {', '.join(NETWORK_KINDS)}, got {kind!r}")
    networks, hand_length_m = _load_wrist_file(path)
    return _trained_for(_core.WristNetworks.from_networks(networks, kind), hand_length_m)


def load_labellers(path: str | os.PathLike[str] | None = None) -> list[_core.WristNetworks]:
    """The relabelling's networks (labeller_1, labeller_2, ...) of a network file written by
    train(), in the order they relabelled; the package's default weights without `path`.
    Empty for a file trained without relabelling."""
    networks, hand_length_m = _load_wrist_file(path)
    labellers = []
    while f"{LABELLER_PREFIX}{len(labellers) + 1}" in networks:
        net = networks[f"{LABELLER_PREFIX}{len(labellers) + 1}"]
        labeller = _core.WristNetworks.from_networks({"single": net}, "single")
        labellers.append(_trained_for(labeller, hand_length_m))
    return labellers


def _trained_for(networks: _core.WristNetworks, hand_length_m: float) -> _core.WristNetworks:
    networks.trained_hand_length_m = hand_length_m
    return networks


def _load_wrist_file(path: str | os.PathLike[str] | None) -> tuple[dict[str, Mlp], float]:
    """The networks of a wrist network file (the package's without `path`) and the length of
    the hand they learned (the adult hand's where the file does not record it), refused with
    the reason when its position outputs are not read as this version reads them or that
    length is not a positive number of metres."""
    source = DEFAULT_WEIGHTS if path is None else Path(path)
    networks, attributes = load_networks_and_attributes(source)
    convention = attributes.get(WRIST_POSITION_ATTRIBUTE)
    if convention != WRIST_POSITION_FROM_PADS:
        raise ValueError(
            f"{os.fspath(source)!r} holds wrist networks whose position outputs are "
            f"{convention or 'the wrist position itself (an older version wrote it)'!r}, not "
            f"{WRIST_POSITION_FROM_PADS!r}: train them again with `violinhand train`"
        )
    recorded = attributes.get(TRAINED_HAND_ATTRIBUTE)
    if recorded is None:
        return networks, _core.Hand.adult().length_m
    try:
        hand_length_m = float(recorded)
    except ValueError:
        hand_length_m = float("nan")
    if not (hand_length_m > 0 and np.isfinite(hand_length_m)):
        raise ValueError(
            f"{os.fspath(source)!r}: attribute {TRAINED_HAND_ATTRIBUTE!r} must be a positive "
            f"length in metres, got {recorded!r}"
        )
    return networks, hand_length_m


def save_examples(path: str | os.PathLike[str], examples: _core.WristExampleSet) -> None:
    """Write training examples as an .npz of their arrays (WristExampleSet.arrays),
    atomically."""
    target = files.check_output_path(path, [".npz"])
    with files.atomic_output(target) as temporary, open(temporary, "wb") as file:
        np.savez(file, **examples.arrays)


def load_examples(path: str | os.PathLike[str]) -> _core.WristExampleSet:
    """Examples that save_examples wrote."""
    with np.load(path, allow_pickle=False) as data:
        return _core.WristExampleSet.from_arrays({key: data[key] for key in data.files})


@contextmanager
def _bar(total: int, desc: str, enabled: bool) -> Iterator[Callable[[int, int], None] | None]:
    if not enabled:
        yield None
        return
    with tqdm(total=total, desc=desc, unit=" " + desc.split()[-1], leave=False) as bar:

        def update(done: int, _total: int) -> None:
            bar.update(done - bar.n)

        yield update


def _generate(
    hand: _core.Hand, samples: int, seed: int, starts: int, threads: int, progress: bool
) -> _core.WristExampleSet:
    options = _core.WristExampleOptions()
    options.samples = samples
    options.seed = seed
    options.starts = starts
    options.threads = threads
    options.validate()
    with _bar(samples, "sampling examples", progress) as update:
        return _core.generate_wrist_examples(hand, _core.Violin(), options, update)


def frame_targets(frames: dict[str, np.ndarray], k: int) -> dict[str, Any]:
    """Frame `k` of a dict of frames (as frames_of_works and _core.constrained_frame_targets
    give them, WristExampleSet.arrays' layout) as the targets dict FrameSolver reads."""
    return {
        "state": frames["state"][k],
        "pad_constrained": frames["constrained"][k],
        "target": frames["targets"][k],
        "string": frames["string"][k],
        "hand_position_x_m": float(frames["hand_position_x_m"][k]),
    }


def frames_of_works(
    hand: _core.Hand,
    count: int,
    seed: int,
    works: tuple[str, ...] = TRAINING_WORKS,
    progress: bool = False,
) -> dict[str, np.ndarray]:
    """`count` frames with a constrained finger (all of them if there are fewer) drawn by
    `seed` from the violin parts of `works` (corpus names), each as a training example holds
    it (violinhand._core.example_frames: its constrained fingers alone). Each part is fingered
    by the search for `hand` with the marks it prints left out (the fingering is the search's
    own), and its timeline sampled at PIECE_FRAME_FPS."""
    from violinhand.api import finger  # (api imports this module)
    from violinhand.score import load_score

    violin = _core.Violin()
    parts = []
    with _bar(2 * len(works), "reading violin parts", progress) as update:
        for w, work in enumerate(works):
            for part in (0, 1):
                score = load_score(f"corpus:{work}", part=part, transpose_out_of_range=True)
                unmarked = np.full(len(score), -1, dtype=score.string.dtype)
                score = replace(score, string=unmarked, finger=unmarked.copy())
                notes = finger(score, hand=hand).notes()
                end_s = float(np.max(score.onset_s + score.duration_s))
                frame_count = int(np.ceil(end_s * PIECE_FRAME_FPS)) + 1
                frames = _core.constrained_frame_targets(
                    notes, frame_count, PIECE_FRAME_FPS, hand, violin
                )
                parts.append(_core.example_frames(frames, violin))
                if update:
                    update(2 * w + part + 1, 2 * len(works))
    every = {key: np.concatenate([p[key] for p in parts]) for key in parts[0]}
    total = len(every["targets"])
    chosen = np.random.default_rng(seed).choice(total, size=min(count, total), replace=False)
    return {key: values[np.sort(chosen)] for key, values in every.items()}


def _piece_examples(
    hand: _core.Hand,
    count: int,
    works: tuple[str, ...],
    seed: int,
    first_index: int,
    starts: int,
    threads: int,
    progress: bool,
) -> tuple[dict[str, np.ndarray], int]:
    """Training examples from `count` frames of `works` (frames_of_works), solved as the
    sampled ones are (training mode, `starts` starts drawn from (seed, first_index + k) for
    frame k, so that no frame shares a sampled example's starts): their arrays (as
    WristExampleSet.arrays) and the number of frames left out as infeasible."""
    frames = frames_of_works(hand, count, seed, works, progress)
    options = _example_options(threads)
    options.seed = seed
    options.starts = starts
    indices = first_index + np.arange(len(frames["targets"]))
    with _bar(len(indices), "solving piece frames", progress) as update:
        solved = _core.solve_training_frames(
            frames, indices, hand, _core.Violin(), options, progress=update
        )
    feasible = solved["feasible"]
    arrays = {key: values[feasible] for key, values in frames.items()}
    for key in ("wrist", "g", "hand_position_x_m"):
        arrays[key] = solved[key][feasible]
    return arrays, int(np.count_nonzero(~feasible))


def _example_options(threads: int) -> _core.WristExampleOptions:
    options = _core.WristExampleOptions()
    options.threads = threads
    return options


def _relabel(
    hand: _core.Hand,
    examples: _core.WristExampleSet,
    rounds: int,
    epochs: int,
    seed: int,
    threads: int,
    progress: bool,
) -> tuple[_core.WristExampleSet, list[_core.WristNetworks], list[int]]:
    labellers, counts = [], []
    for _ in range(rounds):
        labeller, _, _ = _train_kind("single", examples, epochs, seed, threads, progress)
        labeller.trained_hand_length_m = hand.length_m
        with _bar(len(examples), "relabelling examples", progress) as update:
            examples, count = _core.relabel_wrist_examples(
                examples,
                labeller,
                hand,
                _core.Violin(),
                _example_options(threads),
                update,
            )
        labellers.append(labeller)
        counts.append(count)
    return examples, labellers, counts


def _train_kind(
    kind: str,
    examples: _core.WristExampleSet,
    epochs: int,
    seed: int,
    threads: int,
    progress: bool,
) -> tuple[_core.WristNetworks, dict[str, Any], float]:
    if kind == "paper_set":
        networks = _core.WristNetworks.paper_set(seed)
        recipe, patience = "paper", PATIENCE_EPOCHS
    else:
        networks = _core.WristNetworks.single(list(SINGLE_HIDDEN), SINGLE_ACTIVATION, seed)
        recipe, patience = "adam", SINGLE_PATIENCE_EPOCHS
    count = len(networks.networks())
    start = time.perf_counter()
    with _bar(count, f"training {kind} networks", progress) as update:
        summary = _core.train_wrist_networks(
            networks,
            examples,
            epochs=epochs,
            validation_patience=patience,
            threads=threads,
            seed=seed,
            recipe=recipe,
            progress=update,
        )
    return networks, summary, time.perf_counter() - start


def plot_loss_curves(summaries: dict[str, dict[str, Any]], path: str | os.PathLike[str]) -> None:
    """Training and validation cost per epoch of every network (log scale), one panel per
    kind, as a PNG written atomically."""
    from matplotlib import colormaps
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    figure = Figure(figsize=(6.0 * len(summaries), 4.5), layout="constrained")
    FigureCanvasAgg(figure)
    axes = figure.subplots(1, len(summaries), squeeze=False)[0]
    for ax, (kind, summary) in zip(axes, summaries.items(), strict=True):
        colours = iter(colormaps["tab20"](np.linspace(0, 1, max(len(summary["names"]), 2))))
        for name, curve, validation in zip(
            summary["names"],
            summary["cost_per_epoch"],
            summary["validation_cost_per_epoch"],
            strict=True,
        ):
            if len(curve) == 0:
                continue
            colour = next(colours)
            epochs = np.arange(1, len(curve) + 1)
            ax.semilogy(epochs, curve, color=colour, lw=1.0, label=name)
            if len(validation):
                ax.semilogy(epochs, validation, color=colour, lw=0.8, ls=":")
        ax.set_title(f"{kind}: training (solid) and validation (dotted) cost")
        ax.set_xlabel("epoch")
        ax.set_ylabel("E, network units")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=6, ncol=2)
    with files.atomic_output(Path(path)) as temporary:
        figure.savefig(temporary, dpi=110)


def train(
    samples: int = 20000,
    epochs: int = 2000,
    seed: int = 0,
    output: str | os.PathLike[str] | None = None,
    *,
    kinds: tuple[str, ...] = NETWORK_KINDS,
    starts: int = 4,
    relabel_rounds: int = RELABEL_ROUNDS,
    threads: int | None = None,
    loss_curve: str | os.PathLike[str] | None = None,
    examples: _core.WristExampleSet | None = None,
    hand: _core.Hand | None = None,
    piece_frames: int = DEFAULT_PIECE_FRAMES,
    piece_works: tuple[str, ...] = TRAINING_WORKS,
    progress: bool = True,
) -> TrainingResult:
    """Make `samples` training examples with the wrist optimiser (each from `starts` starts)
    and `piece_frames` more from frames of the violin parts of `piece_works` (corpus names;
    frames_of_works() draws them; 0: none), relabel them `relabel_rounds` times (module
    docstring) and train the networks of `kinds` for at most `epochs` epochs (early stopping
    on 10 % held out); `seed` fixes the examples and the weights. With `output` (.npz) the
    networks and the labellers are written there; with `loss_curve` (.png) the cost curves.
    `examples` skips making them and starts from those (as made:
    TrainingResult.sampled_examples, with the same hand). `hand` is the hand whose wrist the
    networks learn (None: the adult hand; the file records its length, and NN mode warns when
    it plays another). `threads` defaults to every core."""
    if samples < 1 or epochs < 1:
        raise ValueError(f"samples and epochs must be >= 1, got {samples} and {epochs}")
    if piece_frames < 0:
        raise ValueError(f"piece_frames must be >= 0, got {piece_frames}")
    if relabel_rounds < 0:
        raise ValueError(f"relabel_rounds must be >= 0, got {relabel_rounds}")
    if not kinds or any(kind not in NETWORK_KINDS for kind in kinds):
        raise ValueError(f"kinds must be among {', '.join(NETWORK_KINDS)}, got {kinds!r}")
    target = None if output is None else files.check_output_path(output, [".npz"])
    curve = None if loss_curve is None else files.check_output_path(loss_curve, [".png"])
    threads = threads or os.cpu_count() or 1
    hand = _core.Hand.adult() if hand is None else hand
    hand.validate()

    start = time.perf_counter()
    pieces_used = pieces_infeasible = 0
    made = examples is None
    if made:
        examples = _generate(hand, samples, seed, starts, threads, progress)
    # What the sampling did (given examples count each as sampled).
    counts = (examples.sampled, examples.infeasible, examples.evaluations)
    if made and piece_frames > 0:
        from_pieces, pieces_infeasible = _piece_examples(
            hand, piece_frames, piece_works, seed, samples, starts, threads, progress
        )
        pieces_used = len(from_pieces["targets"]) + pieces_infeasible
        examples = _core.WristExampleSet.from_arrays(
            {
                key: np.concatenate([values, from_pieces[key]])
                for key, values in examples.arrays.items()
            }
        )
    generation_s = time.perf_counter() - start
    if len(examples) == 0:
        raise ValueError("the optimiser found no feasible example to train on")
    sampled = examples
    start = time.perf_counter()
    examples, labellers, relabelled = _relabel(
        hand, sampled, relabel_rounds, epochs, seed, threads, progress
    )
    relabelling_s = time.perf_counter() - start

    networks: dict[str, _core.WristNetworks] = {}
    summaries: dict[str, dict[str, Any]] = {}
    training_s: dict[str, float] = {}
    for kind in kinds:
        networks[kind], summaries[kind], training_s[kind] = _train_kind(
            kind, examples, epochs, seed, threads, progress
        )
        networks[kind].trained_hand_length_m = hand.length_m
    if target is not None:
        named: dict[str, _core.Mlp] = {}
        for kind_networks in networks.values():
            named.update(kind_networks.networks())
        for r, labeller in enumerate(labellers):
            named[f"{LABELLER_PREFIX}{r + 1}"] = labeller.networks()["single"]
        attributes = {
            WRIST_POSITION_ATTRIBUTE: WRIST_POSITION_FROM_PADS,
            TRAINED_HAND_ATTRIBUTE: repr(hand.length_m),
        }
        save_networks(target, named, attributes)
    if curve is not None:
        plot_loss_curves(summaries, curve)
    return TrainingResult(
        networks=networks,
        example_set=examples,
        sampled_examples=sampled,
        labellers=labellers,
        relabelled=relabelled,
        examples=len(examples),
        sampled=counts[0],
        infeasible=counts[1],
        piece_frames=pieces_used,
        piece_infeasible=pieces_infeasible,
        evaluations=counts[2],
        generation_s=generation_s,
        relabelling_s=relabelling_s,
        training_s=training_s,
        summaries=summaries,
        output=target,
        loss_curve=curve,
    )
