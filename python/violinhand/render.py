"""Blender as a second, independent client of our stages: what its USD importer plays, and
Cycles renders of the performance (PNG frames, MP4 or GIF).

Blender runs as its own program: bpy carries its own USD, so it never shares this process.
The interpreter or executable is found, in order, from the `blender` argument, the
environment variable VIOLINHAND_BLENDER (a Python that imports bpy, or the `blender`
executable), or a `blender` executable on PATH. `make blender` makes `.venv-blender` with
bpy from PyPI.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from pxr import Usd, UsdGeom, UsdSkel
from tqdm import tqdm

from violinhand import files

SCRIPTS = Path(__file__).with_name("blender_scripts")
ENVIRONMENT_VARIABLE = "VIOLINHAND_BLENDER"
OUTPUT_EXTENSIONS = (".mp4", ".gif", ".png")


@dataclass(frozen=True)
class CameraPreset:
    """A camera looking at the hand from `direction` (unit, violin frame unless `in_world`)
    at `distance_m`, with a lens of `lens_mm`."""

    direction: tuple[float, float, float]
    distance_m: float
    lens_mm: float
    in_world: bool = False


CAMERAS = {
    # The player's eyes: above the chin rest, looking down the fingerboard toward the scroll.
    "player": CameraPreset((0.75, 0.15, 0.65), 0.42, 40.0),
    # In front of the player, a little to the violin's side (the player faces +Z).
    "audience": CameraPreset((0.35, 0.10, 1.0), 0.70, 50.0, in_world=True),
    # Straight above the strings, slightly toward the E side: the fingers on the board.
    "fingerboard": CameraPreset((0.05, 0.25, 1.0), 0.30, 35.0),
}


def blender_command(blender: str | os.PathLike[str] | None = None) -> list[str]:
    """The command that runs a script under Blender, arguments to follow. Raises
    FileNotFoundError naming where it looked when there is none."""
    candidate = blender or os.environ.get(ENVIRONMENT_VARIABLE) or shutil.which("blender")
    if not candidate:
        raise FileNotFoundError(
            f"no Blender found: pass blender=, set {ENVIRONMENT_VARIABLE} to a Python that "
            "imports bpy (make blender builds .venv-blender) or put `blender` on PATH"
        )
    path = Path(candidate)
    if not path.exists():
        raise FileNotFoundError(f"Blender not found at {str(path)!r}")
    if path.name.startswith("blender"):
        return [
            str(path),
            "--background",
            "--factory-startup",
            "--python-exit-code",
            "1",
            "--python",
        ]
    return [str(path)]


def _run_script(command: list[str], script: str, *args: str) -> subprocess.Popen[str]:
    full = [*command, str(SCRIPTS / script)]
    if len(command) > 1:  # the blender executable takes the script's arguments after "--"
        full.append("--")
    return subprocess.Popen(
        [*full, *args], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
    )


def _finish(process: subprocess.Popen[str], what: str) -> None:
    _, stderr = process.communicate()
    if process.returncode != 0:
        raise RuntimeError(
            f"Blender failed to {what} (exit {process.returncode}): {stderr[-2000:]}"
        )


def _time_codes(stage: Usd.Stage) -> tuple[int, int, float]:
    return (
        int(round(stage.GetStartTimeCode())),
        int(round(stage.GetEndTimeCode())),
        stage.GetTimeCodesPerSecond(),
    )


def blender_playback(
    stage_path: str | os.PathLike[str],
    frames: list[int],
    bones: list[str],
    objects: list[str] = (),
    *,
    blender: str | os.PathLike[str] | None = None,
) -> dict:
    """Import the stage with Blender's USD importer and report what it plays: frame range and
    rate, armatures and bones, each of `bones`' heads and each of `objects`' origins at each
    of `frames` in Blender's world (Z up, metres), and each mesh's skinning and materials."""
    stage_path = Path(stage_path)
    if not stage_path.is_file():
        raise FileNotFoundError(f"no stage at {str(stage_path)!r}")
    command = blender_command(blender)
    with tempfile.TemporaryDirectory() as scratch:
        request = Path(scratch, "request.json")
        report = Path(scratch, "report.json")
        request.write_text(
            json.dumps(
                {"frames": list(map(int, frames)), "bones": list(bones), "objects": list(objects)}
            )
        )
        process = _run_script(command, "playback.py", str(stage_path), str(request), str(report))
        _finish(process, f"import {stage_path}")
        return json.loads(report.read_text())


def usd_to_blender(points: np.ndarray) -> np.ndarray:
    """Blender's importer turns a Y-up stage Z up: (x, y, z) -> (x, -z, y)."""
    points = np.asarray(points, dtype=float)
    return np.stack([points[..., 0], -points[..., 2], points[..., 1]], axis=-1)


