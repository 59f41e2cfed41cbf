"""The result of violinhand.animate(): a performance as numpy arrays.

Per frame (N frames at `fps` from time 0, the score's first beat), violin frame, SI units:

- time (N,) seconds
- wrist_position (N, 3) metres; wrist_orientation (N, 4) unit quaternions w, x, y, z
  (violin frame <- hand frame)
- finger_angles (N, 4, 4) radians: per finger (index .. little) MCP flexion, MCP abduction,
  PIP, DIP; thumb_angles (N, 4): CMC flexion, CMC abduction, MCP, IP
- fingertip_positions (N, 4, 3) pad points; thumb_position (N, 3) the thumb's pad
- finger_states (N, 4) codes of FINGER_STATES; finger_notes (N, 4) the note each finger is
  heading to, holds or leaves (-1 idle)
- bow_pose (N, 4, 4) violin frame <- bow frame (origin on the hair at the frog, +x along the
  hair to the tip, +z toward the stick), column vectors; bow_position (N,) along the hair,
  0 frog .. 1 tip; bow_velocity (N,) m/s, + toward the tip (down bow); bow_string (N, 2) the
  bowed string(s), -1 padded

Per note (index-aligned with the score): `notes` (onset_s, duration_s, pitch, string, finger,
position, hand_frame, and late: whether its finger reached its stop only after the note began,
the hand held to its top speeds). Diagnostics: g_terms (N, K) with g_term_names, evaluations
and iterations per frame, feasible (N,), thumb_residual_m (N,), wrist_source (N,) codes of
WRIST_SOURCES (where each frame's wrist came from), and per piece refingerings (times
the fingering search was asked again), refingered_notes, infeasible_frames,
approached_jumps (solved wrists beyond the top speeds, reached over the frames before them)
and late_arrivals (late notes).
"""

from __future__ import annotations

import os
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from violinhand import files

__all__ = ["FINGER_STATES", "WRIST_SOURCES", "Performance", "PerformanceNotes"]

FINGER_STATES = ("idle", "pre_fly", "push", "sound", "pull", "post_fly")
# Where a frame's wrist came from (C++ WristSource): Powell on G; the wrist networks; the
# networks', polished by Powell where they left a stop out of reach (or solved as in the
# optimisation mode where that stayed infeasible); NN mode's drift to the rest pose with no
# finger on the string; solved again on the way to a jump of the wrist; the networks' (or
# the frame before's, where theirs stayed infeasible), moved onto the stops they left out of
# reach; the optimisation mode's wrist held to the top speeds where no approach got there in
# time.
WRIST_SOURCES = (
    "optimised",
    "networks",
    "polished",
    "rest_drift",
    "approaching",
    "reached",
    "speed_limited",
)


def _frozen(values: Any, dtype: type) -> np.ndarray:
    array = np.array(values, dtype=dtype)
    array.flags.writeable = False
    return array


@dataclass(frozen=True)
class PerformanceNotes:
    """The notes as played: timing (seconds) and fingering, index-aligned with the score."""

    onset_s: np.ndarray
    duration_s: np.ndarray
    pitch: np.ndarray
    string: np.ndarray
    finger: np.ndarray
    position: np.ndarray
    hand_frame: np.ndarray
    late: np.ndarray

    def __post_init__(self) -> None:
        for name in ("onset_s", "duration_s"):
            object.__setattr__(self, name, _frozen(getattr(self, name), np.float64))
        for name in ("pitch", "string", "finger", "position", "hand_frame"):
            object.__setattr__(self, name, _frozen(getattr(self, name), np.int32))
        object.__setattr__(self, "late", _frozen(self.late, np.bool_))

    def __len__(self) -> int:
        return len(self.pitch)

    @property
    def shifts(self) -> int:
        """Changes of hand position between consecutive stopped notes."""
        stopped = self.finger > 0
        places = np.stack([self.position[stopped], self.hand_frame[stopped]], axis=1)
        return int(np.count_nonzero(np.any(places[1:] != places[:-1], axis=1)))


_FRAME_FIELDS = {
    "time": (np.float64, ()),
    "wrist_position": (np.float64, (3,)),
    "wrist_orientation": (np.float64, (4,)),
    "finger_angles": (np.float64, (4, 4)),
    "thumb_angles": (np.float64, (4,)),
    "fingertip_positions": (np.float64, (4, 3)),
    "thumb_position": (np.float64, (3,)),
    "finger_states": (np.int32, (4,)),
    "finger_notes": (np.int32, (4,)),
    "bow_pose": (np.float64, (4, 4)),
    "bow_position": (np.float64, ()),
    "bow_velocity": (np.float64, ()),
    "bow_string": (np.int32, (2,)),
    "evaluations": (np.int32, ()),
    "iterations": (np.int32, ()),
    "feasible": (np.bool_, ()),
    "thumb_residual_m": (np.float64, ()),
    "wrist_source": (np.int32, ()),
}


