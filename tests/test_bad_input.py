"""Bad input at every public entry point, Python API, C++ module and console script.

Every array argument of every binding and public function is fed wrong dtypes, NaN and
infinities, wrong shapes; every scalar NaN; every model field NaN; every index one past its
range. Each gets a ValueError (IndexError for an index, FileNotFoundError for a missing file)
whose message names the argument, and never a crash or NaN in an output. Writers check their
output path before they read their input, so nothing is computed for a file that cannot be
written, and nothing is left behind.
"""

from __future__ import annotations

import contextlib
import dataclasses
import os
import re
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import violinhand
from violinhand import _core, cli, files, preview, training, usd
from violinhand.score import Score, render_fingered_svg, write_fingered_musicxml

ROOT = Path(__file__).resolve().parent.parent
OCTAVES = ROOT / "examples" / "g_major_broken_octaves.musicxml"
IDENTITY = np.array([1.0, 0.0, 0.0, 0.0])

# ---------------------------------------------------------------------------------------
# Array arguments


@dataclasses.dataclass(frozen=True)
class ArrayCall:
    """A public callable, valid array arguments for it, and which of them are integers."""

    call: Callable[..., Any]
    arrays: dict[str, np.ndarray]
    ints: tuple[str, ...] = ()
    optional: tuple[str, ...] = ()  # None means "not given"
    unbounded: tuple[str, ...] = ()  # infinities allowed (bounds)
    int32: bool = True  # integers cross into C++ as int (False: numpy int64 in Python)

    def __call__(self, **changes: Any) -> Any:
        return self.call(**{**self.arrays, **changes})


def _set(target: Any, name: str) -> Callable[..., None]:
    return lambda **kwargs: setattr(target(), name, kwargs[name])


def _mlp() -> violinhand.Mlp:
    return violinhand.Mlp([3, 4, 2], ["tanh", "linear"], seed=1)


XY = {"x": np.linspace(-1, 1, 12).reshape(4, 3), "y": np.linspace(0, 1, 8).reshape(4, 2)}
HAND = violinhand.Hand.adult()
PAD = HAND.forward_kinematics(np.zeros(3), IDENTITY, HAND.relaxed_angles()).pad_points

SOLVER = violinhand.FrameSolver()
_STOP = violinhand.Violin().stop_point(2, 4)
TARGETS = {
    "state": np.array([0, 3, 0, 0]),
    "pad_constrained": np.array([False, True, False, False]),
    "target": np.array([np.zeros(3), _STOP.pad_target, np.zeros(3), np.zeros(3)]),
    "string": np.array([-1, 2, -1, -1]),
    "hand_position_x_m": violinhand.Violin().stop_distance(2),
}
REST = SOLVER.rest_pose(TARGETS["hand_position_x_m"])
# A few frames suffice to run the synthesis on valid arguments.
SYNTHESIS_OPTIONS = _core.SynthesisOptions()
SYNTHESIS_OPTIONS.fps = 10.0