def _camera_settings(stage: Usd.Stage, frames: list[int], camera: str) -> dict:
    preset = CAMERAS[camera]
    skeleton = next(UsdSkel.Skeleton(p) for p in stage.Traverse() if p.IsA(UsdSkel.Skeleton))
    query = UsdSkel.Cache().GetSkelQuery(skeleton)
    joints: list[np.ndarray] = []
    for frame in frames[:: max(1, len(frames) // 8)]:
        world = query.ComputeJointWorldTransforms(UsdGeom.XformCache(frame))
        joints += [np.array(m.ExtractTranslation()) for m in world]
    target = np.mean(joints, axis=0)
    # The skeleton lives in the violin frame: its parent's transform turns directions out.
    violin_to_world = np.array(
        UsdGeom.XformCache(frames[0]).GetParentToWorldTransform(skeleton.GetPrim())
    )
    direction = np.array(preset.direction, dtype=float)
    if not preset.in_world:
        direction = direction @ violin_to_world[:3, :3]  # row vectors, as USD stores them
    eye = target + preset.distance_m * direction / np.linalg.norm(direction)
    return {
        "eye": usd_to_blender(eye).tolist(),
        "target": usd_to_blender(target).tolist(),
        "lens_mm": preset.lens_mm,
    }


def parse_frames(text: str | None, start: int, end: int) -> list[int]:
    """Frames from "A:B" or "A:B:STEP" (inclusive, time codes), clipped to the stage; all
    frames when `text` is None. Raises ValueError for anything else."""
    if text is None:
        return list(range(start, end + 1))
    parts = text.split(":")
    try:
        numbers = [int(p) for p in parts]
    except ValueError:
        raise ValueError(f"frames must look like A:B or A:B:STEP, got {text!r}") from None
    if len(numbers) not in (2, 3) or (len(numbers) == 3 and numbers[2] <= 0):
        raise ValueError(f"frames must look like A:B or A:B:STEP with STEP > 0, got {text!r}")
    first, last = max(numbers[0], start), min(numbers[1], end)
    if first > last:
        raise ValueError(f"frames {text!r} lie outside the stage's frames {start}:{end}")
    return list(range(first, last + 1, numbers[2] if len(numbers) == 3 else 1))


def render(
    stage_path: str | os.PathLike[str],
    output: str | os.PathLike[str],
    *,
    frames: str | None = None,
    camera: str = "player",
    samples: int = 16,
    resolution: tuple[int, int] = (640, 360),
    progress: bool = True,
    blender: str | os.PathLike[str] | None = None,
) -> Path:
    """Render the stage with Cycles on the CPU to `output`: .png (a still of the first of
    `frames`), .mp4 or .gif (ffmpeg, at the stage's rate divided by the frame step). The file
    appears only when complete."""
    if camera not in CAMERAS:
        raise ValueError(f"camera must be one of {sorted(CAMERAS)}, got {camera!r}")
    if not (isinstance(samples, int) and 1 <= samples <= 4096):
        raise ValueError(f"samples must be an integer in 1..4096, got {samples!r}")
    width, height = resolution
    if not (16 <= width <= 7680 and 16 <= height <= 4320):
        raise ValueError(f"resolution must lie within 16x16..7680x4320, got {width}x{height}")
    target = files.check_output_path(output, OUTPUT_EXTENSIONS)
    stage_path = Path(stage_path)
    if not stage_path.is_file():
        raise FileNotFoundError(f"no stage at {str(stage_path)!r}")
    stage = Usd.Stage.Open(str(stage_path))
    start, end, fps = _time_codes(stage)
    selected = parse_frames(frames, start, end)
    if target.suffix == ".png":
        selected = selected[:1]
    if target.suffix != ".png" and shutil.which("ffmpeg") is None:
        raise FileNotFoundError(
            "ffmpeg is needed for .mp4 and .gif output (apt-get install ffmpeg)"
        )
    settings = {
        "frames": selected,
        "samples": samples,
        "resolution": [width, height],
        "fps": fps,
        **_camera_settings(stage, selected, camera),
    }
    command = blender_command(blender)
    with tempfile.TemporaryDirectory(prefix="violinhand-render-") as scratch:
        settings_path = Path(scratch, "settings.json")
        settings_path.write_text(json.dumps(settings))
        process = _run_script(
            command, "render_scene.py", str(stage_path), str(settings_path), scratch
        )
        assert process.stdout is not None
        with tqdm(
            total=len(selected), unit="frame", disable=not progress, desc=f"render {target.name}"
        ) as bar:
            for line in process.stdout:
                if line.startswith("rendered "):
                    bar.update(1)
        _finish(process, f"render {stage_path}")
        step = selected[1] - selected[0] if len(selected) > 1 else 1
        with files.atomic_output(target) as partial:
            if target.suffix == ".png":
                shutil.copyfile(Path(scratch, "frame_00000.png"), partial)
            else:
                _encode(Path(scratch), fps / step, Path(partial))
    return target


def _encode(frames_dir: Path, fps: float, output: Path) -> None:
    source = ["-framerate", f"{fps:g}", "-i", str(frames_dir / "frame_%05d.png")]
    if output.suffix == ".gif":
        codec = ["-vf", "split[a][b];[a]palettegen[p];[b][p]paletteuse"]
    else:
        codec = ["-c:v", "libx264", "-pix_fmt", "yuv420p", "-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2"]
    result = subprocess.run(
        ["ffmpeg", "-y", "-loglevel", "error", *source, *codec, str(output)],
        capture_output=True,
        text=True,
    )
    if result.returncode != 0:
        raise RuntimeError(f"ffmpeg could not encode {output.name}: {result.stderr[-2000:]}")
