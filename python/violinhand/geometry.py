"""Meshes of the scene in their own frames: the hand's rounded segments, the violin's parts
(violin frame) and the bow (bow frame). Shared by the USD writer and the previews.

A mesh is (points (P, 3) metres, face vertex counts (F,), face vertex indices), faces wound
counter-clockwise seen from outside (USD's rightHanded orientation).

Bow frame: origin on the hair at the frog, +x along the hair toward the tip, +z from the
hair toward the stick, metres.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from violinhand import _core

__all__ = [
    "Mesh",
    "bow_meshes",
    "hand_segment_meshes",
    "instrument_meshes",
    "string_meshes",
    "transform_points",
]

Mesh = tuple[np.ndarray, np.ndarray, np.ndarray]

# Bow (DESIGN.md): 0.75 m overall, hair 0.65 m. Stick height above the hair at the frog and at
# the head, stick radius at both ends, hair ribbon width (modern bow measurements).
BOW_HAIR_LENGTH_M = 0.65
BOW_STICK_BEHIND_FROG_M = 0.045
BOW_STICK_BEYOND_HAIR_M = 0.055
BOW_STICK_HEIGHT_FROG_M = 0.018
BOW_STICK_HEIGHT_TIP_M = 0.014
BOW_STICK_RADIUS_FROG_M = 0.0043
BOW_STICK_RADIUS_TIP_M = 0.0028
BOW_HAIR_WIDTH_M = 0.010
BOW_HAIR_THICKNESS_M = 0.0006

# Violin body (4/4): 356 mm long from the neck's heel, ribs 31 mm deep, top and back arched
# by about 15 mm; the top plate's rim lies 27 mm below the fingerboard's plane at the bridge
# (the 'neck projection' of a standard set-up).
BODY_LENGTH_M = 0.356
RIB_DEPTH_M = 0.031
TOP_ARCH_M = 0.015
BACK_ARCH_M = 0.014
NECK_PROJECTION_M = 0.027
# Half-widths of the body outline (metres) at distances from the upper end (metres): upper
# bout 168 mm wide, C-bouts 111 mm, lower bout 208 mm.
BODY_OUTLINE = np.array(
    [
        [0.000, 0.000],
        [0.008, 0.046],
        [0.030, 0.074],
        [0.070, 0.084],
        [0.110, 0.074],
        [0.140, 0.058],
        [0.172, 0.0555],
        [0.205, 0.064],
        [0.245, 0.094],
        [0.290, 0.104],
        [0.330, 0.092],
        [0.350, 0.058],
        [0.356, 0.000],
    ]
)
# Bridge: 41 mm wide at the top, 4 mm thick at its feet; the strings rest on its crown.
BRIDGE_WIDTH_M = 0.041
BRIDGE_THICKNESS_M = 0.004
# Head: pegbox 72 mm long and 21 mm wide; the scroll a spiral of 2.4 turns, 42 mm across.
PEGBOX_LENGTH_M = 0.072
PEGBOX_WIDTH_M = 0.021
PEGBOX_DEPTH_M = 0.026
SCROLL_RADIUS_M = 0.021
SCROLL_TURNS = 2.4
PEG_RADIUS_M = 0.004
PEG_LENGTH_M = 0.055

# Mesh resolution: vertices around a rounded segment, rings in each end cap.
SEGMENT_SIDES = 16
SEGMENT_CAP_RINGS = 4


def _ring_mesh(
    rings: np.ndarray, start_pole: np.ndarray | None, end_pole: np.ndarray | None
) -> Mesh:
    """Faces over closed rings (R, S, 3), wound counter-clockwise seen from outside when each
    ring runs counter-clockwise about the direction from ring 0 to ring R-1; optional poles
    close the ends with triangle fans."""
    r, s = rings.shape[:2]
    points = [rings.reshape(-1, 3)]
    j = np.arange(s)
    jn = (j + 1) % s
    quads = []
    for i in range(r - 1):
        quads.append(np.stack([i * s + j, i * s + jn, (i + 1) * s + jn, (i + 1) * s + j], axis=1))
    faces: list[np.ndarray] = [np.concatenate(quads)] if quads else []
    counts = [np.full(len(faces[0]), 4)] if quads else []
    next_index = r * s
    if start_pole is not None:
        points.append(start_pole[None])
        faces.append(np.stack([np.full(s, next_index), jn, j], axis=1))
        counts.append(np.full(s, 3))
        next_index += 1
    if end_pole is not None:
        points.append(end_pole[None])
        last = (r - 1) * s
        faces.append(np.stack([last + j, last + jn, np.full(s, next_index)], axis=1))
        counts.append(np.full(s, 3))
    indices = np.concatenate([f.reshape(-1) for f in faces])
    return np.concatenate(points), np.concatenate(counts), indices


def _perpendicular_frame(axis: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Two unit vectors e1, e2 with e1 x e2 = axis (axis a unit vector)."""
    helper = np.array([0.0, 0.0, 1.0]) if abs(axis[2]) < 0.9 else np.array([1.0, 0.0, 0.0])
    e1 = np.cross(helper, axis)
    e1 /= np.linalg.norm(e1)
    return e1, np.cross(axis, e1)


