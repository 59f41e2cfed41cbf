"""Scores in and fingered scores out, through music21.

`load_score` reads MusicXML, MIDI, ABC, a music21 stream or a work of music21's corpus into a
`Score`: index-aligned numpy arrays with one entry per sounding note (tied notes merged),
ordered by onset and, within a chord, from low to high. `Score.from_notes` builds one from
arrays. `fingered_stream`, `write_fingered_musicxml` and `render_fingered_svg` put a
fingering (a string and a finger per note) back into the score.

music21 is imported here and nowhere else in the package.
"""

from __future__ import annotations

import copy
import errno
import io
import itertools
import math
import os
import re
import zipfile
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any
from xml.etree.ElementTree import Element, SubElement

import numpy as np
from music21 import (
    articulations,
    chord,
    converter,
    corpus,
    dynamics,
    instrument,
    metadata,
    meter,
    note,
    spanner,
    stream,
)
from music21 import tempo as m21tempo
from music21.exceptions21 import TimeSignatureException
from music21.musicxml import m21ToXml

from violinhand import files
from violinhand._core import Violin

__all__ = [
    "DEFAULT_TEMPO_QPM",
    "DEFAULT_TOP_PITCH",
    "GRACE_NOTE_BEATS",
    "MAX_TEMPO_QPM",
    "MAX_SCORE_S",
    "MAX_TIME_SIGNATURE_BEATS",
    "MIN_TEMPO_QPM",
    "STRING_NAMES",
    "SVG_PAGE_HEIGHT",
    "Score",
    "fingered_stream",
    "load_score",
    "render_fingered_svg",
    "write_fingered_musicxml",
]

# A score without a tempo mark plays at quarter = 100 (issue 9).
DEFAULT_TEMPO_QPM = 100.0
# Tempo bounds, quarter notes per minute. The slowest marked tempi (Largo, eighth = 40) are
# quarter = 20; the fastest (Prestissimo, half = 208) quarter = 416. Beyond these bounds a
# tempo is a mistake in the file or the call, not music.
MIN_TEMPO_QPM = 10.0
MAX_TEMPO_QPM = 1000.0
# Highest pitch accepted by default: E7, two octaves above the open E string (issue 9).
DEFAULT_TOP_PITCH = 100
# A grace note's length in quarter-note beats: a thirty-second note, 75 ms at quarter = 100,
# the quick pre-beat grace note (acciaccatura) of classical string writing.
GRACE_NOTE_BEATS = 0.125
# Loudness of notes before the first dynamic mark.
DEFAULT_DYNAMIC = "mf"
# Most beats a time signature may have. music21 builds a meter's beat hierarchy in time
# growing about as the square of its numerator (0.2 s at 128 beats, 0.9 s at 256, 17 s at
# 1,000, more than ten minutes at 100,000; at 1e12 it took all of 24 GB), so a file's larger
# numerators are refused before parsing; the longest bars of the repertoire (Bartok's
# additive meters, 25/16 and the like) stay far below it.
MAX_TIME_SIGNATURE_BEATS = 128
# String names, index = string number of the Score and Fingering arrays (0 G .. 3 E).
STRING_NAMES = ("G", "D", "A", "E")
# Page height for verovio (its units, tenths of a millimetre at scale 100): its largest
# page, on which most parts fit; longer ones get more pages, stacked into one SVG.
SVG_PAGE_HEIGHT = 60000
# Most notes a violinist stops at once: one per string.
MAX_CHORD_NOTES = 4
# Longest a part may last, seconds: a day. The longest works ever performed last hours; a
# note that ends later comes from a corrupt duration or onset in the file.
MAX_SCORE_S = 24 * 3600.0

# Onsets closer than this (beats) are simultaneous: offsets in a score are exact fractions,
# but durations given as floats (1/3 of a beat) do not add up exactly.
_SAME_TIME_BEATS = 1e-6
# Accent dynamics apply to the note they stand at: (music21 level of that note, level after
# it, None = the level before the accent goes on).
_ACCENT_DYNAMICS = {
    "sf": ("sf", None),
    "sfz": ("sf", None),
    "sffz": ("sf", None),
    "fz": ("sf", None),
    "ffz": ("sf", None),
    "rf": ("f", None),
    "rfz": ("f", None),
    "fp": ("f", "p"),
    "sfp": ("sf", "p"),
    "sfpp": ("sf", "pp"),
    "fzp": ("sf", "p"),
}
# Score formats by file suffix, as music21 names them.
_FORMATS = {
    ".musicxml": "musicxml",
    ".xml": "musicxml",
    ".mxl": "musicxml",
    ".mid": "midi",
    ".midi": "midi",
    ".abc": "abc",
}
# Words that name a violin part ("Violin I", "Violino 2", "Violon", "Vln."); not viola,
# violoncello.
_VIOLIN_NAME = re.compile(r"\b(violin[oie]?|violon|vln?|vn)\b", re.IGNORECASE)
_NOTE_NAMES = ("C", "C#", "D", "D#", "E", "F", "F#", "G", "G#", "A", "A#", "B")

# The instrument whose strings bound pitches and chords: a 4/4 violin.
_VIOLIN = Violin()


