"""Write the two scales of the paper's Table 1 as MusicXML scores for the violin.

Kim, Cordier and Magnenat-Thalmann (2000), Table 1: G major in broken octaves and in broken
thirds. The notes come from tests/data/paper-table1.json; the paper gives no rhythm, so they
are even eighth notes at quarter = 72, in 4/4, with no fingering marks (the search is to
find them). Run from anywhere:

    python examples/make_paper_scores.py
"""

import json
from pathlib import Path

from music21 import clef, instrument, key, metadata, meter, note, stream, tempo

HERE = Path(__file__).resolve().parent
TABLE = HERE.parent / "tests" / "data" / "paper-table1.json"
QUARTERS_PER_MINUTE = 72
EIGHTH_NOTE_BEATS = 0.5


def scale_score(piece: dict) -> stream.Score:
    """One piece of the table as a score with a single violin part."""
    part = stream.Part()
    part.partName = "Violin"
    part.insert(0, instrument.Violin())
    part.append(clef.TrebleClef())
    part.append(key.Key("G"))
    part.append(meter.TimeSignature("4/4"))
    part.append(tempo.MetronomeMark(number=QUARTERS_PER_MINUTE))
    for entry in piece["notes"]:
        sounding = note.Note(entry["pitch"], quarterLength=EIGHTH_NOTE_BEATS)
        if sounding.pitch.midi != entry["midi"]:
            raise ValueError(f"{piece['id']}: {entry['pitch']} is not MIDI {entry['midi']}")
        part.append(sounding)
    score = stream.Score([part])
    # The scales and their fingerings are from Nerini's book, which the paper cites.
    score.metadata = metadata.Metadata(title=piece["title"], composer="E. Nerini")
    return score


def main() -> None:
    table = json.loads(TABLE.read_text())
    for piece in table["pieces"]:
        path = HERE / f"{piece['id']}.musicxml"
        scale_score(piece).write("musicxml", fp=path)
        print(f"wrote {path}")


if __name__ == "__main__":
    main()
