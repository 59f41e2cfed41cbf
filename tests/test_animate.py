"""violinhand.animate() end to end (score -> fingering -> motion -> Performance [-> USD]) and the
physical checks of the motion on the paper's two pieces and on a real part: the first violin of
Mozart's quartet K. 155, first movement, from music21's corpus (bars 1-16 at every frame rate,
the whole part, 285 s of music, at 60 fps). Every check uses the instrument's and the hand's own
geometry through the bindings, not the motion code."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from music21 import corpus
from scipy.spatial.distance import cdist

import violinhand
from violinhand import _core
from violinhand.api import MODES

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
# A pad's soft tissue yields half a millimetre: the tolerance of every contact check.
CONTACT_TOLERANCE_M = 0.0005
# Half the width of a phalanx's bone: shafts are 7-10 mm wide in adults (proximal phalanges
# 8-10 mm, distal 7-8 mm; radiographic hand anthropometry). Neighbouring fingers may press
# their soft tissue together, never their bones.
PHALANX_BONE_RADIUS_M = 0.0035
# Film's and games' rates, and the low ones a preview or a sweep uses, at which a pull and a
# post-fly (30 and 60 ms) or a whole short note fall between two frames.
FRAME_RATES = (60.0, 30.0, 20.0, 12.0, 10.0)


def mozart_k155(measures: tuple[int, int] | None = None) -> violinhand.Score:
    """The first violin of Mozart K. 155/i, or the bars `measures` (first, last) of it."""
    movement = corpus.parse("mozart/k155/movement1")
    if measures is not None:
        movement = movement.measures(*measures)
    return violinhand.load_score(movement, part="violin i")


# Whole first violin parts: K. 155/i (some 17,000 frames at 60 fps, its shifts up to fifth
# position, double and triple stops, ornaments) and K. 80/i (some 7,000, with runs of 75 ms
# notes that shift on the way).
WHOLE_PARTS = ("mozart/k155/movement1", "mozart/k80/movement1")


@pytest.fixture(scope="module", params=["paper piece 1", "paper piece 2", "mozart k155"])
def piece(request: pytest.FixtureRequest) -> violinhand.Score:
    if request.param == "mozart k155":
        return mozart_k155((1, 16))
    name = {"paper piece 1": "g_major_broken_octaves", "paper piece 2": "g_major_broken_thirds"}
    return violinhand.load_score(EXAMPLES / f"{name[request.param]}.musicxml")


@pytest.fixture(scope="module", params=FRAME_RATES)
def fps(request: pytest.FixtureRequest) -> float:
    return request.param


@pytest.fixture(scope="module", params=MODES)
def performance(
    piece: violinhand.Score, fps: float, request: pytest.FixtureRequest
) -> violinhand.Performance:
    """Each piece in each mode at each frame rate: every physical check below runs on all."""
    return violinhand.animate(piece, fps=fps, mode=request.param, progress=False)


def held_stops(performance: violinhand.Performance) -> np.ndarray:
    """(M, 2, 3) the points where each note's pad may lie: its stop's pad target, or for one
    finger across two strings (a fifth) the point between the two; and where the same finger
    plays that stop again next as part of a fifth, the fifth's point (the finger laid across
    both strings already, a prepared fifth), else the first point again."""
    violin = violinhand.Violin()
    notes = performance.notes
    stops = np.zeros((len(notes), 3))
    for j in range(len(notes)):
        if notes.finger[j] > 0:
            semitones = int(notes.pitch[j]) - violin.open_pitch_midi[int(notes.string[j])]
            stops[j] = violin.stop_point(int(notes.string[j]), semitones).pad_target
    own = stops.copy()
    in_fifth = np.zeros(len(notes), dtype=bool)
    for j in range(len(notes)):
        partners = np.flatnonzero(
            (notes.onset_s == notes.onset_s[j]) & (notes.finger == notes.finger[j])
        )
        if notes.finger[j] > 0 and len(partners) == 2:
            own[j] = stops[partners].mean(axis=0)
            in_fifth[j] = True
    prepared = own.copy()
    for j in np.argsort(-notes.onset_s, kind="stable"):
        later = np.flatnonzero(
            (notes.finger == notes.finger[j]) & (notes.onset_s > notes.onset_s[j])
        )
        if notes.finger[j] <= 0 or in_fifth[j] or len(later) == 0:
            continue
        first_later = later[notes.onset_s[later] == notes.onset_s[later].min()]
        same_stop = first_later[
            (notes.string[first_later] == notes.string[j])
            & (notes.pitch[first_later] == notes.pitch[j])
        ]
        if len(same_stop) == 1:
            prepared[j] = prepared[same_stop[0]]
    return np.stack([own, prepared], axis=1)


def distance_to_held(points: np.ndarray, held: np.ndarray) -> np.ndarray:
    """(N,) distance of each point (N, 3) to the nearer of its note's held points (N, 2, 3)."""
    return np.linalg.norm(points[:, None, :] - held, axis=2).min(axis=1)


