"""Pictures of a performance that need no USD viewer and no display (matplotlib, Agg).

- contact_sheet: the hand on the fingerboard from the player's eyes, one snapshot per note
  group (notes that start together), as in the paper's Figure 5;
- fingertip_plot: each fingertip's height over the strings against time, its states shaded
  (the paper's Figure 2), the fingering under the time axis;
- preview_video: the player's view as an MP4, when ffmpeg is installed.

The hand is drawn from the same rounded segments as the USD stage (violinhand.geometry),
placed by the same forward kinematics, with a painter's algorithm and Lambert shading.
"""

from __future__ import annotations

import math
import os
import shutil
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.collections import PolyCollection
from matplotlib.figure import Figure
from matplotlib.patches import Patch

from violinhand import _core, files, geometry
from violinhand.checks import check_fps
from violinhand.usd import COLOURS, PerformanceLike

__all__ = [
    "IMAGE_EXTENSIONS",
    "STATE_NAMES",
    "contact_sheet",
    "ffmpeg_available",
    "fingertip_plot",
    "preview_video",
    "write_previews",
]

STATE_NAMES = ("idle", "pre-fly", "push", "sound", "pull", "post-fly")
STATE_COLOURS = ("none", "#9ecae1", "#fdae6b", "#74c476", "#fb6a4a", "#c6b3e0")
FINGER_NAMES = ("index", "middle", "ring", "little")
STRING_LETTERS = "GDAE"
NOTE_NAMES = ("C", "C#", "D", "Eb", "E", "F", "F#", "G", "Ab", "A", "Bb", "B")
TIP_JOINTS = tuple(1 + 4 * d + 3 for d in range(4))

# The player's eyes relative to the bridge: above it (world up) and behind it along the
# strings, about where a violinist's eyes are with the chin on the instrument (metres).
EYE_ABOVE_BRIDGE_M = 0.17
EYE_BEHIND_BRIDGE_M = 0.08
# What the camera looks at: the fingerboard's centre line this far from the nut.
LOOK_AT_FROM_NUT_M = 0.11
# Light: from the camera, raised; shading = ambient + diffuse * cos(angle).
AMBIENT = 0.35
DIFFUSE = 0.65
# How many snapshots a contact sheet holds at most (evenly chosen among the note groups).
MAX_SNAPSHOTS = 24
SHEET_COLUMNS = 6
# Strings are drawn wider than they are so that they show at preview resolution.
DRAWN_STRING_WIDTH_M = 0.0009
VIDEO_FPS = 30
IMAGE_EXTENSIONS = (".png", ".svg", ".pdf", ".jpg")


def note_name(midi: int) -> str:
    """Scientific pitch name of a MIDI note: 60 -> 'C4'."""
    return f"{NOTE_NAMES[midi % 12]}{midi // 12 - 1}"


def ffmpeg_available() -> bool:
    return shutil.which("ffmpeg") is not None


