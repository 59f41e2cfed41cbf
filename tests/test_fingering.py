"""violinhand.finger: the paper's Table 1, constraints, alternatives, hand size, properties."""

import json
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import violinhand
from violinhand import Hand, Score, Violin, finger, load_score
from violinhand._core import FingeringGraph, fingering_hand_span

ROOT = Path(__file__).resolve().parent.parent
TABLE = json.loads((ROOT / "tests" / "data" / "paper-table1.json").read_text())
PIECES = {piece["id"]: piece for piece in TABLE["pieces"]}
STRINGS = "GDAE"
OPEN_PITCH = (55, 62, 69, 76)
VIOLIN = Violin()
SPAN = fingering_hand_span(Hand.adult())


def table_score(piece_id: str, tempo: float) -> Score:
    """The piece as even eighth notes at `tempo` (the paper gives no rhythm)."""
    pitches = [n["midi"] for n in PIECES[piece_id]["notes"]]
    beats = 0.5 * np.arange(len(pitches))
    return Score.from_notes(pitches, beats, np.full(len(pitches), 0.5), tempo=tempo)


def assert_published(fingering: violinhand.Fingering, piece_id: str) -> None:
    notes = PIECES[piece_id]["notes"]
    got = [(STRINGS[s], int(f)) for s, f in zip(fingering.string, fingering.finger, strict=True)]
    published = [(n["string"], n["finger"]) for n in notes]
    assert got == published, "\n" + str(fingering)


@pytest.mark.parametrize("piece_id", sorted(PIECES))
@pytest.mark.parametrize("tempo", [60, 72, 100])
def test_table1_from_notes(piece_id: str, tempo: float) -> None:
    assert_published(finger(table_score(piece_id, tempo)), piece_id)


@pytest.mark.parametrize("piece_id", sorted(PIECES))
def test_table1_from_the_musicxml_examples(piece_id: str) -> None:
    score = load_score(ROOT / "examples" / f"{piece_id}.musicxml")
    fingering = finger(score)
    assert_published(fingering, piece_id)
    # Where the paper prints a position, it is this one too.
    for i, n in enumerate(PIECES[piece_id]["notes"]):
        if n["position"] is not None:
            assert fingering.position[i] == n["position"], (i, n)


def test_the_search_and_the_dynamic_programme_agree_on_table1() -> None:
    score = table_score("g_major_broken_thirds", 72)
    search = finger(score)
    dp = finger(score, method="dynamic_programming")
    assert search.total_cost == pytest.approx(dp.total_cost, abs=1e-9)
    assert search.summary["nodes_expanded"] <= search.summary["candidates"]
    assert search.summary["initial_cost"] <= search.total_cost + 1e-9


def test_a_smaller_hand_fingers_differently() -> None:
    # A first-position passage whose fourths (first to fourth finger) fit the adult hand.
    pitches = [71, 73, 74, 76, 74, 73, 71, 73, 74, 76, 78, 76]
    score = Score.from_notes(pitches, np.arange(12) * 0.5, np.full(12, 0.5), tempo=80)
    adult = finger(score)
    small = finger(score, hand=0.8)
    assert not np.array_equal(adult.finger, small.finger)
    assert finger(score, hand=Hand.adult(0.8)).total_cost == pytest.approx(small.total_cost)
    # ...because its span is smaller, finger by finger.
    adult_span = fingering_hand_span(Hand.adult())
    small_span = fingering_hand_span(Hand.adult(0.8))
    np.testing.assert_allclose(small_span.natural_m, 0.8 * adult_span.natural_m, atol=1e-12)


def test_arrays_table_and_cost() -> None:
    fingering = finger(table_score("g_major_broken_octaves", 72))
    n = 16
    for name in ("string", "finger", "position", "frame"):
        values = getattr(fingering, name)
        assert values.shape == (n,) and values.dtype == np.int64
        assert not values.flags.writeable
    assert fingering.cost.shape == (n,)
    assert fingering.total_cost == pytest.approx(float(fingering.cost.sum()))
    text = str(fingering)
    lines = text.splitlines()
    assert lines[0].split()[:5] == ["#", "note", "string", "finger", "position"]
    assert lines[1].split()[:5] == ["0", "G3", "G", "0", "(1)"]
    assert lines[2].split()[:5] == ["1", "G4", "D", "3", "1"]
    assert lines[-1].startswith("total effort")


