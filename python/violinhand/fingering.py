"""The fingering of a score: string, finger and hand position per note (`violinhand.finger`).

The search runs in C++ (`violinhand._core.FingeringGraph`); this module turns a Score into its
arrays, keeps what is needed to ask the graph again (alternatives, the k best fingerings, a
forbidden placement) and prints the result as a table like the paper's Table 1.
"""

from __future__ import annotations

import os
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from violinhand._core import FingeringGraph, FingeringOptions, FingeringSolution, Hand, Violin
from violinhand.score import STRING_NAMES, Score, render_fingered_svg, write_fingered_musicxml
from violinhand.score import _beat_text as beat_text
from violinhand.score import _pitch_name as pitch_name

METHODS = ("best_first", "dynamic_programming")
OPTION_NAMES = tuple(
    name for name in dir(FingeringOptions) if not name.startswith("_") and name != "validate"
)


class Alternative(NamedTuple):
    """One way to play a note, and the total effort of the best fingering that uses it."""

    string: int
    finger: int
    position: int
    total_cost: float


@dataclass(frozen=True)
class _Request:
    """Everything a search was asked, to ask again with one more forbidden placement."""

    score: Score
    hand: Hand
    violin: Violin
    options: FingeringOptions
    method: str
    forbidden: tuple[tuple[int, int, int, int], ...] = field(default=())

    def graph(self, notes: np.ndarray | None = None) -> FingeringGraph:
        """The graph of the score; given `notes` (score indices), of those notes alone, free
        of printed marks and forbidden placements."""
        s = self.score
        chosen = slice(None) if notes is None else notes
        arrays = [
            np.asarray(values[chosen], dtype=np.float64)
            for values in (
                s.pitch,
                s.onset_s,
                s.duration_s,
                s.velocity,
                s.chord,
                s.string,
                s.finger,
            )
        ]
        if notes is not None:
            arrays[5:] = [np.full(len(notes), -1.0)] * 2
        return FingeringGraph(
            *arrays,
            hand=self.hand,
            options=self.options,
            violin=self.violin,
            forbidden=list(self.forbidden) if notes is None else [],
        )


def _frozen(values: np.ndarray, dtype: type) -> np.ndarray:
    out = np.array(values, dtype=dtype)
    out.flags.writeable = False
    return out


class Fingering:
    """A fingering of a Score, index-aligned with its notes.

    Attributes:
        string: (N,) int64, 0 G .. 3 E.
        finger: (N,) int64, 0 open, 1 index .. 4 little.
        position: (N,) int64, conventional position number (1 = first; half position counts
            as 1); an open string carries the position the hand is in.
        frame: (N,) int64, the hand frame: semitones from the nut of the first finger's
            natural stop (2 = first position).
        cost: (N,) float64, each note's effort and that of the step into it.
        total_cost: the sum of `cost`: the minimum total effort.
        summary: the search's figures (status, nodes expanded and generated, duplicates
            pruned, peak queue, lower bound, ...).
        score: the Score it fingers.
    """

    def __init__(
        self,
        request: _Request,
        graph: FingeringGraph,
        solution: FingeringSolution,
        summary: dict[str, Any],
    ) -> None:
        self._request = request
        self._graph = graph
        self._alternatives: list[list[tuple[int, int, int, int, float]]] | None = None
        self.score = request.score
        self.string = _frozen(solution.string, np.int64)
        self.finger = _frozen(solution.finger, np.int64)
        self.position = _frozen(solution.position, np.int64)
        self.frame = _frozen(solution.frame, np.int64)
        self.cost = _frozen(solution.cost, np.float64)
        self.total_cost = float(solution.total_cost)
        self.summary = dict(summary)

    def __len__(self) -> int:
        return len(self.string)

    def __repr__(self) -> str:
        shifts = int(np.count_nonzero(np.diff(self.frame))) if len(self) else 0
        return (
            f"Fingering({len(self)} notes, total effort {self.total_cost:.3f},"
            f" {shifts} shifts, {self.summary['nodes_expanded']} nodes expanded)"
        )

    def __str__(self) -> str:
        return self.table()

    def notes(self) -> dict[str, np.ndarray]:
        """The fingered notes as the motion stage reads them (violinhand._core's `notes`
        dicts): the score's timing (seconds) and pitch with this fingering."""
        return {
            "onset_s": self.score.onset_s,
            "duration_s": self.score.duration_s,
            "pitch": self.score.pitch,
            "string": self.string,
            "finger": self.finger,
            "position": self.position,
            "hand_frame": self.frame,
        }

    @property
    def graph(self) -> FingeringGraph:
        """The graph that was searched: candidates and step costs, for other solvers."""
        return self._graph

    def alternatives(self, i: int, k: int = 3) -> list[Alternative]:
        """Note `i`'s `k` cheapest placements, each with the total effort of the best complete
        fingering that uses it (exact min-marginals); the first is this fingering's."""
        if not isinstance(i, (int, np.integer)) or not -len(self) <= i < len(self):
            raise IndexError(f"note must lie in 0..{len(self) - 1}, got {i!r}")
        if not isinstance(k, (int, np.integer)) or k < 1:
            raise ValueError(f"k must be a whole number >= 1, got {k!r}")
        if self._alternatives is None:
            self._alternatives = self._graph.alternatives()
        return [Alternative(s, f, p, cost) for s, f, p, _, cost in self._alternatives[int(i)][:k]]

    def k_best(self, k: int) -> list[Fingering]:
        """The `k` cheapest fingerings that differ in the string, finger or position of some
        note, cheapest first; the first is this one's equal. Fewer when fewer exist."""
        if not isinstance(k, (int, np.integer)) or k < 1:
            raise ValueError(f"k must be a whole number >= 1, got {k!r}")
        summary = dict(self.summary, status="optimal")
        return [
            Fingering(self._request, self._graph, solution, summary)
            for solution in self._graph.k_best(int(k))
        ]

    def forbid(
        self,
        i: int,
        string: int | None = None,
        finger: int | None = None,
        position: int | None = None,
    ) -> Fingering:
        """Search again with note `i` not played on `string` with `finger` in `position`
        (None = any); earlier forbidden placements stay forbidden."""
        if not isinstance(i, (int, np.integer)) or not 0 <= i < len(self):
            raise IndexError(f"note must lie in 0..{len(self) - 1}, got {i!r}")
        pattern = tuple(-1 if v is None else int(v) for v in (string, finger, position))
        request = _Request(
            self._request.score,
            self._request.hand,
            self._request.violin,
            self._request.options,
            self._request.method,
            self._request.forbidden + ((int(i), *pattern),),
        )
        return solve(request)

    def table(self, alternatives: int = 0) -> str:
        """One line per note: note, string, finger, position (as the paper's Table 1; an open
        string's position, the hand's, in parentheses) and effort; with `alternatives` > 0
        also each note's next best placements and the total effort of the best fingering
        through each."""
        lines = [f"{'#':>5}  {'note':<5} {'string':<6} {'finger':>6} {'position':>8} {'effort':>7}"]
        if alternatives:
            lines[0] += "  alternatives (string finger position: total effort)"
        for i in range(len(self)):
            position = str(self.position[i])
            if self.finger[i] == 0:
                position = f"({position})"
            line = (
                f"{i:>5}  {pitch_name(int(self.score.pitch[i])):<5}"
                f" {STRING_NAMES[self.string[i]]:<6} {self.finger[i]:>6} {position:>8}"
                f" {self.cost[i]:>7.3f}"
            )
            if alternatives:
                others = self.alternatives(i, alternatives + 1)[1:]
                line += "  " + ", ".join(
                    f"{STRING_NAMES[a.string]}{a.finger} p{a.position}: {a.total_cost:.3f}"
                    for a in others
                )
            lines.append(line)
        lines.append(f"total effort {self.total_cost:.3f}")
        return "\n".join(lines)

    def write_musicxml(self, path: str | os.PathLike) -> Path:
        """The score with this fingering's finger and string on every note, as MusicXML."""
        return write_fingered_musicxml(self.score, self.string, self.finger, path)

    def render_svg(self, path: str | os.PathLike) -> Path:
        """The fingered score engraved as SVG (verovio)."""
        return render_fingered_svg(self.score, self.string, self.finger, path)


