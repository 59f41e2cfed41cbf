"""The skeleton bindings: paths and parents as USD wants them, transforms that agree with the
hand's own forward kinematics, errors that name the argument."""

from __future__ import annotations

import numpy as np
import pytest

import violinhand
from fk_performance import fk_performance
from violinhand import _core


def test_paths_follow_the_hand_joint_names() -> None:
    hand = violinhand.Hand.adult()
    paths = _core.skeleton_joint_paths(hand=hand)
    parents = _core.skeleton_joint_parents()
    assert [p.rsplit("/", 1)[-1] for p in paths] == hand.joint_names
    for path, parent in zip(paths, parents, strict=True):
        assert path == (paths[parent] + "/" + path.rsplit("/", 1)[-1] if parent >= 0 else "wrist")


@pytest.mark.parametrize("size", [1.0, 0.8])
def test_transforms_agree_with_the_hands_forward_kinematics(size) -> None:
    hand = violinhand.Hand.adult(size)
    p = fk_performance()
    frames = _core.skeleton_transforms(
        p.wrist_position, p.wrist_orientation, p.finger_angles, p.thumb_angles, hand=hand
    )
    angles = np.concatenate([p.finger_angles, p.thumb_angles[:, None, :]], axis=1)
    reference = hand.forward_kinematics(p.wrist_position, p.wrist_orientation, angles)
    np.testing.assert_allclose(frames["skeleton_transforms"], reference.joint_world, atol=1e-12)
    np.testing.assert_allclose(
        frames["skeleton_transforms"][:, [4, 8, 12, 16, 20]][:, :, :3, 3],
        reference.pad_points,
        atol=1e-12,
    )


def test_bad_poses_are_value_errors() -> None:
    n = 2
    good = dict(
        wrist_position=np.zeros((n, 3)),
        wrist_orientation=np.tile([1.0, 0.0, 0.0, 0.0], (n, 1)),
        finger_angles=np.zeros((n, 4, 4)),
        thumb_angles=np.zeros((n, 4)),
    )
    with pytest.raises(ValueError, match=r"wrist_orientation must have shape \(N, 4\)"):
        _core.skeleton_transforms(**{**good, "wrist_orientation": np.zeros((n + 1, 4))})
    with pytest.raises(ValueError, match="unit quaternions"):
        _core.skeleton_transforms(**{**good, "wrist_orientation": np.tile([2.0, 0, 0, 0], (n, 1))})
    with pytest.raises(ValueError, match="thumb_angles must be finite"):
        _core.skeleton_transforms(**{**good, "thumb_angles": np.full((n, 4), np.inf)})
