"""Score loading and writing, held against music21's own reading, hand-computed timings and
the paper's Table 1."""

import json
import os
import re
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

import numpy as np
import pytest
from music21 import (
    articulations,
    chord,
    converter,
    corpus,
    dynamics,
    instrument,
    meter,
    note,
    spanner,
    stream,
    tempo,
    tie,
)

import violinhand
from violinhand import score as score_module
from violinhand.score import (
    Score,
    fingered_stream,
    load_score,
    render_fingered_svg,
    write_fingered_musicxml,
)

ROOT = Path(__file__).resolve().parent.parent
TABLE = json.loads((ROOT / "tests" / "data" / "paper-table1.json").read_text())
PIECES = {piece["id"]: piece for piece in TABLE["pieces"]}
STRING_OF_LETTER = {"G": 0, "D": 1, "A": 2, "E": 3}


def part_of(*measures: stream.Measure, name: str = "Violin I") -> stream.Part:
    p = stream.Part()
    p.partName = name
    p.insert(0, instrument.Violin())
    p.append(list(measures))
    return p


def measure(number: int, *elements, signature: str | None = None) -> stream.Measure:
    m = stream.Measure(number=number)
    if signature:
        m.append(meter.TimeSignature(signature))
    for element in elements:
        if isinstance(element, stream.Voice):
            m.insert(0, element)  # voices sound together
        else:
            m.append(element)
    return m


def n(name: str, beats: float = 1.0, **marks) -> note.Note:
    made = note.Note(name, quarterLength=beats)
    if "tie" in marks:
        made.tie = tie.Tie(marks["tie"])
    if "finger" in marks:
        made.articulations.append(articulations.Fingering(marks["finger"]))
    if "string" in marks:
        made.articulations.append(articulations.StringIndication(marks["string"]))
    return made


def write_xml(s: stream.Stream, path: Path) -> Path:
    s.write("musicxml", fp=path)
    return path


@pytest.fixture
def rich_score(tmp_path: Path) -> Path:
    """3/4: quarter = 60 then 120, p then ff, a slur, a grace note, a tie over the bar line,
    a chord, printed marks."""
    slurred = [n("G3", finger=0, string=4), n("A3")]
    grace = n("C5").getGrace()
    m1 = measure(
        1,
        tempo.MetronomeMark(number=60),
        dynamics.Dynamic("p"),
        *slurred,
        grace,
        n("B3", tie="start"),
        signature="3/4",
    )
    double_stop = chord.Chord(["A4", "D4"], quarterLength=2)
    m2 = measure(
        2, tempo.MetronomeMark(number=120), dynamics.Dynamic("ff"), n("B3", tie="stop"), double_stop
    )
    p = part_of(m1, m2)
    p.insert(0, spanner.Slur(slurred))
    return write_xml(stream.Score([p]), tmp_path / "rich.musicxml")


def test_musicxml_notes_ties_grace_chord(rich_score: Path) -> None:
    s = load_score(rich_score)
    assert len(s) == 6
    assert s.part_name == "Violin I"
    #                      G3  A3  C5 grace  B3 tied  D4  A4
    np.testing.assert_array_equal(s.pitch, [55, 57, 72, 59, 62, 69])
    # The grace note takes an eighth of a beat from the A3 before it.
    np.testing.assert_allclose(s.onset, [0, 1, 1.875, 2, 4, 4])
    np.testing.assert_allclose(s.duration, [1, 0.875, 0.125, 2, 2, 2])
    np.testing.assert_array_equal(s.measure, [1, 1, 1, 1, 2, 2])
    np.testing.assert_allclose(s.beat, [1, 2, 3, 3, 2, 2])
    np.testing.assert_array_equal(s.chord, [0, 1, 2, 3, 4, 4])
    np.testing.assert_array_equal(s.string, [0, -1, -1, -1, -1, -1])
    np.testing.assert_array_equal(s.finger, [0, -1, -1, -1, -1, -1])
    np.testing.assert_array_equal(s.slur, [0, 0, -1, -1, -1, -1])
    assert s.source_stream is not None
    assert "6 notes" in repr(s) and "Violin I" in repr(s)


def test_tempo_change_gives_hand_computed_seconds(rich_score: Path) -> None:
    s = load_score(rich_score)
    # Beats 0..3 at quarter = 60 (1 s a beat), from beat 3 on at quarter = 120 (0.5 s).
    np.testing.assert_allclose(s.onset_s, [0, 1, 1.875, 2, 3 + 0.5, 3 + 0.5])
    # The tied B3 starts at 60 and ends at 120: 1 s + 1 beat at 0.5 s.
    np.testing.assert_allclose(s.duration_s, [1, 0.875, 0.125, 1.5, 1, 1])
    np.testing.assert_allclose(s.tempo_onset, [0, 3])
    np.testing.assert_allclose(s.tempo_qpm, [60, 120])
    flat = load_score(rich_score, tempo=90)
    np.testing.assert_allclose(flat.onset_s, flat.onset * 60 / 90)


