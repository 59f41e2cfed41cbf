"""Property-based tests (hypothesis): the score loader never crashes or hangs on random
bytes and random mutations of valid MusicXML; it answers with a valid Score or one of its
documented errors (ValueError, FileNotFoundError). animate() plays random playable melodies
and the physical checks of the motion hold. (The fingering's properties on random playable
scores, every pitch sounded, every finger in its position, the search's optimum the DP's,
are tested in test_fingering.py.)"""

from __future__ import annotations

import contextlib
import os
import re
import signal
from collections.abc import Iterator
from pathlib import Path

import numpy as np
from hypothesis import Phase, example, given, note, settings
from hypothesis import strategies as st

import violinhand
from test_animate import (
    FRAME_RATES,
    check_bones_apart,
    check_bow,
    check_joints_and_passive_fingertips,
    check_pads_on_their_stops,
    check_wrist_speed,
    check_wrist_turn_rate,
)
from violinhand.score import DEFAULT_TOP_PITCH, MAX_TEMPO_QPM, MIN_TEMPO_QPM, Score

ROOT = Path(__file__).resolve().parent.parent
# Open strings G3 D4 A4 E5, MIDI.
OPEN_PITCH = (55, 62, 69, 76)
SEEDS = [
    ROOT / "examples" / "g_major_broken_octaves.musicxml",
    ROOT / "examples" / "g_major_broken_thirds.musicxml",
]
SEED_BYTES = [path.read_bytes() for path in SEEDS]
SUFFIXES = [".musicxml", ".xml", ".mxl", ".mid", ".abc"]
# The loader's documented errors.
DOCUMENTED = (ValueError, FileNotFoundError)
# Longest a single load may take before it counts as a hang: the seed scores load in well
# under a second; a mutated one that takes a hundred times longer is stuck.
HANG_S = 30


class Hang(Exception):
    """A load that did not finish within HANG_S."""


@contextlib.contextmanager
def bounded_time(seconds: int) -> Iterator[None]:
    def stop(signum: int, frame: object) -> None:
        raise Hang(f"load_score did not finish within {seconds} s")

    previous = signal.signal(signal.SIGALRM, stop)
    signal.alarm(seconds)
    try:
        yield
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)


def check_score(score: Score) -> None:
    """The invariants every Score the loader returns must hold."""
    n = len(score)
    assert n > 0
    for name in ("pitch", "onset", "duration", "onset_s", "duration_s", "velocity", "beat"):
        values = getattr(score, name)
        assert values.shape == (n,), name
        assert np.all(np.isfinite(values)), name
    assert np.all(score.duration > 0) and np.all(score.duration_s > 0)
    assert np.all(np.diff(score.onset) >= 0) and np.all(np.diff(score.onset_s) >= 0)
    assert np.all((score.pitch >= 55) & (score.pitch <= DEFAULT_TOP_PITCH))
    assert np.all((score.velocity >= 0) & (score.velocity <= 1))
    assert np.all((score.tempo_qpm >= MIN_TEMPO_QPM) & (score.tempo_qpm <= MAX_TEMPO_QPM))
    assert np.all((score.string >= -1) & (score.string <= 3))
    assert np.all((score.finger >= -1) & (score.finger <= 4))


def load_or_refuse(path: Path) -> None:
    """load_score gives a valid Score or a documented error, in bounded time."""
    with bounded_time(HANG_S):
        try:
            score = violinhand.load_score(path)
        except DOCUMENTED as error:
            assert str(error), "an error must say what is wrong"
            return
    check_score(score)


@settings(max_examples=60)
@given(data=st.binary(max_size=4096), suffix=st.sampled_from(SUFFIXES))
def test_random_bytes_are_refused_or_read(tmp_path_factory, data: bytes, suffix: str) -> None:
    path = tmp_path_factory.mktemp("bytes") / f"random{suffix}"
    path.write_bytes(data)
    load_or_refuse(path)


@st.composite
def byte_mutations(draw: st.DrawFn) -> bytes:
    """A seed score with a few bytes deleted, replaced, inserted or a span duplicated."""
    data = bytearray(draw(st.sampled_from(SEED_BYTES)))
    for _ in range(draw(st.integers(1, 4))):
        start = draw(st.integers(0, len(data) - 1))
        length = draw(st.integers(1, 64))
        kind = draw(st.sampled_from(["delete", "replace", "insert", "duplicate", "truncate"]))
        if kind == "delete":
            del data[start : start + length]
        elif kind == "replace":
            data[start : start + length] = draw(st.binary(min_size=length, max_size=length))
        elif kind == "insert":
            data[start:start] = draw(st.binary(min_size=1, max_size=length))
        elif kind == "duplicate":
            data[start:start] = data[start : start + length]
        else:
            del data[start:]
        if not data:
            break
    return bytes(data)