def options_from(overrides: dict[str, Any]) -> FingeringOptions:
    """FingeringOptions with the named weights changed; ValueError for an unknown name or a
    weight that is not physical."""
    options = FingeringOptions()
    for name, value in overrides.items():
        if name not in OPTION_NAMES:
            raise ValueError(
                f"unknown fingering option {name!r}; options are: {', '.join(OPTION_NAMES)}"
            )
        if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)):
            raise ValueError(f"fingering option {name} must be a number, got {value!r}")
        setattr(options, name, float(value))
    options.validate()
    return options


def forbidden_from(
    forbid: Iterable[tuple[int, int | None, int | None, int | None]],
) -> tuple[tuple[int, int, int, int], ...]:
    """(note, string, finger, position) patterns with None = any, as the graph takes them."""
    patterns = []
    for entry in forbid:
        values = tuple(entry)
        if len(values) != 4:
            raise ValueError(f"forbid entries are (note, string, finger, position), got {entry!r}")
        patterns.append(tuple(-1 if v is None else int(v) for v in values))
    return tuple(patterns)


def solve(request: _Request) -> Fingering:
    """Build the graph of `request` and search it; ValueError when nothing satisfies the
    printed marks and forbidden placements."""
    if request.method not in METHODS:
        raise ValueError(f"method must be one of {', '.join(METHODS)}, got {request.method!r}")
    graph = request.graph()
    solution, summary = graph.solve(request.method)
    if summary["status"] != "optimal":
        raise ValueError(_infeasible_message(request, graph))
    return Fingering(request, graph, solution, summary)


def _infeasible_message(request: _Request, graph: FingeringGraph) -> str:
    score = request.score
    order = graph.order
    for k in range(graph.note_count):
        if len(graph.candidates(k)["string"]) == 0:
            i = int(order[k])
            return (
                f"no way to play note {i} ({pitch_name(int(score.pitch[i]))}, measure"
                f" {score.measure[i]}): its printed string or finger and the forbidden"
                " placements rule out every string and finger"
            )
    _, first, sizes = np.unique(score.chord, return_index=True, return_counts=True)
    for start, size in zip(first, sizes, strict=True):
        chord = np.arange(start, start + size)
        if size < 2 or request.graph(chord).solve(request.method)[1]["status"] == "optimal":
            continue
        names = " ".join(pitch_name(int(p)) for p in score.pitch[chord])
        where = f"measure {score.measure[start]}, beat {beat_text(score.beat[start])}"
        return (
            f"{where}: the chord {names}"
            " cannot be stopped by this hand: no position has a finger for each of its stopped"
            " notes (one finger holds two only as a fifth on neighbouring strings)"
        )
    return (
        "no fingering satisfies the printed strings and fingers and the forbidden placements"
        " together (a chord whose marks put two notes on one string or far apart)"
    )