ARRAY_CALLS: dict[str, ArrayCall] = {
    "Violin.signed_distance": ArrayCall(
        lambda points: violinhand.Violin().signed_distance(points),
        {"points": np.array([[0.1, 0.0, 0.01], [0.2, 0.01, -0.01]])},
    ),
    "Violin.height_above_string": ArrayCall(
        lambda points: violinhand.Violin().height_above_string(1, points),
        {"points": np.array([[0.1, 0.0, 0.01]])},
    ),
    "PlayingPose.nut_position_m": ArrayCall(
        _set(violinhand.PlayingPose, "nut_position_m"),
        {"nut_position_m": np.array([0.25, 1.45, 0.42])},
    ),
    "Digit.base_position": ArrayCall(
        _set(lambda: violinhand.Hand.adult().digits[0], "base_position"),
        {"base_position": np.array([0.08, -0.02, 0.0])},
    ),
    "Digit.base_orientation": ArrayCall(
        _set(lambda: violinhand.Hand.adult().digits[0], "base_orientation"),
        {"base_orientation": IDENTITY},
    ),
    "Digit.segment_length_m": ArrayCall(
        _set(lambda: violinhand.Hand.adult().digits[0], "segment_length_m"),
        {"segment_length_m": np.array([0.04, 0.022, 0.016])},
    ),
    "Hand.max_spread_rad": ArrayCall(
        _set(violinhand.Hand.adult, "max_spread_rad"), {"max_spread_rad": np.full(3, 0.3)}
    ),
    "Digit.coupled_angles": ArrayCall(
        lambda free_angles: HAND.digits[1].coupled_angles(free_angles),
        {"free_angles": np.array([0.3, 0.0, 0.6])},
    ),
    "Digit.pad_in_base": ArrayCall(
        lambda free_angles: HAND.digits[2].pad_in_base(free_angles),
        {"free_angles": np.array([0.3, 0.0, 0.6])},
    ),
    "Hand.forward_kinematics": ArrayCall(
        HAND.forward_kinematics,
        {
            "wrist_position": np.zeros((2, 3)),
            "wrist_orientation": np.tile(IDENTITY, (2, 1)),
            "angles": np.tile(HAND.relaxed_angles(), (2, 1, 1)),
        },
    ),
    "Hand.solve_ik": ArrayCall(
        lambda **kw: HAND.solve_ik(1, **kw),
        {
            "target": PAD[1] + 0.002,
            "wrist_position": np.zeros(3),
            "wrist_orientation": IDENTITY,
            "start": np.array([0.2, 0.0, 0.4]),
        },
        optional=("start",),
    ),
    "Hand.solve_ik_batch": ArrayCall(
        HAND.solve_ik_batch,
        {
            "digits": np.array([0, 3]),
            "targets": PAD[[0, 3]] + 0.002,
            "wrist_positions": np.zeros((2, 3)),
            "wrist_orientations": np.tile(IDENTITY, (2, 1)),
            "starts": np.zeros((2, 3)),
        },
        ints=("digits",),
        optional=("starts",),
    ),
    "Mlp.forward": ArrayCall(lambda x: _mlp().forward(x), {"x": XY["x"]}),
    "Mlp.fit_scaling": ArrayCall(lambda x, y: _mlp().fit_scaling(x, y), XY),
    "Mlp.cost": ArrayCall(lambda x, y: _mlp().cost(x, y), XY),
    "Mlp.gradient": ArrayCall(lambda x, y: _mlp().gradient(x, y), XY),
    "Mlp.train": ArrayCall(lambda x, y: _mlp().train(x, y, epochs=2), XY),
    "Mlp.parameters": ArrayCall(_set(_mlp, "parameters"), {"parameters": np.zeros(26)}),
    "skeleton_transforms": ArrayCall(
        _core.skeleton_transforms,
        {
            "wrist_position": np.zeros((2, 3)),
            "wrist_orientation": np.tile(IDENTITY, (2, 1)),
            "finger_angles": np.zeros((2, 4, 4)),
            "thumb_angles": np.zeros((2, 4)),
        },
    ),
    "FingeringGraph": ArrayCall(
        _core.FingeringGraph,
        {
            "pitch": np.array([67.0, 69.0, 71.0]),
            "onset_s": np.array([0.0, 0.5, 1.0]),
            "duration_s": np.array([0.5, 0.5, 1.0]),
            "velocity": np.array([0.5, 0.5, 0.5]),
            "chord": np.array([0.0, 1.0, 2.0]),
            "string": np.array([-1.0, -1.0, 2.0]),
            "finger": np.array([-1.0, -1.0, -1.0]),
        },
        ints=("pitch", "chord", "string", "finger"),
    ),
    "minimize_powell": ArrayCall(
        lambda **kw: violinhand.minimize_powell(lambda x: float(x @ x), **kw),
        {
            "x0": np.array([0.3, -0.2]),
            "lower": np.array([-1.0, -np.inf]),
            "upper": np.array([1.0, 1.0]),
            "scale": np.array([1.0, 2.0]),
        },
        optional=("lower", "upper", "scale"),
        unbounded=("lower", "upper"),
    ),
    "WristLikeProblem": ArrayCall(
        lambda previous_state: _core.WristLikeProblem(2, previous_state),
        {"previous_state": _core.WristLikeProblem.rest_state()},
        optional=("previous_state",),
    ),
    "WristLikeProblem.__call__": ArrayCall(
        lambda x: _core.WristLikeProblem()(x), {"x": _core.WristLikeProblem.rest_state()}
    ),
    "FrameSolver.solve": ArrayCall(
        lambda wrist_position, wrist_orientation, angles, **targets: (
            SOLVER.solve(
                {**TARGETS, **targets},
                {
                    "wrist_position": wrist_position,
                    "wrist_orientation": wrist_orientation,
                    "angles": angles,
                },
                1.0 / 60.0,
            ).pad_points
        ),
        {
            **{k: v for k, v in TARGETS.items() if k in ("state", "target", "string")},
            **{k: v for k, v in REST.items()},
        },
        ints=("state", "string"),
    ),
    "WristObjective": ArrayCall(
        lambda parameters: SOLVER.objective(TARGETS, REST, 1.0 / 60.0)(parameters),
        {"parameters": np.zeros(6)},
    ),
    "WristObjective.minimize": ArrayCall(
        lambda start: SOLVER.objective(TARGETS, REST, 1.0 / 60.0).minimize(start),
        {"start": np.zeros(6)},
    ),
    "WristObjective.terms": ArrayCall(
        lambda parameters: SOLVER.objective(TARGETS, REST, 1.0 / 60.0).terms(parameters),
        {"parameters": np.zeros(6)},
    ),
    "synthesize": ArrayCall(
        lambda **kw: _core.synthesize(**kw, options=SYNTHESIS_OPTIONS),
        {
            # G3, A3, B3 on the G string: open, first and second finger in first position.
            "pitch": np.array([55, 57, 59]),
            "onset_s": np.array([0.0, 0.25, 0.5]),
            "duration_s": np.full(3, 0.25),
            "velocity": np.full(3, 0.5),
            "chord": np.arange(3),
            "slur": np.full(3, -1),
            "score_string": np.full(3, -1),
            "score_finger": np.full(3, -1),
            "string": np.zeros(3, dtype=int),
            "finger": np.array([0, 1, 2]),
            "position": np.ones(3, dtype=int),
            "hand_frame": np.full(3, -1),
        },
        ints=(
            "pitch",
            "chord",
            "slur",
            "score_string",
            "score_finger",
            "string",
            "finger",
            "position",
            "hand_frame",
        ),
    ),
    "Score.from_notes": ArrayCall(
        Score.from_notes,
        {
            "pitch": np.array([67, 69, 71]),
            "onset": np.array([0.0, 1.0, 2.0]),
            "duration": np.array([1.0, 1.0, 2.0]),
            "velocity": np.array([0.5, 0.6, 0.7]),
            "slur": np.array([0, 0, -1]),
            "string": np.array([1, -1, -1]),
            "finger": np.array([-1, -1, 1]),
        },
        ints=("pitch", "slur", "string", "finger"),
        optional=("velocity", "slur", "string", "finger"),
        int32=False,
    ),
}


def _arguments(kind: str) -> list[Any]:
    return [
        pytest.param(name, argument, id=f"{name}-{argument}")
        for name, entry in ARRAY_CALLS.items()
        for argument in entry.arrays
        if kind == "all" or (kind == "int") == (argument in entry.ints)
    ]


def _outputs(value: Any) -> Iterator[np.ndarray]:
    """Every float array in a result (arrays, dicts of them, result objects)."""
    if isinstance(value, np.ndarray):
        if value.dtype.kind == "f":
            yield value
    elif isinstance(value, dict):
        for item in value.values():
            yield from _outputs(item)
    elif isinstance(value, (tuple, list)):
        for item in value:
            yield from _outputs(item)
    elif isinstance(value, float):
        yield np.array(value)
    elif type(value).__module__ == "violinhand._core" and not hasattr(value, "__members__"):
        for name in dir(value):
            # A training summary's validation costs are NaN by definition without validation
            # examples (documented); everything else must be a number.
            if not name.startswith("_") and "validation_cost" not in name:
                yield from _outputs(getattr(value, name))


@pytest.mark.parametrize("name", ARRAY_CALLS)
def test_valid_arguments_give_finite_outputs(name: str) -> None:
    for output in _outputs(ARRAY_CALLS[name]()):
        assert np.all(np.isfinite(output))


def _bad_dtypes(valid: np.ndarray) -> dict[str, Any]:
    return {
        "str": np.full(valid.shape, "1"),
        "complex": valid.astype(complex),
        "bool": np.ones(valid.shape, dtype=bool),
        "object": np.full(valid.shape, None, dtype=object),
        "datetime": np.full(valid.shape, np.datetime64("2024-01-01")),
        "ragged": [valid.tolist(), [0]],
        "text": "not an array",
        "none": None,
    }


DTYPE_KINDS = ["str", "complex", "bool", "object", "datetime", "ragged", "text", "none"]


@pytest.mark.parametrize(
    ("name", "argument", "kind"),
    [
        pytest.param(*p.values, kind, id=f"{p.id}-{kind}")
        for p in _arguments("all")
        for kind in DTYPE_KINDS
        # None for an optional argument means "not given".
        if not (kind == "none" and p.values[1] in ARRAY_CALLS[p.values[0]].optional)
    ],
)
def test_wrong_dtypes_are_value_errors_naming_the_argument(
    name: str, argument: str, kind: str
) -> None:
    entry = ARRAY_CALLS[name]
    bad = _bad_dtypes(entry.arrays[argument])[kind]
    with pytest.raises(ValueError, match=re.escape(argument)):
        entry(**{argument: bad})