def test_metronome_mark_of_a_dotted_quarter_and_the_default_tempo(tmp_path: Path) -> None:
    dotted = tempo.MetronomeMark(number=60, referent=note.Note(type="quarter", dots=1))
    s = load_score(part_of(measure(1, dotted, n("A4", 1.5), n("B4", 1.5), signature="6/8")))
    np.testing.assert_allclose(s.tempo_qpm, [90])  # 60 dotted quarters = 90 quarters
    np.testing.assert_allclose(s.onset_s, [0, 1.0])
    np.testing.assert_allclose(s.beat, [1, 2])  # 6/8 beats in dotted quarters
    bare = load_score(part_of(measure(1, n("A4"), n("B4"), signature="4/4")))
    np.testing.assert_allclose(bare.tempo_qpm, [100])
    np.testing.assert_allclose(bare.onset_s, [0, 0.6])


def test_tempo_marks_printed_only_in_another_part_count() -> None:
    top = part_of(measure(1, tempo.MetronomeMark(number=50), n("A4"), n("B4"), signature="2/4"))
    second = part_of(measure(1, n("D4"), n("E4"), signature="2/4"), name="Violin II")
    s = load_score(stream.Score([top, second]), part="Violin II")
    np.testing.assert_allclose(s.onset_s, [0, 1.2])


def test_tie_chains_merge_into_one_note_in_chords_too() -> None:
    held = chord.Chord(["D4", "A4"], quarterLength=4)
    held.tie = tie.Tie("start")
    held_on = chord.Chord(["D4", "A4"], quarterLength=4)
    held_on.tie = tie.Tie("stop")
    s = load_score(
        part_of(
            measure(1, n("G4", 4, tie="start"), signature="4/4"),
            measure(2, n("G4", 4, tie="continue")),
            measure(3, n("G4", 2, tie="stop"), n("G4", 2)),
            measure(4, held),
            measure(5, held_on),
        )
    )
    np.testing.assert_array_equal(s.pitch, [67, 67, 62, 69])
    np.testing.assert_allclose(s.onset, [0, 10, 12, 12])
    np.testing.assert_allclose(s.duration, [10, 2, 8, 8])
    assert [len(chain) for chain in s.source_notes] == [3, 1, 2, 2]


def test_grace_notes_at_the_start_take_time_from_the_main_note() -> None:
    first, second = n("E5").getGrace(), n("F#5").getGrace()
    s = load_score(part_of(measure(1, first, second, n("G5", 2), n("A5", 2), signature="4/4")))
    np.testing.assert_array_equal(s.pitch, [76, 78, 79, 81])
    np.testing.assert_allclose(s.onset, [0, 0.125, 0.25, 2])
    np.testing.assert_allclose(s.duration, [0.125, 0.125, 1.75, 2])
    shorter = load_score(
        part_of(measure(1, n("E5").getGrace(), n("G5", 2), n("A5", 2), signature="4/4")),
        grace_beats=0.25,
    )
    np.testing.assert_allclose(shorter.duration[:2], [0.25, 1.75])


def test_hidden_playback_notes_are_left_out() -> None:
    hidden = n("E5", 0.5)
    hidden.style.hideObjectOnPrint = True
    upper, lower = stream.Voice([n("D5", 2)]), stream.Voice([hidden, n("D5", 1.5)])
    lower[-1].style.hideObjectOnPrint = True
    s = load_score(part_of(measure(1, upper, lower, signature="2/4")))
    np.testing.assert_array_equal(s.pitch, [74])


def test_dynamics_give_velocity() -> None:
    s = load_score(
        part_of(
            measure(1, n("A4"), dynamics.Dynamic("pp"), n("A4"), signature="4/4"),
            measure(2, dynamics.Dynamic("ff"), n("A4"), dynamics.Dynamic("sf"), n("A4")),
            measure(3, n("A4"), dynamics.Dynamic("fp"), n("A4"), n("A4")),
        )
    )
    scale = dynamics.dynamicStrToScalar  # music21's loudness scale
    expected = [
        scale["mf"],  # before any mark
        scale["pp"],
        scale["ff"],
        scale["sf"],  # the accent
        scale["ff"],  # back to the level before it
        scale["f"],  # fp: forte on the note ...
        scale["p"],  # ... piano after it
    ]
    np.testing.assert_allclose(s.velocity, expected)
    assert s.velocity[1] < s.velocity[0] < s.velocity[2]


def test_slurs_get_ids_innermost_wins() -> None:
    notes = [n(name) for name in ["G4", "A4", "B4", "C5", "D5", "E5", "F#5", "G5"]]
    p = part_of(measure(1, *notes[:4], signature="4/4"), measure(2, *notes[4:]))
    p.insert(0, spanner.Slur([notes[0], notes[3]]))  # a phrase mark over the bar
    p.insert(0, spanner.Slur([notes[1], notes[2]]))  # a bowing slur inside it
    p.insert(0, spanner.Slur([notes[5], notes[6]]))
    s = load_score(p)
    np.testing.assert_array_equal(s.slur, [0, 1, 1, 0, -1, 2, 2, -1])


def test_chords_and_voices_at_one_onset_are_one_group() -> None:
    upper = stream.Voice([n("E5", 2), n("D5", 2)])
    lower = stream.Voice([n("C5", 2), n("B4", 1), n("G4", 1)])
    s = load_score(part_of(measure(1, upper, lower, signature="4/4")))
    np.testing.assert_array_equal(s.pitch, [72, 76, 71, 74, 67])  # low to high in a chord
    np.testing.assert_array_equal(s.chord, [0, 0, 1, 1, 2])


