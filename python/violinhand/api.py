"""The public functions of violinhand (re-exported by the package)."""

from __future__ import annotations

import contextlib
import math
import numbers
import os
import time
import warnings
from collections.abc import Callable, Iterable, Iterator
from typing import Any

from tqdm import tqdm

from violinhand import _core, usd
from violinhand._core import Hand, Violin
from violinhand.checks import check_fps
from violinhand.fingering import Fingering, _Request, forbidden_from, options_from, solve
from violinhand.performance import Performance
from violinhand.score import Score, load_score
from violinhand.training import load_wrist_networks

# The ways animate() finds the wrist in each frame.
MODES = ("nn", "optimize")
# NN mode warns when the hand that plays is longer or shorter than the one its networks
# learned by more than this share: at 0.8 or 1.2 times the adult hand the adult networks'
# wrist lies about 20 mm from the optimiser's for that hand, against 5 mm (README, NN mode).
HAND_MISMATCH_SHARE = 0.01


def finger(
    score: Score | str | os.PathLike | Any,
    hand: Hand | float | None = None,
    *,
    violin: Violin | None = None,
    method: str = "best_first",
    forbid: Iterable[tuple[int, int | None, int | None, int | None]] = (),
    **options: float,
) -> Fingering:
    """The fingering of least effort for `score` (string, finger and position per note).

    Args:
        score: a Score, or anything `load_score` reads (a path, a music21 stream,
            "corpus:<name>").
        hand: a Hand, a size factor for the adult hand (0.8 = a hand 20 % smaller), or None
            for the adult hand.
        violin: the instrument (default a 4/4 violin).
        method: "best_first" (the search) or "dynamic_programming" (the exact programme it is
            tested against; the same optimum).
        forbid: (note, string, finger, position) placements not to use, None = any.
        **options: weights of the effort (FingeringOptions field names, e.g.
            shift_weight=2.0).

    Raises:
        ValueError: an unknown option or one that is not physical, a note no string can play,
            or printed marks and forbidden placements that leave no fingering.
    """
    if not isinstance(score, Score):
        score = load_score(score)
    request = _Request(
        score=score,
        hand=_hand_from(hand),
        violin=violin if violin is not None else Violin(),
        options=options_from(options),
        method=method,
        forbidden=forbidden_from(forbid),
    )
    return solve(request)


def animate(
    score: Score | str | os.PathLike | Any,
    output: str | os.PathLike | None = None,
    fps: float = 60,
    mode: str = "nn",
    part: str | int | None = None,
    tempo: float | None = None,
    hand: Hand | float | None = None,
    progress: bool = True,
    networks: _core.WristNetworks | str | os.PathLike | None = None,
) -> Performance:
    """A violinist's left hand and bow playing `score`, frame by frame.

    Args:
        score: a Score, or anything `load_score` reads (a path, a music21 stream,
            "corpus:<name>"); `part` and `tempo` as for load_score (with a Score, `tempo`
            re-times it: quarter notes per minute).
        output: also write the performance as USD there (.usda, .usdc, .usdz).
        fps: frames per second, in (0, 1000].
        mode: "nn" (the default): the wrist of every frame from the wrist networks (paper
            section 6), moved onto the stops they leave out of reach (Gauss-Newton steps of
            the whole hand) and polished by the optimiser only where a collision remains;
            "optimize": the wrist of every frame by Powell's method on the evaluation
            function G (paper section 5).
        hand: a Hand, a size factor for the adult hand, or None for the adult hand.
        progress: show a progress bar (tqdm, on standard error).
        networks: NN mode's networks: WristNetworks, or a network file `violinhand.train`
            wrote; None for the weights shipped in the package.

    Returns:
        The Performance: per-frame arrays, the fingering played (the search's, with any
        placement the motion could not play searched again) and diagnostics.

    Raises:
        ValueError: a bad argument (before any work), or a score that cannot be played.

    Warns:
        UserWarning: in NN mode, when the networks learned a hand of another length than
            `hand` (HAND_MISMATCH_SHARE).
    """
    fps = check_fps(fps)
    if tempo is not None:
        tempo = _positive(tempo, "tempo")
    if mode not in MODES:
        known = ", ".join(repr(m) for m in MODES)
        raise ValueError(f"mode must be one of {known}, got {mode!r}")
    hand = _hand_from(hand)
    if mode == "nn" and not isinstance(networks, _core.WristNetworks):
        networks = load_wrist_networks(networks)
    if mode == "nn":
        _warn_unless_trained_for(hand, networks)
    if output is not None:
        usd.check_output_path(output)
    if isinstance(score, Score):
        if tempo is not None:
            score = Score.from_notes(
                score.pitch,
                score.onset,
                score.duration,
                tempo=tempo,
                velocity=score.velocity,
                slur=score.slur,
                string=score.string,
                finger=score.finger,
            )
    else:
        score = load_score(score, part=part, tempo=tempo)
    if len(score) == 0:
        raise ValueError("the score has no notes to animate")
    fingering = finger(score, hand=hand)
    options = _core.SynthesisOptions()
    options.fps = fps
    started = time.perf_counter()
    with _progress_bar(progress) as report:
        arrays = _core.synthesize(
            pitch=score.pitch,
            onset_s=score.onset_s,
            duration_s=score.duration_s,
            velocity=score.velocity,
            chord=score.chord,
            slur=score.slur,
            score_string=score.string,
            score_finger=score.finger,
            string=fingering.string,
            finger=fingering.finger,
            position=fingering.position,
            hand_frame=fingering.frame,
            options=options,
            hand=hand,
            progress=report,
            networks=networks if mode == "nn" else None,
        )
    performance = Performance(arrays, compute_s=time.perf_counter() - started)
    if output is not None:
        performance.write_usd(output, hand=hand)
    return performance


def _warn_unless_trained_for(hand: Hand, networks: _core.WristNetworks) -> None:
    trained = networks.trained_hand_length_m
    if abs(hand.length_m / trained - 1.0) > HAND_MISMATCH_SHARE:
        warnings.warn(
            f"the wrist networks learned a hand {1000 * trained:.1f} mm long and this one is "
            f"{1000 * hand.length_m:.1f} mm: NN mode's wrist will lie farther from the "
            "optimiser's and its repairs do more of the work; train networks for this hand "
            "(violinhand train --hand-size) or use mode='optimize'",
            stacklevel=3,
        )


def _hand_from(hand: Hand | float | None) -> Hand:
    """A Hand from a Hand, a size factor of the adult hand, or None (the adult hand)."""
    if hand is None:
        return Hand.adult()
    if isinstance(hand, Hand):
        return hand
    if isinstance(hand, bool) or not isinstance(hand, (int, float)):
        raise ValueError(f"hand must be a Hand or a size factor, got {hand!r}")
    return Hand.adult(float(hand))


def _positive(value: Any, name: str) -> float:
    """`value` as a float; ValueError unless it is a finite number > 0."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ValueError(f"{name} must be a number, got {value!r}")
    number = float(value)
    if not (math.isfinite(number) and number > 0.0):
        raise ValueError(f"{name} must be a finite number > 0, got {value!r}")
    return number


@contextlib.contextmanager
def _progress_bar(enabled: bool) -> Iterator[Callable[[int, int], None] | None]:
    """A callback (frames done, frames in all) driving a tqdm bar, or None when disabled."""
    if not enabled:
        yield None
        return
    with tqdm(total=0, unit="frame", desc="animate", leave=False) as bar:

        def report(done: int, total: int) -> None:
            if bar.total != total:
                bar.reset(total=total)
            bar.update(done - bar.n)

        yield report