@pytest.mark.parametrize(
    ("name", "argument", "value"),
    [
        pytest.param(*p.values, value, id=f"{p.id}-{value}")
        for p in _arguments("float")
        for value in (np.nan, np.inf, -np.inf)
        if np.isnan(value) or p.values[1] not in ARRAY_CALLS[p.values[0]].unbounded
    ],
)
def test_non_finite_values_are_value_errors_naming_the_argument(
    name: str, argument: str, value: float
) -> None:
    entry = ARRAY_CALLS[name]
    bad = np.array(entry.arrays[argument], dtype=np.float64)
    bad.flat[-1] = value
    with pytest.raises(ValueError, match=re.escape(argument)):
        entry(**{argument: bad})


@pytest.mark.parametrize(
    ("name", "argument", "value"),
    [
        pytest.param(*p.values, value, id=f"{p.id}-{value:g}")
        for p in _arguments("int")
        for value in (0.5, np.nan, 2.0**40, -(2.0**40))
        # Integers that Python keeps as int64 may exceed an int.
        if abs(value) < 2**31 or ARRAY_CALLS[p.values[0]].int32
    ],
)
def test_integer_arguments_must_be_whole_and_fit(name: str, argument: str, value: float) -> None:
    entry = ARRAY_CALLS[name]
    bad = np.array(entry.arrays[argument], dtype=np.float64)
    bad.flat[0] = value
    with pytest.raises(ValueError, match=re.escape(argument)):
        entry(**{argument: bad})


@pytest.mark.parametrize(("name", "argument"), _arguments("all"))
def test_wrong_shapes_are_value_errors_naming_the_argument(name: str, argument: str) -> None:
    entry = ARRAY_CALLS[name]
    valid = entry.arrays[argument]
    for bad in (np.stack([valid, valid], axis=-1), valid.reshape(-1)[:1].reshape(())):
        with pytest.raises(ValueError, match=re.escape(argument)):
            entry(**{argument: bad})


def test_whole_floats_and_any_integer_width_are_accepted_as_integers() -> None:
    entry = ARRAY_CALLS["Hand.solve_ik_batch"]
    expected = entry().angles
    for digits in (np.array([0.0, 3.0]), np.array([0, 3], dtype=np.uint8), [0, 3]):
        np.testing.assert_array_equal(entry(digits=digits).angles, expected)


# ---------------------------------------------------------------------------------------
# Scalars, model fields, indices

NOT_FINITE = [np.nan, np.inf, -np.inf]


@pytest.mark.parametrize("value", NOT_FINITE)
@pytest.mark.parametrize(
    ("method", "argument"),
    [
        ("stop_distance", "semitones"),
        ("semitones_at", "x_m"),
        ("fingerboard_width", "x_m"),
        ("fingerboard_surface_height", "y_m"),
        ("fingerboard_normal", "y_m"),
    ],
)
def test_violin_scalars_must_be_finite(method: str, argument: str, value: float) -> None:
    with pytest.raises(ValueError, match=argument):
        getattr(violinhand.Violin(), method)(value)


@pytest.mark.parametrize("value", NOT_FINITE)
def test_violin_points_on_strings_and_neck_must_be_finite(value: float) -> None:
    violin = violinhand.Violin()
    with pytest.raises(ValueError, match="x_m"):
        violin.string_point(0, value)
    with pytest.raises(ValueError, match="x_m"):
        violin.neck_surface_point(value, 0.5)
    with pytest.raises(ValueError, match="angle_rad"):
        violin.neck_surface_point(0.05, value)


def test_semitones_at_the_bridge_or_beyond_is_an_error() -> None:
    violin = violinhand.Violin()
    for x in (violin.string_length_m, 1.0):
        with pytest.raises(ValueError, match="x_m must lie before the bridge"):
            violin.semitones_at(x)


VIOLIN_FIELDS = [
    "string_length_m",
    "string_spread_nut_m",
    "string_spread_bridge_m",
    "fingerboard_length_m",
    "fingerboard_width_nut_m",
    "fingerboard_width_end_m",
    "fingerboard_cross_radius_m",
    "fingerboard_edge_thickness_m",
    "neck_length_m",
    "neck_depth_nut_m",
    "neck_depth_heel_m",
    "fingerboard_end_margin_m",
    "string_height_nut_m",
    "string_height_end_m",
    "string_diameter_m",
]


@pytest.mark.parametrize(
    ("field", "value"),
    [
        (field, value)
        for field in VIOLIN_FIELDS
        for value in (np.nan, 0.0, -1.0)
        if not (field == "fingerboard_end_margin_m" and value == 0.0)  # no margin is valid
    ],
)
def test_every_violin_method_checks_the_model_first(field: str, value: float) -> None:
    violin = violinhand.Violin()
    is_list = isinstance(getattr(violin, field), list)
    setattr(violin, field, [value] * 4 if is_list else value)
    calls = [
        lambda: violin.stop_point(0, 3),
        lambda: violin.stop_distance(3),
        lambda: violin.semitones_at(0.1),
        lambda: violin.highest_semitone,
        lambda: violin.placements(69),
        lambda: violin.string_point(1, 0.1),
        lambda: violin.string_direction(1),
        lambda: violin.fingerboard_width(0.1),
        lambda: violin.fingerboard_normal(0.0),
        lambda: violin.signed_distance(np.zeros((1, 3))),
        lambda: violin.height_above_string(0, np.zeros((1, 3))),
        lambda: violin.neck_surface_point(0.05, 1.0),
        lambda: violin.violin_to_world(),
    ]
    for call in calls:
        with pytest.raises(ValueError, match=field):
            call()


@pytest.mark.parametrize("field", ["yaw_rad", "elevation_rad", "roll_rad"])
def test_a_playing_pose_that_is_not_finite_is_refused(field: str) -> None:
    violin = violinhand.Violin()
    pose = violin.pose
    setattr(pose, field, np.nan)
    violin.pose = pose
    with pytest.raises(ValueError, match="pose"):
        violin.violin_to_world()


DIGIT_FIELDS = {
    "pad_radius_m": np.nan,
    "pad_angle_rad": np.nan,
    "flexion3_ratio": np.nan,
    "flexion1_range": (np.nan, 1.0),
    "abduction1_range": (0.2, -0.2),
    "flexion2_range": (0.0, np.inf),
    "segment_length_m": np.array([0.04, 1.0, 0.016]),
}


@pytest.mark.parametrize("field", DIGIT_FIELDS)
def test_every_hand_and_digit_call_checks_the_digit_first(field: str) -> None:
    hand = violinhand.Hand.adult()
    digit = hand.digits[2]
    setattr(digit, field, DIGIT_FIELDS[field])
    name = field.removesuffix("_range")
    calls = [
        lambda: digit.relaxed_angles,
        lambda: digit.lower_limits,
        lambda: digit.coupled_angles(np.zeros(3)),
        lambda: digit.pad_in_base(np.zeros(3)),
        lambda: hand.relaxed_angles(),
        lambda: hand.forward_kinematics(np.zeros(3), IDENTITY, np.zeros((5, 4))),
        lambda: hand.solve_ik(0, np.zeros(3), np.zeros(3), IDENTITY),
        lambda: _core.skeleton_transforms(
            np.zeros((1, 3)), IDENTITY[None], np.zeros((1, 4, 4)), np.zeros((1, 4)), hand=hand
        ),
        lambda: _core.bone_segments(hand),
    ]
    for call in calls:
        with pytest.raises(ValueError, match=f"ring.{name}"):
            call()