class _Scene:
    """The hand, fingerboard, neck and strings of one performance, drawable at any frame
    from the player's eyes."""

    def __init__(
        self, performance: PerformanceLike, hand: _core.Hand | None, violin: _core.Violin | None
    ) -> None:
        self.violin = violin if violin is not None else _core.Violin()
        self.to_world = self.violin.violin_to_world()
        self.frames = _core.skeleton_transforms(
            performance.wrist_position,
            performance.wrist_orientation,
            performance.finger_angles,
            performance.thumb_angles,
            hand=hand,
        )["skeleton_transforms"]
        self.hand = [
            (joint, points, _triangles(counts, indices))
            for _, joint, (points, counts, indices) in geometry.hand_segment_meshes(hand)
        ]
        parts = geometry.instrument_meshes(self.violin)
        static = []
        for name in ("Fingerboard", "Neck", "Pegbox", "Scroll"):
            (points, counts, indices), material = parts[name]
            static.append((points, _triangles(counts, indices), COLOURS[material]))
        static += [(p, t, COLOURS["String"]) for p, t in self._string_ribbons()]
        self.static = [(geometry.transform_points(p, self.to_world), t, c) for p, t, c in static]
        self._camera()

    def _string_ribbons(self) -> list[tuple[np.ndarray, np.ndarray]]:
        ribbons = []
        for s in range(4):
            nut = self.violin.string_point(s, 0.0)
            bridge = self.violin.string_point(s, self.violin.string_length_m)
            side = np.array([0.0, 0.5 * DRAWN_STRING_WIDTH_M, 0.0])
            points = np.array([nut - side, nut + side, bridge + side, bridge - side])
            ribbons.append((points, np.array([[0, 1, 2], [0, 2, 3]])))
        return ribbons

    def _camera(self) -> None:
        bridge = self._world(np.array([self.violin.string_length_m, 0.0, 0.0]))
        nut = self._world(np.zeros(3))
        along = (bridge - nut) / np.linalg.norm(bridge - nut)
        self.eye = bridge + EYE_BEHIND_BRIDGE_M * along + np.array([0.0, EYE_ABOVE_BRIDGE_M, 0.0])
        target = self._world(np.array([LOOK_AT_FROM_NUT_M, 0.0, 0.0]))
        forward = (target - self.eye) / np.linalg.norm(target - self.eye)
        right = np.cross(forward, [0.0, 1.0, 0.0])
        right /= np.linalg.norm(right)
        up = np.cross(right, forward)
        self.view = np.stack([right, up, forward])  # rows: camera axes in the world
        self.light = -forward + 0.4 * up
        self.light /= np.linalg.norm(self.light)

    def _world(self, point: np.ndarray) -> np.ndarray:
        return self.to_world[:3, :3] @ point + self.to_world[:3, 3]

    def hand_at(self, frame: int) -> list[tuple[np.ndarray, np.ndarray, tuple[float, ...]]]:
        world = self.to_world @ self.frames[frame]  # (J, 4, 4)
        return [
            (geometry.transform_points(points, world[joint]), triangles, COLOURS["Skin"])
            for joint, points, triangles in self.hand
        ]

    def project(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Image coordinates (P, 2) (a pinhole of focal length 1) and depths (P,)."""
        camera = (points - self.eye) @ self.view.T
        depth = camera[:, 2]
        return camera[:, :2] / depth[:, None], depth

    def draw(self, ax: Any, frame: int) -> None:
        polygons, colours, depths = [], [], []
        for points, triangles, colour in self.static + self.hand_at(frame):
            image, depth = self.project(points)
            corners = points[triangles]  # (T, 3, 3)
            normal = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
            length = np.linalg.norm(normal, axis=1)
            keep = length > 0
            normal = normal[keep] / length[keep, None]
            tri = triangles[keep]
            centre = corners[keep].mean(axis=1)
            facing = np.einsum("ij,ij->i", normal, self.eye - centre) > 0
            # Thin open surfaces (ribbons, the neck) show from both sides.
            lit = np.abs(normal @ self.light)
            shade = AMBIENT + DIFFUSE * lit
            if len(triangles) > 12:
                tri, shade = tri[facing], shade[facing]
            polygons.append(image[tri])
            colours.append(np.clip(shade[:, None] * np.asarray(colour)[None, :], 0.0, 1.0))
            depths.append(depth[tri].mean(axis=1))
        polys = np.concatenate(polygons)
        order = np.argsort(-np.concatenate(depths), kind="stable")
        rgb = np.concatenate(colours)[order]
        ax.add_collection(
            PolyCollection(polys[order], facecolors=rgb, edgecolors=rgb, linewidths=0.2)
        )

    def bounds(self, frames: Sequence[int]) -> tuple[float, float, float, float]:
        """Image region covering the fingerboard and the hand at `frames`."""
        points = [self.static[0][0]] + [p for f in frames for p, _, _ in self.hand_at(f)]
        image, _ = self.project(np.concatenate(points))
        low, high = image.min(axis=0), image.max(axis=0)
        margin = 0.05 * (high - low)
        return low[0] - margin[0], high[0] + margin[0], low[1] - margin[1], high[1] + margin[1]


def _triangles(counts: np.ndarray, indices: np.ndarray) -> np.ndarray:
    """Fan triangulation (T, 3) of polygon faces."""
    out = []
    start = 0
    for count in counts.tolist():
        face = indices[start : start + count]
        out.extend((face[0], face[k], face[k + 1]) for k in range(1, count - 1))
        start += count
    return np.array(out, dtype=np.int64)


def _note_groups(performance: PerformanceLike) -> list[np.ndarray]:
    """Indices of the notes that start together, in time order."""
    onset = np.asarray(performance.notes.onset_s, dtype=np.float64)
    order = np.argsort(onset, kind="stable")
    groups: list[list[int]] = []
    for i in order.tolist():
        if groups and abs(onset[i] - onset[groups[-1][0]]) < 1e-9:
            groups[-1].append(i)
        else:
            groups.append([i])
    return [np.array(g) for g in groups]


def _frame_at(performance: PerformanceLike, time_s: float) -> int:
    return int(np.argmin(np.abs(np.asarray(performance.time) - time_s)))


def _caption(performance: PerformanceLike, group: np.ndarray) -> str:
    notes = performance.notes
    parts = []
    for i in group.tolist():
        parts.append(
            f"{note_name(int(notes.pitch[i]))} {STRING_LETTERS[int(notes.string[i])]}"
            f"{int(notes.finger[i])}"
        )
    return " + ".join(parts) + f"  pos {int(notes.position[group[0]])}"


def _save(figure: Figure, path: Path) -> Path:
    FigureCanvasAgg(figure)
    with files.atomic_output(path) as temporary:
        figure.savefig(temporary, format=path.suffix[1:], dpi=figure.dpi)
    return path


def contact_sheet(
    performance: PerformanceLike,
    path: str | os.PathLike[str],
    *,
    hand: _core.Hand | None = None,
    violin: _core.Violin | None = None,
    max_snapshots: int = MAX_SNAPSHOTS,
) -> Path:
    """A grid of snapshots, one per note group (at most `max_snapshots`, evenly chosen), of
    the hand on the fingerboard from the player's eyes at the middle of the group's first
    note, captioned with note, string and finger, and position. PNG (or any format matplotlib
    writes, by extension)."""
    target = files.check_output_path(path, IMAGE_EXTENSIONS)
    groups = _note_groups(performance)
    if not groups:
        raise ValueError("the performance has no notes to show")
    if len(groups) > max_snapshots:
        groups = [
            groups[k] for k in np.linspace(0, len(groups) - 1, max_snapshots).round().astype(int)
        ]
    notes = performance.notes
    frames = [
        _frame_at(performance, notes.onset_s[g[0]] + 0.5 * notes.duration_s[g[0]]) for g in groups
    ]
    scene = _Scene(performance, hand, violin)
    x0, x1, y0, y1 = scene.bounds(frames)
    columns = min(SHEET_COLUMNS, len(groups))
    rows = math.ceil(len(groups) / columns)
    panel_width = 2.4
    panel_height = panel_width * (y1 - y0) / (x1 - x0) + 0.3
    figure = Figure(figsize=(panel_width * columns, panel_height * rows), dpi=100)
    for k, (group, frame) in enumerate(zip(groups, frames, strict=True)):
        ax = figure.add_subplot(rows, columns, k + 1)
        scene.draw(ax, frame)
        ax.set_xlim(x0, x1)
        ax.set_ylim(y0, y1)
        ax.set_aspect("equal")
        ax.set_axis_off()
        ax.set_title(_caption(performance, group), fontsize=8)
    figure.subplots_adjust(left=0.01, right=0.99, bottom=0.01, top=0.95, wspace=0.03, hspace=0.15)
    return _save(figure, target)


def fingertip_heights(
    performance: PerformanceLike, violin: _core.Violin | None = None
) -> np.ndarray:
    """Height (N, 4) in metres of each fingertip's pad point above the surface of the string
    nearest to it across the fingerboard."""
    violin = violin if violin is not None else _core.Violin()
    tips = np.asarray(performance.fingertip_positions, dtype=np.float64)
    nut = np.array([violin.string_point(s, 0.0) for s in range(4)])
    bridge = np.array([violin.string_point(s, violin.string_length_m) for s in range(4)])
    heights = np.empty(tips.shape[:2])
    for finger in range(4):
        points = tips[:, finger]
        # Strings are straight: each one's lateral position at the fingertip's x.
        share = points[:, 0:1] / violin.string_length_m
        lateral = nut[None, :, 1] + share * (bridge[None, :, 1] - nut[None, :, 1])  # (N, 4)
        nearest = np.argmin(np.abs(lateral - points[:, 1:2]), axis=1)
        by_string = np.stack([violin.height_above_string(s, points) for s in range(4)], axis=1)
        heights[:, finger] = by_string[np.arange(len(points)), nearest]
    return heights


def fingertip_plot(
    performance: PerformanceLike,
    path: str | os.PathLike[str],
    *,
    violin: _core.Violin | None = None,
) -> Path:
    """Each fingertip's height over the strings against time, one panel per finger, shaded
    by its state, with the fingering (finger, string, position) under the time axis."""
    target = files.check_output_path(path, IMAGE_EXTENSIONS)
    time = np.asarray(performance.time, dtype=np.float64)
    states = np.asarray(performance.finger_states)
    heights_mm = 1000.0 * fingertip_heights(performance, violin)
    figure = Figure(figsize=(max(8.0, min(40.0, 2.0 + 2.5 * time[-1])), 7.0), dpi=100)
    grid = figure.add_gridspec(5, 1, height_ratios=[1, 1, 1, 1, 0.55], hspace=0.12)
    axes = [figure.add_subplot(grid[k]) for k in range(4)]
    for finger, ax in enumerate(axes):
        for state in range(1, len(STATE_NAMES)):
            mask = states[:, finger] == state
            ax.fill_between(
                time,
                0,
                1,
                where=mask,
                transform=ax.get_xaxis_transform(),
                color=STATE_COLOURS[state],
                alpha=0.6,
                linewidth=0,
                step="mid",
            )
        ax.plot(time, heights_mm[:, finger], color="black", linewidth=1.0)
        ax.axhline(0.0, color="0.5", linewidth=0.6, linestyle="--")
        ax.set_ylabel(f"{finger + 1} {FINGER_NAMES[finger]}\n(mm)", fontsize=8)
        ax.set_xlim(time[0], time[-1])
        ax.tick_params(labelbottom=False, labelsize=7)
    axes[0].set_title("Fingertip height over the strings", fontsize=10)
    axes[0].legend(
        handles=[Patch(color=STATE_COLOURS[s], label=STATE_NAMES[s]) for s in range(1, 6)],
        loc="upper right",
        ncol=5,
        fontsize=7,
        framealpha=0.9,
    )
    fingering = figure.add_subplot(grid[4], sharex=axes[0])
    notes = performance.notes
    previous_position = None
    for i in np.argsort(notes.onset_s, kind="stable").tolist():
        onset = float(notes.onset_s[i])
        fingering.text(onset, 0.78, str(int(notes.finger[i])), fontsize=8, ha="left")
        fingering.text(onset, 0.45, STRING_LETTERS[int(notes.string[i])], fontsize=8, ha="left")
        position = int(notes.position[i])
        if position != previous_position:
            fingering.text(onset, 0.12, f"pos {position}", fontsize=7, ha="left", color="0.3")
            previous_position = position
    fingering.set_ylim(0, 1)
    fingering.set_yticks([0.85, 0.52, 0.19], ["finger", "string", "position"], fontsize=7)
    fingering.tick_params(labelsize=7)
    for side in ("top", "right", "left"):
        fingering.spines[side].set_visible(False)
    fingering.set_xlabel("time (s)", fontsize=8)
    return _save(figure, target)


def preview_video(
    performance: PerformanceLike,
    path: str | os.PathLike[str],
    *,
    hand: _core.Hand | None = None,
    violin: _core.Violin | None = None,
    fps: float = VIDEO_FPS,
) -> Path:
    """The player's view as an H.264 MP4 at `fps` (needs ffmpeg: RuntimeError without)."""
    from matplotlib.animation import FFMpegWriter

    target = files.check_output_path(path, (".mp4",))
    fps = check_fps(fps)
    if not ffmpeg_available():
        raise RuntimeError("a video preview needs ffmpeg (Debian package 'ffmpeg')")
    time = np.asarray(performance.time, dtype=np.float64)
    sample_times = np.arange(time[0], time[-1] + 1e-9, 1.0 / fps)
    frames = [_frame_at(performance, t) for t in sample_times]
    scene = _Scene(performance, hand, violin)
    x0, x1, y0, y1 = scene.bounds(frames[:: max(1, len(frames) // 20)])
    # H.264 wants even pixel sizes: 640 wide, the height rounded to an even count.
    height_px = 2 * round(320 * (y1 - y0) / (x1 - x0))
    figure = Figure(figsize=(6.4, height_px / 100), dpi=100)
    FigureCanvasAgg(figure)
    ax = figure.add_axes((0, 0, 1, 1))
    writer = FFMpegWriter(fps=fps, codec="libx264", extra_args=["-pix_fmt", "yuv420p"])
    with files.atomic_output(target) as temporary, writer.saving(figure, temporary, dpi=100):
        for frame in frames:
            ax.clear()
            scene.draw(ax, frame)
            ax.set_xlim(x0, x1)
            ax.set_ylim(y0, y1)
            ax.set_axis_off()
            ax.text(0.01, 0.02, f"{time[frame]:6.2f} s", transform=ax.transAxes, fontsize=8)
            writer.grab_frame()
    return target


def write_previews(
    performance: PerformanceLike,
    prefix: str | os.PathLike[str],
    *,
    video: bool = False,
    hand: _core.Hand | None = None,
    violin: _core.Violin | None = None,
) -> dict[str, Path]:
    """Write `<prefix>_contact_sheet.png`, `<prefix>_fingertips.png` and, with `video` and
    ffmpeg present, `<prefix>.mp4`; return what was written by kind."""
    prefix = Path(prefix)
    written = {
        "contact_sheet": contact_sheet(
            performance, f"{prefix}_contact_sheet.png", hand=hand, violin=violin
        ),
        "fingertips": fingertip_plot(performance, f"{prefix}_fingertips.png", violin=violin),
    }
    if video and ffmpeg_available():
        written["video"] = preview_video(performance, f"{prefix}.mp4", hand=hand, violin=violin)
    return written