def test_printed_marks_on_chords_are_read_per_note(tmp_path: Path) -> None:
    marked = chord.Chord(["E4", "B4"], quarterLength=2)
    marked.articulations = [
        articulations.Fingering(1),
        articulations.StringIndication(3),
        articulations.Fingering(1),
        articulations.StringIndication(2),
    ]
    s = load_score(
        write_xml(
            stream.Score([part_of(measure(1, marked, n("C5", 2, finger=2), signature="4/4"))]),
            tmp_path / "marked.musicxml",
        )
    )
    np.testing.assert_array_equal(s.string, [1, 2, -1])
    np.testing.assert_array_equal(s.finger, [1, 1, 2])


def test_midi_file(tmp_path: Path) -> None:
    p = part_of(
        measure(
            1, tempo.MetronomeMark(number=80), n("G3"), n("D4", 0.5), n("A4", 0.5), signature="2/4"
        ),
        measure(2, chord.Chord(["D4", "A4"], quarterLength=2)),
    )
    for element in p.recurse().notes:
        element.volume.velocity = 100
    path = tmp_path / "tune.mid"
    stream.Score([p]).write("midi", fp=path)
    s = load_score(path)
    np.testing.assert_array_equal(s.pitch, [55, 62, 69, 62, 69])
    np.testing.assert_allclose(s.onset, [0, 1, 1.5, 2, 2])
    np.testing.assert_allclose(s.onset_s, s.onset * 60 / 80)
    np.testing.assert_allclose(s.velocity, 100 / 127, atol=1 / 127)
    np.testing.assert_array_equal(s.chord, [0, 1, 2, 3, 3])


def test_abc_file(tmp_path: Path) -> None:
    path = tmp_path / "tune.abc"
    path.write_text("X:1\nT:Test\nM:3/4\nL:1/8\nQ:1/4=90\nK:G\nG2 (AB) c2 | [DA]4 d2- | d6 |]\n")
    s = load_score(path)
    np.testing.assert_array_equal(s.pitch, [67, 69, 71, 72, 62, 69, 74])  # K:G: the F is F#
    np.testing.assert_allclose(s.onset, [0, 1, 1.5, 2, 3, 3, 5])
    np.testing.assert_allclose(s.duration, [1, 0.5, 0.5, 1, 2, 2, 4])  # d2- tied into d6
    np.testing.assert_allclose(s.onset_s, s.onset * 60 / 90)
    np.testing.assert_array_equal(s.slur, [-1, 0, 0, -1, -1, -1, -1])


def test_time_signatures_of_too_many_beats_are_refused_before_parsing(
    rich_score: Path, tmp_path: Path
) -> None:
    """music21 would take 17 s at a thousand beats and all the memory at 1e12."""
    text = rich_score.read_text()
    assert text.count("<beats>3</beats>") == 1
    for beats, message in (
        ("1000", "1000 beats"),
        ("64+65", r"64\+65 beats"),
        ("1099511627776", "1099511627776 beats"),
    ):
        path = tmp_path / "long_bars.musicxml"
        path.write_text(text.replace("<beats>3</beats>", f"<beats>{beats}</beats>"))
        with pytest.raises(
            ValueError,
            match=rf"long_bars.musicxml: the time signature in measure 1 has {message}; at"
            rf" most {score_module.MAX_TIME_SIGNATURE_BEATS} are read",
        ):
            load_score(path)
        compressed = tmp_path / "long_bars.mxl"
        with zipfile.ZipFile(compressed, "w") as archive:
            archive.writestr("score.musicxml", path.read_text())
        with pytest.raises(ValueError, match=r"long_bars.mxl: the time signature in measure 1"):
            load_score(compressed)
    renumbered = tmp_path / "renumbered.musicxml"
    renumbered.write_text(
        re.sub(r'(<measure\b[^>]*number=")1"', r'\g<1>7"', text, count=1).replace(
            "<beats>3</beats>", "<beats>200</beats>"
        )
    )
    with pytest.raises(ValueError, match="the time signature in measure 7 has 200 beats"):
        load_score(renumbered)
    widest = tmp_path / "widest.musicxml"
    widest.write_text(text.replace("<beats>3</beats>", "<beats>128</beats>"))
    assert len(load_score(widest)) == len(load_score(rich_score))
    abc = tmp_path / "long_bars.abc"
    abc.write_text("X:1\nT:Test\nM:1000/4\nL:1/4\nK:G\nG A B c |]\n")
    with pytest.raises(ValueError, match="the time signature on line 3 has 1000 beats"):
        load_score(abc)


def test_additive_meters_name_beats_in_their_beat_type() -> None:
    """3+2/8: a beat is an eighth, though the meter's two beats are 3 and 2 eighths long."""
    low = part_of(measure(1, n("A4", 0.5), n("B4", 0.5), n("F3", 0.5), signature="3+2/8"))
    with pytest.raises(ValueError, match=r"measure 1, beat 3: F3 \(MIDI 53\) is below G3"):
        load_score(low)


def test_mxl_and_corpus_and_stream_sources(rich_score: Path, tmp_path: Path) -> None:
    parsed = converter.parse(rich_score)
    compressed = tmp_path / "rich.mxl"
    parsed.write("mxl", fp=compressed)
    from_mxl = load_score(compressed)
    np.testing.assert_array_equal(from_mxl.pitch, load_score(parsed).pitch)
    k155 = load_score("corpus:mozart/k155/movement1", part="violin i")
    assert k155.part_name == "Violin I" and len(k155) > 500


