"""Hand forward kinematics and finger IK through the bindings: shapes, dtypes, errors, and the
IK against scipy.optimize.least_squares with bounds on the same forward kinematics."""

import numpy as np
import pytest
from scipy.optimize import least_squares

import violinhand

WRIST_POSITION = np.array([0.06, -0.08, 0.03])
WRIST_ORIENTATION = np.array([0.8, 0.1, 0.2, 0.55]) / np.linalg.norm([0.8, 0.1, 0.2, 0.55])


@pytest.fixture(scope="module")
def hand() -> violinhand.Hand:
    return violinhand.Hand.adult()


def random_angles(hand: violinhand.Hand, rng: np.random.Generator) -> np.ndarray:
    """(5, 4) angles with every free angle uniform inside its limits."""
    out = np.empty((5, 4))
    for d, digit in enumerate(hand.digits):
        out[d] = digit.coupled_angles(rng.uniform(digit.lower_limits, digit.upper_limits))
    return out


def pad_of(hand: violinhand.Hand, digit: int, free_angles: np.ndarray) -> np.ndarray:
    """The pad point of one digit by the bindings' forward kinematics, the others relaxed."""
    angles = hand.relaxed_angles()
    angles[digit] = hand.digits[digit].coupled_angles(free_angles)
    return hand.forward_kinematics(WRIST_POSITION, WRIST_ORIENTATION, angles).pad_points[digit]


def test_model_fields_are_live_and_validated() -> None:
    hand = violinhand.Hand.adult(size=0.9)
    index = hand.digits[0]
    assert index.name == "index"
    np.testing.assert_allclose(index.segment_length_m, 0.9 * np.array([0.0398, 0.0224, 0.0158]))
    index.segment_length_m = np.array([0.04, 0.025, 0.016])
    np.testing.assert_array_equal(hand.digit(0).segment_length_m, [0.04, 0.025, 0.016])
    hand.digits[3].abduction1_range = (-0.6, 0.6)
    assert hand.digits[3].abduction1_range == (-0.6, 0.6)
    hand.validate()
    hand.digits[2].flexion2_range = (1.0, 0.5)
    with pytest.raises(ValueError, match="ring.flexion2"):
        hand.validate()
    with pytest.raises(IndexError, match="digit"):
        hand.digit(5)
    with pytest.raises(ValueError, match=r"segment_length_m must have shape \(3,\)"):
        index.segment_length_m = np.zeros(2)
    assert violinhand.Hand.adult().digits[0].segment_length_m[0] == pytest.approx(0.0398)


def test_joint_names_and_parents(hand: violinhand.Hand) -> None:
    names = hand.joint_names
    parents = hand.joint_parents
    assert len(names) == 21 and names[0] == "wrist" and names[4] == "index_tip"
    assert parents.shape == (21,) and parents[0] == -1
    assert all(0 <= parents[j] < j for j in range(1, 21))


def test_forward_kinematics_shapes_and_dtypes(hand: violinhand.Hand) -> None:
    one = hand.forward_kinematics(WRIST_POSITION, WRIST_ORIENTATION, hand.relaxed_angles())
    assert one.joint_world.shape == (21, 4, 4)
    assert one.pad_points.shape == (5, 3)
    assert one.pad_normals.shape == (5, 3)
    for array in (one.joint_world, one.pad_points, one.pad_normals):
        assert array.dtype == np.float64
    n = 7
    many = hand.forward_kinematics(
        np.tile(WRIST_POSITION, (n, 1)),
        np.tile(WRIST_ORIENTATION, (n, 1)),
        np.tile(hand.relaxed_angles(), (n, 1, 1)),
    )
    assert many.joint_world.shape == (n, 21, 4, 4)
    assert many.pad_points.shape == (n, 5, 3)
    assert many.pad_normals.shape == (n, 5, 3)
    # A single wrist applies to every pose.
    broadcast = hand.forward_kinematics(
        WRIST_POSITION, WRIST_ORIENTATION, np.tile(hand.relaxed_angles(), (n, 1, 1))
    )
    np.testing.assert_array_equal(broadcast.pad_points, many.pad_points)