def check_pads_on_their_stops(p: violinhand.Performance) -> None:
    """Every sounding pad is on its stop, and each stopped note's pad is there at its onset
    (the first frame at or after it, if that frame falls within the note), but for the notes
    the hand reached late, where it could not be in time (check_late_only_where_impossible)."""
    check_late_only_where_impossible(p)
    held = held_stops(p)
    on_time = ~p.notes.late[np.maximum(p.finger_notes, 0)]
    sound = (p.finger_states == violinhand.FINGER_STATES.index("sound")) & on_time
    frames, fingers = np.nonzero(sound)
    errors = distance_to_held(
        p.fingertip_positions[frames, fingers], held[p.finger_notes[frames, fingers]]
    )
    assert errors.max(initial=0.0) <= CONTACT_TOLERANCE_M
    stopped = np.flatnonzero((p.notes.finger > 0) & ~p.notes.late)
    arrival = np.ceil(p.notes.onset_s[stopped] * p.fps - 1e-9).astype(int)
    # A note that ends by the first frame after its onset falls between two frames (an
    # ornament's 75 ms at 10 fps): no frame can show its finger down, as the next note may
    # need that string free.
    spans_a_frame = p.time[arrival] < p.notes.onset_s[stopped] + p.notes.duration_s[stopped]
    stopped, arrival = stopped[spans_a_frame], arrival[spans_a_frame]
    pads = p.fingertip_positions[arrival, p.notes.finger[stopped] - 1]
    assert distance_to_held(pads, held[stopped]).max(initial=0.0) <= CONTACT_TOLERANCE_M


def check_late_only_where_impossible(p: violinhand.Performance) -> None:
    """A note is late only after a leap that the hand would have to cover at more than half its
    top speed on average from the onset of the note before (a smooth move peaks at 1.5 times
    its mean, and the note before sounds for a while)."""
    hand = violinhand.Hand.adult()
    violin = violinhand.Violin()
    notes = p.notes
    assert p.late_arrivals == int(np.count_nonzero(notes.late))
    for j in np.flatnonzero(notes.late):
        before = np.flatnonzero((notes.onset_s < notes.onset_s[j]) & (notes.finger > 0))
        assert len(before) > 0, f"note {j} is late with no note before it"
        i = before[-1]
        stops = [
            violin.stop_point(
                int(notes.string[k]),
                int(notes.pitch[k]) - violin.open_pitch_midi[int(notes.string[k])],
            ).pad_target
            for k in (i, j)
        ]
        leap_m = abs(stops[1][0] - stops[0][0])
        time_s = notes.onset_s[j] - notes.onset_s[i]
        assert leap_m > 0.5 * hand.wrist_top_speed_mps * time_s, (j, leap_m, time_s)


def check_joints_and_passive_fingertips(p: violinhand.Performance) -> None:
    """Joints stay in their ranges (DIP coupled to PIP); passive fingertips keep off the
    fingerboard and the strings."""
    hand = violinhand.Hand.adult()
    violin = violinhand.Violin()
    angles = np.concatenate([p.finger_angles, p.thumb_angles[:, None]], axis=1)
    for d, digit in enumerate(hand.digits):
        free = angles[:, d, :3]
        assert np.all(free >= np.asarray(digit.lower_limits) - 1e-9), digit.name
        assert np.all(free <= np.asarray(digit.upper_limits) + 1e-9), digit.name
        np.testing.assert_allclose(angles[:, d, 3], digit.flexion3_ratio * angles[:, d, 2])
    kinematics = hand.forward_kinematics(p.wrist_position, p.wrist_orientation, angles)
    pads = np.asarray(kinematics.pad_points)[:, :4]
    normals = np.asarray(kinematics.pad_normals)[:, :4]
    passive = np.isin(
        p.finger_states,
        [violinhand.FINGER_STATES.index(s) for s in ("idle", "pre_fly", "post_fly")],
    )
    radius = np.array([hand.digits[f].pad_radius_m for f in range(4)])
    centres = (pads - radius[None, :, None] * normals)[passive]
    radii = np.broadcast_to(radius, passive.shape)[passive]
    depth = radii - violin.signed_distance(centres)
    for s in range(4):
        nut = violin.string_point(s, 0.0)
        direction = violin.string_direction(s)
        along = (centres - nut) @ direction
        gap = np.linalg.norm(centres - nut - along[:, None] * direction, axis=1)
        depth = np.maximum(depth, radii + 0.5 * violin.string_diameter_m[s] - gap)
    assert depth.max(initial=-np.inf) <= CONTACT_TOLERANCE_M


