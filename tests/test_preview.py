"""Previews: the pictures exist, show what they say, and are written atomically."""

from __future__ import annotations

import json
import shutil
import subprocess
from types import SimpleNamespace

import numpy as np
import pytest
from matplotlib.image import imread

import violinhand
from fk_performance import fk_performance
from violinhand import preview


@pytest.fixture(scope="module")
def performance():
    return fk_performance()


def test_contact_sheet_has_one_snapshot_per_note_group(tmp_path) -> None:
    # Three notes, the last two together (a double stop): two snapshots side by side.
    performance = fk_performance(notes=[(57, 0, 1), (64, 1, 1), (71, 2, 1)])
    performance.notes.onset_s = np.array([0.1, 0.35, 0.35])
    path = preview.contact_sheet(performance, tmp_path / "sheet.png")
    image = imread(path)
    assert image.shape[1] == 2 * 240  # two panels of 2.4 inches at 100 dpi
    # The hand is there: skin-coloured pixels (shaded) in both halves.
    skin = np.asarray(violinhand.usd.COLOURS["Skin"])
    rgb = image[..., :3]
    hue = rgb / np.maximum(rgb.sum(axis=2, keepdims=True), 1e-9)
    close = np.linalg.norm(hue - skin / skin.sum(), axis=2) < 0.02
    assert close[:, :240].sum() > 500 and close[:, 240:].sum() > 500


def test_contact_sheet_limits_its_snapshots(performance, tmp_path) -> None:
    path = preview.contact_sheet(performance, tmp_path / "few.png", max_snapshots=3)
    assert imread(path).shape[1] == 3 * 240


def test_fingertip_heights_are_measured_over_the_nearest_string() -> None:
    violin = violinhand.Violin()
    n = 8
    tips = np.zeros((n, 4, 3))
    expected = np.zeros((n, 4))
    for frame in range(n):
        for finger in range(4):
            string = (frame + finger) % 4
            stop = violin.stop_point(string, 2 + frame)
            height = 0.001 * (finger + 1) * (1 if frame % 2 else 2)
            radius = 0.5 * violin.string_diameter_m[string]
            tips[frame, finger] = stop.resting_point + (radius + height) * stop.surface_normal
            expected[frame, finger] = height
    fake = SimpleNamespace(fingertip_positions=tips)
    np.testing.assert_allclose(preview.fingertip_heights(fake, violin), expected, atol=2e-5)


def test_fingertip_plot_is_written(performance, tmp_path) -> None:
    path = preview.fingertip_plot(performance, tmp_path / "tips.png")
    image = imread(path)
    assert image.shape[0] == 700 and image.shape[1] >= 800


def test_previews_are_atomic_and_checked_first(performance, tmp_path, monkeypatch) -> None:
    with pytest.raises(FileNotFoundError, match="does not exist"):
        preview.contact_sheet(object(), tmp_path / "missing" / "sheet.png")
    with pytest.raises(ValueError, match=r"\.png"):
        preview.fingertip_plot(object(), tmp_path / "tips.txt")

    def fail(*args, **kwargs):
        raise OSError("disk full")

    monkeypatch.setattr(preview.Figure, "savefig", fail)
    with pytest.raises(OSError, match="disk full"):
        preview.fingertip_plot(performance, tmp_path / "tips.png")
    assert list(tmp_path.iterdir()) == []


@pytest.mark.skipif(shutil.which("ffprobe") is None, reason="ffmpeg is not installed")
def test_video_has_the_performance_length(tmp_path) -> None:
    performance = fk_performance(notes=[(57, 0, 1), (64, 1, 1)], note_s=0.3)
    path = preview.preview_video(performance, tmp_path / "clip.mp4", fps=10)
    probe = subprocess.run(
        ["ffprobe", "-v", "error", "-count_frames", "-show_streams", "-of", "json", str(path)],
        check=True,
        capture_output=True,
        text=True,
    )
    stream = json.loads(probe.stdout)["streams"][0]
    expected = len(np.arange(0.0, performance.time[-1] + 1e-9, 0.1))
    assert int(stream["nb_read_frames"]) == expected
    assert stream["codec_name"] == "h264"


def test_write_previews_names_its_files(performance, tmp_path) -> None:
    written = preview.write_previews(performance, tmp_path / "scale")
    assert written == {
        "contact_sheet": tmp_path / "scale_contact_sheet.png",
        "fingertips": tmp_path / "scale_fingertips.png",
    }
    assert all(p.is_file() for p in written.values())