@dataclass(frozen=True, eq=False, repr=False)
class Score:
    """The notes of one violin part as index-aligned arrays (see DESIGN.md, "Score").

    Every array has shape (N,), one entry per sounding note, ordered by onset and within a
    chord from low to high. Tied notes are one note. Rests are gaps between notes.

    Attributes:
        pitch: MIDI pitch, int64.
        onset: start, quarter-note beats from the beginning, float64.
        duration: quarter-note beats, float64, > 0.
        onset_s: start in seconds after the tempo map, float64.
        duration_s: seconds, float64.
        velocity: loudness 0..1 from the dynamics (music21's scale: pp 0.25, mf 0.55,
            ff 0.85), or from the note itself in MIDI files, float64.
        slur: id of the innermost slur over the note (0, 1, .. in order of appearance), or -1.
        measure: measure number as printed (music21's numbering), int64.
        beat: beat within the measure, 1 = downbeat, in beats of the time signature, float64.
        chord: id of the group of simultaneous notes (0, 1, .. in time order; a single note
            is a group of one), int64.
        string: string printed in the score (0 G, 1 D, 2 A, 3 E), or -1, int64.
        finger: finger printed in the score (0 open .. 4 little), or -1, int64.
        tempo_onset: (K,) beats where each tempo of the tempo map starts; the first is 0.
        tempo_qpm: (K,) quarter notes per minute from each tempo_onset on.
        part_name: the part's name, "" when it has none.
        source_stream: the music21 part the notes came from (None for `from_notes`); the
            fingering writers copy it. Do not change it after loading.
        source_notes: per note, the music21 (element, chord member index) pairs of its tie
            chain, first to last; () for `from_notes`.
        source_metadata: the music21 Metadata (title, composer) of the score the part
            belongs to, for the written file; None when there is none.
    """

    pitch: np.ndarray
    onset: np.ndarray
    duration: np.ndarray
    onset_s: np.ndarray
    duration_s: np.ndarray
    velocity: np.ndarray
    slur: np.ndarray
    measure: np.ndarray
    beat: np.ndarray
    chord: np.ndarray
    string: np.ndarray
    finger: np.ndarray
    tempo_onset: np.ndarray
    tempo_qpm: np.ndarray
    part_name: str = ""
    source_stream: Any = None
    source_notes: tuple = field(default=())
    source_metadata: Any = None

    _INT_FIELDS = ("pitch", "slur", "measure", "chord", "string", "finger")
    _FLOAT_FIELDS = ("onset", "duration", "onset_s", "duration_s", "velocity", "beat")

    def __post_init__(self) -> None:
        n = len(self.pitch)
        for name in self._INT_FIELDS + self._FLOAT_FIELDS:
            dtype = np.int64 if name in self._INT_FIELDS else np.float64
            values = np.array(getattr(self, name), dtype=dtype)
            if values.shape != (n,):
                raise ValueError(f"{name} must have shape ({n},) like pitch, got {values.shape}")
            values.flags.writeable = False
            object.__setattr__(self, name, values)
        for name in ("tempo_onset", "tempo_qpm"):
            values = np.array(getattr(self, name), dtype=np.float64)
            values.flags.writeable = False
            object.__setattr__(self, name, values)

    def __len__(self) -> int:
        return len(self.pitch)

    def __repr__(self) -> str:
        name = f" {self.part_name!r}," if self.part_name else ""
        if len(self) == 0:
            return "Score(0 notes)"
        end_s = float(np.max(self.onset_s + self.duration_s))
        tempi = ", ".join(f"{q:g}" for q in self.tempo_qpm)
        return (
            f"Score({len(self)} notes,{name} measures {self.measure.min()}-{self.measure.max()},"
            f" {_pitch_name(int(self.pitch.min()))}-{_pitch_name(int(self.pitch.max()))},"
            f" {end_s:.1f} s at quarter = {tempi})"
        )

    def table(self) -> str:
        """One line per note: measure, beat, pitch, beats, seconds, loudness, marks."""
        lines = [
            f"{'note':>5} {'measure':>7} {'beat':>6} {'pitch':>5} {'onset':>8} {'beats':>6}"
            f" {'onset_s':>8} {'vel':>4} {'slur':>4} {'chord':>5} {'string':>6} {'finger':>6}"
        ]
        for i in range(len(self)):
            string = STRING_NAMES[self.string[i]] if self.string[i] >= 0 else "-"
            finger = str(self.finger[i]) if self.finger[i] >= 0 else "-"
            slur = str(self.slur[i]) if self.slur[i] >= 0 else "-"
            lines.append(
                f"{i:>5} {self.measure[i]:>7} {_beat_text(self.beat[i]):>6}"
                f" {_pitch_name(int(self.pitch[i])):>5} {self.onset[i]:>8.3f}"
                f" {self.duration[i]:>6.3f} {self.onset_s[i]:>8.3f} {self.velocity[i]:>4.2f}"
                f" {slur:>4} {self.chord[i]:>5} {string:>6} {finger:>6}"
            )
        return "\n".join(lines)

    @classmethod
    def from_notes(
        cls,
        pitch: Sequence[int] | np.ndarray,
        onset: Sequence[float] | np.ndarray,
        duration: Sequence[float] | np.ndarray,
        tempo: float = DEFAULT_TEMPO_QPM,
        velocity: Sequence[float] | np.ndarray | None = None,
        slur: Sequence[int] | np.ndarray | None = None,
        *,
        string: Sequence[int] | np.ndarray | None = None,
        finger: Sequence[int] | np.ndarray | None = None,
        top_pitch: int = DEFAULT_TOP_PITCH,
    ) -> Score:
        """A Score from arrays, in the given order.

        Args:
            pitch: (N,) MIDI pitches, G3 (55) .. `top_pitch`.
            onset: (N,) quarter-note beats, >= 0, never decreasing; equal onsets are a chord.
            duration: (N,) quarter-note beats, > 0.
            tempo: quarter notes per minute, constant.
            velocity: (N,) loudness 0..1; None = mf.
            slur: (N,) slur ids, -1 = not slurred; None = no slurs.
            string: (N,) strings the fingering must use (0 G .. 3 E), -1 = free; None = all free.
            finger: (N,) fingers the fingering must use (0 open .. 4), -1 = free.
            top_pitch: highest MIDI pitch accepted.

        Measures are counted as four quarter notes (4/4) for `measure`, `beat` and messages.

        Raises:
            ValueError: an array of the wrong shape or type, not finite, or out of range,
                decreasing onsets, a bad tempo, or a chord no violinist can stop.
        """
        top_pitch = _check_top_pitch(top_pitch)
        qpm = _check_tempo(tempo, "tempo")
        pitch_values = _integer_array("pitch", pitch)
        n = len(pitch_values)
        if n == 0:
            raise ValueError("pitch is empty: a score needs at least one note")
        onsets = _float_array("onset", onset, n)
        durations = _float_array("duration", duration, n)
        if np.any(onsets < 0):
            i = int(np.argmax(onsets < 0))
            raise ValueError(f"onset must be >= 0 beats; onset[{i}] is {onsets[i]:g}")
        decreasing = np.flatnonzero(np.diff(onsets) < 0)
        if decreasing.size:
            i = int(decreasing[0]) + 1
            raise ValueError(
                f"onset must not decrease; onset[{i}] = {onsets[i]:g} comes after"
                f" onset[{i - 1}] = {onsets[i - 1]:g}"
            )
        if np.any(durations <= 0):
            i = int(np.argmax(durations <= 0))
            raise ValueError(f"duration must be > 0 beats; duration[{i}] is {durations[i]:g}")
        velocities = _velocity_of_dynamic(DEFAULT_DYNAMIC) * np.ones(n)
        if velocity is not None:
            velocities = _float_array("velocity", velocity, n)
            _check_range("velocity", velocities, 0.0, 1.0)
        slurs = -np.ones(n, dtype=np.int64)
        if slur is not None:
            slurs = _integer_array("slur", slur, n)
            _check_range("slur", slurs, -1, None)
        strings = _marks_array("string", string, n, len(STRING_NAMES) - 1)
        fingers = _marks_array("finger", finger, n, 4)

        measures, beats = _measure_and_beat(onsets, bar_beats=4.0, beat_beats=1.0)
        places = _note_places(measures, beats, pitch_values)
        return _checked_score(
            cls,
            places,
            top_pitch,
            pitch=pitch_values,
            onset=onsets,
            duration=durations,
            tempo_onset=np.zeros(1),
            tempo_qpm=np.array([qpm]),
            velocity=velocities,
            slur=slurs,
            measure=measures,
            beat=beats,
            string=strings,
            finger=fingers,
        )