def finger_bone_samples(
    performance: violinhand.Performance, samples_per_bone: int = 41
) -> np.ndarray:
    """(N, 4, 3 * samples_per_bone, 3) points along each finger's three bones (MCP to PIP,
    PIP to DIP, DIP to the fingertip's centre) in every frame, from the hand's own forward
    kinematics."""
    hand = violinhand.Hand.adult()
    p = performance
    angles = np.concatenate([p.finger_angles, p.thumb_angles[:, None]], axis=1)
    kinematics = hand.forward_kinematics(p.wrist_position, p.wrist_orientation, angles)
    joints = np.asarray(kinematics.joint_world)[..., :3, 3]
    names = hand.joint_names
    t = np.linspace(0.0, 1.0, samples_per_bone)[None, :, None]
    fingers = []
    for f in range(4):
        digit = hand.digits[f]
        mcp, pip, dip = (joints[:, names.index(f"{digit.name}_{j}")] for j in ("mcp", "pip", "dip"))
        centre = (
            np.asarray(kinematics.pad_points)[:, f]
            - digit.pad_radius_m * np.asarray(kinematics.pad_normals)[:, f]
        )
        bones = [
            a[:, None] + (b - a)[:, None] * t for a, b in ((mcp, pip), (pip, dip), (dip, centre))
        ]
        fingers.append(np.concatenate(bones, axis=1))
    return np.stack(fingers, axis=1)


def check_bones_apart(p: violinhand.Performance) -> None:
    """Neighbouring fingers never press bone into bone."""
    # Dense samples along the bones: the closest sampled pair overestimates the bones' true
    # distance by well under 0.1 mm at these spacings (1 mm or less along a bone).
    points = finger_bone_samples(p)
    for f in range(3):
        closest = min(cdist(frame[f], frame[f + 1]).min() for frame in points)
        assert closest >= 2.0 * PHALANX_BONE_RADIUS_M, (f, closest)


def check_wrist_speed(p: violinhand.Performance) -> None:
    """The wrist moves no faster than the hand's top speed."""
    hand = violinhand.Hand.adult()
    speed = np.linalg.norm(np.diff(p.wrist_position, axis=0), axis=1) * p.fps
    assert speed.max(initial=0.0) <= hand.wrist_top_speed_mps


def check_wrist_turn_rate(p: violinhand.Performance) -> None:
    """The wrist turns no faster than its top turn rate."""
    cosine = np.abs(np.sum(p.wrist_orientation[1:] * p.wrist_orientation[:-1], axis=1))
    turn = 2.0 * np.arccos(np.minimum(cosine, 1.0)) * p.fps
    assert turn.max(initial=0.0) <= _core.SynthesisOptions().wrist_top_turn_rate_rad_s


def check_bow(piece: violinhand.Score, p: violinhand.Performance) -> None:
    """The bow reverses exactly at bow changes (between two frames exactly when an odd number
    of them lies between) and stays on its hair."""
    assert p.bow_position.min() >= 0.0 and p.bow_position.max() <= 1.0
    onsets = np.unique(piece.onset_s)
    slur_of = {o: piece.slur[piece.onset_s == o].max() for o in onsets}
    changes = [
        b
        for a, b in zip(onsets[:-1], onsets[1:], strict=True)
        if slur_of[b] < 0 or slur_of[b] != slur_of[a]
    ]
    v = p.bow_velocity
    reversal = v[1:] * v[:-1] < 0.0
    # Bow changes between each two frames: at low frame rates two short notes may fall
    # between two frames, and the bow then runs the same way at both.
    changes_between = np.zeros(len(p) - 1, dtype=int)
    np.add.at(changes_between, np.searchsorted(p.time, changes) - 1, 1)
    odd = changes_between % 2 == 1
    assert not np.any(reversal & ~odd)
    assert np.all(reversal | ~odd | (v[:-1] == 0.0))


def test_every_sounding_pad_is_on_its_stop_and_arrives_at_the_onset(
    performance: violinhand.Performance,
) -> None:
    check_pads_on_their_stops(performance)


def test_joints_stay_in_their_ranges_and_passive_fingertips_off_the_instrument(
    performance: violinhand.Performance,
) -> None:
    check_joints_and_passive_fingertips(performance)


def test_neighbouring_fingers_never_press_bone_into_bone(
    performance: violinhand.Performance,
) -> None:
    check_bones_apart(performance)


def test_the_wrist_keeps_to_its_top_speeds(performance: violinhand.Performance) -> None:
    check_wrist_speed(performance)
    check_wrist_turn_rate(performance)


def test_the_bow_reverses_exactly_at_bow_changes_and_stays_on_its_hair(
    piece: violinhand.Score, performance: violinhand.Performance
) -> None:
    check_bow(piece, performance)