def test_forward_kinematics_batch_equals_single_poses(hand: violinhand.Hand) -> None:
    rng = np.random.default_rng(1)
    n = 20
    positions = rng.normal(0.0, 0.1, (n, 3))
    orientations = rng.normal(size=(n, 4))
    orientations /= np.linalg.norm(orientations, axis=1, keepdims=True)
    angles = np.stack([random_angles(hand, rng) for _ in range(n)])
    many = hand.forward_kinematics(positions, orientations, angles)
    for i in range(n):
        one = hand.forward_kinematics(positions[i], orientations[i], angles[i])
        np.testing.assert_array_equal(many.joint_world[i], one.joint_world)
        np.testing.assert_array_equal(many.pad_points[i], one.pad_points)
        np.testing.assert_array_equal(many.pad_normals[i], one.pad_normals)
    # Rigid joint frames; each tip joint sits on its pad point.
    r = many.joint_world[..., :3, :3]
    np.testing.assert_allclose(
        r @ np.swapaxes(r, -1, -2), np.broadcast_to(np.eye(3), r.shape), atol=1e-12
    )
    np.testing.assert_allclose(
        many.joint_world[:, [4, 8, 12, 16, 20]][..., :3, 3], many.pad_points, atol=1e-15
    )
    np.testing.assert_allclose(np.linalg.norm(many.pad_normals, axis=-1), 1.0, atol=1e-12)