@pytest.mark.parametrize("size", [0.0, -1.0, np.nan, np.inf, 1e300])
def test_hand_size_factor_is_bounded(size: float) -> None:
    with pytest.raises(ValueError, match="size_factor"):
        violinhand.Hand.adult(size)


@pytest.mark.parametrize("field", ["fingertip_top_speed_mps", "wrist_top_speed_mps"])
@pytest.mark.parametrize("value", [np.nan, np.inf, 0.0])
def test_hand_speeds_must_be_positive_and_finite(field: str, value: float) -> None:
    hand = violinhand.Hand.adult()
    setattr(hand, field, value)
    with pytest.raises(ValueError, match="top speeds"):
        hand.validate()


@pytest.mark.parametrize("field", ["polish_ftol", "polish_xtol"])
@pytest.mark.parametrize("value", [np.nan, np.inf, 0.0, -1e-3])
def test_nn_mode_polish_tolerances_must_be_positive_and_finite(field: str, value: float) -> None:
    options = violinhand.SynthesisOptions()
    setattr(options.networks, field, value)
    assert getattr(options.networks, field) == value or np.isnan(value)  # reaches the C++ side
    with pytest.raises(ValueError, match="polish_ftol and polish_xtol"):
        options.validate()


@pytest.mark.parametrize(
    "call",
    [
        lambda: violinhand.Violin().stop_point(4, 0),
        lambda: violinhand.Violin().stop_point(0, -1),
        lambda: violinhand.Violin().stop_point(0, 2**31 - 1),
        lambda: violinhand.Violin().string_point(-1, 0.0),
        lambda: violinhand.Violin().string_direction(4),
        lambda: violinhand.Violin().height_above_string(4, np.zeros((1, 3))),
        lambda: HAND.digit(5),
        lambda: HAND.solve_ik(5, np.zeros(3), np.zeros(3), IDENTITY),
        lambda: HAND.solve_ik_batch([0, 9], np.zeros((2, 3)), np.zeros(3), IDENTITY),
    ],
    ids=[
        "stop_point-string",
        "stop_point-below",
        "stop_point-above",
        "string_point",
        "string_direction",
        "height_above_string",
        "digit",
        "solve_ik",
        "solve_ik_batch",
    ],
)
def test_indices_out_of_range_are_index_errors(call: Callable[[], Any]) -> None:
    with pytest.raises(IndexError, match=r"must be|must lie|must be in"):
        call()


@pytest.mark.parametrize("sizes", [[0, 3], [3, -1], [50000, 50000], [2**20, 2**20, 1]], ids=str)
def test_network_topologies_that_cannot_exist_are_refused_before_allocation(
    sizes: list[int],
) -> None:
    with pytest.raises(ValueError, match="layer_sizes|parameters"):
        violinhand.Mlp(sizes, ["linear"] * (len(sizes) - 1))


def test_far_targets_and_wild_angles_still_give_finite_answers() -> None:
    far = HAND.solve_ik(0, np.array([1e3, -1e3, 1e3]), np.zeros(3), IDENTITY)
    assert far.summary.status == violinhand.IkStatus.UNREACHABLE
    assert np.all(np.isfinite(far.angles)) and np.isfinite(far.summary.residual_m)
    wild = HAND.forward_kinematics(np.zeros(3), IDENTITY, np.full((5, 4), 1e6))
    assert np.all(np.isfinite(wild.joint_world))
    distances = violinhand.Violin().signed_distance(np.array([[1e6, -1e6, 1e6], [-5, 0, 0]]))
    assert np.all(np.isfinite(distances))


# ---------------------------------------------------------------------------------------
# Tempo and frame rates


@pytest.mark.parametrize("tempo", [0, -60, np.nan, np.inf, 1e6, "fast", None, True])
def test_tempo_zero_negative_nan_or_absurd(tempo: Any) -> None:
    with pytest.raises(ValueError, match="tempo"):
        Score.from_notes([67], [0], [1], tempo=tempo)
    if tempo is not None:
        with pytest.raises(ValueError, match="tempo"):
            violinhand.load_score(OCTAVES, tempo=tempo)


BAD_FPS = [0, -24, np.nan, np.inf, 1001, 1e9, "60", None, True]


@pytest.mark.parametrize("fps", BAD_FPS, ids=str)
def test_fps_zero_negative_nan_or_absurd(fps: Any, tmp_path: Path) -> None:
    from fk_performance import fk_performance

    performance = fk_performance(fps=30.0)
    performance.fps = fps
    with pytest.raises(ValueError, match="fps"):
        usd.build_stage(performance)
    with pytest.raises(ValueError, match="fps"):
        preview.preview_video(fk_performance(fps=30.0), tmp_path / "clip.mp4", fps=fps)
    assert list(tmp_path.iterdir()) == []
    if isinstance(fps, (int, float)) and not isinstance(fps, bool):  # a C++ double
        with pytest.raises(ValueError, match="frames_per_second"):
            _core.WristLikeProblem(1, None, fps)


@pytest.mark.parametrize("change", ["nan", "decreasing"])
def test_performance_time_must_be_finite_and_increasing(change: str) -> None:
    from fk_performance import fk_performance

    performance = fk_performance(fps=30.0)
    time = performance.time.copy()
    if change == "nan":
        time[3] = np.nan
    else:
        time[3] = time[1]
    performance.time = time
    with pytest.raises(ValueError, match="performance.time"):
        usd.build_stage(performance)


# ---------------------------------------------------------------------------------------
# Files in


def test_network_files_that_are_not_ours_are_value_errors(tmp_path: Path) -> None:
    cases = {
        "garbage.npz": b"not a zip file",
        "truncated.npz": b"PK\x03\x04\x14\x00\x00",
        "empty.npz": b"",
    }
    for name, content in cases.items():
        (tmp_path / name).write_bytes(content)
        with pytest.raises(ValueError, match="is not a violinhand network file"):
            violinhand.load_networks(tmp_path / name)
    np.savez(tmp_path / "pickled.npz", weights=np.array([None, 1], dtype=object))
    np.savez(tmp_path / "version.npz", format_version=np.array("one"))
    for name in ("pickled.npz", "version.npz"):
        with pytest.raises(ValueError, match="is not a violinhand network file"):
            violinhand.load_networks(tmp_path / name)
    with pytest.raises(ValueError, match="is not a violinhand network file"):
        violinhand.load_networks(tmp_path)
    with pytest.raises(FileNotFoundError, match="missing.npz"):
        violinhand.load_networks(tmp_path / "missing.npz")


