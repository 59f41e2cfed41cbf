"""The demo behind `make demo`: the paper's piece 1, G major in broken octaves, read from
MusicXML and fingered by the best-first search; the fingering table printed, the fingered
score written back as MusicXML and rendered as SVG under out/."""

from pathlib import Path

import violinhand

EXAMPLES = Path(__file__).parent
PIECE = EXAMPLES / "g_major_broken_octaves.musicxml"
OUT = Path("out")


def main() -> None:
    OUT.mkdir(exist_ok=True)
    score = violinhand.load_score(PIECE)
    fingering = violinhand.finger(score)
    print(f"{PIECE.name}: {len(score)} notes")
    print(fingering.table(alternatives=2))
    written = [
        fingering.write_musicxml(OUT / f"{PIECE.stem}.fingered.musicxml"),
        fingering.render_svg(OUT / f"{PIECE.stem}.fingered.svg"),
    ]
    for path in written:
        print(f"wrote {path}")


if __name__ == "__main__":
    main()
