"""Blender, a second and independent program, imports the stage violinhand.animate() writes
for the paper's piece 1 and plays the score.

Blender's USD importer builds an armature from the UsdSkel skeleton and bakes the animation
into keys; we read the bones back from Blender's evaluated pose. Needs a Python with bpy
(`make blender`, found through VIOLINHAND_BLENDER) and is skipped, saying why, without one.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
from pathlib import Path

import matplotlib.image
import numpy as np
import pytest
from pxr import Usd, UsdGeom, UsdShade

import violinhand
from violinhand import cli, render

FINGER_NAMES = ["index", "middle", "ring", "little"]
PIECE_1 = Path(__file__).resolve().parent.parent / "examples" / "g_major_broken_octaves.musicxml"
FPS = 30

pytestmark = pytest.mark.skipif(
    not (os.environ.get(render.ENVIRONMENT_VARIABLE) or shutil.which("blender"))
    or not Path(os.environ.get(render.ENVIRONMENT_VARIABLE, "/")).exists(),
    reason="no Blender: run `make blender` or set VIOLINHAND_BLENDER",
)


@pytest.fixture(scope="module")
def performance() -> violinhand.Performance:
    return violinhand.animate(PIECE_1, fps=FPS, progress=False)


@pytest.fixture(scope="module")
def stage_path(performance, tmp_path_factory) -> Path:
    return performance.write_usd(tmp_path_factory.mktemp("blender") / "performance.usda")


@pytest.fixture(scope="module")
def stage(stage_path) -> Usd.Stage:
    return Usd.Stage.Open(str(stage_path))


def _notes(stage: Usd.Stage) -> dict[str, np.ndarray]:
    root = stage.GetDefaultPrim()
    return {
        name: np.array(root.GetAttribute(f"violinhand:notes:{name}").Get())
        for name in ("onset", "duration", "finger", "contact")
    }


@pytest.fixture(scope="module")
def playback(stage, stage_path) -> dict:
    notes = _notes(stage)
    fps = stage.GetTimeCodesPerSecond()
    frames = np.rint((notes["onset"] + notes["duration"] / 2) * fps).astype(int)
    bones = [f"{name}_tip" for name in FINGER_NAMES]
    return render.blender_playback(stage_path, sorted(set(frames.tolist())), bones, ["Bow"])


def test_blender_plays_every_stopped_note_under_its_fingertip(stage, playback) -> None:
    notes = _notes(stage)
    fps = stage.GetTimeCodesPerSecond()
    contacts = render.usd_to_blender(notes["contact"])
    stopped = np.flatnonzero(notes["finger"] > 0)
    assert stopped.size > 0
    for i in stopped:
        frame = int(np.rint((notes["onset"][i] + notes["duration"][i] / 2) * fps))
        bone = f"{FINGER_NAMES[notes['finger'][i] - 1]}_tip"
        head = np.array(playback["heads"][str(frame)][bone])
        error_mm = 1000 * np.linalg.norm(head - contacts[i])
        assert error_mm < 1.0, f"note {i}: Blender's {bone} is {error_mm:.3f} mm off its contact"


def test_frame_range_and_keys_are_the_stage_time_codes(stage, playback) -> None:
    start, end = int(stage.GetStartTimeCode()), int(stage.GetEndTimeCode())
    assert (playback["frame_start"], playback["frame_end"]) == (start, end)
    # One key per time code on the armature: played at the stage's rate, Blender's frames are
    # the stage's frames. (Blender 4.2's importer keeps the scene's own rate setting; our
    # renders set it from the stage's timeCodesPerSecond, and their clips play at that rate:
    # test_a_clip_plays_at_the_stage_rate.)
    keys = playback["keyframes"]["LeftHand"]
    assert keys == [float(frame) for frame in range(start, end + 1)]


def test_the_bow_moves_as_authored(stage, playback) -> None:
    bow = stage.GetPrimAtPath("/Violinist/ViolinFrame/Bow")
    origins = []
    for frame, objects in playback["origins"].items():
        authored = UsdGeom.Xformable(bow).ComputeLocalToWorldTransform(float(frame))
        expected = render.usd_to_blender(np.array(authored.ExtractTranslation()))
        np.testing.assert_allclose(objects["Bow"], expected, atol=1e-6)
        origins.append(objects["Bow"])
    assert np.ptp(np.array(origins), axis=0).max() > 0.01, "the bow travels"


def test_hand_meshes_come_in_skinned_and_every_mesh_coloured_as_authored(stage, playback) -> None:
    authored = {}
    for prim in stage.Traverse():
        if prim.IsA(UsdShade.Material):
            colour = UsdShade.Shader(prim.GetChild("Surface")).GetInput("diffuseColor")
            # A colour read from the mesh's displayColor primvar has no value of its own.
            authored[prim.GetName()] = (
                None if colour.HasConnectedSource() else np.array(colour.Get())
            )
    bones = set(playback["armatures"]["LeftHand"])
    hand_meshes = {
        p.GetName() for p in stage.GetPrimAtPath("/Violinist/ViolinFrame/HandBody").GetChildren()
    }
    meshes = {mesh["name"]: mesh for mesh in playback["meshes"]}
    assert hand_meshes <= meshes.keys()
    for name in hand_meshes:
        mesh = meshes[name]
        assert mesh["armatures"] == ["LeftHand"], name
        assert len(mesh["vertex_groups"]) == 1 and mesh["vertex_groups"][0] in bones, name
    for mesh in playback["meshes"]:
        assert mesh["materials"], f"{mesh['name']} has no material"
        for material in mesh["materials"]:
            expected = authored[material["name"]]
            if expected is None:
                assert "displayColor" in mesh["color_attributes"], mesh["name"]
            else:
                np.testing.assert_allclose(material["base_color"][:3], expected, atol=1e-3)


def test_a_render_shows_the_hand(stage_path, tmp_path) -> None:
    still = render.render(
        stage_path,
        tmp_path / "still.png",
        frames="30:30",
        samples=4,
        resolution=(96, 54),
        progress=False,
    )
    image = matplotlib.image.imread(still)
    assert image.shape[:2] == (54, 96)
    # The background is a flat grey; the hand and violin make the picture vary.
    assert image[..., :3].std() > 0.05


def _video_stream(path: Path) -> dict:
    """What ffprobe, a program of its own, reads in a clip: its first video stream."""
    probe = subprocess.run(
        ["ffprobe", "-v", "error", "-count_frames", "-show_streams", "-of", "json", str(path)],
        capture_output=True,
        text=True,
        check=True,
    )
    return json.loads(probe.stdout)["streams"][0]


def test_a_clip_plays_at_the_stage_rate(stage, stage_path, tmp_path) -> None:
    step = 2
    clip = render.render(
        stage_path,
        tmp_path / "clip.mp4",
        frames=f"0:8:{step}",
        samples=1,
        resolution=(48, 32),
        progress=False,
    )
    stream = _video_stream(clip)
    # Every second time code of the stage: half its rate, five frames.
    assert stream["r_frame_rate"] == f"{round(stage.GetTimeCodesPerSecond() / step)}/1"
    assert int(stream["nb_read_frames"]) == 5
    assert (int(stream["width"]), int(stream["height"])) == (48, 32)
    assert not list(tmp_path.glob(".*partial*"))


def test_a_performance_renders_itself(performance, tmp_path) -> None:
    clip = performance.render(
        tmp_path / "clip.gif", frames="0:3", samples=1, resolution=(32, 16), progress=False
    )
    stream = _video_stream(clip)
    assert int(stream["nb_read_frames"]) == 4
    assert list(tmp_path.iterdir()) == [clip]


def test_the_cli_renders_a_still_and_rejects_bad_input(stage_path, tmp_path, capsys) -> None:
    still = tmp_path / "cli.png"
    arguments = ["render", str(stage_path), "-o", str(still), "--frames", "10:10"]
    assert cli.main([*arguments, "--samples", "2", "--resolution", "48x32", "--quiet"]) == 0
    assert still.stat().st_size > 0
    assert cli.main([*arguments, "--resolution", "big"]) == 2
    assert cli.main(["render", str(tmp_path / "none.usda"), "-o", str(still)]) == 2
    errors = capsys.readouterr().err.splitlines()
    assert len(errors) == 2 and all(e.startswith("violinhand: error: ") for e in errors)


def test_bad_render_arguments_are_value_errors(stage_path, tmp_path) -> None:
    with pytest.raises(ValueError, match="camera"):
        render.render(stage_path, tmp_path / "x.png", camera="ceiling")
    with pytest.raises(ValueError, match="frames"):
        render.render(stage_path, tmp_path / "x.png", frames="a:b")
    with pytest.raises(ValueError, match="outside"):
        render.render(stage_path, tmp_path / "x.png", frames="100000:100010")
    with pytest.raises(ValueError, match="must end in"):
        render.render(stage_path, tmp_path / "x.avi")
    with pytest.raises(FileNotFoundError, match="no stage"):
        render.render(tmp_path / "missing.usda", tmp_path / "x.png")
    assert not list(tmp_path.iterdir())