def test_wrist_networks_of_another_output_convention_are_refused(tmp_path: Path) -> None:
    # The package's weights as an older version wrote them: no attribute saying that the
    # position outputs are measured from the pads.
    networks = violinhand.load_networks(training.DEFAULT_WEIGHTS)
    violinhand.save_networks(tmp_path / "old.npz", networks)
    violinhand.save_networks(tmp_path / "other.npz", networks, {"wrist_position": "absolute"})
    for name, said in (("old.npz", "older version"), ("other.npz", "absolute")):
        for load in (training.load_wrist_networks, training.load_labellers):
            with pytest.raises(ValueError, match=f"{said}.*train them again"):
                load(tmp_path / name)
    with pytest.raises(ValueError, match="older version"):
        violinhand.animate(violinhand.load_score(OCTAVES), networks=tmp_path / "old.npz")
    np.savez(tmp_path / "bad.npz", format_version=np.array(2), **{"attributes/x": np.array([1.0])})
    with pytest.raises(ValueError, match="attribute 'x' is not a str"):
        violinhand.load_networks(tmp_path / "bad.npz")


def test_a_malformed_network_in_a_file_is_named(tmp_path: Path) -> None:
    arrays = {f"paper/{k}": v for k, v in _mlp().to_arrays().items()}
    arrays["paper/layer_sizes"] = np.array(["3", "4", "2"])
    np.savez(tmp_path / "bad.npz", format_version=np.array(1), **arrays)
    with pytest.raises(ValueError, match=r"network 'paper'.*layer_sizes"):
        violinhand.load_networks(tmp_path / "bad.npz")


# ---------------------------------------------------------------------------------------
# Files out: checked before any work, nothing left behind


class Untouchable:
    """An input that fails the test when a writer reads it: the path check must come first."""

    def __getattr__(self, name: str) -> Any:
        raise AssertionError(f"the writer read its input ({name}) before checking the path")

    def __len__(self) -> int:
        raise AssertionError("the writer read its input before checking the path")

    def items(self) -> Any:
        raise AssertionError("the writer read its input before checking the path")


WRITERS: dict[str, tuple[Callable[[Path], Any], str]] = {
    "write_usd": (lambda path: usd.write_usd(Untouchable(), path), ".usda"),
    "save_networks": (lambda path: violinhand.save_networks(path, Untouchable()), ".npz"),
    "write_fingered_musicxml": (
        lambda path: write_fingered_musicxml(Untouchable(), [0], [0], path),
        ".musicxml",
    ),
    "render_fingered_svg": (
        lambda path: render_fingered_svg(Untouchable(), [0], [0], path),
        ".svg",
    ),
    "contact_sheet": (lambda path: preview.contact_sheet(Untouchable(), path), ".png"),
    "fingertip_plot": (lambda path: preview.fingertip_plot(Untouchable(), path), ".png"),
    "preview_video": (lambda path: preview.preview_video(Untouchable(), path), ".mp4"),
}


@pytest.fixture
def unwritable_directory(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Iterator[Path]:
    """A directory the process may not write into. Root may write anywhere, so for root the
    permission check (os.access) is told the truth it would see as any other user."""
    directory = tmp_path / "read-only"
    directory.mkdir()
    directory.chmod(0o555)
    if os.access(directory, os.W_OK):
        real_access = os.access

        def access(path: Any, mode: int, **kwargs: Any) -> bool:
            if Path(path) == directory and mode & os.W_OK:
                return False
            return real_access(path, mode, **kwargs)

        monkeypatch.setattr(files.os, "access", access)
    yield directory
    directory.chmod(0o755)


@pytest.mark.parametrize("writer", WRITERS)
def test_output_paths_are_checked_before_any_work(
    writer: str, tmp_path: Path, unwritable_directory: Path
) -> None:
    write, suffix = WRITERS[writer]
    with pytest.raises(FileNotFoundError, match="does not exist"):
        write(tmp_path / "missing" / f"out{suffix}")
    with pytest.raises(PermissionError, match="not writable"):
        write(unwritable_directory / f"out{suffix}")
    (tmp_path / f"taken{suffix}").mkdir()
    with pytest.raises(IsADirectoryError, match="is a directory"):
        write(tmp_path / f"taken{suffix}")
    with pytest.raises(ValueError, match="must end in one of"):
        write(tmp_path / "out.unknown")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["read-only", f"taken{suffix}"]
    assert list(unwritable_directory.iterdir()) == []


def test_a_failing_write_leaves_neither_file_nor_temporary(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    from fk_performance import fk_performance

    def failing_export(stage: Any, path: str) -> None:
        Path(path).write_text("half a stage")
        raise OSError("disk full")

    monkeypatch.setattr(usd, "_export", failing_export)
    with pytest.raises(OSError, match="disk full"):
        usd.write_usd(fk_performance(fps=30.0), tmp_path / "piece.usda")
    assert list(tmp_path.iterdir()) == []


# ---------------------------------------------------------------------------------------
# The console script


def _cli(capsys: pytest.CaptureFixture[str], argv: list[str]) -> tuple[int, list[str]]:
    status = cli.main(argv)
    return status, capsys.readouterr().err.splitlines()


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["score", "{tmp}/missing.musicxml"], "no such score file"),
        (["score", "{tmp}/garbage.musicxml"], "could not read"),
        (["score", "{tmp}/page.musicxml"], "could not read"),
        (["score", "{tmp}"], "is a directory"),
        (["score", str(OCTAVES), "--tempo", "nan"], "tempo"),
        (["score", str(OCTAVES), "--tempo", "-1"], "tempo"),
        (["score", str(OCTAVES), "--tempo", "inf"], "tempo"),
        (["score", str(OCTAVES), "--part", "7"], "no part 7"),
        (["score", str(OCTAVES), "--top-pitch", "sixty"], "invalid int value"),
        (["render", "{tmp}/missing.usda", "-o", "{tmp}/out.png"], "no stage"),
        (["render", "{tmp}/missing.usda", "-o", "{tmp}/nowhere/out.png"], "does not exist"),
        (["render", "{tmp}/missing.usda", "-o", "{tmp}/out.txt"], "must end in one of"),
        (["render", "{tmp}/s.usda", "-o", "{tmp}/o.png", "--samples", "0"], "samples"),
        (["render", "{tmp}/s.usda", "-o", "{tmp}/o.png", "--resolution", "9x9"], "resolution"),
        (["train", "-o", "{tmp}/w.npz", "--samples", "0"], "samples"),
        (["train", "-o", "{tmp}/w.npz", "--epochs", "-1"], "epochs"),
        (["train", "-o", "{tmp}/w.npz", "--piece-frames", "-1"], "piece_frames"),
        (["train", "-o", "{tmp}/w.npz", "--samples", "many"], "invalid int value"),
        (["train", "-o", "{tmp}/nowhere/w.npz", "--samples", "10"], "does not exist"),
        (["train", "-o", "{tmp}/w.txt", "--samples", "10"], "must end in one of"),
        (["train", "-o", "{tmp}/w.npz", "--loss-curve", "{tmp}/c.jpg"], "must end in one of"),
        (["train", "-o", "{tmp}/w.npz", "--examples", "{tmp}/missing.npz"], "missing.npz"),
        (["train", "-o", "{tmp}/w.npz", "--networks", "big"], "invalid choice"),
        (["frobnicate"], "invalid choice"),
    ],
)
def test_cli_bad_input_is_one_error_line_and_status_2(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, argv: list[str], message: str
) -> None:
    (tmp_path / "garbage.musicxml").write_bytes(bytes(range(256)) * 4)
    (tmp_path / "page.musicxml").write_text("<!DOCTYPE html><html><body>score</body></html>")
    before = sorted(tmp_path.iterdir())
    status, err = _cli(capsys, [a.replace("{tmp}", str(tmp_path)) for a in argv])
    assert status == cli.EXIT_BAD_INPUT
    assert len(err) == 1, err
    assert err[0].startswith("violinhand: error: ")
    assert message in err[0]
    assert sorted(tmp_path.iterdir()) == before