def load_score(
    source: str | os.PathLike | stream.Stream,
    part: str | int | None = None,
    tempo: float | None = None,
    top_pitch: int = DEFAULT_TOP_PITCH,
    transpose_out_of_range: bool = False,
    *,
    grace_beats: float = GRACE_NOTE_BEATS,
) -> Score:
    """Read one violin part of a score.

    Args:
        source: a path to MusicXML (.musicxml, .xml, .mxl), MIDI (.mid, .midi) or ABC (.abc);
            a music21 stream (Score, Part, Opus of one score); or "corpus:<name>" for a work
            of music21's corpus, e.g. "corpus:mozart/k155/movement1".
        part: the part's name (e.g. "Violin I", matched without regard to case), its index,
            or None for the first part whose instrument or name is a violin, else the first.
        tempo: quarter notes per minute for the whole score, overriding its tempo marks.
            None: the score's metronome marks, tempo changes included (quarter = 100 before
            the first one); marks of other parts count too, since scores often print them
            only in the top part.
        top_pitch: highest MIDI pitch accepted (default E7).
        transpose_out_of_range: move notes below G3 or above `top_pitch` by octaves into
            range (dropping any fingering printed on them) instead of raising.
        grace_beats: length of a grace note in quarter-note beats. Grace notes sound before
            their main note and take their time from the notes leading to it (or from the
            main note when nothing comes before it); several share the time available. A
            note written with no duration counts as a grace note.

    Returns:
        The part as a Score, with the strings and fingers the score prints (music21
        StringIndication / Fingering; on a chord only when every note of it has one).
        Notes the score hides (MusicXML print-object="no", such as a written-out trill for
        playback beside the printed note) are left out.

    Raises:
        FileNotFoundError: no file at the path.
        ValueError: the file cannot be read (music21's reason is given), the part does not
            exist (the parts are listed), the score or part has no notes, a pitch is out of
            range or a chord cannot be stopped (measure, beat and pitches named), a tempo is
            not within MIN_TEMPO_QPM..MAX_TEMPO_QPM, or a printed string cannot play its note.
    """
    top_pitch = _check_top_pitch(top_pitch)
    grace_beats = _check_positive("grace_beats", grace_beats)
    override_qpm = None if tempo is None else _check_tempo(tempo, "tempo")
    root, label = _read(source)
    parts = _parts_of(root, label)
    chosen = _choose_part(parts, part, label)
    name = _part_name(chosen)
    where = f"part {name!r} of {label}" if name else label

    notes = _notes_of(chosen, grace_beats, where)
    if not notes:
        raise ValueError(f"{where} has no notes")
    heads = [tied.soundings[0] for tied in notes]
    pitch = np.array([h.pitch.midi for h in heads], dtype=np.int64)
    onset = np.array([tied.onset for tied in notes])
    duration = np.array([tied.duration for tied in notes])
    measure = np.array([h.measure for h in heads], dtype=np.int64)
    beat = np.array([h.beat for h in heads])
    places = [
        f"{where}, measure {h.measure}, beat {_beat_text(h.beat)}: {_spelled(h.pitch)}"
        for h in heads
    ]
    strings, fingers = _printed_marks(heads)
    if transpose_out_of_range:
        moved = _transpose_into_range(pitch, top_pitch)
        strings[moved], fingers[moved] = -1, -1
    if override_qpm is not None:
        tempo_onset, tempo_qpm = np.zeros(1), np.array([override_qpm])
    else:
        tempo_onset, tempo_qpm = _tempo_map(chosen, parts, where)
    return _checked_score(
        Score,
        places,
        top_pitch,
        pitch=pitch,
        onset=onset,
        duration=duration,
        tempo_onset=tempo_onset,
        tempo_qpm=tempo_qpm,
        velocity=_velocities(chosen, heads),
        slur=_slur_ids(chosen, root, notes),
        measure=measure,
        beat=beat,
        string=strings,
        finger=fingers,
        part_name=name,
        source_stream=chosen,
        source_notes=tuple(tuple((s.element, s.member) for s in t.soundings) for t in notes),
        # music21 parts hold their score only weakly: keep what the writers need of it.
        source_metadata=root.metadata if isinstance(root, stream.Score) else None,
    )


def _checked_score(cls: type[Score], places: list[str], top_pitch: int, **fields: Any) -> Score:
    """Check pitches, chords and printed marks (`places` names each note in messages), time
    the notes after the tempo map and make the Score."""
    pitch, onset, duration = fields["pitch"], fields["onset"], fields["duration"]
    _check_pitch_range(pitch, top_pitch, places)
    chords = _chord_groups(onset)
    _check_chords(pitch, chords, places)
    _check_marks(pitch, fields["string"], fields["finger"], places)
    onset_s, duration_s = _seconds(onset, duration, fields["tempo_onset"], fields["tempo_qpm"])
    ends = onset_s + duration_s
    if not np.max(ends) <= MAX_SCORE_S:  # NaN too
        i = int(np.argmax(np.where(np.isfinite(ends), ends, np.inf)))
        raise ValueError(
            f"{places[i]} ends {ends[i]:.3g} s after the start, more than {MAX_SCORE_S:g} s:"
            f" its onset ({onset[i]:g} beats) or duration ({duration[i]:g} beats) is corrupt"
        )
    return cls(chord=chords, onset_s=onset_s, duration_s=duration_s, **fields)


# ---------------------------------------------------------------------------------------
# Reading


def _read(source: Any) -> tuple[stream.Stream, str]:
    """The parsed score and how to name it in messages."""
    if isinstance(source, stream.Stream):
        root, label = source, "the given stream"
    elif isinstance(source, str) and source.startswith("corpus:"):
        try:
            root = corpus.parse(source[len("corpus:") :])
        except Exception as error:  # music21 raises many kinds; its message is the reason
            raise ValueError(f"could not read {source}: {_reason(error)}") from error
        label = source
    elif isinstance(source, (str, os.PathLike)):
        path = Path(source)
        root, label = _parse_file(path), str(path)
    else:
        raise TypeError(
            "source must be a path, a music21 stream or 'corpus:<name>', got"
            f" {type(source).__name__}"
        )
    if isinstance(root, stream.Opus):
        scores = list(root.scores)
        if len(scores) != 1:
            raise ValueError(
                f"{label} holds {len(scores)} scores; pass one of them (a music21 Score)"
            )
        root = scores[0]
    return root, label


def _parse_file(path: Path) -> stream.Stream:
    if not path.exists():
        raise FileNotFoundError(errno.ENOENT, "no such score file", str(path))
    if path.is_dir():
        raise ValueError(f"could not read {path}: it is a directory, not a score file")
    fmt = _FORMATS.get(path.suffix.lower())
    if fmt is None:
        raise ValueError(
            f"could not read {path}: unknown score format {path.suffix!r}; expected one of"
            f" {', '.join(sorted(_FORMATS))}"
        )
    try:
        if fmt == "musicxml":
            _check_musicxml_meters(path)
            # music21 unpacks .mxl itself and closes the file whatever happens.
            return converter.parse(path, format=fmt, forceSource=True, storePickle=False)
        # music21 leaves MIDI and ABC files open when they fail to parse, so it gets the bytes.
        data = path.read_bytes()
        if fmt == "abc":
            text = data.decode("utf-8")
            _check_abc_meters(text)
            return converter.parseData(text, format=fmt)
        return converter.parseData(data, format=fmt)
    except Exception as error:  # music21 raises many kinds; its message is the reason
        raise ValueError(f"could not read {path}: {_reason(error)}") from error


# A measure's start (its number) or a time signature's beats, in the order of the file.
_MUSICXML_MEASURE_OR_BEATS = re.compile(
    rb"<measure\b[^>]*?\bnumber=\"(?P<measure>[^\"]*)\"|<beats>(?P<beats>[^<]*)</beats>"
)
_ABC_METER = re.compile(r"^[ \t]*M:[ \t]*\(?([^/\n]*)/", re.MULTILINE)


def _check_beats(numerator: str, where: str) -> None:
    """Refuses a time signature whose numerator ("3", or additive "3+2+3") counts more than
    MAX_TIME_SIGNATURE_BEATS beats; anything else is left to music21."""
    beats = sum(int(term) for term in re.findall(r"\d+", numerator))
    if beats > MAX_TIME_SIGNATURE_BEATS:
        raise ValueError(
            f"the time signature {where} has {numerator.strip()} beats; at most"
            f" {MAX_TIME_SIGNATURE_BEATS} are read"
        )


def _check_musicxml_meters(path: Path) -> None:
    if path.suffix.lower() == ".mxl":
        with zipfile.ZipFile(path) as archive:
            documents = [
                archive.read(name)
                for name in archive.namelist()
                if name.lower().endswith((".xml", ".musicxml")) and not name.startswith("META-INF")
            ]
    else:
        documents = [path.read_bytes()]
    for data in documents:
        where = "before the first measure"
        for match in _MUSICXML_MEASURE_OR_BEATS.finditer(data):
            if match["measure"] is not None:
                where = f"in measure {match['measure'].decode(errors='replace')}"
            else:
                _check_beats(match["beats"].decode(errors="replace"), where)


def _check_abc_meters(text: str) -> None:
    for match in _ABC_METER.finditer(text):
        _check_beats(match.group(1), f"on line {text.count(chr(10), 0, match.start()) + 1}")


def _reason(error: BaseException) -> str:
    text = " ".join(str(error).split())
    return text or type(error).__name__


def _parts_of(root: stream.Stream, label: str) -> list[stream.Stream]:
    if not root.recurse().getElementsByClass((note.Note, chord.Chord)).first():
        raise ValueError(f"{label} has no notes")
    parts = list(root.parts) if isinstance(root, stream.Score) else []
    return parts or [root]


