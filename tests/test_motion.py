"""The synthesis driver through the bindings: shapes, types, the Performance class, errors.
(The physical checks run in C++ on the paper's pieces and end to end in test_animate.py.)"""

import numpy as np
import pytest

import violinhand
from violinhand import _core
from violinhand.performance import FINGER_STATES, Performance

# The paper's Table 1 piece 1: (string, semitones, finger, position), even eighths at 72.
PIECE_ONE = [
    (0, 0, 0, 1), (1, 5, 3, 1), (0, 2, 1, 1), (1, 7, 4, 1), (0, 4, 1, 2), (1, 9, 4, 2),
    (0, 5, 1, 3), (1, 10, 4, 3), (1, 0, 0, 3), (2, 5, 3, 1), (1, 2, 1, 1), (2, 7, 4, 1),
    (1, 4, 1, 2), (2, 9, 4, 2), (1, 5, 1, 3), (2, 10, 4, 3),
]  # fmt: skip
EIGHTH_S = 60.0 / 72.0 / 2.0


def synthesize(**overrides: object) -> dict:
    violin = violinhand.Violin()
    m = len(PIECE_ONE)
    string = np.array([row[0] for row in PIECE_ONE])
    arguments = {
        "pitch": np.array([violin.open_pitch_midi[row[0]] + row[1] for row in PIECE_ONE]),
        "onset_s": np.arange(m) * EIGHTH_S,
        "duration_s": np.full(m, EIGHTH_S),
        "velocity": np.full(m, 0.5),
        "chord": np.arange(m),
        "slur": np.full(m, -1),
        "score_string": np.full(m, -1),
        "score_finger": np.full(m, -1),
        "string": string,
        "finger": np.array([row[2] for row in PIECE_ONE]),
        "position": np.array([row[3] for row in PIECE_ONE]),
        "hand_frame": np.full(m, -1),
    }
    arguments.update(overrides)
    return _core.synthesize(**arguments)


@pytest.fixture(scope="module")
def performance() -> Performance:
    options = _core.SynthesisOptions()
    options.fps = 30.0
    return Performance(synthesize(options=options), compute_s=1.0)


def test_every_array_has_its_documented_shape(performance: Performance) -> None:
    n = len(performance)
    assert performance.fps == 30.0
    np.testing.assert_allclose(performance.time, np.arange(n) / 30.0)
    assert performance.time[-1] >= len(PIECE_ONE) * EIGHTH_S
    shapes = {
        "wrist_position": (n, 3), "wrist_orientation": (n, 4), "finger_angles": (n, 4, 4),
        "thumb_angles": (n, 4), "fingertip_positions": (n, 4, 3), "thumb_position": (n, 3),
        "finger_states": (n, 4), "finger_notes": (n, 4), "bow_pose": (n, 4, 4),
        "bow_position": (n,), "bow_velocity": (n,), "bow_string": (n, 2),
        "g_terms": (n, len(_core.G_TERM_NAMES)), "evaluations": (n,), "iterations": (n,),
        "feasible": (n,), "thumb_residual_m": (n,),
    }  # fmt: skip
    for name, shape in shapes.items():
        assert getattr(performance, name).shape == shape, name
        assert not getattr(performance, name).flags.writeable, name
    assert performance.g_term_names == tuple(_core.G_TERM_NAMES)
    np.testing.assert_allclose(np.linalg.norm(performance.wrist_orientation, axis=1), 1.0)
    assert set(np.unique(performance.finger_states)) <= set(range(len(FINGER_STATES)))
    assert performance.finger_states.dtype == np.int32
    assert np.all(performance.bow_pose[:, 3] == [0.0, 0.0, 0.0, 1.0])
    assert np.all(performance.evaluations >= 0) and performance.evaluations.sum() > 0
    assert len(performance.notes) == len(PIECE_ONE)
    np.testing.assert_array_equal(performance.notes.finger, [row[2] for row in PIECE_ONE])


def test_the_fingertips_and_bow_follow_the_arrays_they_come_with(performance: Performance) -> None:
    # Pads from the hand's own forward kinematics of the angles and wrist in the arrays.
    hand = violinhand.Hand.adult()
    step = 7
    angles = np.concatenate(
        [performance.finger_angles[::step], performance.thumb_angles[::step, None]], axis=1
    )
    kinematics = hand.forward_kinematics(
        performance.wrist_position[::step], performance.wrist_orientation[::step], angles
    )
    pads = np.asarray(kinematics.pad_points)[:, :4]
    np.testing.assert_allclose(
        np.asarray(kinematics.pad_points)[:, 4], performance.thumb_position[::step], atol=1e-9
    )
    np.testing.assert_allclose(pads, performance.fingertip_positions[::step], atol=1e-9)
    # The hair runs along the bow frame's +x: position * 0.65 m from the frog at the contact.
    contact = performance.bow_pose[:, :3, 3] + (
        performance.bow_position[:, None] * 0.65 * performance.bow_pose[:, :3, 0]
    )
    violin = violinhand.Violin()
    np.testing.assert_allclose(contact[:, 0], violin.string_length_m - 0.025, atol=1e-12)


def test_the_summary_names_what_happened(performance: Performance) -> None:
    text = performance.summary()
    assert f"{len(PIECE_ONE)} notes" in text
    assert f"{len(performance)} frames" in text
    assert f"{performance.notes.shifts} shifts" in text
    assert performance.notes.shifts == 5
    assert repr(performance).startswith("Performance(")


def test_bad_arrays_are_value_errors_naming_them() -> None:
    with pytest.raises(ValueError, match="string must have shape"):
        synthesize(string=np.zeros(3, dtype=int))
    with pytest.raises(ValueError, match="onset_s must be finite"):
        synthesize(onset_s=np.full(len(PIECE_ONE), np.nan))
    with pytest.raises(ValueError, match="fps"):
        options = _core.SynthesisOptions()
        options.fps = 0.0
        synthesize(options=options)
    with pytest.raises(ValueError, match="note 3"):
        finger = np.array([row[2] for row in PIECE_ONE])
        finger[3] = 7
        synthesize(finger=finger)


def test_progress_is_reported_and_its_errors_propagate() -> None:
    seen: list[tuple[int, int]] = []
    options = _core.SynthesisOptions()
    options.fps = 20.0
    synthesize(options=options, progress=lambda done, total: seen.append((done, total)))
    assert seen and seen[-1][0] == seen[-1][1]

    def fail(done: int, total: int) -> None:
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        synthesize(options=options, progress=fail)
