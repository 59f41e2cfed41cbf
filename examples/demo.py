"""The demo behind `make demo`: the paper's piece 1, G major in broken octaves, read from
MusicXML, fingered by the best-first search and animated. Writes under out/ the USD stage
(open it in usdview), the fingered score (MusicXML and SVG), a contact sheet of the hand at
every note, the fingertips' heights over time, and with Blender (`make blender`) a still and
a short clip rendered by Cycles; prints the fingering table, the render time per frame and
where the files are.

    python examples/demo.py [--docs DIR] [--no-render]

--docs also writes the README's pictures, small, into DIR (docs/ in the repository).
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from PIL import Image

import violinhand
from violinhand import preview, render
from violinhand.score import render_fingered_svg, write_fingered_musicxml

EXAMPLES = Path(__file__).parent
PIECE = EXAMPLES / "g_major_broken_octaves.musicxml"
OUT = Path("out")
# The README's pictures: at most this wide, in a palette, to stay small.
DOCS_WIDTH_PX = 720
# Blender renders (Cycles on the CPU): the still at the middle of this note, the clip over
# the first seconds at a quarter of the stage's frame rate, small so that they stay quick.
CAMERA = "fingerboard"
STILL_NOTE = 5
STILL = {"samples": 16, "resolution": (640, 360)}
CLIP_SECONDS = 2.0
CLIP_STEP = 4
CLIP = {"samples": 8, "resolution": (320, 180)}


def small_copy(picture: Path, directory: Path, colours: int) -> Path:
    """`picture` at most DOCS_WIDTH_PX wide with a palette of `colours`, as a PNG in
    `directory`."""
    with Image.open(picture) as image:
        rgb = image.convert("RGB")
    if rgb.width > DOCS_WIDTH_PX:
        height = round(rgb.height * DOCS_WIDTH_PX / rgb.width)
        rgb = rgb.resize((DOCS_WIDTH_PX, height), Image.Resampling.LANCZOS)
    target = directory / picture.name
    rgb.quantize(colours, dither=Image.Dither.NONE).save(target, optimize=True)
    return target


def render_with_blender(
    performance: violinhand.Performance, stage: Path, stem: Path
) -> dict[str, Path]:
    """The still and the clip, each with its time per frame printed (Blender's start and
    the stage's import included)."""
    notes = performance.notes
    middle = notes.onset_s[STILL_NOTE] + 0.5 * notes.duration_s[STILL_NOTE]
    still_frame = round(middle * performance.fps)
    last = round(CLIP_SECONDS * performance.fps)
    jobs = {
        "still (Blender)": (Path(f"{stem}_still.png"), f"{still_frame}:{still_frame}", STILL),
        "clip (Blender)": (Path(f"{stem}_clip.mp4"), f"0:{last}:{CLIP_STEP}", CLIP),
    }
    written = {}
    for label, (output, frames, settings) in jobs.items():
        count = len(render.parse_frames(frames, 0, len(performance) - 1))
        count = 1 if output.suffix == ".png" else count
        started = time.perf_counter()
        written[label] = render.render(stage, output, frames=frames, camera=CAMERA, **settings)
        seconds = time.perf_counter() - started
        width, height = settings["resolution"]
        print(
            f"{label}: {count} frame(s) at {width}x{height}, {settings['samples']} samples,"
            f" in {seconds:.1f} s: {seconds / count:.2f} s a frame"
        )
    return written


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--docs", type=Path, help="also write the README's pictures here")
    parser.add_argument("--no-render", action="store_true", help="skip the Blender renders")
    args = parser.parse_args()
    OUT.mkdir(exist_ok=True)
    stem = OUT / PIECE.stem
    score = violinhand.load_score(PIECE)
    fingering = violinhand.finger(score)
    print(f"{PIECE.name}: {len(score)} notes")
    print(fingering.table(alternatives=2))
    stage = stem.with_suffix(".usda")
    performance = violinhand.animate(score, output=stage)
    print(performance.summary())
    # The fingering played: the search's, with any placement the motion could not play
    # searched again.
    played = performance.notes
    written = {
        "USD stage (usdview)": stage,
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
    if not args.no_render:
        try:
            render.blender_command()
        except FileNotFoundError as missing:
            print(f"skipping the renders: {missing}")
        else:
            written.update(render_with_blender(performance, stage, stem))
    if args.docs:
        args.docs.mkdir(parents=True, exist_ok=True)
        written["README contact sheet"] = small_copy(pictures["contact_sheet"], args.docs, 64)
        if "still (Blender)" in written:
            written["README still"] = small_copy(written["still (Blender)"], args.docs, 256)
    for label, path in written.items():
        print(f"{label:>20}: {path}")


if __name__ == "__main__":
    main()