class Performance:
    """A synthesised performance (see the module docstring for every array and its shape)."""

    fps: float
    time: np.ndarray
    wrist_position: np.ndarray
    wrist_orientation: np.ndarray
    finger_angles: np.ndarray
    thumb_angles: np.ndarray
    fingertip_positions: np.ndarray
    thumb_position: np.ndarray
    finger_states: np.ndarray
    finger_notes: np.ndarray
    bow_pose: np.ndarray
    bow_position: np.ndarray
    bow_velocity: np.ndarray
    bow_string: np.ndarray
    g_terms: np.ndarray
    g_term_names: tuple[str, ...]
    evaluations: np.ndarray
    iterations: np.ndarray
    feasible: np.ndarray
    thumb_residual_m: np.ndarray
    wrist_source: np.ndarray
    notes: PerformanceNotes
    refingerings: int
    refingered_notes: int
    infeasible_frames: int
    approached_jumps: int
    late_arrivals: int
    compute_s: float

    def __init__(self, arrays: dict[str, Any], compute_s: float = 0.0) -> None:
        """From the dict violinhand._core.synthesize returns; `compute_s` is how long it took."""
        self.fps = float(arrays["fps"])
        n = len(arrays["time"])
        for name, (dtype, shape) in _FRAME_FIELDS.items():
            values = _frozen(arrays[name], dtype)
            if values.shape != (n, *shape):
                raise ValueError(f"{name} must have shape {(n, *shape)}, got {values.shape}")
            setattr(self, name, values)
        self.g_term_names = tuple(arrays["g_term_names"])
        self.g_terms = _frozen(arrays["g_terms"], np.float64)
        if self.g_terms.shape != (n, len(self.g_term_names)):
            raise ValueError(
                f"g_terms must have shape {(n, len(self.g_term_names))}, got {self.g_terms.shape}"
            )
        self.notes = PerformanceNotes(**arrays["notes"])
        self.refingerings = int(arrays["refingerings"])
        self.refingered_notes = int(arrays["refingered_notes"])
        self.infeasible_frames = int(arrays["infeasible_frames"])
        self.approached_jumps = int(arrays["approached_jumps"])
        self.late_arrivals = int(arrays["late_arrivals"])
        self.compute_s = float(compute_s)

    def __len__(self) -> int:
        return len(self.time)

    @property
    def duration_s(self) -> float:
        """Seconds from the first frame to the last."""
        return float(self.time[-1] - self.time[0]) if len(self) else 0.0

    def write_usd(self, path: str | os.PathLike[str], *, hand: Any = None) -> Path:
        """Write the performance as a USD stage (.usda, .usdc, .usdz); see violinhand.usd."""
        from violinhand import usd

        return usd.write_usd(self, path, hand=hand)

    def render(self, output: str | os.PathLike[str], *, hand: Any = None, **options: Any) -> Path:
        """Render the performance with Blender (Cycles, CPU) to `output`: .png (a still),
        .mp4 or .gif. `options` as for violinhand.render.render: frames ("A:B" or "A:B:STEP",
        frames from 0), camera, samples, resolution, progress, blender. The stage (of `hand`,
        None = the adult hand) is written to a temporary directory first."""
        from violinhand import render

        files.check_output_path(output, render.OUTPUT_EXTENSIONS)
        with tempfile.TemporaryDirectory(prefix="violinhand-stage-") as scratch:
            stage = self.write_usd(Path(scratch, "performance.usdc"), hand=hand)
            return render.render(stage, output, **options)

    def summary(self) -> str:
        """One line: notes, frames, shifts, feedback to the search, time taken."""
        speed = f", {self.duration_s / self.compute_s:.1f}x real time" if self.compute_s > 0 else ""
        return (
            f"{len(self.notes)} notes, {len(self)} frames at {self.fps:g} fps"
            f" ({self.duration_s:.2f} s), {self.notes.shifts} shifts,"
            f" {self.refingered_notes} notes re-fingered ({self.refingerings} searches),"
            f" {self.infeasible_frames} infeasible frames,"
            f" computed in {self.compute_s:.2f} s{speed}"
        )

    def __repr__(self) -> str:
        return f"Performance({self.summary()})"