def _rounded_segment(
    start: np.ndarray,
    end: np.ndarray,
    start_radius: float,
    end_radius: float,
    sides: int = SEGMENT_SIDES,
    cap_rings: int = SEGMENT_CAP_RINGS,
) -> Mesh:
    """The convex hull of two spheres (centres `start`, `end`) as a closed mesh."""
    start, end = np.asarray(start, dtype=np.float64), np.asarray(end, dtype=np.float64)
    length = float(np.linalg.norm(end - start))
    axis = (end - start) / length
    e1, e2 = _perpendicular_frame(axis)
    # The cone touches both spheres where the normal leans by beta toward the thinner end.
    beta = math.asin(max(-1.0, min(1.0, (start_radius - end_radius) / length)))
    # Normal directions along the profile, from the start pole (0) to the end pole (pi).
    start_angles = np.linspace(0.0, 0.5 * math.pi + beta, cap_rings + 1)[1:]
    end_angles = np.linspace(0.5 * math.pi + beta, math.pi, cap_rings + 1)[:-1]
    around = np.linspace(0.0, 2.0 * math.pi, sides, endpoint=False)
    radial = np.cos(around)[:, None] * e1 + np.sin(around)[:, None] * e2  # (S, 3)
    rings = []
    for centre, radius, angles in (
        (start, start_radius, start_angles),
        (end, end_radius, end_angles),
    ):
        for psi in angles:
            rings.append(centre + radius * (-math.cos(psi) * axis + math.sin(psi) * radial))
    return _ring_mesh(np.array(rings), start - start_radius * axis, end + end_radius * axis)


def _box(low: Sequence[float], high: Sequence[float]) -> Mesh:
    (x0, y0, z0), (x1, y1, z1) = low, high
    points = np.array(
        [[x, y, z] for z in (z0, z1) for y in (y0, y1) for x in (x0, x1)], dtype=np.float64
    )
    faces = np.array(
        [[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]]
    )
    return points, np.full(6, 4), faces.reshape(-1)


def _prism(outline: np.ndarray, axis: np.ndarray, depth: float) -> Mesh:
    """A polygon `outline` (K, 3), counter-clockwise about `axis`, extruded by `depth` along
    it (centred), closed with its two faces."""
    offset = 0.5 * depth * axis
    rings = np.array([outline - offset, outline + offset])
    points, counts, indices = _ring_mesh(rings, None, None)
    k = len(outline)
    faces = [indices, np.arange(k)[::-1], k + np.arange(k)]
    return points, np.concatenate([counts, [k, k]]), np.concatenate(faces)