def _choose_part(parts: list[stream.Stream], part: str | int | None, label: str) -> stream.Stream:
    if part is None:
        return next((p for p in parts if _is_violin(p)), parts[0])
    listing = ", ".join(f"{i} {_part_name(p)!r}" for i, p in enumerate(parts))
    if isinstance(part, bool) or not isinstance(part, (int, str)):
        raise TypeError(f"part must be a name, an index or None, got {type(part).__name__}")
    if isinstance(part, int):
        if 0 <= part < len(parts):
            return parts[part]
        raise ValueError(f"no part {part} in {label}; the parts are: {listing}")
    wanted = part.strip().casefold()
    for p in parts:
        if wanted in (name.strip().casefold() for name in _part_names(p)):
            return p
    raise ValueError(f"no part named {part!r} in {label}; the parts are: {listing}")


def _part_names(p: stream.Stream) -> list[str]:
    names = [p.partName] if isinstance(p, stream.Part) else []
    inst = p.getInstrument(returnDefault=False)
    if inst is not None:
        names += [inst.partName, inst.instrumentName]
    if isinstance(p.id, str):
        names.append(p.id)
    return [name for name in names if name]


def _part_name(p: stream.Stream) -> str:
    names = _part_names(p)
    return names[0] if names else ""


def _is_violin(p: stream.Stream) -> bool:
    inst = p.getInstrument(returnDefault=False)
    return isinstance(inst, instrument.Violin) or any(
        _VIOLIN_NAME.search(name) for name in _part_names(p)
    )


@dataclass
class _Sounding:
    """One pitch as the score writes it, before ties are merged."""

    element: note.Note | chord.Chord  # carries the articulations
    member: int  # index of the pitch within its chord, low to high; 0 for a note
    pitch: Any  # music21 Pitch
    onset: float  # beats, where the score writes it (a grace note: its main note's onset)
    duration: float
    grace: bool
    tie: str | None
    measure: int
    beat: float
    order: int  # position in the stream, for a stable order


@dataclass
class _Note:
    """A sounding note: a tie chain of one or more soundings."""

    soundings: list[_Sounding]
    onset: float
    duration: float

    @property
    def head(self) -> _Sounding:
        return self.soundings[0]


def _notes_of(part: stream.Stream, grace_beats: float, where: str) -> list[_Note]:
    """The part's notes in Score order: by onset, then from low to high."""
    soundings = _soundings_of(part, where)
    soundings.sort(key=lambda s: (s.onset, not s.grace, s.order))
    notes = _merge_ties(soundings)
    _place_grace_notes(notes, grace_beats)
    notes.sort(key=lambda t: (t.onset, t.head.pitch.ps, t.head.order))
    return notes


def _soundings_of(part: stream.Stream, where: str) -> list[_Sounding]:
    out: list[_Sounding] = []
    sounding = (note.Note, chord.Chord)
    measures = _with_offsets(part, stream.Measure, descend=False)
    if measures:
        signature = meter.TimeSignature("4/4")  # music21's assumption when none is printed
        for m, measure_onset in measures:
            signature = m.timeSignature or signature
            beat_beats = _beat_length(signature)
            for element, offset in _printed(_with_offsets(m, sounding)):
                beat = 1 + float(offset + m.paddingLeft) / beat_beats
                onset = float(measure_onset + offset)
                _add_soundings(out, element, onset, int(m.number), beat, where)
        return out
    signature = part.recurse().getElementsByClass(meter.TimeSignature).first()
    signature = signature or meter.TimeSignature("4/4")
    found = _printed(_with_offsets(part, sounding))
    onsets = np.array([float(offset) for _, offset in found])
    numbers, beats = _measure_and_beat(
        onsets,
        float(signature.barDuration.quarterLength),
        _beat_length(signature),
    )
    for (element, _), onset, number, beat in zip(found, onsets, numbers, beats, strict=True):
        _add_soundings(out, element, float(onset), int(number), float(beat), where)
    return out


def _beat_length(signature: meter.TimeSignature) -> float:
    """Quarter notes per beat of a meter, for naming a note's beat; an additive meter's beats
    (3+2/8) differ in length, so it counts in notes of its beat type."""
    try:
        return float(signature.beatDuration.quarterLength)
    except TimeSignatureException:
        return 4.0 / signature.denominator


def _with_offsets(
    container: stream.Stream, classes: Any, descend: bool = True
) -> list[tuple[Any, Any]]:
    """Elements of `classes` in `container` (and, with `descend`, in the streams within it:
    voices, measures) with their offsets from the container's start, exact as music21 keeps
    them (floats or fractions). Much faster than asking music21 element by element."""
    found = []
    for element in container:
        offset = element.offset  # while iterating, relative to `container`
        if isinstance(element, classes):
            found.append((element, offset))
        elif descend and isinstance(element, stream.Stream):
            found.extend((inner, offset + o) for inner, o in _with_offsets(element, classes))
    return found


def _printed(found: list[tuple[Any, Any]]) -> list[tuple[Any, Any]]:
    """Leave out notes the score hides (MusicXML print-object="no"): playback realisations
    such as a written-out trill beside the printed note."""
    return [(e, offset) for e, offset in found if not e.style.hideObjectOnPrint]


def _add_soundings(
    out: list[_Sounding], element: Any, onset: float, measure: int, beat: float, where: str
) -> None:
    length = float(element.duration.quarterLength)
    if not length >= 0:  # NaN too
        raise ValueError(
            f"{where}, measure {measure}, beat {_beat_text(beat)}: a note has a negative"
            f" duration ({length:g} beats)"
        )
    members = _members(element)
    for index, member in enumerate(members):
        out.append(
            _Sounding(
                element=element,
                member=index,
                pitch=member.pitch,
                onset=onset,
                duration=length,
                # A note written with no duration and no grace mark (scanned scores have
                # them) is timed like the grace note it reads as.
                grace=bool(element.duration.isGrace) or length == 0,
                tie=member.tie.type if member.tie is not None else None,
                measure=measure,
                beat=beat,
                order=len(out),
            )
        )


def _members(element: Any) -> list[note.Note]:
    """The notes of a chord from low to high, the order in which music21 reads a chord's
    fingerings and string marks from MusicXML."""
    if isinstance(element, chord.Chord):
        return sorted(element.notes, key=lambda member: member.pitch.ps)
    return [element]


def _merge_ties(soundings: list[_Sounding]) -> list[_Note]:
    notes: list[_Note] = []
    open_chains: dict[float, _Note] = {}
    for s in soundings:
        key = s.pitch.ps
        chain = open_chains.get(key)
        continues = (
            s.tie in ("continue", "stop")
            and chain is not None
            and not s.grace
            and abs(chain.onset + chain.duration - s.onset) < _SAME_TIME_BEATS
        )
        if continues:
            chain.soundings.append(s)
            chain.duration += s.duration
            if s.tie == "stop":
                del open_chains[key]
            continue
        tied = _Note([s], s.onset, s.duration)
        notes.append(tied)
        if s.tie in ("start", "continue"):
            open_chains[key] = tied
        else:
            open_chains.pop(key, None)
    return notes


def _place_grace_notes(notes: list[_Note], grace_beats: float) -> None:
    """Give grace notes (written with no duration) their time, in place.

    `notes` is in written order: by onset, grace notes before their main note.
    """
    previous_onset: float | None = None
    i = 0
    while i < len(notes):
        j = i
        while j < len(notes) and abs(notes[j].onset - notes[i].onset) < _SAME_TIME_BEATS:
            j += 1
        group = notes[i:j]
        graces = [t for t in group if t.head.grace]
        mains = [t for t in group if not t.head.grace]
        if graces:
            _time_grace_group(notes[:i], graces, mains, previous_onset, grace_beats)
        if mains:
            previous_onset = mains[0].onset
        i = j