def test_alternatives_are_exact_min_marginals() -> None:
    score = table_score("g_major_broken_thirds", 72)
    fingering = finger(score)
    for i in (3, 8, 15):
        alternatives = fingering.alternatives(i, k=3)
        assert alternatives[0][:3] == (
            fingering.string[i],
            fingering.finger[i],
            fingering.position[i],
        )
        assert alternatives[0].total_cost == pytest.approx(fingering.total_cost)
        costs = [a.total_cost for a in alternatives]
        assert costs == sorted(costs)
        # The second alternative is what the search finds when the first is forbidden.
        second = alternatives[1]
        again = fingering.forbid(i, fingering.string[i], fingering.finger[i], fingering.position[i])
        assert again.total_cost == pytest.approx(second.total_cost)
        assert (again.string[i], again.finger[i], again.position[i]) != alternatives[0][:3]
    with pytest.raises(IndexError):
        fingering.alternatives(16)
    with pytest.raises(ValueError, match="k must be"):
        fingering.alternatives(0, k=0)
    table = fingering.table(alternatives=2)
    assert "alternatives" in table.splitlines()[0]


def test_k_best_are_distinct_and_cheapest_first() -> None:
    fingering = finger(table_score("g_major_broken_octaves", 100))
    best = fingering.k_best(4)
    assert len(best) == 4
    assert best[0].total_cost == pytest.approx(fingering.total_cost)
    costs = [f.total_cost for f in best]
    assert costs == sorted(costs)
    keys = {tuple(np.concatenate([f.string, f.finger, f.position])) for f in best}
    assert len(keys) == 4


def test_printed_marks_and_forbidden_placements_are_kept() -> None:
    pitches = [67, 69, 71, 72, 74]
    score = Score.from_notes(
        pitches, np.arange(5) * 0.5, np.full(5, 0.5), string=[0, -1, -1, -1, -1]
    )
    fingering = finger(score, forbid=[(4, None, 0, None)])
    assert fingering.string[0] == 0  # G4 sul G
    assert fingering.finger[4] != 0  # D5 not the open... (it has none) and not finger 0
    with pytest.raises(ValueError, match="no way to play note 2"):
        finger(score, forbid=[(2, None, None, None)])


def test_bad_options_and_hands_are_value_errors() -> None:
    score = table_score("g_major_broken_octaves", 72)
    with pytest.raises(ValueError, match="unknown fingering option 'shfit_weight'"):
        finger(score, shfit_weight=1.0)
    with pytest.raises(ValueError, match="shift_weight"):
        finger(score, shift_weight=-1.0)
    with pytest.raises(ValueError, match="hand must be"):
        finger(score, hand="small")
    with pytest.raises(ValueError, match="size_factor"):
        finger(score, hand=0.0)
    with pytest.raises(ValueError, match="method"):
        finger(score, method="greedy")


def test_the_graph_rejects_bad_arrays() -> None:
    ones = np.ones(3)
    with pytest.raises(ValueError, match=r"onset_s must have shape \(N,\) like pitch"):
        FingeringGraph(np.array([60.0, 62, 64]), np.ones(2), ones, ones, -ones, -ones, -ones)
    with pytest.raises(ValueError, match="pitch must hold whole numbers, got nan"):
        FingeringGraph(np.array([60.0, np.nan, 64]), ones, ones, ones, -ones, -ones, -ones)
    with pytest.raises(ValueError, match="pitch must hold whole numbers"):
        FingeringGraph(np.array([60.5, 62, 64]), ones, ones, ones, -ones, -ones, -ones)


def test_violin_model_is_used() -> None:
    # A violin with a longer string has wider semitones: the same passage costs more stretch.
    score = table_score("g_major_broken_octaves", 72)
    long_violin = Violin()
    long_violin.string_length_m = 0.36
    assert finger(score, violin=long_violin).total_cost != pytest.approx(finger(score).total_cost)


