"""The public functions of violinhand (re-exported by the package)."""

from __future__ import annotations

import os
from collections.abc import Iterable
from typing import Any

from violinhand._core import Hand, Violin
from violinhand.fingering import Fingering, _Request, forbidden_from, options_from, solve
from violinhand.score import Score, load_score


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
    if hand is None:
        hand = Hand.adult()
    elif not isinstance(hand, Hand):
        if isinstance(hand, bool) or not isinstance(hand, (int, float)):
            raise ValueError(f"hand must be a Hand or a size factor, got {hand!r}")
        hand = Hand.adult(float(hand))
    request = _Request(
        score=score,
        hand=hand,
        violin=violin if violin is not None else Violin(),
        options=options_from(options),
        method=method,
        forbidden=forbidden_from(forbid),
    )
    return solve(request)