def _time_grace_group(
    before: list[_Note],
    graces: list[_Note],
    mains: list[_Note],
    previous_onset: float | None,
    grace_beats: float,
) -> None:
    # A grace chord is one slot; successive grace elements are successive slots.
    slots: list[int] = []
    for t in graces:
        same = bool(slots) and t.head.element is graces[len(slots) - 1].head.element
        slots.append(slots[-1] if same else (slots[-1] + 1 if slots else 0))
    count = slots[-1] + 1
    onset = graces[0].onset
    room = onset - (previous_onset if previous_onset is not None else 0.0)
    if room > _SAME_TIME_BEATS:
        length = min(grace_beats, room / (count + 1))
        start = onset - count * length
        for t in before:  # notes leading into the main note give up their end
            end = t.onset + t.duration
            if t.onset < start and start < end <= onset + _SAME_TIME_BEATS:
                t.duration = start - t.onset
    else:  # nothing before: the grace notes take their time from the main note
        shortest = min((t.duration for t in mains), default=grace_beats * (count + 1))
        length = min(grace_beats, shortest / (count + 1))
        start = onset
        for t in mains:
            t.onset += count * length
            t.duration -= count * length
    for t, slot in zip(graces, slots, strict=True):
        t.onset = start + slot * length
        t.duration = length


def _measure_and_beat(
    onset: np.ndarray, bar_beats: float, beat_beats: float
) -> tuple[np.ndarray, np.ndarray]:
    """Measure (from 1) and beat (from 1) of onsets in a piece without printed measures."""
    measure = np.floor(onset / bar_beats + _SAME_TIME_BEATS)
    beat = 1 + (onset - measure * bar_beats) / beat_beats
    return measure.astype(np.int64) + 1, np.maximum(beat, 1.0)


def _printed_marks(heads: list[_Sounding]) -> tuple[np.ndarray, np.ndarray]:
    """Strings and fingers the score prints on each note, -1 where it prints none."""
    strings = -np.ones(len(heads), dtype=np.int64)
    fingers = -np.ones(len(heads), dtype=np.int64)
    for i, head in enumerate(heads):
        marks = head.element.articulations
        count = len(_members(head.element))
        string_marks = [a for a in marks if isinstance(a, articulations.StringIndication)]
        finger_marks = [a for a in marks if isinstance(a, articulations.Fingering)]
        # On a chord, music21 keeps one mark per note, low to high, on the chord itself; with
        # fewer marks than notes there is no telling which note has which.
        if len(string_marks) == count:
            number = string_marks[head.member].number
            if isinstance(number, int) and 1 <= number <= len(STRING_NAMES):
                strings[i] = len(STRING_NAMES) - number  # MusicXML numbers strings from the top
        if len(finger_marks) == count:
            number = finger_marks[head.member].fingerNumber
            if str(number).isdigit() and 0 <= int(number) <= 4:
                fingers[i] = int(number)
    return strings, fingers


def _velocities(part: stream.Stream, heads: list[_Sounding]) -> np.ndarray:
    """Loudness per note: the note's own MIDI velocity, else the dynamics in force."""
    level_onsets, level_values = [0.0], [_velocity_of_dynamic(DEFAULT_DYNAMIC)]
    accents: dict[float, float] = {}  # rounded onset -> loudness of the accented notes
    marks = sorted(
        (float(offset), d.value)
        for d, offset in _with_offsets(part, dynamics.Dynamic)
        if isinstance(d.value, str)
    )
    for offset, value in marks:
        if value in _ACCENT_DYNAMICS:
            on_note, after = _ACCENT_DYNAMICS[value]
            accents[round(offset, 6)] = _velocity_of_dynamic(on_note)
            if after is not None:
                level_onsets.append(offset)
                level_values.append(_velocity_of_dynamic(after))
        elif value in dynamics.dynamicStrToScalar:
            level_onsets.append(offset)
            level_values.append(_velocity_of_dynamic(value))
    onsets = np.array([h.onset for h in heads])
    k = np.searchsorted(np.array(level_onsets), onsets + _SAME_TIME_BEATS, side="right") - 1
    out = np.array(level_values)[np.maximum(k, 0)]
    for i, head in enumerate(heads):
        own = _own_velocity(head)
        if own is not None:
            out[i] = own
        elif round(head.onset, 6) in accents:
            out[i] = accents[round(head.onset, 6)]
    return out


def _velocity_of_dynamic(value: str) -> float:
    return float(dynamics.dynamicStrToScalar[value])


def _own_velocity(head: _Sounding) -> float | None:
    """A note's own velocity (MIDI files carry one per note), 0..1."""
    for carrier in (_members(head.element)[head.member], head.element):
        if carrier.hasVolumeInformation() and carrier.volume.velocity is not None:
            return min(max(carrier.volume.velocity / 127.0, 0.0), 1.0)
    return None


def _slur_ids(part: stream.Stream, root: stream.Stream, notes: list[_Note]) -> np.ndarray:
    """Id of the innermost slur over each note, -1 where none.

    A slur covers every note from its first to its last element in time, in all voices:
    one bow plays them all. music21 often keeps only a slur's two ends, so the span is
    what counts, not the elements listed.
    """
    position = {}  # music21 element -> (onset, 0 for a grace note, 1 for others)
    for t in notes:
        for s in t.soundings:
            position.setdefault(id(s.element), (s.onset, 0 if s.grace else 1))
    slurs = {id(sl): sl for sl in part.recurse().getElementsByClass(spanner.Slur)}
    if root is not part:
        slurs.update({id(sl): sl for sl in root.getElementsByClass(spanner.Slur)})
    spans = []
    for sl in slurs.values():
        ends = [position[id(e)] for e in sl.getSpannedElements() if id(e) in position]
        if ends:
            spans.append((min(ends), max(ends)))
    onset = np.array([t.head.onset for t in notes])
    rank = np.array([0 if t.head.grace else 1 for t in notes])
    ids = -np.ones(len(notes), dtype=np.int64)
    length = np.zeros(len(notes))
    for number, (start, end) in enumerate(sorted(spans)):
        after_start = (onset > start[0]) | ((onset == start[0]) & (rank >= start[1]))
        before_end = (onset < end[0]) | ((onset == end[0]) & (rank <= end[1]))
        span_length = end[0] - start[0]
        # The innermost slur wins; of two as long, the later.
        better = after_start & before_end & ((ids < 0) | (span_length <= length))
        ids[better], length[better] = number, span_length
    used, first = np.unique(ids[ids >= 0], return_index=True)
    renumber = {int(old): new for new, old in enumerate(used[np.argsort(first)])}
    return np.array([renumber.get(int(i), -1) for i in ids], dtype=np.int64)


def _tempo_map(
    chosen: stream.Stream, parts: list[stream.Stream], where: str
) -> tuple[np.ndarray, np.ndarray]:
    """Beats where each tempo starts and its quarter notes per minute; the chosen part's
    marks win over other parts' marks at the same beat."""
    marks: dict[float, float] = {}
    for p in [chosen] + [p for p in parts if p is not chosen]:
        for mark, offset in _with_offsets(p, m21tempo.MetronomeMark):
            try:
                qpm = mark.getQuarterBPM()
            except ZeroDivisionError:  # music21 divides by a mark's number of 0 per minute
                qpm = 0.0
            if qpm is None:  # a tempo word music21 gives no number
                continue
            _check_tempo(qpm, f"the tempo mark in measure {mark.measureNumber} of {where}")
            marks.setdefault(round(float(offset), 9), float(qpm))
    if not marks or min(marks) > 0:
        marks[0.0] = DEFAULT_TEMPO_QPM
    onsets = np.array(sorted(marks))
    return onsets, np.array([marks[o] for o in onsets])


