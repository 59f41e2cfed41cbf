"""Chords of three and four notes: the fingering holds the whole chord as a hand can (every
note sounding its pitch, the strings rising one at a time, the stopped notes in one frame,
distinct fingers but for one finger across two neighbouring strings at one stop, a fifth),
the search finds the exact programme's optimum, and animate() plays them. (The C++ tests
try every printed fingering of such chords against the same rule.)"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import Phase, given, settings
from hypothesis import strategies as st

import violinhand
from test_fingering import OPEN_PITCH, assert_every_note_sounds_its_pitch
from violinhand import Score, finger

FINGERS = range(1, 5)
# Stops a first-position hand reaches with each finger without stretching or crowding its
# neighbours (semitones up the string; Galamian's finger patterns), each above the last.
FIRST_POSITION_STOPS = {1: (1, 2), 2: (3,), 3: (4, 5), 4: (6,)}


def chords_of(score: Score) -> list[list[int]]:
    """The notes of each chord of two or more, lowest first (score indices)."""
    groups: dict[int, list[int]] = {}
    for i, chord in enumerate(score.chord):
        groups.setdefault(int(chord), []).append(i)
    return [
        sorted(members, key=lambda i: score.pitch[i])
        for members in groups.values()
        if len(members) > 1
    ]


def assert_holds_its_chords(
    score: Score, string: np.ndarray, finger: np.ndarray, frame: np.ndarray, position: np.ndarray
) -> None:
    """Every note sounds its pitch, and a hand holds each chord as fingered: strings rising
    one at a time, the stopped notes in one frame, no finger on two strings that are not
    neighbours, no finger on two notes but for a fifth (the same stop on both). (N,) arrays
    in score order."""
    assert_every_note_sounds_its_pitch(score.pitch, string, finger, frame, position)
    for members in chords_of(score):
        strings = [int(string[i]) for i in members]
        assert strings == list(range(strings[0], strings[0] + len(members))), strings
        assert len({int(frame[i]) for i in members if finger[i] > 0}) <= 1
        for f in FINGERS:
            on = [k for k, i in enumerate(members) if finger[i] == f]
            assert len(on) <= 2, f"finger {f} on {len(on)} strings"
            if len(on) == 2:
                assert on[1] == on[0] + 1, (
                    f"finger {f} on strings {strings[on[0]]}, {strings[on[1]]}"
                )
                stops = [int(score.pitch[members[k]]) - OPEN_PITCH[strings[k]] for k in on]
                assert stops[0] == stops[1], f"finger {f} on two notes, stops {stops}: not a fifth"


def assert_fingering_holds_its_chords(fingering: violinhand.Fingering) -> None:
    assert_holds_its_chords(
        fingering.score, fingering.string, fingering.finger, fingering.frame, fingering.position
    )


def assert_plays_its_chords(score: Score, performance: violinhand.Performance) -> None:
    """animate() played every note of `score`, each chord held as a hand can (the fingering
    as played, after any refingering of the motion), with finite motion."""
    notes = performance.notes
    np.testing.assert_array_equal(notes.pitch, score.pitch)
    assert_holds_its_chords(score, notes.string, notes.finger, notes.hand_frame, notes.position)
    for array in ("wrist_position", "finger_angles", "fingertip_positions"):
        assert np.all(np.isfinite(getattr(performance, array))), array


def chord_score(chords: list[list[int]], tempo: float = 72.0) -> Score:
    """Each chord a half note, with a quarter-note melody note (the middle of the chord
    before it) between chords."""
    pitches: list[int] = []
    onsets: list[float] = []
    durations: list[float] = []
    beat = 0.0
    for number, chord in enumerate(chords):
        if number > 0:
            pitches.append(chords[number - 1][1])
            onsets.append(beat)
            durations.append(1.0)
            beat += 1.0
        pitches.extend(chord)
        onsets.extend([beat] * len(chord))
        durations.extend([2.0] * len(chord))
        beat += 2.0
    return Score.from_notes(pitches, onsets, durations, tempo=tempo)


CHORDS = {
    "C4 A4 D#5 (Clara Schumann, op. 17/iii, measure 57)": [60, 69, 75],
    "G3 D4 B4 G5": [55, 62, 71, 79],
    "B3 D4 C5 (stopped, open, stopped)": [59, 62, 72],
    "C4 G4 D5 (one stop on three strings)": [60, 67, 74],
    "Bb3 F4 D5 A5 (two fifths)": [58, 65, 74, 81],
    "G#3 F4 B4": [56, 65, 71],
    "E4 B4 F#5 C6": [64, 71, 78, 84],
    "D4 A4 F#5 (open, open, stopped)": [62, 69, 78],
}


@pytest.mark.parametrize("name", sorted(CHORDS))
def test_a_chord_of_three_or_four_notes_is_held_and_played(name: str) -> None:
    chord = CHORDS[name]
    score = chord_score([chord, chord])
    fingering = finger(score)
    dp = finger(score, method="dynamic_programming")
    assert fingering.total_cost == pytest.approx(dp.total_cost, rel=1e-9, abs=1e-9)
    assert_fingering_holds_its_chords(fingering)
    assert_plays_its_chords(score, violinhand.animate(score, fps=10, progress=False))


def test_a_chord_no_hand_holds_is_refused_naming_it() -> None:
    # A3 E4 B4 F#5: one stop on four strings; a finger reaches across two strings, not three
    # or four, and two fingers never share one place on the strings.
    score = chord_score([[59, 62, 72], [57, 64, 71, 78]])
    with pytest.raises(
        ValueError, match=r"measure 1, beat 4: the chord A3 E4 B4 F#5 cannot be stopped"
    ):
        finger(score)


@st.composite
def chords_a_hand_holds(draw: st.DrawFn) -> list[int]:
    """Three or four notes on consecutive strings as a first-position hand holds them: each
    string open or stopped by a finger of its own at one of its FIRST_POSITION_STOPS, now
    and then at the stop of the string below (a fifth, one finger across both strings, never
    a third)."""
    size = draw(st.integers(3, 4))
    lowest = draw(st.integers(0, 4 - size))
    fingers = iter(draw(st.permutations(list(FINGERS))))
    pitches, stop, fifth_below = [], 0, False
    for string in range(lowest, lowest + size):
        shape = draw(st.sampled_from(["open", "fifth", "stopped", "stopped"]))
        fifth = shape == "fifth" and stop > 0 and not fifth_below
        if shape == "open":
            stop = 0
        elif not fifth:
            stop = draw(st.sampled_from(FIRST_POSITION_STOPS[next(fingers)]))
        fifth_below = fifth
        pitches.append(OPEN_PITCH[string] + stop)
    return pitches


@settings(max_examples=80)
@given(chords=st.lists(chords_a_hand_holds(), min_size=1, max_size=4), tempo=st.floats(50, 120))
def test_random_chords_are_held_and_the_search_is_exact(
    chords: list[list[int]], tempo: float
) -> None:
    score = chord_score(chords, tempo)
    fingering = finger(score)
    dp = finger(score, method="dynamic_programming")
    assert fingering.total_cost == pytest.approx(dp.total_cost, rel=1e-9, abs=1e-9)
    assert_fingering_holds_its_chords(fingering)


# Each animation takes a second or so: a failure is reported as found, not shrunk.
@settings(max_examples=6, phases=[Phase.explicit, Phase.reuse, Phase.generate])
@given(chords=st.lists(chords_a_hand_holds(), min_size=1, max_size=3))
def test_animate_plays_random_chords(chords: list[list[int]]) -> None:
    score = chord_score(chords)
    assert_plays_its_chords(score, violinhand.animate(score, fps=10, progress=False))