@st.composite
def playable_scores(draw: st.DrawFn, max_notes: int = 40) -> Score:
    """Random melodies over the violin's range with now and then a double stop of two
    neighbouring-string notes, at random tempi and dynamics; at most `max_notes` onsets."""
    n = draw(st.integers(1, max_notes))
    pitches, onsets, durations = [], [], []
    beat = 0.0
    for _ in range(n):
        length = draw(st.sampled_from([0.25, 0.5, 1.0, 2.0]))
        if draw(st.integers(0, 9)) == 0:
            lower = draw(st.integers(0, 2))  # a double stop on strings lower, lower + 1
            low = OPEN_PITCH[lower] + draw(st.integers(0, 7))
            high = OPEN_PITCH[lower + 1] + draw(st.integers(0, 7))
            for p in sorted((low, high)):
                pitches.append(p)
                onsets.append(beat)
                durations.append(length)
        else:
            pitches.append(draw(st.integers(55, 96)))
            onsets.append(beat)
            durations.append(length)
        beat += length + draw(st.sampled_from([0.0, 0.0, 0.5]))
    velocity = draw(st.lists(st.floats(0, 1), min_size=len(pitches), max_size=len(pitches)))
    tempo = draw(st.floats(40, 200))
    return Score.from_notes(pitches, onsets, durations, tempo=tempo, velocity=velocity)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(playable_scores())
def test_random_playable_scores(score: Score) -> None:
    fingering = finger(score)
    dp = finger(score, method="dynamic_programming")
    assert fingering.total_cost == pytest.approx(dp.total_cost, rel=1e-9, abs=1e-9)
    assert_every_note_sounds_its_pitch(
        score.pitch, fingering.string, fingering.finger, fingering.frame, fingering.position
    )


def assert_every_note_sounds_its_pitch(
    pitch: np.ndarray,
    string: np.ndarray,
    finger: np.ndarray,
    frame: np.ndarray,
    position: np.ndarray,
) -> None:
    """Open pitch + stop = pitch, and each finger fits the position: its pad lies within the
    finger's reach of its place in the hand frame (first position's natural places scaled
    by the frame's semitone), on its own side of its neighbours. (N,) arrays in score order."""
    for i in range(len(pitch)):
        s, f, frame_i = int(string[i]), int(finger[i]), int(frame[i])
        semitones = int(pitch[i]) - OPEN_PITCH[s]
        assert semitones >= 0
        assert (f == 0) == (semitones == 0)
        if f > 0:
            semitone = VIOLIN.stop_distance(frame_i + 1) - VIOLIN.stop_distance(frame_i)
            scale = semitone / (VIOLIN.stop_distance(3) - VIOLIN.stop_distance(2))
            natural = scale * SPAN.natural_m
            offset = VIOLIN.stop_distance(semitones) - VIOLIN.stop_distance(frame_i)
            offset -= natural[f - 1]
            if f == 1:
                assert -SPAN.max_back_m[0] - 1e-9 <= offset <= natural[1]
            else:
                assert -natural[f - 1] <= offset <= SPAN.max_forward_m[f - 1] + 1e-9
        assert position[i] == violinhand._core.position_number(frame_i)


def test_cli_prints_the_table_and_writes_the_fingered_score(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from violinhand import cli

    source = ROOT / "examples" / "g_major_broken_thirds.musicxml"
    out = tmp_path / "fingered.musicxml"
    svg = tmp_path / "fingered.svg"
    argv = ["finger", str(source), "-o", str(out), "--svg", str(svg), "--alternatives", "2"]
    assert cli.main(argv) == cli.EXIT_OK
    lines = capsys.readouterr().out.splitlines()
    assert "alternatives" in lines[0]
    assert lines[1].split()[:5] == ["0", "G3", "G", "0", "(1)"]
    assert lines[-2] == f"wrote {out}" and lines[-1] == f"wrote {svg}"
    # The written score carries the published fingering.
    again = load_score(out)
    published = PIECES["g_major_broken_thirds"]["notes"]
    assert [STRINGS[s] for s in again.string] == [n["string"] for n in published]
    assert list(again.finger) == [n["finger"] for n in published]
    assert svg.read_text().lstrip().startswith("<")


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (["--alternatives", "-1"], "--alternatives must be >= 0"),
        (["-o", "nowhere/x.musicxml"], "output directory 'nowhere' does not exist"),
        (["--svg", "x.png"], "must end in one of .svg"),
        (["--hand-size", "-2"], "size_factor must lie in (0, 3"),
    ],
)
def test_cli_bad_input_is_one_line_and_status_2(
    capsys: pytest.CaptureFixture[str], extra: list[str], message: str
) -> None:
    from violinhand import cli

    source = ROOT / "examples" / "g_major_broken_octaves.musicxml"
    assert cli.main(["finger", str(source), *extra]) == cli.EXIT_BAD_INPUT
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 1 and err[0].startswith("violinhand: error: ")
    assert message in err[0]