def _body_outline(samples: int = 40) -> np.ndarray:
    """Half of the body's outline, (K, 2): (distance from the upper end, half-width), a
    Catmull-Rom spline through BODY_OUTLINE."""
    p = BODY_OUTLINE
    padded = np.vstack([2 * p[0] - p[1], p, 2 * p[-1] - p[-2]])
    out = []
    for i in range(1, len(padded) - 2):
        p0, p1, p2, p3 = padded[i - 1 : i + 3]
        for t in np.linspace(0.0, 1.0, samples // (len(p) - 1), endpoint=False):
            out.append(
                0.5
                * (
                    2 * p1
                    + (-p0 + p2) * t
                    + (2 * p0 - 5 * p1 + 4 * p2 - p3) * t * t
                    + (-p0 + 3 * p1 - 3 * p2 + p3) * t**3
                )
            )
    out.append(p[-1])
    return np.array(out)


def _body_mesh(violin: _core.Violin) -> Mesh:
    half = _body_outline()
    x0 = violin.neck_length_m
    # Full outline counter-clockwise about +z: down the E side (+y), back up the G side.
    side = np.vstack([half, half[-2:0:-1] * [1.0, -1.0]])
    outline = np.column_stack([x0 + side[:, 0], side[:, 1]])
    rim_top = -NECK_PROJECTION_M
    rim_back = rim_top - RIB_DEPTH_M
    centre = np.array([x0 + 0.55 * BODY_LENGTH_M, 0.0])
    shares = np.linspace(0.0, 1.0, 7)[:-1]
    rings = []
    # Back plate from its centre out, ribs, then top plate from the rim in.
    for share in shares[::-1]:
        xy = centre + (1.0 - share) * (outline - centre) if share > 0 else outline
        z = rim_back - BACK_ARCH_M * (1.0 - (1.0 - share) ** 2)
        rings.append(np.column_stack([xy, np.full(len(xy), z)]))
    for share in shares:
        xy = centre + (1.0 - share) * (outline - centre)
        z = rim_top + TOP_ARCH_M * (1.0 - (1.0 - share) ** 2)
        rings.append(np.column_stack([xy, np.full(len(xy), z)]))
    back_pole = np.array([*centre, rim_back - BACK_ARCH_M])
    top_pole = np.array([*centre, rim_top + TOP_ARCH_M])
    return _ring_mesh(np.array(rings), back_pole, top_pole)


def _neck_mesh(violin: _core.Violin) -> Mesh:
    xs = np.linspace(0.0, violin.neck_length_m, 12)
    angles = np.linspace(0.0, math.pi, 13)
    rings = [[violin.neck_surface_point(x, a) for a in angles] for x in xs]
    grid = np.array(rings)  # (X, A, 3): from the nut to the heel, G edge around to E edge
    rows, cols = grid.shape[:2]
    i, j = np.meshgrid(np.arange(rows - 1), np.arange(cols - 1), indexing="ij")
    base = (i * cols + j).reshape(-1)
    faces = np.stack([base, base + cols, base + cols + 1, base + 1], axis=1)
    return grid.reshape(-1, 3), np.full(len(faces), 4), faces.reshape(-1)


def _fingerboard_mesh(violin: _core.Violin) -> Mesh:
    xs = np.linspace(0.0, violin.fingerboard_length_m, 16)
    across = np.linspace(-0.5, 0.5, 13)
    rings = []
    for x in xs:
        width = violin.fingerboard_width(x)
        underside = violin.neck_surface_point(x, 0.0)[2]
        ys = across * width
        top = [(x, y, violin.fingerboard_surface_height(y)) for y in ys]
        bottom = [(x, y, underside) for y in ys[::-1]]
        # Counter-clockwise about +x: across the top from E to G, then back under from G to E.
        rings.append(np.array(top[::-1] + bottom))
    rings_array = np.array(rings)
    return _ring_mesh(rings_array, rings_array[0].mean(axis=0), rings_array[-1].mean(axis=0))


def _bridge_mesh(violin: _core.Violin) -> Mesh:
    x = violin.string_length_m
    foot = -NECK_PROJECTION_M + 0.9 * TOP_ARCH_M
    crown = [violin.string_point(s, x) for s in range(4)]
    lowest = min(p[2] for p in crown)
    half = 0.5 * BRIDGE_WIDTH_M
    # Outline in the y-z plane, counter-clockwise about +x: feet, E side up, crown, G side down.
    outline = [(x, -0.45 * half, foot), (x, 0.45 * half, foot), (x, half, lowest - 0.004)]
    outline += [
        (x, p[1], p[2] - 0.5 * violin.string_diameter_m[s])
        for s, p in reversed(list(enumerate(crown)))
    ]
    outline += [(x, -half, lowest - 0.004)]
    return _prism(np.array(outline), np.array([1.0, 0.0, 0.0]), BRIDGE_THICKNESS_M)


def _pegbox_mesh() -> Mesh:
    half = 0.5 * PEGBOX_WIDTH_M
    return _box((-PEGBOX_LENGTH_M, -half, -PEGBOX_DEPTH_M), (0.0, half, -0.004))


def _scroll_mesh() -> Mesh:
    """A tube wound as a tightening spiral in the x-z plane, from the pegbox's end up, back
    and round."""
    theta = np.linspace(0.0, SCROLL_TURNS * 2.0 * math.pi, 72)
    radius = SCROLL_RADIUS_M * (1.0 - 0.7 * theta / theta[-1])
    centre = np.array([-PEGBOX_LENGTH_M - SCROLL_RADIUS_M, 0.0, -0.5 * PEGBOX_DEPTH_M])
    line = centre + radius[:, None] * np.column_stack(
        [np.cos(theta), np.zeros_like(theta), np.sin(theta)]
    )
    tangents = np.gradient(line, axis=0)
    tangents /= np.linalg.norm(tangents, axis=1, keepdims=True)
    across = np.array([0.0, 1.0, 0.0])
    around = np.linspace(0.0, 2.0 * math.pi, 12, endpoint=False)
    thickness = 0.45 * radius
    rings = [
        line[k]
        + thickness[k]
        * (
            np.cos(around)[:, None] * across
            + np.sin(around)[:, None] * np.cross(tangents[k], across)
        )
        for k in range(len(line))
    ]
    start = line[0] - thickness[0] * tangents[0]
    end = line[-1] + thickness[-1] * tangents[-1]
    return _ring_mesh(np.array(rings), start, end)


def _peg_meshes() -> list[Mesh]:
    pegs = []
    for k in range(4):
        x = -0.012 - k * (PEGBOX_LENGTH_M - 0.02) / 3.0
        side = 1.0 if k % 2 == 0 else -1.0
        z = -0.5 * PEGBOX_DEPTH_M
        pegs.append(
            _rounded_segment(
                (x, -side * 0.5 * PEGBOX_WIDTH_M, z),
                (x, side * (0.5 * PEGBOX_WIDTH_M + PEG_LENGTH_M - PEGBOX_WIDTH_M), z),
                PEG_RADIUS_M,
                1.6 * PEG_RADIUS_M,
                sides=10,
                cap_rings=2,
            )
        )
    return pegs


def hand_segment_meshes(hand: _core.Hand | None = None) -> list[tuple[str, int, Mesh]]:
    """The hand's body: per bone segment its name, the joint it moves with, and its mesh in
    that joint's frame (see _core.bone_segments)."""
    segments = _core.bone_segments(hand=hand)
    return [
        (name, int(joint), _rounded_segment(start, end, radius[0], radius[1]))
        for name, joint, start, end, radius in zip(
            segments["name"],
            segments["joint"],
            segments["start"],
            segments["end"],
            segments["radius"],
            strict=True,
        )
    ]


def instrument_meshes(violin: _core.Violin) -> dict[str, tuple[Mesh, str]]:
    """The violin's static parts in the violin frame, each with the name of its material."""
    parts = {
        "Body": (_body_mesh(violin), "Wood"),
        "Neck": (_neck_mesh(violin), "Wood"),
        "Fingerboard": (_fingerboard_mesh(violin), "Ebony"),
        "Bridge": (_bridge_mesh(violin), "Wood"),
        "Pegbox": (_pegbox_mesh(), "Wood"),
        "Scroll": (_scroll_mesh(), "Wood"),
    }
    for k, peg in enumerate(_peg_meshes()):
        parts[f"Peg{k + 1}"] = (peg, "Ebony")
    return parts


def string_meshes(violin: _core.Violin) -> list[Mesh]:
    """The four strings, G to E, from the nut to the bridge at their true diameters."""
    return [
        _rounded_segment(
            violin.string_point(s, 0.0),
            violin.string_point(s, violin.string_length_m),
            0.5 * violin.string_diameter_m[s],
            0.5 * violin.string_diameter_m[s],
            sides=8,
            cap_rings=1,
        )
        for s in range(4)
    ]


def bow_meshes() -> dict[str, tuple[Mesh, str]]:
    """Stick, hair, frog and head in the bow frame, each with the name of its material."""
    stick = _rounded_segment(
        (-BOW_STICK_BEHIND_FROG_M, 0.0, BOW_STICK_HEIGHT_FROG_M),
        (BOW_HAIR_LENGTH_M + BOW_STICK_BEYOND_HAIR_M, 0.0, BOW_STICK_HEIGHT_TIP_M),
        BOW_STICK_RADIUS_FROG_M,
        BOW_STICK_RADIUS_TIP_M,
        sides=10,
        cap_rings=2,
    )
    half = 0.5 * BOW_HAIR_WIDTH_M
    hair = _box((0.0, -half, 0.0), (BOW_HAIR_LENGTH_M, half, BOW_HAIR_THICKNESS_M))
    frog = _box((-0.035, -0.008, 0.0), (0.012, 0.008, BOW_STICK_HEIGHT_FROG_M))
    head = _box(
        (BOW_HAIR_LENGTH_M, -0.004, 0.0),
        (BOW_HAIR_LENGTH_M + 0.012, 0.004, BOW_STICK_HEIGHT_TIP_M),
    )
    return {
        "Stick": (stick, "BowStick"),
        "Hair": (hair, "BowHair"),
        "Frog": (frog, "Ebony"),
        "Head": (head, "BowStick"),
    }


def transform_points(points: np.ndarray, transform: np.ndarray) -> np.ndarray:
    """Points (P, 3) through a column-vector transform (4, 4): p' = M p."""
    return points @ transform[:3, :3].T + transform[:3, 3]