@pytest.fixture(scope="module", params=WHOLE_PARTS)
def whole_part(request: pytest.FixtureRequest) -> violinhand.Score:
    return violinhand.load_score(f"corpus:{request.param}", part="violin i")


@pytest.fixture(scope="module", params=MODES)
def whole_part_performance(
    whole_part: violinhand.Score, request: pytest.FixtureRequest
) -> violinhand.Performance:
    """Each of WHOLE_PARTS in each mode at 60 fps."""
    return violinhand.animate(whole_part, fps=60.0, mode=request.param, progress=False)


def test_the_whole_quartet_part_is_played_physically(
    whole_part: violinhand.Score, whole_part_performance: violinhand.Performance
) -> None:
    p = whole_part_performance
    check_pads_on_their_stops(p)
    check_joints_and_passive_fingertips(p)
    check_bones_apart(p)
    check_wrist_speed(p)
    check_wrist_turn_rate(p)
    check_bow(whole_part, p)


@pytest.mark.parametrize("mode", MODES)
def test_animate_plays_the_papers_piece_and_writes_usd(tmp_path: Path, mode: str) -> None:
    output = tmp_path / "piece1.usda"
    p = violinhand.animate(
        EXAMPLES / "g_major_broken_octaves.musicxml",
        output=output,
        fps=30,
        mode=mode,
        progress=False,
    )
    assert output.is_file()
    assert len(p.notes) == 16
    assert p.fps == 30.0
    assert p.infeasible_frames == 0
    np.testing.assert_allclose(np.diff(p.time), 1.0 / 30.0)
    # The fingering played is the search's: Table 1 of the paper.
    fingering = violinhand.finger(EXAMPLES / "g_major_broken_octaves.musicxml")
    if p.refingered_notes == 0:
        np.testing.assert_array_equal(p.notes.finger, fingering.finger)
        np.testing.assert_array_equal(p.notes.string, fingering.string)


@pytest.mark.parametrize(
    ("arguments", "message"),
    [
        ({"fps": 0}, "fps"),
        ({"fps": -5}, "fps"),
        ({"fps": math.nan}, "fps"),
        ({"fps": 1001}, "fps"),
        ({"fps": "60"}, "fps"),
        ({"tempo": 0}, "tempo"),
        ({"tempo": math.inf}, "tempo"),
        ({"mode": "fast"}, "mode"),
        ({"mode": "optimise"}, "mode"),
        ({"output": "piece.txt"}, "usda"),
    ],
)
def test_bad_arguments_are_value_errors_before_any_work(arguments: dict, message: str) -> None:
    score = violinhand.Score.from_notes([67, 69], [0.0, 1.0], [1.0, 1.0], tempo=72)
    with pytest.raises(ValueError, match=message):
        violinhand.animate(score, progress=False, **arguments)


def test_a_score_can_be_retimed_and_animated_from_notes() -> None:
    score = violinhand.Score.from_notes([67, 69, 71, 72], [0, 1, 2, 3], [1, 1, 1, 1], tempo=60)
    slow = violinhand.animate(score, fps=20, progress=False)
    fast = violinhand.animate(score, fps=20, tempo=120, progress=False)
    np.testing.assert_allclose(slow.notes.onset_s, [0, 1, 2, 3])
    np.testing.assert_allclose(fast.notes.onset_s, [0, 0.5, 1, 1.5])
    assert len(fast) < len(slow)


def test_nn_mode_is_the_default_and_takes_its_wrists_from_the_networks() -> None:
    score = violinhand.Score.from_notes(
        [67, 69, 71, 74, 76, 79], [0, 1, 2, 3, 4, 5], [1, 1, 1, 1, 1, 1], tempo=120
    )
    sources = violinhand.WRIST_SOURCES
    default = violinhand.animate(score, fps=30, progress=False)
    used = {sources[s] for s in default.wrist_source}
    assert "networks" in used and "optimised" not in used
    assert np.all(default.iterations[default.wrist_source == sources.index("networks")] == 0)
    optimised = violinhand.animate(score, fps=30, mode="optimize", progress=False)
    assert {sources[s] for s in optimised.wrist_source} <= {"optimised", "approaching"}
    # The shipped file named, or its networks given, are the default networks.
    named = violinhand.animate(
        score, fps=30, networks=violinhand.training.DEFAULT_WEIGHTS, progress=False
    )
    np.testing.assert_array_equal(named.wrist_position, default.wrist_position)
    default_kind = violinhand.training.DEFAULT_KIND
    other_kind = next(k for k in violinhand.training.NETWORK_KINDS if k != default_kind)
    other = violinhand.animate(
        score, fps=30, networks=violinhand.load_wrist_networks(kind=other_kind), progress=False
    )
    assert not np.array_equal(other.wrist_position, default.wrist_position)
