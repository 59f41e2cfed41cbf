"""The corpus sweep: every violin part of music21's corpus through load_score, finger() and
animate(), each outcome counted by kind.

    python tests/corpus_sweep.py [--fps 10] [--mode M] [--measures N] [--limit K]
                                 [--json out.json]

A work is a candidate when its file names a violin among its parts or instruments; every
part of it named for a violin ("Violin I", "Violino II.", "2nd Violin"; a part without a
name: one whose instrument is a violin) is swept. Outcomes: "ok"; "out of range" (a documented
refusal: a pitch below G3 or above the top pitch, or a chord no violinist can stop); any
other exception is a failure, reported with its kind and message. The tests run a sample
(tests/test_corpus_sweep.py); `make sweep` runs them all.
"""

from __future__ import annotations

import argparse
import inspect
import json
import os
import re
import sys
import time
import zipfile
from collections import Counter
from collections.abc import Iterator
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
from music21 import corpus, stream

import violinhand
from violinhand.api import MODES
from violinhand.score import _is_violin  # the loader's own test of a violin part

DEFAULT_MODE = inspect.signature(violinhand.animate).parameters["mode"].default

# A violin named in a MusicXML part list or instrument list (not a viola, violone or
# violoncello).
_NAMES = re.compile(rb"<(?:part-name|instrument-name)>([^<]*)</")
_VIOLIN = re.compile(rb"viol(?:in|ino)(?!cello)|\bvln\b|\bvl\.", re.IGNORECASE)
_VIOLIN_TEXT = re.compile(_VIOLIN.pattern.decode(), re.IGNORECASE)
_SUFFIXES = (".mxl", ".xml", ".musicxml")
# The documented refusals of real scores: notes outside the violin's range, chords that
# cannot be stopped.
_DOCUMENTED = re.compile(r"is below G3|is above the top pitch|cannot be stopped|has \d+ notes")


@dataclass
class Outcome:
    """One part's sweep."""

    work: str
    part: int
    part_name: str
    kind: str  # "ok", "out of range", or the failure's exception type
    message: str = ""
    notes: int = 0
    frames: int = 0
    shifts: int = 0
    infeasible_frames: int = 0
    seconds: float = 0.0


def _musicxml_text(path: Path) -> bytes:
    if path.suffix == ".mxl":
        with zipfile.ZipFile(path) as archive:
            return b"".join(
                archive.read(name)
                for name in archive.namelist()
                if not name.startswith("META-INF") and name.endswith((".xml", ".musicxml"))
            )
    return path.read_bytes()


def candidate_works() -> list[str]:
    """The corpus works (names for corpus.parse, e.g. "mozart/k155/movement1.mxl") whose
    MusicXML names a violin, sorted."""
    paths = [Path(p) for p in corpus.getCorePaths()]
    root = Path(os.path.commonpath(paths))
    works = []
    for path in paths:
        if path.suffix in _SUFFIXES and any(
            _VIOLIN.search(name) for name in _NAMES.findall(_musicxml_text(path))
        ):
            works.append(str(path.relative_to(root)))
    return sorted(works)


def is_violin_part(part: stream.Part) -> bool:
    """A part named for a violin; without a name, one whose instrument is a violin. (Names
    first: some quartets in the corpus give their viola and cello parts a violin instrument.)"""
    if part.partName:
        return bool(_VIOLIN_TEXT.search(part.partName))
    return _is_violin(part)


def sweep_work(
    work: str, fps: float, measures: int | None, mode: str = DEFAULT_MODE
) -> Iterator[Outcome]:
    """Every violin part of `work`: loaded, fingered and animated."""
    parsed = corpus.parse(work)
    if measures is not None:
        parsed = parsed.measures(1, measures)
    for index, part in enumerate(parsed.parts):
        if not is_violin_part(part):
            continue
        outcome = Outcome(work, index, part.partName or "", "ok")
        started = time.perf_counter()
        try:
            score = violinhand.load_score(parsed, part=index)
            outcome.notes = len(score)
            violinhand.finger(score)
            performance = violinhand.animate(score, fps=fps, mode=mode, progress=False)
            for name in ("wrist_position", "finger_angles", "fingertip_positions", "bow_pose"):
                if not np.all(np.isfinite(getattr(performance, name))):
                    raise FloatingPointError(f"{name} is not finite")
            outcome.frames = len(performance)
            outcome.shifts = performance.notes.shifts
            outcome.infeasible_frames = performance.infeasible_frames
        except ValueError as error:
            documented = _DOCUMENTED.search(str(error))
            outcome.kind = "out of range" if documented else "ValueError"
            outcome.message = " ".join(str(error).split())
        except Exception as error:  # a failure to report, whatever it is
            outcome.kind = type(error).__name__
            outcome.message = " ".join(str(error).split())
        outcome.seconds = time.perf_counter() - started
        yield outcome


def report(outcomes: list[Outcome], seconds: float) -> str:
    """The summary: parts, notes, frames, outcomes by kind, time taken."""
    kinds = Counter(o.kind for o in outcomes)
    lines = [
        f"{len(outcomes)} violin parts of {len({o.work for o in outcomes})} works,"
        f" {sum(o.notes for o in outcomes)} notes, {sum(o.frames for o in outcomes)} frames,"
        f" {sum(o.infeasible_frames for o in outcomes)} infeasible frames, {seconds:.0f} s",
        "outcomes: " + ", ".join(f"{kind} {count}" for kind, count in sorted(kinds.items())),
    ]
    for o in outcomes:
        if o.kind != "ok":
            lines.append(f"  {o.kind}: {o.work} part {o.part} ({o.part_name}): {o.message}")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--fps", type=float, default=10.0, help="animation frame rate")
    parser.add_argument("--mode", choices=MODES, default=DEFAULT_MODE, help="animate()'s mode")
    parser.add_argument("--measures", type=int, help="only the first N measures of each work")
    parser.add_argument("--limit", type=int, help="only the first K candidate works")
    parser.add_argument("--json", type=Path, help="also write every outcome as JSON")
    args = parser.parse_args(argv)
    started = time.perf_counter()
    outcomes: list[Outcome] = []
    works = candidate_works()[: args.limit]
    for number, work in enumerate(works, start=1):
        for outcome in sweep_work(work, args.fps, args.measures, args.mode):
            outcomes.append(outcome)
            print(
                f"[{number}/{len(works)}] {work} part {outcome.part} ({outcome.part_name}):"
                f" {outcome.kind}, {outcome.notes} notes, {outcome.seconds:.1f} s"
                + (f": {outcome.message}" if outcome.message else ""),
                file=sys.stderr,
                flush=True,
            )
    print(report(outcomes, time.perf_counter() - started))
    if args.json:
        args.json.write_text(json.dumps([asdict(o) for o in outcomes], indent=1))
    failures = [o for o in outcomes if o.kind not in ("ok", "out of range")]
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