def test_cli_internal_failure_is_one_line_and_status_1(
    capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    def broken(*args: Any, **kwargs: Any) -> None:
        raise RuntimeError("the core\nfell over")

    monkeypatch.setattr(cli, "load_score", broken)
    status, err = _cli(capsys, ["score", str(OCTAVES)])
    assert status == cli.EXIT_INTERNAL_ERROR
    assert err == ["violinhand: internal error: RuntimeError: the core fell over"]


def test_cli_bad_input_prints_no_traceback_from_the_console_script(tmp_path: Path) -> None:
    (tmp_path / "garbage.mxl").write_bytes(b"PK\x03\x04 truncated")
    result = subprocess.run(
        [sys.executable, "-m", "violinhand.cli", "score", str(tmp_path / "garbage.mxl")],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert result.returncode == cli.EXIT_BAD_INPUT
    lines = result.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("violinhand: error: could not read"), lines


@pytest.mark.parametrize(
    ("onset_s", "duration_s", "message"),
    [
        ([0.0, -0.5, 1.0], [0.5, 0.5, 0.5], "note 1: onset must be >= 0"),
        ([0.0, 0.5, 1.0], [0.5, 0.0, 0.5], "note 1: onset must be >= 0, duration > 0"),
        ([0.0, 0.5, 1e12], [0.5, 0.5, 0.5], "note 2: .* must end within 86400"),
        ([0.0, 0.5, 86400.0], [0.5, 0.5, 1e-3], "note 2: .* must end within 86400"),
        ([0.0, 1.0, 0.5], [0.5, 0.5, 0.5], "note 2: onsets must not decrease"),
    ],
)
def test_synthesis_refuses_notes_outside_a_day_or_out_of_order(
    onset_s: list[float], duration_s: list[float], message: str
) -> None:
    with pytest.raises(ValueError, match=message):
        ARRAY_CALLS["synthesize"](onset_s=np.array(onset_s), duration_s=np.array(duration_s))


# ---------------------------------------------------------------------------------------
# The scores users have, through finger(), animate() and the console script


def _notes_replaced(text: str) -> str:
    return re.sub(r"<pitch>.*?</pitch>", "<rest />", text, flags=re.DOTALL)


def _first_note_an_octave_low(text: str) -> str:
    return text.replace("<octave>3</octave>", "<octave>2</octave>", 1)


def _first_three_notes_a_chord(text: str) -> str:
    # G3 G4 A3 (G3 and A3 both need the G string), a dotted quarter so that the measure
    # keeps its length.
    notes = text.split("<note>")
    for k in (1, 2, 3):
        notes[k] = notes[k].replace("<duration>5040</duration>", "<duration>15120</duration>")
        notes[k] = notes[k].replace("<type>eighth</type>", "<type>quarter</type><dot />")
    return (
        "<note>".join(notes[:2])
        + "".join("<note><chord />" + n for n in notes[2:4])
        + ("<note>" + "<note>".join(notes[4:]))
    )


def _truncated_mxl(path: Path) -> None:
    import io
    import zipfile

    container = (
        '<?xml version="1.0" encoding="UTF-8"?><container><rootfiles>'
        '<rootfile full-path="score.musicxml"/></rootfiles></container>'
    )
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w", zipfile.ZIP_DEFLATED) as archive:
        archive.writestr("META-INF/container.xml", container)
        archive.writestr("score.musicxml", OCTAVES.read_text())
    whole = buffer.getvalue()
    path.write_bytes(whole[: len(whole) // 2])


@dataclasses.dataclass(frozen=True)
class BadScore:
    """A score file as users have them, and the answer every entry point must give."""

    name: str
    write: Callable[[Path], None]  # writes the file at the path
    error: type[Exception]
    message: str  # a regular expression the error's text matches
    options: dict[str, Any] = dataclasses.field(default_factory=dict)  # of load_score/animate
    argv: tuple[str, ...] = ()  # the same options on the command line


def _text(transform: Callable[[str], str]) -> Callable[[Path], None]:
    return lambda path: path.write_text(transform(OCTAVES.read_text()))


BAD_SCORES = [
    BadScore("missing.musicxml", lambda path: None, FileNotFoundError, "missing.musicxml"),
    BadScore(
        "garbage.musicxml",
        lambda path: path.write_bytes(bytes(range(256)) * 4),
        ValueError,
        "could not read .*garbage.musicxml: .*not well-formed",
    ),
    BadScore("cut.mxl", _truncated_mxl, ValueError, "could not read .*cut.mxl: "),
    BadScore(
        "page.musicxml",
        lambda path: path.write_text("<!DOCTYPE html><html><body><p>score</p></body></html>"),
        ValueError,
        "could not read .*page.musicxml: .*html",
    ),
    BadScore("rests.musicxml", _text(_notes_replaced), ValueError, "has no notes"),
    BadScore(
        "low.musicxml",
        _text(_first_note_an_octave_low),
        ValueError,
        r"measure 1, beat 1: G2 \(MIDI 43\) is below G3",
    ),
    BadScore(
        "chord.musicxml",
        _text(_first_three_notes_a_chord),
        ValueError,
        r"measure 1, beat 1: the chord G3 A3 G4 cannot be stopped: G3 and A3",
    ),
    BadScore(
        "parts.musicxml",
        lambda path: path.write_bytes(OCTAVES.read_bytes()),
        ValueError,
        r"no part named 'Viola' .*; the parts are: 0 'Violin'",
        {"part": "Viola"},
        ("--part", "Viola"),
    ),
    *(
        BadScore(
            f"tempo-{tempo}.musicxml",
            lambda path: path.write_bytes(OCTAVES.read_bytes()),
            ValueError,
            "tempo",
            {"tempo": float(tempo)},
            ("--tempo", tempo),
        )
        for tempo in ("0", "-60", "nan", "inf", "1e6")
    ),
]


@pytest.fixture
def bad_score(request: pytest.FixtureRequest, tmp_path: Path) -> Iterator[tuple[BadScore, Path]]:
    """The case's file written into a directory of its own; afterwards the directory holds
    nothing else: no output, no temporary."""
    case: BadScore = request.param
    path = tmp_path / case.name
    case.write(path)
    before = sorted(tmp_path.iterdir())
    yield case, path
    assert sorted(tmp_path.iterdir()) == before


def _cases(with_options: bool = True) -> list[Any]:
    return [
        pytest.param(case, id=case.name) for case in BAD_SCORES if with_options or not case.options
    ]


@pytest.mark.parametrize("bad_score", _cases(with_options=False), indirect=True)
def test_finger_answers_bad_scores_naming_what_is_wrong(bad_score: tuple[BadScore, Path]) -> None:
    case, path = bad_score
    with pytest.raises(case.error, match=case.message):
        violinhand.finger(path)


@pytest.mark.parametrize("bad_score", _cases(), indirect=True)
def test_animate_answers_bad_scores_before_writing_anything(
    bad_score: tuple[BadScore, Path],
) -> None:
    case, path = bad_score
    with pytest.raises(case.error, match=case.message):
        violinhand.animate(
            path, output=path.with_name("out.usda"), fps=10, progress=False, **case.options
        )


# Each command that reads a score, with an output it would write into the case's directory.
SCORE_COMMANDS = {
    "finger": ("-o", "out.musicxml"),
    "animate": ("-o", "out.usda", "--fps", "10", "--quiet"),
}


@pytest.mark.parametrize("command", SCORE_COMMANDS)
@pytest.mark.parametrize("bad_score", _cases(), indirect=True)
def test_the_commands_answer_bad_scores_in_one_line(
    bad_score: tuple[BadScore, Path], command: str, capsys: pytest.CaptureFixture[str]
) -> None:
    case, path = bad_score
    flag, output, *rest = SCORE_COMMANDS[command]
    argv = [command, str(path), flag, str(path.with_name(output)), *rest, *case.argv]
    status, err = _cli(capsys, argv)
    assert status == cli.EXIT_BAD_INPUT
    assert len(err) == 1 and err[0].startswith("violinhand: error: "), err
    assert re.search(case.message, err[0]), err[0]


def test_out_of_range_notes_are_moved_by_octaves_only_when_asked(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    low = tmp_path / "low.musicxml"
    _text(_first_note_an_octave_low)(low)
    out = tmp_path / "fingered.musicxml"
    status, _ = _cli(capsys, ["finger", str(low), "--transpose-out-of-range", "-o", str(out)])
    assert status == cli.EXIT_OK
    moved = violinhand.load_score(low, transpose_out_of_range=True)
    assert moved.pitch[0] == 55  # G2 up an octave: the open G
    np.testing.assert_array_equal(moved.pitch[1:], violinhand.load_score(OCTAVES).pitch[1:])
    assert violinhand.load_score(out).pitch[0] == 55
    assert violinhand.animate(moved, fps=10, progress=False).notes.pitch[0] == 55


@pytest.mark.parametrize("fps", BAD_FPS, ids=str)
def test_animate_refuses_a_bad_frame_rate_before_reading_the_score(fps: Any) -> None:
    with pytest.raises(ValueError, match="fps"):
        violinhand.animate(Untouchable(), fps=fps, progress=False)


def test_animate_checks_its_output_before_reading_the_score(
    tmp_path: Path, unwritable_directory: Path
) -> None:
    with pytest.raises(FileNotFoundError, match="does not exist"):
        violinhand.animate(Untouchable(), output=tmp_path / "missing" / "out.usda")
    with pytest.raises(PermissionError, match="not writable"):
        violinhand.animate(Untouchable(), output=unwritable_directory / "out.usda")
    with pytest.raises(ValueError, match="must end in one of"):
        violinhand.animate(Untouchable(), output=tmp_path / "out.txt")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["read-only"]


# ---------------------------------------------------------------------------------------
# Ctrl-C


# Scales up and down the G string, 16 s at 60 fps: about a thousand frames.
SHORT_PIECE = Score.from_notes(
    [55, 57, 59, 60, 62, 60, 59, 57] * 8, np.arange(64) * 0.5, np.full(64, 0.5), tempo=120
)
# For the tests that interrupt from outside: long enough (128 s of music, seconds of CPU in the
# optimisation mode) that the signal lands while the synthesis runs even on a loaded machine.
LONG_PIECE = Score.from_notes(
    [55, 57, 59, 60, 62, 60, 59, 57] * 32, np.arange(256) * 0.5, np.full(256, 0.5), tempo=120
)


def test_an_interrupt_from_the_progress_report_stops_animate_and_leaves_no_file(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    from violinhand import api

    reports = []

    @contextlib.contextmanager
    def interrupting(enabled: bool) -> Iterator[Callable[[int, int], None]]:
        def report(done: int, total: int) -> None:
            reports.append(done)
            raise KeyboardInterrupt

        yield report

    monkeypatch.setattr(api, "_progress_bar", interrupting)
    with pytest.raises(KeyboardInterrupt):
        violinhand.animate(SHORT_PIECE, output=tmp_path / "piece.usda", fps=60)
    assert reports == [32]  # the first report: the synthesis stopped there
    assert list(tmp_path.iterdir()) == []


@contextlib.contextmanager
def python_ctrl_c_handler() -> Iterator[None]:
    """Python's own Ctrl-C handler, also where the suite was started with SIGINT ignored (a
    shell's background job), which a child process would inherit; a handler, unlike an
    ignored signal, becomes the default in a child, which Python turns into KeyboardInterrupt."""
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)


def test_ctrl_c_stops_the_synthesis_within_a_few_frames(monkeypatch: pytest.MonkeyPatch) -> None:
    # SIGINT while the synthesis runs without the GIL. The progress report is a builtin
    # (dict.__setitem__) that runs no Python code, so Python itself never looks at the
    # signal during the call: only the synthesis' own check can stop it before the end.
    from violinhand import api

    reports: dict[int, int] = {}

    @contextlib.contextmanager
    def builtin_report(enabled: bool) -> Iterator[Callable[[int, int], None]]:
        yield reports.__setitem__

    def interrupt_once_under_way() -> None:
        while not reports:
            time.sleep(0.001)
        os.kill(os.getpid(), signal.SIGINT)

    monkeypatch.setattr(api, "_progress_bar", builtin_report)
    with python_ctrl_c_handler():
        thread = threading.Thread(target=interrupt_once_under_way)
        thread.start()
        try:
            with pytest.raises(KeyboardInterrupt):
                violinhand.animate(LONG_PIECE, fps=60, mode="optimize")
        finally:
            thread.join()
    frames = next(iter(reports.values()))
    assert max(reports) < frames


def test_ctrl_c_stops_the_animate_command_with_status_130_and_no_file(tmp_path: Path) -> None:
    score = tmp_path / "scales.musicxml"
    violinhand.finger(LONG_PIECE).write_musicxml(score)
    output = tmp_path / "scales.usda"
    script = Path(sys.executable).with_name("violinhand")
    command = [str(script), "animate", str(score), "-o", str(output), "--mode", "optimize"]
    with python_ctrl_c_handler():
        process = subprocess.Popen(command, stderr=subprocess.PIPE, stdout=subprocess.PIPE)
    assert process.stderr is not None
    # The progress bar with its total: the synthesis is under way.
    seen = b""
    while b"%|" not in seen:
        chunk = process.stderr.read1(256)
        assert chunk, f"the command ended before reporting progress: {seen!r}"
        seen += chunk
    process.send_signal(signal.SIGINT)
    _, rest = process.communicate(timeout=120)
    assert process.returncode == cli.EXIT_INTERRUPTED
    assert (seen + rest).decode().rstrip().endswith("violinhand: interrupted")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["scales.musicxml"]


# ---------------------------------------------------------------------------------------
# The wrist networks' bindings

NETWORKS = violinhand.load_wrist_networks()
ONE_STOP = np.tile(_STOP.pad_target, (1, 4, 1))
INDEX_DOWN = np.array([[True, False, False, False]])
EXAMPLE_ARRAYS = {
    "targets": ONE_STOP,
    "constrained": INDEX_DOWN,
    "string": np.full((1, 4), 2),
    "state": np.array([[3, 0, 0, 0]]),
    "hand_position_x_m": np.array([_STOP.x_m]),
    "wrist": np.zeros((1, 6)),
    "g": np.zeros(1),
}
NETWORK_CALLS: dict[str, Callable[..., Any]] = {
    "WristNetworks.predict": lambda targets=ONE_STOP, constrained=INDEX_DOWN: NETWORKS.predict(
        targets, constrained
    ),
    "WristExampleSet.from_arrays": lambda **changes: _core.WristExampleSet.from_arrays(
        {**EXAMPLE_ARRAYS, **changes}
    ),
    "solve_training_frames": lambda **changes: _core.solve_training_frames(
        {**EXAMPLE_ARRAYS, **changes}, [0], HAND, violinhand.Violin(), _core.WristExampleOptions()
    ),
    "example_frames": lambda **changes: _core.example_frames(
        {**EXAMPLE_ARRAYS, **changes}, violinhand.Violin()
    ),
}
BAD_FLAGS = {
    "text": "down",
    "strings": np.full((1, 4), "1"),
    "two": np.full((1, 4), 2),
    "half": np.full((1, 4), 0.5),
    "nan": np.full((1, 4), np.nan),
    "none": None,
}


@pytest.mark.parametrize("name", NETWORK_CALLS)
def test_network_calls_with_valid_arguments_give_finite_outputs(name: str) -> None:
    result = NETWORK_CALLS[name]()
    if isinstance(result, np.ndarray):
        assert np.all(np.isfinite(result))


@pytest.mark.parametrize("name", NETWORK_CALLS)
@pytest.mark.parametrize("bad", BAD_FLAGS)
def test_constrained_flags_must_be_booleans(name: str, bad: str) -> None:
    with pytest.raises(ValueError, match="constrained"):
        NETWORK_CALLS[name](constrained=BAD_FLAGS[bad])
    with pytest.raises(ValueError, match="constrained"):
        flags = BAD_FLAGS[bad]
        _core.wrist_network_member(flags[0] if isinstance(flags, np.ndarray) else flags)


@pytest.mark.parametrize("name", NETWORK_CALLS)
@pytest.mark.parametrize("kind", ["str", "complex", "bool", "object", "ragged", "text"])
def test_network_targets_of_a_wrong_dtype_are_refused_by_name(name: str, kind: str) -> None:
    with pytest.raises(ValueError, match="targets"):
        NETWORK_CALLS[name](targets=_bad_dtypes(ONE_STOP)[kind])


# One fingered note as the network comparison reads it: the middle finger's C#5 on A.
ONE_NOTE = {
    "onset_s": np.array([0.0]),
    "duration_s": np.array([0.5]),
    "pitch": np.array([73]),
    "string": np.array([2]),
    "finger": np.array([2]),
    "position": np.array([1]),
    "hand_frame": np.array([-1]),
}


def test_training_frames_need_one_seed_index_each_and_a_frame_rate() -> None:
    options = _core.WristExampleOptions()
    for seeds in ([], [0, 1], [-1], [[0]]):
        with pytest.raises(ValueError, match="seed_indices"):
            _core.solve_training_frames(EXAMPLE_ARRAYS, seeds, HAND, violinhand.Violin(), options)
    notes = ONE_NOTE
    for fps in (0.0, -60.0, np.nan):
        with pytest.raises(ValueError, match="fps"):
            _core.constrained_frame_targets(notes, 10, fps, HAND, violinhand.Violin())
    with pytest.raises(ValueError, match="frame_count"):
        _core.constrained_frame_targets(notes, -1, 60.0, HAND, violinhand.Violin())
    frames = _core.constrained_frame_targets(notes, 30, 60.0, HAND, violinhand.Violin())
    assert len(frames["frame"]) >= 1 and frames["targets"].shape == (len(frames["frame"]), 4, 3)


@pytest.mark.parametrize(
    ("key", "value"),
    [
        ("string", np.full((1, 4), 2.5)),
        ("state", np.full((1, 4), "sound")),
        ("state", np.full((1, 4), 9)),
        ("hand_position_x_m", np.array([np.inf])),
        ("wrist", np.zeros((1, 5))),
        ("g", np.array(["low"])),
    ],
)
def test_example_arrays_are_checked_by_key(key: str, value: Any) -> None:
    with pytest.raises(ValueError, match=key):
        _core.WristExampleSet.from_arrays({**EXAMPLE_ARRAYS, key: value})
    missing = {k: v for k, v in EXAMPLE_ARRAYS.items() if k != key}
    with pytest.raises(ValueError, match=key):
        _core.WristExampleSet.from_arrays(missing)


@pytest.mark.parametrize(
    ("argument", "value"),
    [
        ("wrist_position", np.full((1, 3), np.nan)),
        ("wrist_orientation", np.full((1, 4), "1")),
        ("finger_angles", np.zeros((1, 4, 3))),
        ("thumb_angles", [[0.0, 0.1], [0.2]]),
    ],
)
def test_network_comparison_poses_are_checked_by_name(argument: str, value: Any) -> None:
    notes = ONE_NOTE
    poses = {
        "wrist_position": np.zeros((1, 3)),
        "wrist_orientation": np.tile(IDENTITY, (1, 1)),
        "finger_angles": np.zeros((1, 4, 4)),
        "thumb_angles": np.zeros((1, 4)),
    }
    with pytest.raises(ValueError, match=argument):
        _core.compare_network_wrists(
            NETWORKS,
            notes,
            **{**poses, argument: value},
            fps=60.0,
            hand=HAND,
            violin=violinhand.Violin(),
            training=_core.WristExampleOptions(),
        )
    with pytest.raises(ValueError, match="pitch"):
        _core.compare_network_wrists(
            NETWORKS,
            {**notes, "pitch": np.array([73.5])},
            **poses,
            fps=60.0,
            hand=HAND,
            violin=violinhand.Violin(),
            training=_core.WristExampleOptions(),
        )