def _seconds(
    onset: np.ndarray, duration: np.ndarray, tempo_onset: np.ndarray, tempo_qpm: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """onset_s and duration_s after a piecewise-constant tempo map."""
    seconds_per_beat = 60.0 / tempo_qpm
    segment_start_s = np.concatenate(
        [[0.0], np.cumsum(np.diff(tempo_onset) * seconds_per_beat[:-1])]
    )

    def at(beats: np.ndarray) -> np.ndarray:
        k = np.clip(np.searchsorted(tempo_onset, beats, side="right") - 1, 0, None)
        return segment_start_s[k] + (beats - tempo_onset[k]) * seconds_per_beat[k]

    start = at(onset)
    return start, at(onset + duration) - start


def _chord_groups(onset: np.ndarray) -> np.ndarray:
    """Group id per note: notes at the same onset (sorted input) share one."""
    new_group = np.concatenate([[True], np.diff(onset) > _SAME_TIME_BEATS])
    return np.cumsum(new_group).astype(np.int64) - 1


# ---------------------------------------------------------------------------------------
# Checks


def _check_top_pitch(top_pitch: Any) -> int:
    """At least an octave above the lowest note (every pitch class fits), at most the end of
    the E string's fingerboard."""
    lowest, highest = _lowest_pitch(), _highest_pitch()
    if isinstance(top_pitch, bool) or not isinstance(top_pitch, (int, np.integer)):
        raise ValueError(f"top_pitch must be a MIDI note number, got {top_pitch!r}")
    if not lowest + 11 <= top_pitch <= highest:
        raise ValueError(
            f"top_pitch must be between {lowest + 11} ({_pitch_name(lowest + 11)}) and"
            f" {highest} ({_pitch_name(highest)}, the end of the E string's fingerboard),"
            f" got {top_pitch}"
        )
    return int(top_pitch)


def _number(name: str, value: Any, kind: str) -> float:
    """`value` as a float, or ValueError saying it must be `kind`."""
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ValueError(f"{name} must be {kind}, got {value!r}")
    return float(value)


def _check_tempo(qpm: Any, what: str) -> float:
    value = _number(what, qpm, "a number of quarter notes per minute")
    if not (math.isfinite(value) and MIN_TEMPO_QPM <= value <= MAX_TEMPO_QPM):
        raise ValueError(
            f"{what} must be between {MIN_TEMPO_QPM:g} and {MAX_TEMPO_QPM:g} quarter notes"
            f" per minute, got {value:g}"
        )
    return value


def _check_positive(name: str, value: Any) -> float:
    number = _number(name, value, "a number")
    if not (math.isfinite(number) and number > 0):
        raise ValueError(f"{name} must be finite and > 0, got {number:g}")
    return number


def _numeric_array(name: str, values: Any, n: int | None) -> np.ndarray:
    try:
        array = np.asarray(values)
    except (TypeError, ValueError) as error:  # ragged nested sequences
        raise ValueError(f"{name} must be a 1-D array of numbers: {error}") from error
    if not (np.issubdtype(array.dtype, np.integer) or np.issubdtype(array.dtype, np.floating)):
        raise ValueError(f"{name} must hold numbers, got dtype {array.dtype}")
    expected = "(N,)" if n is None else f"({n},) like pitch"
    if array.ndim != 1 or (n is not None and len(array) != n):
        raise ValueError(f"{name} must have shape {expected}, got {array.shape}")
    if np.issubdtype(array.dtype, np.floating) and not np.all(np.isfinite(array)):
        i = int(np.argmin(np.isfinite(array)))
        raise ValueError(f"{name} must be finite; {name}[{i}] is {array[i]}")
    return array


def _float_array(name: str, values: Any, n: int) -> np.ndarray:
    return _numeric_array(name, values, n).astype(np.float64)


def _integer_array(name: str, values: Any, n: int | None = None) -> np.ndarray:
    array = _numeric_array(name, values, n)
    if np.issubdtype(array.dtype, np.floating):
        fractional = array != np.round(array)
        if np.any(fractional):
            i = int(np.argmax(fractional))
            raise ValueError(f"{name} must hold whole numbers; {name}[{i}] is {array[i]:g}")
    return array.astype(np.int64)


def _marks_array(name: str, values: Any, n: int, highest: int) -> np.ndarray:
    if values is None:
        return -np.ones(n, dtype=np.int64)
    array = _integer_array(name, values, n)
    _check_range(name, array, -1, highest)
    return array


def _check_range(name: str, values: np.ndarray, low: float, high: float | None) -> None:
    bad = (values < low) | (values > high if high is not None else False)
    if np.any(bad):
        i = int(np.argmax(bad))
        bounds = f"{low:g}..{high:g}" if high is not None else f">= {low:g}"
        raise ValueError(f"{name} must be {bounds}; {name}[{i}] is {values[i]:g}")


def _lowest_pitch() -> int:
    return int(_VIOLIN.open_pitch_midi[0])


def _highest_pitch() -> int:
    return int(_VIOLIN.open_pitch_midi[-1]) + int(_VIOLIN.highest_semitone)


def _transpose_into_range(pitch: np.ndarray, top_pitch: int) -> np.ndarray:
    """Move out-of-range pitches by octaves into range, in place; which notes moved."""
    lowest = _lowest_pitch()
    moved = (pitch < lowest) | (pitch > top_pitch)
    up = np.ceil(np.maximum(lowest - pitch, 0) / 12).astype(np.int64)
    down = np.ceil(np.maximum(pitch - top_pitch, 0) / 12).astype(np.int64)
    pitch += 12 * (up - down)
    return moved


def _check_pitch_range(pitch: np.ndarray, top_pitch: int, places: list[str]) -> None:
    lowest = _lowest_pitch()
    for i in np.flatnonzero((pitch < lowest) | (pitch > top_pitch)):
        p = int(pitch[i])
        if p < lowest:
            problem = f"below {_pitch_name(lowest)} (MIDI {lowest}), the violin's lowest note"
        else:
            problem = f"above the top pitch {_pitch_name(top_pitch)} (MIDI {top_pitch})"
        raise ValueError(
            f"{places[i]} (MIDI {p}) is {problem}; to move such notes by octaves, pass"
            " transpose_out_of_range=True (--transpose-out-of-range)"
            + (", or raise top_pitch (--top-pitch)" if p > top_pitch else "")
        )


def _check_chords(pitch: np.ndarray, chords: np.ndarray, places: list[str]) -> None:
    """Every chord must be stoppable: at most four notes, each on a string of its own."""
    starts = np.flatnonzero(np.concatenate([[True], np.diff(chords) != 0]))
    for start, end in zip(starts, list(starts[1:]) + [len(pitch)], strict=True):
        if end - start < 2:
            continue
        members = list(range(start, end))
        names = " ".join(_pitch_name(int(pitch[i])) for i in members)
        where = places[start].rsplit(":", 1)[0]
        if len(members) > MAX_CHORD_NOTES:
            raise ValueError(
                f"{where}: the chord {names} has {len(members)} notes; a violin has"
                f" {MAX_CHORD_NOTES} strings"
            )
        strings = [{s for s, _ in _VIOLIN.placements(int(pitch[i]))} for i in members]
        if any(len(set(choice)) == len(choice) for choice in itertools.product(*strings)):
            continue
        # Hall's condition fails for some notes: name the smallest such set.
        for size in range(2, len(members) + 1):
            for subset in itertools.combinations(range(len(members)), size):
                shared = set().union(*(strings[k] for k in subset))
                if len(shared) < size:
                    crowded = " and ".join(_pitch_name(int(pitch[members[k]])) for k in subset)
                    on = "/".join(STRING_NAMES[s] for s in sorted(shared))
                    raise ValueError(
                        f"{where}: the chord {names} cannot be stopped: {crowded} can only be"
                        f" played on the {on} string{'s' if len(shared) > 1 else ''}"
                    )


def _check_marks(
    pitch: np.ndarray, string: np.ndarray, finger: np.ndarray, places: list[str]
) -> None:
    """A string must be able to sound its note; finger 0 (open) only on an open-string pitch."""
    open_pitch = [int(p) for p in _VIOLIN.open_pitch_midi]
    for i in np.flatnonzero((string >= 0) | (finger >= 0)):
        p, s, f = int(pitch[i]), int(string[i]), int(finger[i])
        strings = {placed for placed, _ in _VIOLIN.placements(p)}
        if s >= 0 and s not in strings:
            raise ValueError(
                f"{places[i]} cannot be played on the {STRING_NAMES[s]} string (it can on"
                f" {'/'.join(STRING_NAMES[k] for k in sorted(strings))})"
            )
        if f == 0 and (p not in open_pitch or (s >= 0 and open_pitch[s] != p)):
            raise ValueError(f"{places[i]} is marked open (finger 0) but is not that open string")
        if f > 0 and s >= 0 and open_pitch[s] == p:
            raise ValueError(
                f"{places[i]} is the open {STRING_NAMES[s]} string but is marked finger {f}"
            )


def _note_places(measure: np.ndarray, beat: np.ndarray, pitch: np.ndarray) -> list[str]:
    """How messages name the notes of arrays: "note 3 (measure 1, beat 4): F#3"."""
    return [
        f"note {i} (measure {measure[i]}, beat {_beat_text(beat[i])}): {_pitch_name(int(p))}"
        for i, p in enumerate(pitch)
    ]


def _pitch_name(midi: int) -> str:
    return f"{_NOTE_NAMES[midi % 12]}{midi // 12 - 1}"


def _spelled(pitch: Any) -> str:
    """A music21 pitch as written, with b for flats: "Bb3", "F#5"."""
    return pitch.nameWithOctave.replace("-", "b")


def _beat_text(beat: float) -> str:
    return f"{round(float(beat), 3):g}"


# ---------------------------------------------------------------------------------------
# Writing


def fingered_stream(
    score: Score, string: Sequence[int] | np.ndarray, finger: Sequence[int] | np.ndarray
) -> stream.Part:
    """The score's part with a fingering and a string mark on every note.

    Args:
        score: a Score from `load_score` or `Score.from_notes`.
        string: (N,) string per note, 0 G .. 3 E.
        finger: (N,) finger per note, 0 open .. 4 little.

    Returns:
        A deep copy of `score.source_stream` with music21 `articulations.Fingering` and
        `articulations.StringIndication` (MusicXML numbering: 1 = E .. 4 = G) on every note,
        chord notes too, and nothing else changed (marks the score printed are replaced)
        but the octave of notes the loader moved into range (transpose_out_of_range); for
        a `from_notes` score, a new violin part of those notes. A tied note carries its marks
        on its first note, except in a chord, which carries one of each for every note.

    Raises:
        ValueError: wrong shape or type, out of range, a string that cannot sound its note,
            an open string marked with a finger or a stopped note marked open, or a source
            stream changed since loading.
    """
    strings, fingers = _checked_fingering(score, string, finger)
    if score.source_stream is None:
        return _part_from_notes(score, strings, fingers)
    memo: dict[int, Any] = {}
    part = copy.deepcopy(score.source_stream, memo)
    marks: dict[int, dict[int, tuple[int, int]]] = {}  # id(copied element) -> member -> marks
    elements: dict[int, Any] = {}
    first_of_chain: set[tuple[int, int]] = set()
    # Notes the loader moved by octaves into range (transpose_out_of_range) sound, and are
    # written, where they were fingered: (note, octaves).
    moved: list[tuple[note.Note, int]] = []
    for i, chain in enumerate(score.source_notes):
        for position, (element, member) in enumerate(chain):
            copied = memo.get(id(element))
            if copied is None:
                raise ValueError("the score's source stream changed after it was loaded")
            elements[id(copied)] = copied
            marks.setdefault(id(copied), {})[member] = (int(strings[i]), int(fingers[i]))
            if position == 0:
                first_of_chain.add((id(copied), member))
            written = _members(copied)[member]
            octaves = (int(score.pitch[i]) - written.pitch.midi) // 12
            if octaves:
                moved.append((written, octaves))
    for key, element in elements.items():
        members = marks[key]
        if not any((key, member) in first_of_chain for member in members):
            continue  # only tied continuations: the marks stand on the first note
        if len(members) != len(_members(element)):
            raise ValueError("the score's source stream changed after it was loaded")
        _set_marks(element, [members[m] for m in range(len(members))])
    for written, octaves in moved:  # after the marks: a chord's order is by pitch
        written.pitch.octave = written.pitch.implicitOctave + octaves
    return part


def _checked_fingering(score: Score, string: Any, finger: Any) -> tuple[np.ndarray, np.ndarray]:
    n = len(score)
    strings = _integer_array("string", string, n)
    fingers = _integer_array("finger", finger, n)
    _check_range("string", strings, 0, len(STRING_NAMES) - 1)
    _check_range("finger", fingers, 0, 4)
    _check_marks(
        score.pitch, strings, fingers, _note_places(score.measure, score.beat, score.pitch)
    )
    return strings, fingers


def _set_marks(element: Any, marks: list[tuple[int, int]]) -> None:
    """Replace the element's fingerings and string marks; `marks` per note, low to high.

    music21 writes a chord's i-th fingering on the chord's i-th note as the chord holds
    them, which need not be low to high, so the marks are put in that order.
    """
    kept = [
        a
        for a in element.articulations
        if not isinstance(a, (articulations.Fingering, articulations.StringIndication))
    ]
    rank = {id(member): r for r, member in enumerate(_members(element))}
    held = element.notes if isinstance(element, chord.Chord) else [element]
    added = []
    for string, finger in (marks[rank[id(member)]] for member in held):
        added.append(articulations.Fingering(finger))
        added.append(articulations.StringIndication(len(STRING_NAMES) - string))
    element.articulations = kept + added


def _part_from_notes(score: Score, strings: np.ndarray, fingers: np.ndarray) -> stream.Part:
    """A violin part of a `from_notes` score: 4/4, its tempo, chords and slurs."""
    part = stream.Part()
    part.partName = "Violin"
    part.insert(0, instrument.Violin())
    part.insert(0, meter.TimeSignature("4/4"))
    for onset, qpm in zip(score.tempo_onset, score.tempo_qpm, strict=True):
        part.insert(float(onset), m21tempo.MetronomeMark(number=float(qpm)))
    slur_ends: dict[int, list[Any]] = {}
    for group in np.unique(score.chord):
        members = np.flatnonzero(score.chord == group)
        # Notes of one length make a chord; notes of other lengths go into other voices.
        for length in np.unique(score.duration[members]):
            same = sorted(members[score.duration[members] == length], key=lambda i: score.pitch[i])
            if len(same) == 1:
                element = note.Note(int(score.pitch[same[0]]))
            else:
                element = chord.Chord([int(score.pitch[i]) for i in same])
            element.quarterLength = float(length)
            _set_marks(element, [(int(strings[i]), int(fingers[i])) for i in same])
            part.insert(float(score.onset[same[0]]), element)
            for i in same:
                if score.slur[i] >= 0:
                    slur_ends.setdefault(int(score.slur[i]), []).append(element)
    for elements in slur_ends.values():
        if len(elements) > 1:
            part.insert(0, spanner.Slur([elements[0], elements[-1]]))
    part.makeVoices(inPlace=True)
    return part


def _musicxml_bytes(part: stream.Part, title: str, source: Any) -> bytes:
    """The part as a MusicXML document, each chord note with its own string mark; title and
    composer from the music21 Metadata `source` if any, else the title `title`."""
    score = stream.Score()
    score.metadata = copy.deepcopy(source) if source is not None else metadata.Metadata()
    if not (score.metadata.title or score.metadata.movementName):
        score.metadata.title = title
    # music21 makes up random part and instrument ids on export when there are none; fixed
    # ones make the same score give the same file (and verovio the same engraving).
    for number, inst in enumerate(part.recurse().getElementsByClass(instrument.Instrument)):
        inst.partId = inst.partId or "P1"
        inst.instrumentId = inst.instrumentId or f"I{number + 1}"
    score.insert(0, part)
    try:
        exporter = m21ToXml.ScoreExporter(m21ToXml.GeneralObjectExporter().fromGeneralObject(score))
        exporter.parse()
    except Exception as error:  # music21 raises many kinds; its message is the reason
        raise ValueError(
            f"music21 could not write the score as MusicXML: {_reason(error)}"
        ) from error
    _spread_chord_string_marks(exporter.xmlRoot)
    return exporter.asBytes()


def _spread_chord_string_marks(root: Element) -> None:
    """music21 writes all string marks of a chord on its first note (fingerings it spreads);
    MusicXML wants each on the note it belongs to."""
    for measure in root.iter("measure"):
        groups: list[list[Element]] = []
        for child in measure.iter("note"):
            if child.find("chord") is not None and groups:
                groups[-1].append(child)
            else:
                groups.append([child])
        for group in groups:
            strings = group[0].findall("notations/technical/string")
            if len(group) < 2 or len(strings) != len(group):
                continue
            technical = group[0].find("notations/technical")
            for member, mark in zip(group[1:], strings[1:], strict=True):
                technical.remove(mark)
                _technical_of(member).append(mark)


def _technical_of(note_element: Element) -> Element:
    notations = note_element.find("notations")
    if notations is None:
        notations = Element("notations")
        # <notations> precedes <lyric>, <play> and <listen> in a MusicXML <note>.
        later = [i for i, c in enumerate(note_element) if c.tag in ("lyric", "play", "listen")]
        note_element.insert(later[0] if later else len(note_element), notations)
    technical = notations.find("technical")
    return technical if technical is not None else SubElement(notations, "technical")


def write_fingered_musicxml(
    score: Score,
    string: Sequence[int] | np.ndarray,
    finger: Sequence[int] | np.ndarray,
    path: str | os.PathLike,
) -> Path:
    """Write the fingered part (`fingered_stream`) as MusicXML; .mxl compresses it.

    The output directory is checked before any work; the file is written to a temporary
    file beside it and renamed into place, so `path` is either the whole new score or as it
    was before. Returns the path.

    Raises:
        FileNotFoundError: the output directory does not exist.
        PermissionError: it is not writable.
        IsADirectoryError: `path` is a directory.
        ValueError: another extension, or an invalid fingering (see `fingered_stream`).
    """
    target = files.check_output_path(path, (".musicxml", ".xml", ".mxl"))
    data = _musicxml_bytes(
        fingered_stream(score, string, finger), target.stem, score.source_metadata
    )
    if target.suffix.lower() == ".mxl":
        data = _mxl_archive(data, target.stem + ".musicxml")
    _write(target, data)
    return target


def _mxl_archive(musicxml: bytes, inner_name: str) -> bytes:
    """A compressed MusicXML (.mxl) archive holding one score."""
    container = (
        '<?xml version="1.0" encoding="UTF-8"?>\n<container><rootfiles>'
        f'<rootfile full-path="{inner_name}" media-type="application/vnd.recordare.musicxml+xml"/>'
        "</rootfiles></container>\n"
    )
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w") as archive:
        # The MusicXML 4 container: an uncompressed mimetype entry first.
        archive.writestr("mimetype", "application/vnd.recordare.musicxml", zipfile.ZIP_STORED)
        archive.writestr("META-INF/container.xml", container, zipfile.ZIP_DEFLATED)
        archive.writestr(inner_name, musicxml, zipfile.ZIP_DEFLATED)
    return buffer.getvalue()


def render_fingered_svg(
    score: Score,
    string: Sequence[int] | np.ndarray,
    finger: Sequence[int] | np.ndarray,
    path: str | os.PathLike,
) -> Path:
    """Engrave the fingered part as one SVG file with verovio.

    Fingers are printed above the notes as fingerings. Verovio does not engrave MusicXML
    string marks, so the string (G, D, A, E) is printed under each note as a line of lyrics,
    where verovio spaces the notes to keep the letters apart (text directions overlap);
    a chord has one line per note, the top line for its highest note. Tied continuations
    carry no marks. Several pages are stacked into one picture. Written atomically like
    `write_fingered_musicxml`; returns the path.

    Raises:
        FileNotFoundError, PermissionError, IsADirectoryError, ValueError: as
            `write_fingered_musicxml`, or ValueError when verovio cannot engrave the score.
        ImportError: verovio is not installed (`pip install violinhand[svg]`).
    """
    try:
        import verovio
    except ImportError as error:
        raise ImportError(
            "render_fingered_svg needs verovio: pip install violinhand[svg]"
        ) from error
    target = files.check_output_path(path, (".svg",))
    part = fingered_stream(score, string, finger)
    _add_string_lyrics(part)
    toolkit = verovio.toolkit()
    toolkit.setOptions(
        {
            "pageHeight": SVG_PAGE_HEIGHT,
            "adjustPageHeight": True,
            "footer": "none",
            "xmlIdSeed": 1,  # element ids from a fixed seed: the same score, the same file
        }
    )
    xml = _musicxml_bytes(part, target.stem, score.source_metadata)
    if not toolkit.loadData(xml.decode("utf-8")):
        raise ValueError("verovio could not read the fingered score")
    pages = [toolkit.renderToSVG(page) for page in range(1, toolkit.getPageCount() + 1)]
    _write(target, _stack_svg_pages(pages).encode("utf-8"))
    return target


def _add_string_lyrics(part: stream.Part) -> None:
    """Print each note's string mark as a lyric line under it (see render_fingered_svg)."""
    base = max((lyric.number for n in part.recurse().notes for lyric in n.lyrics), default=0)
    for element in part.recurse().getElementsByClass((note.Note, chord.Chord)):
        marks = [a for a in element.articulations if isinstance(a, articulations.StringIndication)]
        held = element.notes if isinstance(element, chord.Chord) else [element]
        if len(marks) != len(held):
            continue  # a tied continuation: its marks stand on the first note
        high_to_low = sorted(zip(held, marks, strict=True), key=lambda pair: -pair[0].pitch.ps)
        for line, (_, mark) in enumerate(high_to_low, start=base + 1):
            if mark.number in (1, 2, 3, 4):
                element.addLyric(STRING_NAMES[len(STRING_NAMES) - mark.number], lyricNumber=line)


def _stack_svg_pages(pages: list[str]) -> str:
    """One SVG document of verovio's pages, one under the other."""
    if len(pages) == 1:
        return pages[0]
    size = re.compile(r'<svg\b[^>]*?\bwidth="([\d.]+)px"[^>]*?\bheight="([\d.]+)px"')
    widths, heights, bodies = [], [], []
    for page in pages:
        found = size.search(page)
        if found is None:
            raise ValueError("verovio wrote a page without a size")
        widths.append(float(found.group(1)))
        heights.append(float(found.group(2)))
        bodies.append(page[found.start() :])
    y = np.concatenate([[0.0], np.cumsum(heights)[:-1]])
    nested = "\n".join(
        body.replace("<svg", f'<svg y="{top:g}"', 1) for body, top in zip(bodies, y, strict=True)
    )
    return (
        '<?xml version="1.0" encoding="UTF-8"?>\n'
        '<svg xmlns="http://www.w3.org/2000/svg" xmlns:xlink="http://www.w3.org/1999/xlink"'
        f' width="{max(widths):g}px" height="{sum(heights):g}px">\n{nested}\n</svg>\n'
    )


def _write(target: Path, data: bytes) -> None:
    with files.atomic_output(target) as temporary:
        Path(temporary).write_bytes(data)
