"""The violin model through the bindings: formula, shapes, errors."""

import numpy as np
import pytest

import violinhand


def test_stop_distance_matches_the_formula() -> None:
    violin = violinhand.Violin()
    for n in range(violin.highest_semitone + 1):
        assert violin.stop_distance(n) == pytest.approx(0.328 * (1 - 2 ** (-n / 12)), abs=1e-15)
        stop = violin.stop_point(2, n)
        assert stop.x_m == pytest.approx(violin.stop_distance(n))
        assert stop.pad_target.shape == (3,)
        assert stop.pad_target.dtype == np.float64


def test_pitch_below_the_g_string_has_no_placement() -> None:
    violin = violinhand.Violin()
    assert violin.placements(54) == []
    assert violin.placements(55) == [(0, 0)]
    assert violin.placements(69) == [(0, 14), (1, 7), (2, 0)]


def test_stop_outside_the_fingerboard_is_an_index_error() -> None:
    violin = violinhand.Violin()
    with pytest.raises(IndexError, match="semitones"):
        violin.stop_point(0, violin.highest_semitone + 1)
    with pytest.raises(IndexError, match="string"):
        violin.stop_point(5, 0)


def test_signed_distance_shapes_and_errors() -> None:
    violin = violinhand.Violin()
    d = violin.signed_distance(np.array([[0.05, 0.0, 0.002], [0.05, 0.0, -0.002]]))
    assert d.shape == (2,)
    assert d[0] == pytest.approx(0.002)
    assert d[1] < 0
    with pytest.raises(ValueError, match=r"points must have shape \(N, 3\), got \(2, 2\)"):
        violin.signed_distance(np.zeros((2, 2)))
    with pytest.raises(ValueError, match="points must be finite"):
        violin.signed_distance(np.array([[np.nan, 0.0, 0.0]]))
    with pytest.raises(ValueError, match="finite"):
        violin.signed_distance(np.array([[np.inf, 0.0, 0.0]]))


def test_violin_to_world_is_rigid() -> None:
    m = violinhand.Violin().violin_to_world()
    assert m.shape == (4, 4)
    r = m[:3, :3]
    np.testing.assert_allclose(r.T @ r, np.eye(3), atol=1e-12)
    assert np.linalg.det(r) == pytest.approx(1.0)


def test_validate_names_the_field() -> None:
    violin = violinhand.Violin()
    violin.fingerboard_cross_radius_m = 0.0
    with pytest.raises(ValueError, match="fingerboard_cross_radius_m"):
        violin.validate()
