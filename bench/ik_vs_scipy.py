"""Finger IK, ours against scipy.optimize.least_squares with bounds on the same forward
kinematics: the same reachable targets, the same starts (the relaxed pose), the same joint
limits; both must put every pad on its target.

Run: .venv/bin/python bench/ik_vs_scipy.py (also run by make bench). The record returned by
compare_ik has issue 6's fields: name, ours_s, peer_s, ratio, agree (plus the residuals that
show agreement).
"""

from __future__ import annotations

import statistics
import time
from typing import Any

import numpy as np
from scipy.optimize import least_squares

import violinhand

# A wrist over the fingerboard (the C++ benchmark's typical wrist).
WRIST_POSITION = np.array([0.06, -0.08, 0.03])
WRIST_AXIS = np.array([0.3, 0.2, 1.0]) / np.linalg.norm([0.3, 0.2, 1.0])
WRIST_ORIENTATION = np.concatenate([[np.cos(0.6)], np.sin(0.6) * WRIST_AXIS])
REACHED_M = 1e-6  # a pad within a micrometre of its target counts as on it


def reachable_targets(
    hand: violinhand.Hand, count: int, seed: int = 0
) -> tuple[np.ndarray, np.ndarray]:
    """Fingers in turn, each target the pad of a pose drawn uniformly inside the limits."""
    rng = np.random.default_rng(seed)
    digits = np.arange(count) % 4
    angles = np.tile(hand.relaxed_angles(), (count, 1, 1))
    for i, d in enumerate(digits):
        model = hand.digits[d]
        angles[i, d] = model.coupled_angles(rng.uniform(model.lower_limits, model.upper_limits))
    pads = hand.forward_kinematics(WRIST_POSITION, WRIST_ORIENTATION, angles).pad_points
    return digits, pads[np.arange(count), digits]


def scipy_ik(hand: violinhand.Hand, digit: int, target: np.ndarray) -> float:
    """least_squares (trust region reflective, bounded) from the relaxed pose; the residual."""
    model = hand.digits[digit]
    angles = hand.relaxed_angles()

    def residual(q: np.ndarray) -> np.ndarray:
        angles[digit] = model.coupled_angles(q)
        fk = hand.forward_kinematics(WRIST_POSITION, WRIST_ORIENTATION, angles)
        return fk.pad_points[digit] - target

    result = least_squares(
        residual,
        model.relaxed_angles,
        bounds=(model.lower_limits, model.upper_limits),
        xtol=1e-15,
        ftol=1e-15,
        gtol=1e-15,
    )
    return float(np.linalg.norm(result.fun))


def compare_ik(count: int = 200, repeats: int = 3) -> dict[str, Any]:
    """Times `count` solves for both, alternating sides, and returns the medians."""
    hand = violinhand.Hand.adult()
    digits, targets = reachable_targets(hand, count)
    ours_s, peer_s = [], []
    for _ in range(repeats):
        began = time.perf_counter()
        ours = hand.solve_ik_batch(digits, targets, WRIST_POSITION, WRIST_ORIENTATION)
        ours_s.append(time.perf_counter() - began)
        began = time.perf_counter()
        peer = np.array([scipy_ik(hand, int(d), t) for d, t in zip(digits, targets, strict=True)])
        peer_s.append(time.perf_counter() - began)
    ours_time, peer_time = statistics.median(ours_s), statistics.median(peer_s)
    converged = ours.status == int(violinhand.IkStatus.CONVERGED)
    return {
        "name": f"finger IK, {count} reachable targets, vs scipy.optimize.least_squares (bounded)",
        "ours_s": ours_time,
        "peer_s": peer_time,
        "ratio": peer_time / ours_time,
        "agree": bool(
            np.all(converged) and ours.residual_m.max() <= REACHED_M and peer.max() <= REACHED_M
        ),
        "ours_max_residual_m": float(ours.residual_m.max()),
        "peer_max_residual_m": float(peer.max()),
    }


def main() -> None:
    record = compare_ik()
    print(
        f"{record['name']}: ours {record['ours_s']:.5f} s, scipy {record['peer_s']:.3f} s, "
        f"{record['ratio']:.0f}x; both on every target {record['agree']} (largest residual "
        f"ours {record['ours_max_residual_m']:.1e} m, scipy {record['peer_max_residual_m']:.1e} m)"
    )


if __name__ == "__main__":
    main()