@pytest.mark.parametrize(
    ("piece_id", "path"),
    [(piece_id, ROOT / "examples" / f"{piece_id}.musicxml") for piece_id in PIECES],
)
def test_paper_examples_are_the_tables_notes(piece_id: str, path: Path) -> None:
    piece = PIECES[piece_id]
    s = load_score(path)
    np.testing.assert_array_equal(s.pitch, [entry["midi"] for entry in piece["notes"]])
    np.testing.assert_allclose(s.onset, 0.5 * np.arange(len(piece["notes"])))
    np.testing.assert_allclose(s.duration, 0.5)
    np.testing.assert_allclose(s.onset_s, s.onset * 60 / 72)  # quarter = 72
    assert np.all(s.string == -1) and np.all(s.finger == -1)  # no fingering in the file
    assert isinstance(s.source_stream.getInstrument(), instrument.Violin)


# ---------------------------------------------------------------------------------------
# Score.from_notes


def test_from_notes_keeps_the_given_order_and_groups_equal_onsets() -> None:
    s = Score.from_notes([69, 62, 64, 76], [0, 0, 1, 2.5], [1, 1, 1.5, 0.5], tempo=120)
    np.testing.assert_array_equal(s.pitch, [69, 62, 64, 76])  # the chord stays high, low
    np.testing.assert_array_equal(s.chord, [0, 0, 1, 2])
    np.testing.assert_allclose(s.onset_s, [0, 0, 0.5, 1.25])
    np.testing.assert_allclose(s.duration_s, [0.5, 0.5, 0.75, 0.25])
    np.testing.assert_array_equal(s.slur, -1)
    np.testing.assert_array_equal(s.measure, [1, 1, 1, 1])
    np.testing.assert_allclose(s.velocity, dynamics.dynamicStrToScalar["mf"])
    assert s.source_stream is None
    with pytest.raises(ValueError):
        s.pitch[0] = 70  # read-only


def test_from_notes_bad_arrays_name_the_argument() -> None:
    good = dict(pitch=[67, 69], onset=[0.0, 1.0], duration=[1.0, 1.0])
    cases = [
        (dict(onset=[0.0, np.nan]), r"onset must be finite; onset\[1\] is nan"),
        (dict(duration=[1.0, np.inf]), r"duration must be finite"),
        (dict(duration=[1.0, 1.0, 1.0]), r"duration must have shape \(2,\) like pitch, got \(3,\)"),
        (dict(pitch=[[67, 69]]), r"pitch must have shape \(N,\), got \(1, 2\)"),
        (dict(pitch=["G4", "A4"]), r"pitch must hold numbers"),
        (dict(pitch=[67.5, 69]), r"pitch must hold whole numbers; pitch\[0\] is 67.5"),
        (dict(pitch=[]), r"pitch is empty"),
        (dict(onset=[1.0, 0.5]), r"onset must not decrease; onset\[1\] = 0.5"),
        (dict(onset=[-1.0, 0.5]), r"onset must be >= 0"),
        (dict(duration=[1.0, 0.0]), r"duration must be > 0 beats; duration\[1\] is 0"),
        (dict(velocity=[0.5, 1.5]), r"velocity must be 0..1; velocity\[1\] is 1.5"),
        (dict(slur=[0, -2]), r"slur must be >= -1"),
        (dict(string=[0, 4]), r"string must be -1..3"),
        (dict(tempo=0), r"tempo must be between 10 and 1000"),
        (dict(tempo=-60), r"tempo must be between"),
        (dict(tempo=float("nan")), r"tempo must be between .* got nan"),
        (dict(tempo=5000), r"tempo must be between"),
        (dict(tempo="fast"), r"tempo must be a number"),
    ]
    for change, message in cases:
        with pytest.raises(ValueError, match=message):
            Score.from_notes(**{**good, **change})


def test_from_notes_range_and_chords() -> None:
    with pytest.raises(
        ValueError, match=r"note 1 \(measure 1, beat 2\): F#3 \(MIDI 54\) is below G3"
    ):
        Score.from_notes([67, 54], [0, 1], [1, 1])
    with pytest.raises(ValueError, match=r"note 0 .*: F7 \(MIDI 101\) is above the top pitch E7"):
        Score.from_notes([101], [0], [1])
    Score.from_notes([101], [0], [1], top_pitch=103)
    with pytest.raises(
        ValueError, match=r"measure 2, beat 1\): the chord G3 A3 cannot be stopped: G3 and A3"
    ):
        Score.from_notes([67, 55, 57], [0, 4, 4], [4, 1, 1])
    with pytest.raises(ValueError, match=r"open \(finger 0\) but is not that open string"):
        Score.from_notes([67], [0], [1], finger=[0])
    with pytest.raises(ValueError, match=r"cannot be played on the E string"):
        Score.from_notes([67], [0], [1], string=[3])
    with pytest.raises(ValueError, match=r"top_pitch must be between 66"):
        Score.from_notes([67], [0], [1], top_pitch=60)


# ---------------------------------------------------------------------------------------
# Bad input to load_score