@settings(max_examples=60)
@given(data=byte_mutations())
def test_byte_mutations_of_musicxml_are_refused_or_read(tmp_path_factory, data: bytes) -> None:
    path = tmp_path_factory.mktemp("mutated") / "mutated.musicxml"
    path.write_bytes(data)
    load_or_refuse(path)


# Element values worth breaking: durations, divisions, pitches, meters, tempi, ties, voices.
NUMERIC_ELEMENT = re.compile(
    rb"<(duration|divisions|octave|alter|beats|beat-type|per-minute|fifths|voice|staff|"
    rb"fret|string|fingering|backup|forward|tempo)>([^<]*)</\1>"
)
VALUES = st.one_of(
    st.integers(-(2**40), 2**40).map(lambda v: str(v).encode()),
    st.sampled_from([b"0", b"-1", b"1e308", b"nan", b"inf", b"", b"x", b"0.0001", b"99999"]),
    st.floats(allow_nan=True, allow_infinity=True).map(lambda v: repr(v).encode()),
)
STEPS = st.sampled_from([b"A", b"B", b"C", b"D", b"E", b"F", b"G", b"H", b"", b"c"])


@st.composite
def value_mutations(draw: st.DrawFn) -> bytes:
    """A seed score with the text of some numeric elements and pitch steps replaced."""
    data = draw(st.sampled_from(SEED_BYTES))
    numeric = list(NUMERIC_ELEMENT.finditer(data))
    steps = list(re.finditer(rb"<step>([^<]*)</step>", data))
    edits = []
    for _ in range(draw(st.integers(1, 6))):
        if steps and draw(st.booleans()):
            match = draw(st.sampled_from(steps))
            edits.append((match.start(1), match.end(1), draw(STEPS)))
        else:
            match = draw(st.sampled_from(numeric))
            edits.append((match.start(2), match.end(2), draw(VALUES)))
    out = bytearray(data)
    for start, end, value in sorted(set(edits), reverse=True):
        out[start:end] = value
    return bytes(out)


@settings(max_examples=80)
@given(data=value_mutations())
def test_value_mutations_of_musicxml_are_refused_or_read(tmp_path_factory, data: bytes) -> None:
    path = tmp_path_factory.mktemp("values") / "values.musicxml"
    path.write_bytes(data)
    load_or_refuse(path)


@st.composite
def playable_melodies(draw: st.DrawFn, max_notes: int = 6) -> Score:
    """Random melodies a violinist can play at their tempo: a few notes over the violin's
    range that move by at most a fifth, now and then a double stop of two neighbouring
    strings in the lower positions, eighths to half notes at quarter = 40..120. (Leaps of
    octaves within a sixth of a second, which the fingering's random scores hold, ask for
    a wrist faster than a hand.)"""
    pitches, onsets, durations = [], [], []
    beat, pitch = 0.0, draw(st.integers(55, 88))
    for _ in range(draw(st.integers(1, max_notes))):
        length = draw(st.sampled_from([0.5, 1.0, 2.0]))
        if draw(st.integers(0, 4)) == 0:
            lower = draw(st.integers(0, 2))
            low = OPEN_PITCH[lower] + draw(st.integers(0, 7))
            high = OPEN_PITCH[lower + 1] + draw(st.integers(0, 7))
            chord = sorted((low, high))
        else:
            pitch = min(max(pitch + draw(st.integers(-7, 7)), 55), 93)
            chord = [pitch]
        for p in chord:
            pitches.append(p)
            onsets.append(beat)
            durations.append(length)
        beat += length
    tempo = draw(st.floats(40, 120))
    return Score.from_notes(pitches, onsets, durations, tempo=tempo)


# A few short scores: each animation takes up to a second or two, so a failure is reported as
# found rather than shrunk (shrinking would animate hundreds of scores). CI plays a few;
# VIOLINHAND_ANIMATE_EXAMPLES asks for more (with pytest's --hypothesis-seed to repeat a run).
ANIMATE_EXAMPLES = int(os.environ.get("VIOLINHAND_ANIMATE_EXAMPLES", "8"))


