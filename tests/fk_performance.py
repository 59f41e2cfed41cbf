"""Performances made by forward kinematics alone, for testing the writer and the previews.

Each stopped note puts its finger's pad on the note's stop point by moving the wrist (the
finger keeps a fixed curl), open strings keep the hand where it was, and a straight bow
crosses the sounding string near the bridge. No motion planning: just enough to know where
every fingertip must be.
"""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np

import violinhand
from violinhand import _core

# (pitch, string, finger) of a G major scale in first position, G3 to A4.
G_MAJOR = [
    (55, 0, 0),
    (57, 0, 1),
    (59, 0, 2),
    (60, 0, 3),
    (62, 1, 0),
    (64, 1, 1),
    (66, 1, 2),
    (67, 1, 3),
    (69, 1, 4),
    (71, 2, 1),
]
ACTIVE_ANGLES = [0.55, 0.0, 0.95, 0.95 * 2.0 / 3.0]
PASSIVE_ANGLES = [0.25, 0.0, 0.55, 0.55 * 2.0 / 3.0]
THUMB_ANGLES = [0.2, 0.1, 0.3, 0.24]
TIP_JOINT = [1 + 4 * d + 3 for d in range(4)]
BOW_FROM_BRIDGE_M = 0.025


def hand_orientation() -> np.ndarray:
    """Violin <- hand rotation: fingers across the board toward the G side and down, back of
    the hand up, little finger toward the bridge."""
    x = np.array([0.15, -1.0, -0.35])
    x /= np.linalg.norm(x)
    z = np.array([0.0, 0.3, 1.0])
    z -= (z @ x) * x
    z /= np.linalg.norm(z)
    return np.column_stack([x, np.cross(z, x), z])


def quaternion_of(rotation: np.ndarray) -> np.ndarray:
    """Unit quaternion (w, x, y, z) of a proper rotation matrix (Shepperd's method, w > 0)."""
    w = 0.5 * np.sqrt(max(0.0, 1.0 + np.trace(rotation)))
    x = (rotation[2, 1] - rotation[1, 2]) / (4.0 * w)
    y = (rotation[0, 2] - rotation[2, 0]) / (4.0 * w)
    z = (rotation[1, 0] - rotation[0, 1]) / (4.0 * w)
    return np.array([w, x, y, z])


def fk_performance(
    fps: float = 60.0,
    notes: list[tuple[int, int, int]] | None = None,
    note_s: float = 0.25,
    lead_s: float = 0.1,
    hand: violinhand.Hand | None = None,
) -> SimpleNamespace:
    """A Performance-shaped object: the notes played one after another, each `note_s` long,
    the first after `lead_s` of silence, by `hand` (None = the adult hand)."""
    notes = G_MAJOR if notes is None else notes
    violin = violinhand.Violin()
    rotation = hand_orientation()
    m = len(notes)
    onset = lead_s + note_s * np.arange(m)
    duration = np.full(m, note_s)
    n = int(round((onset[-1] + note_s + lead_s) * fps)) + 1
    time = np.arange(n) / fps
    note_of_frame = np.searchsorted(onset, time, side="right") - 1  # -1 before the first
    finger_angles = np.tile(PASSIVE_ANGLES, (n, 4, 1))
    finger_states = np.zeros((n, 4), dtype=np.int32)
    wrist = np.zeros((n, 3))
    bow_position = np.zeros(n)
    bow_string = np.full((n, 2), -1, dtype=np.int32)
    bow_pose = np.zeros((n, 4, 4))
    # Pads in the hand frame (wrist at the origin) with the active curl.
    identity = np.tile([1.0, 0.0, 0.0, 0.0], (1, 1))
    active = np.tile(ACTIVE_ANGLES, (1, 4, 1))
    at_origin = _core.skeleton_transforms(
        np.zeros((1, 3)), identity, active, np.array([THUMB_ANGLES]), hand=hand
    )
    pads = at_origin["skeleton_transforms"][0][TIP_JOINT, :3, 3]
    current_wrist = None
    wrist_of_note = []
    for pitch, string, finger in notes:
        if finger > 0:
            target = violin.stop_point(string, pitch - violin.open_pitch_midi[string]).pad_target
            current_wrist = target - rotation @ pads[finger - 1]
        wrist_of_note.append(current_wrist)
    first = next(w for w in wrist_of_note if w is not None)
    wrist_of_note = [first if w is None else w for w in wrist_of_note]
    for i in range(n):
        k = max(note_of_frame[i], 0)
        pitch, string, finger = notes[k]
        wrist[i] = wrist_of_note[k]
        sounding = note_of_frame[i] >= 0 and time[i] < onset[k] + duration[k]
        if finger > 0 and note_of_frame[i] >= 0:
            finger_angles[i, finger - 1] = ACTIVE_ANGLES
            into = round((time[i] - onset[k]) * fps)
            left = round((onset[k] + duration[k] - time[i]) * fps)
            finger_states[i, finger - 1] = 2 if into < 2 else (4 if left <= 2 else 3)
        share = (time[i] - onset[k]) / duration[k] if note_of_frame[i] >= 0 else 0.0
        share = min(max(share, 0.0), 1.0)
        bow_position[i] = 0.1 + 0.8 * (share if k % 2 == 0 else 1.0 - share)
        if sounding:
            bow_string[i, 0] = string
        bow_pose[i] = _bow_pose(violin, string, bow_position[i])
    orientation = np.tile(quaternion_of(rotation), (n, 1))
    thumb = np.tile(THUMB_ANGLES, (n, 1))
    joints = _core.skeleton_transforms(wrist, orientation, finger_angles, thumb, hand=hand)
    tips = joints["skeleton_transforms"][:, TIP_JOINT][:, :, :3, 3]
    return SimpleNamespace(
        fps=fps,
        time=time,
        wrist_position=wrist,
        wrist_orientation=orientation,
        finger_angles=finger_angles,
        thumb_angles=thumb,
        fingertip_positions=tips,
        finger_states=finger_states,
        bow_pose=bow_pose,
        bow_position=bow_position,
        bow_velocity=np.gradient(bow_position, time) * 0.65,
        bow_string=bow_string,
        notes=SimpleNamespace(
            onset_s=onset,
            duration_s=duration,
            pitch=np.array([p for p, _, _ in notes]),
            string=np.array([s for _, s, _ in notes]),
            finger=np.array([f for _, _, f in notes]),
            position=np.ones(m, dtype=np.int64),
        ),
    )


def _bow_pose(violin: violinhand.Violin, string: int, bow_position: float) -> np.ndarray:
    """Hair across `string` near the bridge, frog on the E side; the stick above the hair."""
    contact = violin.string_point(string, violin.string_length_m - BOW_FROM_BRIDGE_M)
    x = np.array([0.0, -1.0, 0.0])
    z = np.array([0.0, 0.0, 1.0])
    pose = np.eye(4)
    pose[:3, :3] = np.column_stack([x, np.cross(z, x), z])
    pose[:3, 3] = contact - bow_position * 0.65 * x
    return pose