def test_missing_file_names_the_path(tmp_path: Path) -> None:
    missing = tmp_path / "nowhere" / "tune.musicxml"
    with pytest.raises(FileNotFoundError, match="tune.musicxml") as caught:
        load_score(missing)
    assert caught.value.filename == str(missing)


@pytest.mark.parametrize(
    ("name", "content", "reason"),
    [
        ("garbage.musicxml", bytes(range(256)) * 3, "not well-formed"),
        ("garbage.mid", bytes(range(256)) * 3, "midi"),
        ("garbage.abc", bytes(range(256)) * 3, "utf-8"),
        ("page.musicxml", b"<!DOCTYPE html><html><body><p>404</p></body></html>", "html"),
        ("empty.xml", b"", "no element found"),
        ("tune.pdf", b"%PDF-1.4", "unknown score format '.pdf'"),
    ],
)
def test_unreadable_files_say_why(tmp_path: Path, name: str, content: bytes, reason: str) -> None:
    path = tmp_path / name
    path.write_bytes(content)
    with pytest.raises(ValueError, match="could not read") as caught:
        load_score(path)
    assert str(path) in str(caught.value)
    assert reason.lower() in str(caught.value).lower()


def test_truncated_mxl(rich_score: Path, tmp_path: Path) -> None:
    whole = tmp_path / "whole.mxl"
    converter.parse(rich_score).write("mxl", fp=whole)
    cut = tmp_path / "cut.mxl"
    cut.write_bytes(whole.read_bytes()[: whole.stat().st_size // 2])
    with pytest.raises(ValueError, match=f"could not read {cut}: "):
        load_score(cut)


def test_a_directory_and_an_unknown_corpus_work(tmp_path: Path) -> None:
    with pytest.raises(ValueError, match="is a directory"):
        load_score(tmp_path)
    with pytest.raises(ValueError, match="could not read corpus:nobody/nothing"):
        load_score("corpus:nobody/nothing")
    with pytest.raises(TypeError, match="source must be"):
        load_score(42)


def test_no_notes_in_the_score_or_the_part(tmp_path: Path) -> None:
    rests = part_of(measure(1, note.Rest(quarterLength=4), signature="4/4"))
    with pytest.raises(ValueError, match="has no notes"):
        load_score(write_xml(stream.Score([rests]), tmp_path / "rests.musicxml"))
    playing = part_of(measure(1, n("A4", 4), signature="4/4"))
    silent = part_of(measure(1, note.Rest(quarterLength=4), signature="4/4"), name="Viola")
    with pytest.raises(ValueError, match="part 'Viola' of the given stream has no notes"):
        load_score(stream.Score([playing, silent]), part="Viola")


def test_a_missing_part_lists_the_parts() -> None:
    two = stream.Score(
        [part_of(measure(1, n("A4"))), part_of(measure(1, n("D4"))), part_of(measure(1, n("E5")))]
    )
    two.parts[1].partName = "Violin II"
    two.parts[2].partName = "Viola"
    listing = "the parts are: 0 'Violin I', 1 'Violin II', 2 'Viola'"
    with pytest.raises(ValueError, match=f"no part named 'Cello' in the given stream; {listing}"):
        load_score(two, part="Cello")
    with pytest.raises(ValueError, match=f"no part 3 in the given stream; {listing}"):
        load_score(two, part=3)
    assert load_score(two, part=1).part_name == "Violin II"
    assert load_score(two, part="VIOLIN II").part_name == "Violin II"


def test_default_part_is_the_first_violin() -> None:
    viola = part_of(measure(1, n("A4")), name="Viola")
    viola.remove(viola.getInstrument())
    viola.insert(0, instrument.Viola())
    violin = part_of(measure(1, n("E5")), name="Vl. 2")
    violin.remove(violin.getInstrument())
    assert load_score(stream.Score([viola, violin])).part_name == "Vl. 2"  # named a violin
    unnamed = stream.Part([n("B4")])
    assert len(load_score(stream.Score([unnamed]))) == 1  # no violin: the first part


def test_out_of_range_pitches_name_measure_beat_and_pitch() -> None:
    low = part_of(measure(1, n("G4"), n("A4"), signature="2/4"), measure(2, n("A4"), n("B-2")))
    with pytest.raises(
        ValueError,
        match=r"part 'Violin I' of the given stream, measure 2, beat 2: Bb2 \(MIDI 46\) is below",
    ):
        load_score(low)
    moved = load_score(low, transpose_out_of_range=True)
    np.testing.assert_array_equal(moved.pitch, [67, 69, 69, 58])  # up one octave
    high = part_of(measure(1, n("G7"), signature="2/4"))
    with pytest.raises(
        ValueError, match=r"measure 1, beat 1: G7 \(MIDI 103\) is above the top pitch E7"
    ):
        load_score(high)
    np.testing.assert_array_equal(load_score(high, top_pitch=103).pitch, [103])
    np.testing.assert_array_equal(load_score(high, transpose_out_of_range=True).pitch, [91])


def test_chords_no_violinist_can_stop() -> None:
    five = chord.Chord(["G3", "D4", "A4", "E5", "B5"], quarterLength=2)
    with pytest.raises(
        ValueError, match=r"measure 3, beat 2: the chord G3 D4 A4 E5 B5 has 5 notes"
    ):
        load_score(part_of(measure(3, n("A4"), five, n("A4"), signature="4/4")))
    low_pair = chord.Chord(["A3", "B3"], quarterLength=1)
    with pytest.raises(
        ValueError,
        match=r"measure 1, beat 1: the chord A3 B3 cannot be stopped: A3 and B3 can only",
    ):
        load_score(part_of(measure(1, low_pair, signature="4/4")))
    three_low = chord.Chord(["G3", "C4", "D#4"], quarterLength=1)  # C4 and G3 need the G string
    with pytest.raises(ValueError, match=r"G3 and C4 can only be played on the G string"):
        load_score(part_of(measure(1, three_low, signature="4/4")))
    unison = chord.Chord(["A4", "A4"], quarterLength=1)  # open A and the D string's fourth finger
    assert len(load_score(part_of(measure(1, unison, signature="4/4")))) == 2


def test_bad_tempo_in_the_call_or_the_file() -> None:
    plain = part_of(measure(1, n("A4"), signature="4/4"))
    for bad in (0, -72, float("nan"), float("inf"), 1e6):
        with pytest.raises(ValueError, match="tempo must be between 10 and 1000"):
            load_score(plain, tempo=bad)
    absurd = part_of(
        measure(1, n("A4"), signature="4/4"), measure(2, tempo.MetronomeMark(number=4000), n("B4"))
    )
    with pytest.raises(ValueError, match="the tempo mark in measure 2 of part 'Violin I'"):
        load_score(absurd)
    assert len(load_score(absurd, tempo=80)) == 2  # the override replaces the marks
    zero = part_of(
        measure(1, n("A4"), signature="4/4"), measure(2, tempo.MetronomeMark(number=0), n("B4"))
    )
    with pytest.raises(ValueError, match="measure 2 of part 'Violin I'.* must be between .* got 0"):
        load_score(zero)
    with pytest.raises(ValueError, match="grace_beats must be finite and > 0"):
        load_score(plain, grace_beats=0)


# ---------------------------------------------------------------------------------------
# Real repertoire: the first violins of three quartets in music21's corpus, one per composer


QUARTETS = ["haydn/opus1no1/movement4", "mozart/k156/movement4", "beethoven/opus18no1/movement3"]
# music21's stripTies mis-merges this one (partly tied chords, a B tied to a B flat), so it
# is not a reference there.
STRIPTIES_AGREES = {"haydn/opus1no1/movement4", "mozart/k156/movement4"}


def printed_soundings(part: stream.Stream) -> list[tuple[float, int, float]]:
    """(onset, MIDI pitch, beats) of every printed pitch but grace notes, ties not merged."""
    return [
        (round(float(e.getOffsetInHierarchy(part)), 6), p.midi, float(e.quarterLength))
        for e in part.recurse().getElementsByClass((note.Note, chord.Chord))
        if not e.duration.isGrace and not e.style.hideObjectOnPrint
        for p in e.pitches
    ]


@pytest.mark.parametrize("work", QUARTETS)
def test_quartet_parts_load_and_agree_with_music21(work: str) -> None:
    parsed = corpus.parse(work)
    for index, part in enumerate(parsed.parts):
        if index >= 2:  # viola and cello go below G3: the documented error
            with pytest.raises(ValueError, match=r"measure \d+, beat [\d.]+: .* is below G3"):
                load_score(parsed, part=index)
            continue
        grace_beats = 1e-4  # grace notes take (almost) no time from the notes before them
        s = load_score(parsed, part=index, grace_beats=grace_beats)
        assert "violin" in s.part_name.lower()
        assert np.all(np.diff(s.onset) >= 0) and np.all(s.duration > 0)
        assert np.all(np.diff(s.onset_s) >= 0) and np.all(s.duration_s > 0)
        grace = np.array([chain[0][0].duration.isGrace for chain in s.source_notes])
        ours = sorted(
            (round(float(o), 6), int(p), float(d))
            for o, p, d in zip(s.onset[~grace], s.pitch[~grace], s.duration[~grace], strict=True)
        )
        printed = printed_soundings(part)
        # Each note starts where a printed note starts, and merging ties keeps the time
        # every pitch sounds.
        assert {(o, p) for o, p, _ in ours} <= {(o, p) for o, p, _ in printed}
        for pitch in {p for _, p, _ in printed}:
            assert sum(d for _, p, d in ours if p == pitch) == pytest.approx(
                sum(d for _, p, d in printed if p == pitch), abs=grace_beats * (grace.sum() + 1)
            )
        if work in STRIPTIES_AGREES:
            merged = part.stripTies(inPlace=False)
            assert [(o, p) for o, p, _ in ours] == sorted(
                (o, p) for o, p, _ in printed_soundings(merged)
            )


# ---------------------------------------------------------------------------------------
# Writing the fingering back


def table_fingering(piece_id: str) -> tuple[np.ndarray, np.ndarray]:
    notes = PIECES[piece_id]["notes"]
    return (
        np.array([STRING_OF_LETTER[entry["string"]] for entry in notes]),
        np.array([entry["finger"] for entry in notes]),
    )


@pytest.mark.parametrize("suffix", [".musicxml", ".mxl"])
def test_written_musicxml_carries_the_fingering_on_every_note(tmp_path: Path, suffix: str) -> None:
    piece_id = "g_major_broken_octaves"
    s = load_score(ROOT / "examples" / f"{piece_id}.musicxml")
    strings, fingers = table_fingering(piece_id)
    out = write_fingered_musicxml(s, strings, fingers, tmp_path / f"fingered{suffix}")
    reread = converter.parse(out, forceSource=True)
    written = list(reread.recurse().notes)
    assert len(written) == len(s)
    for element, string, finger in zip(written, strings, fingers, strict=True):
        marks = element.articulations
        assert [a.fingerNumber for a in marks if isinstance(a, articulations.Fingering)] == [finger]
        assert [a.number for a in marks if isinstance(a, articulations.StringIndication)] == [
            4 - string
        ]
    again = load_score(out)
    np.testing.assert_array_equal(again.pitch, s.pitch)
    np.testing.assert_allclose(again.onset_s, s.onset_s)
    np.testing.assert_array_equal(again.string, strings)
    np.testing.assert_array_equal(again.finger, fingers)
    assert reread.metadata.bestTitle == PIECES[piece_id]["title"]  # otherwise unchanged
    assert [f.name for f in tmp_path.iterdir()] == [f"fingered{suffix}"]  # no temporary left


def test_chord_notes_each_get_their_own_marks(rich_score: Path, tmp_path: Path) -> None:
    s = load_score(rich_score)
    strings = [0, 0, 2, 0, 1, 2]  # G3 open, A3, C5 on A, B3, then D4 and A4 open
    fingers = [0, 1, 2, 3, 0, 0]
    part = fingered_stream(s, strings, fingers)
    assert part is not s.source_stream
    assert not any(
        isinstance(a, articulations.Fingering)
        for e in s.source_stream.recurse().notes
        for a in e.articulations
        if e.pitches[0].midi != 55
    )  # the source is left alone
    out = write_fingered_musicxml(s, strings, fingers, tmp_path / "fingered.xml")
    # Read the XML itself: every <note> but the tied continuation has one finger and string.
    notes = ET.parse(out).getroot().findall(".//note")
    marks = {
        (
            element.findtext("pitch/step") + element.findtext("pitch/octave"),
            element.find("chord") is not None,
            tuple(f.text for f in element.findall("notations/technical/fingering")),
            tuple(t.text for t in element.findall("notations/technical/string")),
        )
        for element in notes
    }
    assert len(notes) == 7
    assert marks == {
        ("G3", False, ("0",), ("4",)),
        ("A3", False, ("1",), ("4",)),
        ("C5", False, ("2",), ("2",)),  # the grace note
        ("B3", False, ("3",), ("4",)),  # tie start
        ("B3", False, (), ()),  # tie stop
        ("A4", False, ("0",), ("2",)),  # the chord as written: A4 first, then D4
        ("D4", True, ("0",), ("3",)),
    }
    again = load_score(out)
    np.testing.assert_array_equal(again.string, strings)
    np.testing.assert_array_equal(again.finger, fingers)


def test_a_chord_holding_a_tied_note_marks_every_chord_note(tmp_path: Path) -> None:
    held = n("D4", 2, tie="start")
    joined = chord.Chord(["D4", "A4"], quarterLength=2)
    joined.notes[0].tie = tie.Tie("stop")  # D4 goes on; A4 comes in over it
    s = load_score(part_of(measure(1, held, joined, signature="4/4")))
    np.testing.assert_array_equal(s.pitch, [62, 69])
    np.testing.assert_allclose(s.duration, [4, 2])
    out = write_fingered_musicxml(s, [1, 2], [0, 0], tmp_path / "held.musicxml")
    notes = ET.parse(out).getroot().findall(".//note")
    # The chord carries a mark per note (music21 keeps them by position), the tied D4 too.
    assert [n.findtext("notations/technical/string") for n in notes] == ["3", "3", "2"]
    again = load_score(out)
    np.testing.assert_array_equal(again.string, [1, 2])
    np.testing.assert_array_equal(again.finger, [0, 0])


def test_from_notes_scores_are_written_as_a_new_violin_part(tmp_path: Path) -> None:
    s = Score.from_notes(
        [62, 69, 71, 74, 76], [0, 0, 2, 3, 3], [2, 1, 1, 1, 2], tempo=90, slur=[-1, -1, 0, 0, 0]
    )
    strings, fingers = [1, 2, 2, 2, 3], [0, 0, 1, 3, 0]
    out = write_fingered_musicxml(s, strings, fingers, tmp_path / "from_notes.musicxml")
    again = load_score(out)
    np.testing.assert_array_equal(again.pitch, s.pitch)
    np.testing.assert_allclose(again.onset, s.onset)
    np.testing.assert_allclose(again.duration, s.duration)
    np.testing.assert_allclose(again.tempo_qpm, [90])
    np.testing.assert_array_equal(again.string, strings)
    np.testing.assert_array_equal(again.finger, fingers)
    np.testing.assert_array_equal(again.slur, [-1, -1, 0, 0, 0])
    assert isinstance(again.source_stream.getInstrument(), instrument.Violin)
    (tmp_path / "again").mkdir()
    twice = write_fingered_musicxml(s, strings, fingers, tmp_path / "again" / out.name)
    assert twice.read_bytes() == out.read_bytes()  # no made-up ids: the same file each time


def test_bad_fingerings_are_refused(rich_score: Path, tmp_path: Path) -> None:
    s = load_score(rich_score)
    good_strings, good_fingers = [0, 0, 2, 0, 1, 2], [0, 1, 2, 3, 0, 0]
    cases = [
        (([0] * 5, good_fingers), r"string must have shape \(6,\) like pitch"),
        (([0, 0, 2, 0, 1, 4], good_fingers), r"string must be 0..3; string\[5\] is 4"),
        ((good_strings, [0, 1, 2, 3, 0, 5]), r"finger must be 0..4"),
        (
            (good_strings, [0, 1, 2, 3, 1, 0]),
            r"note 4 .* is the open D string but is marked finger 1",
        ),
        ((good_strings, [0, 0, 2, 3, 0, 0]), r"note 1 .*: A3 is marked open"),
        (([0, 0, 3, 0, 1, 2], good_fingers), r"note 2 .*: C5 cannot be played on the E string"),
        ((good_strings, np.array([0, 1, 2, 3, 0, np.nan])), r"finger must be finite"),
    ]
    for (strings, fingers), message in cases:
        with pytest.raises(ValueError, match=message):
            fingered_stream(s, strings, fingers)


def test_output_is_checked_first_and_written_atomically(
    rich_score: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    s = load_score(rich_score)
    strings, fingers = [0, 0, 2, 0, 1, 2], [0, 1, 2, 3, 0, 0]
    # The missing directory is reported before the (bad) fingering is even looked at.
    with pytest.raises(FileNotFoundError, match="output directory .* does not exist"):
        write_fingered_musicxml(s, [9] * 6, fingers, tmp_path / "missing" / "out.musicxml")
    with pytest.raises(IsADirectoryError, match="is a directory"):
        (tmp_path / "taken.musicxml").mkdir()
        write_fingered_musicxml(s, strings, fingers, tmp_path / "taken.musicxml")
    with pytest.raises(ValueError, match="must end in one of .musicxml, .xml, .mxl"):
        write_fingered_musicxml(s, strings, fingers, tmp_path / "out.txt")
    target = tmp_path / "out.musicxml"
    target.write_text("the previous version")
    with pytest.raises(ValueError, match="string must be 0..3"):
        write_fingered_musicxml(s, [9] * 6, fingers, target)
    assert target.read_text() == "the previous version"

    def interrupted(source: str, destination: str) -> None:
        raise KeyboardInterrupt

    monkeypatch.setattr(os, "replace", interrupted)
    with pytest.raises(KeyboardInterrupt):
        write_fingered_musicxml(s, strings, fingers, target)
    assert target.read_text() == "the previous version"
    assert sorted(f.name for f in tmp_path.iterdir()) == [
        "out.musicxml",
        "rich.musicxml",
        "taken.musicxml",
    ]
    monkeypatch.undo()
    write_fingered_musicxml(s, strings, fingers, target)
    assert oct(target.stat().st_mode & 0o777) == oct(0o666 & ~current_umask())


def current_umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def svg_texts(path: Path, css_class: str) -> list[str]:
    root = ET.parse(path).getroot()
    return [
        "".join(element.itertext()).strip()
        for element in root.iter()
        if element.get("class") == css_class
    ]


def test_svg_shows_finger_and_string_of_every_note(tmp_path: Path) -> None:
    piece_id = "g_major_broken_thirds"
    s = load_score(ROOT / "examples" / f"{piece_id}.musicxml")
    strings, fingers = table_fingering(piece_id)
    out = render_fingered_svg(s, strings, fingers, tmp_path / "thirds.svg")
    assert svg_texts(out, "fing") == [str(f) for f in fingers]
    assert svg_texts(out, "syl") == [entry["string"] for entry in PIECES[piece_id]["notes"]]
    first = out.read_bytes()
    render_fingered_svg(s, strings, fingers, out)
    assert out.read_bytes() == first  # verovio's ids come from a fixed seed


def test_svg_of_a_chord_lists_its_strings_top_down(tmp_path: Path) -> None:
    s = Score.from_notes([62, 69, 67], [0, 0, 2], [2, 2, 2])
    out = render_fingered_svg(s, [1, 2, 1], [0, 0, 3], tmp_path / "chord.svg")
    assert sorted(svg_texts(out, "fing")) == ["0", "0", "3"]
    assert svg_texts(out, "syl") == ["A", "D", "D"]  # the chord's high note first


def test_long_parts_stack_their_pages_into_one_svg(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(score_module, "SVG_PAGE_HEIGHT", 1000)  # two systems a page
    count = 160
    pitch = np.resize([55, 57, 59, 60, 62, 64, 66, 67], count)
    strings = np.where(pitch < 62, 0, 1)
    fingers = np.where(np.isin(pitch, [55, 62]), 0, 1)
    s = Score.from_notes(pitch, 0.5 * np.arange(count), np.full(count, 0.5))
    out = render_fingered_svg(s, strings, fingers, tmp_path / "long.svg")
    root = ET.parse(out).getroot()
    pages = [child for child in root if child.tag.endswith("svg")]
    assert len(pages) > 1
    assert [float(page.get("y")) for page in pages] == sorted(float(p.get("y")) for p in pages)
    assert svg_texts(out, "fing") == [str(f) for f in fingers]


def test_package_exports() -> None:
    assert violinhand.load_score is load_score
    assert violinhand.Score is Score
    assert {"load_score", "Score"} <= set(violinhand.__all__)