@settings(max_examples=ANIMATE_EXAMPLES, phases=[Phase.explicit, Phase.reuse, Phase.generate])
@given(score=playable_melodies(), fps=st.sampled_from(FRAME_RATES))
# Found with --hypothesis-seed=5: as a chord's two fingers pushed down beside a sounding one,
# bones came too close in the optimisation mode at 20 fps, until its last resort also ran
# Powell to the mode's own tolerances.
@example(
    score=Score.from_notes(
        [82, 83, 78, 70, 82, 85, 80],
        [0.0, 2.0, 2.5, 3.0, 3.0, 3.5, 5.5],
        [2.0, 0.5, 0.5, 0.5, 0.5, 2.0, 2.0],
        tempo=104.21343182,
    ),
    fps=20.0,
)
# Found with --hypothesis-seed=10: NN mode's hand, going toward a wrist beyond the top speeds,
# found no share of the way feasible as it was and pressed bone on bone; the reach steps
# within the top speeds make one feasible.
@example(
    score=Score.from_notes(
        [68, 65, 68, 76, 61, 65, 66, 68],
        [0.0, 0.5, 1.5, 1.5, 2.5, 2.5, 3.0, 3.5],
        [0.5, 1.0, 1.0, 1.0, 0.5, 0.5, 0.5, 0.5],
        tempo=61.39083587,
    ),
    fps=60.0,
)
# Found with --hypothesis-seed=11: a finger repeating D#4 on the D string into the fifth
# D#4-A#4 lies across both strings from the first D#4 on (a prepared fifth), 3 mm from the D
# string's own stop point; the pad checks accept the fifth's point for the notes before it.
@example(
    score=Score.from_notes(
        [55, 60, 63, 63, 70, 75, 79],
        [0.0, 0.5, 2.5, 3.0, 3.0, 3.5, 3.5],
        [0.5, 2.0, 0.5, 0.5, 0.5, 2.0, 2.0],
        tempo=44.38543893,
    ),
    fps=60.0,
)
# Found with --hypothesis-seed=25: in NN mode at 20 fps the index landed on the D string as
# the ring finger left it; the networks' wrist for the two lay beyond the hand's reach in one
# frame and no wrist within it was feasible, until the hand set off in time for the
# optimiser's answer.
@example(
    score=Score.from_notes(
        [61, 61, 67, 69, 63, 67],
        [0.0, 1.0, 1.5, 1.5, 3.5, 4.0],
        [1.0, 0.5, 2.0, 2.0, 0.5, 2.0],
        tempo=74.17164488,
    ),
    fps=20.0,
)
# A neighbour of the melody --hypothesis-seed=26 finds (its tempo 80.8272458532873): as the
# ring finger stretches to D#5 on the A string beside the little finger's flight, every search
# of the optimisation mode ended for 15 frames where their bones pressed together, until the
# last resort searched on with G's collision penalty made stiffer.
@example(
    score=Score.from_notes(
        [80, 64, 75, 86, 85, 83, 84],
        [0.0, 0.5, 0.5, 1.0, 2.0, 3.0, 5.0],
        [0.5, 0.5, 0.5, 1.0, 1.0, 2.0, 1.0],
        tempo=80.82724585,
    ),
    fps=60.0,
)
# Found with --hypothesis-seed=26, the melody above at its own tempo: the ring finger swept
# past the passive little finger as it stretched to D#5, leaving the little finger on its
# far side, held bone on bone for 15 frames in the optimisation mode, until a passive finger
# left in a neighbour was searched again from where it would hover.
@example(
    score=Score.from_notes(
        [80, 64, 75, 86, 85, 83, 84],
        [0.0, 0.5, 0.5, 1.0, 2.0, 3.0, 5.0],
        [0.5, 0.5, 0.5, 1.0, 1.0, 2.0, 1.0],
        tempo=80.8272458532873,
    ),
    fps=60.0,
)
# Found with --hypothesis-seed=26 once the melody above played: in the optimisation mode at
# 20 fps the wrist, turning toward a chord at its top turn rate, left the index 2 mm off its
# stop (a late note after a small leap), until the hand, held to its top speeds, also took
# the reach steps onto the stops and the shorter shares of the way.
@example(
    score=Score.from_notes(
        [60, 63, 74, 67, 69, 56, 57],
        [0.0, 0.5, 0.5, 2.5, 2.5, 4.5, 5.0],
        [0.5, 2.0, 2.0, 2.0, 2.0, 0.5, 0.5],
        tempo=55.544576023373565,
    ),
    fps=20.0,
)
# Found with --hypothesis-seed=40: a leap of 17 cm in 0.75 s, the optimisation mode's wrist
# behind as the fingers pushed toward the new stops and held to its top speeds there, the note
# late; in time once the hand, so held, took the reach steps onto the stops as the note began,
# and, with no finger sounding the frame before, the whole share of the way rather than the
# share that touched nothing.
@example(
    score=Score.from_notes(
        [59, 63, 77, 56, 67, 75],
        [0.0, 0.0, 2.0, 2.5, 2.5, 3.0],
        [2.0, 2.0, 0.5, 0.5, 0.5, 2.0],
        tempo=40.0,
    ),
    fps=60.0,
)
def test_animate_plays_random_playable_scores_physically(score: Score, fps: float) -> None:
    for mode in ("nn", "optimize"):
        note(f"mode={mode}")
        performance = violinhand.animate(score, fps=fps, mode=mode, progress=False)
        np.testing.assert_array_equal(performance.notes.pitch, score.pitch)
        for name in ("wrist_position", "finger_angles", "fingertip_positions", "bow_pose"):
            assert np.all(np.isfinite(getattr(performance, name))), f"{mode}: {name}"
        check_pads_on_their_stops(performance)
        check_joints_and_passive_fingertips(performance)
        check_bones_apart(performance)
        check_wrist_speed(performance)
        check_wrist_turn_rate(performance)
        check_bow(score, performance)
