"""The demo behind `make demo`: the paper's piece 1, G major in broken octaves, read from
MusicXML, fingered by the best-first search and animated. Writes under out/ the USD stage
(open it in usdview), the fingered score (MusicXML and SVG), a contact sheet of the hand at
every note and the fingertips' heights over time; prints the fingering table and where the
files are.

    python examples/demo.py [--docs DIR]

--docs also writes the README's pictures, small, into DIR (docs/ in the repository).
"""

from __future__ import annotations

import argparse
from pathlib import Path

from PIL import Image

import violinhand
from violinhand import preview
from violinhand.score import render_fingered_svg, write_fingered_musicxml

EXAMPLES = Path(__file__).parent
PIECE = EXAMPLES / "g_major_broken_octaves.musicxml"
OUT = Path("out")
# The README's pictures: this wide, in a palette of this many colours, to stay small.
DOCS_WIDTH_PX = 720
DOCS_COLOURS = 64


def small_copy(picture: Path, directory: Path) -> Path:
    """`picture` scaled to DOCS_WIDTH_PX wide and reduced to a palette, as a PNG in
    `directory`."""
    with Image.open(picture) as image:
        rgb = image.convert("RGB")
    height = round(rgb.height * DOCS_WIDTH_PX / rgb.width)
    small = rgb.resize((DOCS_WIDTH_PX, height), Image.Resampling.LANCZOS)
    target = directory / picture.name
    small.quantize(DOCS_COLOURS, dither=Image.Dither.NONE).save(target, optimize=True)
    return target


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--docs", type=Path, help="also write the README's pictures here")
    args = parser.parse_args()
    OUT.mkdir(exist_ok=True)
    stem = OUT / PIECE.stem
    score = violinhand.load_score(PIECE)
    fingering = violinhand.finger(score)
    print(f"{PIECE.name}: {len(score)} notes")
    print(fingering.table(alternatives=2))
    performance = violinhand.animate(score, output=stem.with_suffix(".usda"))
    print(performance.summary())
    # The fingering played: the search's, with any placement the motion could not play
    # searched again.
    played = performance.notes
    written = {
        "USD stage (usdview)": stem.with_suffix(".usda"),
        "fingered score": write_fingered_musicxml(
            score, played.string, played.finger, f"{stem}.fingered.musicxml"
        ),
        "engraved": render_fingered_svg(
            score, played.string, played.finger, f"{stem}.fingered.svg"
        ),
    }
    pictures = preview.write_previews(performance, stem)
    written["contact sheet"] = pictures["contact_sheet"]
    written["fingertip heights"] = pictures["fingertips"]
    if args.docs:
        args.docs.mkdir(parents=True, exist_ok=True)
        written["README contact sheet"] = small_copy(pictures["contact_sheet"], args.docs)
    for label, path in written.items():
        print(f"{label:>20}: {path}")


if __name__ == "__main__":
    main()