@pytest.mark.parametrize(
    ("arguments", "message"),
    [
        (
            (np.zeros(2), WRIST_ORIENTATION, np.zeros((5, 4))),
            r"wrist_position must have shape \(3,\) or \(N, 3\), got \(2,\)",
        ),
        (
            (WRIST_POSITION, np.zeros(3), np.zeros((5, 4))),
            r"wrist_orientation must have shape \(4,\) or \(N, 4\), got \(3,\)",
        ),
        (
            (WRIST_POSITION, WRIST_ORIENTATION, np.zeros((4, 4))),
            r"angles must have shape \(5, 4\) or \(N, 5, 4\), got \(4, 4\)",
        ),
        (
            (np.zeros((3, 3)), WRIST_ORIENTATION, np.zeros((2, 5, 4))),
            r"angles .*N = 2.*wrist_position .*N = 3|wrist_position .*N = 3.*angles .*N = 2",
        ),
        (
            (WRIST_POSITION, 2.0 * WRIST_ORIENTATION, np.zeros((5, 4))),
            r"wrist_orientation must hold unit quaternions",
        ),
        (
            (np.array([np.nan, 0.0, 0.0]), WRIST_ORIENTATION, np.zeros((5, 4))),
            r"wrist_position must be finite",
        ),
        ((WRIST_POSITION, WRIST_ORIENTATION, np.full((5, 4), np.inf)), r"angles must be finite"),
    ],
)
def test_forward_kinematics_errors(hand: violinhand.Hand, arguments: tuple, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        hand.forward_kinematics(*arguments)


def test_ik_errors(hand: violinhand.Hand) -> None:
    target = pad_of(hand, 1, np.array([0.6, 0.0, 1.0]))
    with pytest.raises(ValueError, match=r"target must have shape \(3,\)"):
        hand.solve_ik(1, target[:2], WRIST_POSITION, WRIST_ORIENTATION)
    with pytest.raises(ValueError, match="target must be finite"):
        hand.solve_ik(1, np.array([np.nan, 0.0, 0.0]), WRIST_POSITION, WRIST_ORIENTATION)
    with pytest.raises(ValueError, match="start must be finite"):
        hand.solve_ik(1, target, WRIST_POSITION, WRIST_ORIENTATION, start=np.array([0, np.inf, 0]))
    with pytest.raises(IndexError, match="digit"):
        hand.solve_ik(5, target, WRIST_POSITION, WRIST_ORIENTATION)
    options = violinhand.IkOptions()
    options.tolerance_m = -1.0
    with pytest.raises(ValueError, match="tolerance_m"):
        hand.solve_ik(1, target, WRIST_POSITION, WRIST_ORIENTATION, options=options)
    targets = np.tile(target, (4, 1))
    with pytest.raises(
        ValueError, match=r"digits must have shape \(N,\) with N = len\(targets\), got \(3,\)"
    ):
        hand.solve_ik_batch(np.zeros(3, dtype=int), targets, WRIST_POSITION, WRIST_ORIENTATION)
    with pytest.raises(ValueError, match=r"wrist_orientations must have shape \(4,\) or \(N, 4\)"):
        hand.solve_ik_batch(np.zeros(4, dtype=int), targets, WRIST_POSITION, np.zeros((4, 3)))
    with pytest.raises(ValueError, match=r"starts must have shape \(N, 3\)"):
        hand.solve_ik_batch(
            np.zeros(4, dtype=int),
            targets,
            WRIST_POSITION,
            WRIST_ORIENTATION,
            starts=np.zeros((3, 3)),
        )
    with pytest.raises(ValueError, match="targets must be finite"):
        hand.solve_ik_batch(
            np.zeros(4, dtype=int), np.full((4, 3), np.inf), WRIST_POSITION, WRIST_ORIENTATION
        )
    with pytest.raises(IndexError, match="digits must be in 0..4, got 9 at index 2"):
        hand.solve_ik_batch(np.array([0, 1, 9, 2]), targets, WRIST_POSITION, WRIST_ORIENTATION)


def scipy_solve(
    hand: violinhand.Hand, digit: int, target: np.ndarray, start: np.ndarray
) -> tuple[np.ndarray, float]:
    digit_model = hand.digits[digit]
    result = least_squares(
        lambda q: pad_of(hand, digit, q) - target,
        start,
        bounds=(digit_model.lower_limits, digit_model.upper_limits),
        method="trf",
        xtol=1e-15,
        ftol=1e-15,
        gtol=1e-15,
    )
    return result.x, float(np.linalg.norm(result.fun))


def test_ik_matches_scipy_on_reachable_targets(hand: violinhand.Hand) -> None:
    rng = np.random.default_rng(2)
    for trial in range(40):
        digit = trial % 5
        model = hand.digits[digit]
        truth = rng.uniform(model.lower_limits, model.upper_limits)
        target = pad_of(hand, digit, truth)
        ours = hand.solve_ik(digit, target, WRIST_POSITION, WRIST_ORIENTATION)
        assert ours.summary.status == violinhand.IkStatus.CONVERGED
        assert ours.angles.shape == (3,) and ours.angles.dtype == np.float64
        assert np.all(ours.angles >= model.lower_limits) and np.all(
            ours.angles <= model.upper_limits
        )
        assert np.linalg.norm(pad_of(hand, digit, ours.angles) - target) == pytest.approx(
            ours.summary.residual_m, abs=1e-12
        )
        theirs, residual = scipy_solve(hand, digit, target, model.relaxed_angles)
        assert ours.summary.residual_m <= 1e-6 and residual <= 1e-6
        # Where the Jacobian is well conditioned the solution is locally unique.
        jacobian = np.column_stack(
            [
                (pad_of(hand, digit, ours.angles + h) - pad_of(hand, digit, ours.angles - h)) / 2e-6
                for h in 1e-6 * np.eye(3)
            ]
        )
        sigma_min = np.linalg.svd(jacobian, compute_uv=False)[-1]
        if sigma_min > 1e-3:
            np.testing.assert_allclose(
                ours.angles,
                theirs,
                atol=2 * (ours.summary.residual_m + residual) / sigma_min + 1e-9,
            )


def test_ik_unreachable_matches_scipy_closest_pose(hand: violinhand.Hand) -> None:
    rng = np.random.default_rng(3)
    for trial in range(10):
        digit = trial % 5
        model = hand.digits[digit]
        # Past the straight digit's reach: 0.3 m from the wrist in a random direction.
        direction = rng.normal(size=3)
        target = WRIST_POSITION + 0.3 * direction / np.linalg.norm(direction)
        ours = hand.solve_ik(digit, target, WRIST_POSITION, WRIST_ORIENTATION)
        assert ours.summary.status == violinhand.IkStatus.UNREACHABLE
        assert np.all(np.isfinite(ours.angles))
        assert np.all(ours.angles >= model.lower_limits) and np.all(
            ours.angles <= model.upper_limits
        )
        lower, upper = model.lower_limits, model.upper_limits
        starts = [model.relaxed_angles] + [
            np.where(
                [(c >> k) & 1 for k in range(3)],
                0.9 * upper + 0.1 * lower,
                0.9 * lower + 0.1 * upper,
            )
            for c in range(8)
        ]
        closest = min(scipy_solve(hand, digit, target, s)[1] for s in starts)
        assert ours.summary.residual_m == pytest.approx(closest, abs=1e-9)


def test_ik_batch_equals_single_solves(hand: violinhand.Hand) -> None:
    rng = np.random.default_rng(4)
    n = 30
    digits = np.arange(n) % 5
    targets = np.stack(
        [
            pad_of(hand, d, rng.uniform(hand.digits[d].lower_limits, hand.digits[d].upper_limits))
            for d in digits
        ]
    )
    targets[3] += [0.5, 0.0, 0.0]  # out of reach
    batch = hand.solve_ik_batch(digits, targets, WRIST_POSITION, WRIST_ORIENTATION)
    assert batch.angles.shape == (n, 3) and batch.angles.dtype == np.float64
    for array in (batch.status, batch.residual_m, batch.initial_residual_m, batch.iterations):
        assert array.shape == (n,)
    for i in range(n):
        one = hand.solve_ik(int(digits[i]), targets[i], WRIST_POSITION, WRIST_ORIENTATION)
        np.testing.assert_array_equal(batch.angles[i], one.angles)
        assert batch.status[i] == int(one.summary.status)
        assert batch.residual_m[i] == one.summary.residual_m
        assert batch.iterations[i] == one.summary.iterations
    assert batch.status[3] == int(violinhand.IkStatus.UNREACHABLE)
    assert np.all(batch.status[np.arange(n) != 3] == int(violinhand.IkStatus.CONVERGED))
