"""A half turn's quaternion does not depend on round-off: q and -q are one rotation, w >= 0
picks one of them, and at a half turn (w zero to round-off) the axis's first component that
is not zero picks it. Reference: Rodrigues' formula, R = I + sin(a) [n]x + (1 - cos a) [n]x^2,
whose quaternion is (cos a/2, sin a/2 n)."""

import math

import numpy as np
import pytest

from sc_casadi.model.se3 import QUATERNION_TIE, quaternion


def _rodrigues(axis, angle):
    n = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    k = np.array([[0, -n[2], n[1]], [n[2], 0, -n[0]], [-n[1], n[0], 0]])
    return np.eye(3) + math.sin(angle) * k + (1 - math.cos(angle)) * k @ k, n


AXES = [(1, 0, 0), (0, 1, 0), (0, 0, 1), (1, 2, 3), (-1, 2, -3), (0, -1, 1), (0, 0, -1),
        (-3, -1, 2)]


@pytest.mark.parametrize("axis", AXES)
def test_a_half_turns_quaternion_is_the_same_whatever_the_round_off(axis):
    rot, n = _rodrigues(axis, math.pi)
    lead = next(v for v in n if abs(v) > 1e-12)
    want = np.concatenate([[0.0], n if lead > 0 else -n])
    rng = np.random.default_rng(7)
    for _ in range(200):
        noisy = rot + rng.normal(scale=3e-16, size=(3, 3))  # the last digits of a solve
        q = quaternion(noisy)
        assert np.abs(q - want).max() <= 1e-15
        assert abs(q[0]) <= QUATERNION_TIE


@pytest.mark.parametrize("axis", AXES)
@pytest.mark.parametrize("angle", [0.3, 2.0, math.pi - 1e-9, math.pi + 1e-9, 4.0, 6.0])
def test_the_quaternion_is_rodrigues_with_w_positive_away_from_a_half_turn(axis, angle):
    rot, n = _rodrigues(axis, angle)
    want = np.concatenate([[math.cos(angle / 2)], math.sin(angle / 2) * n])
    want = want if want[0] > 0 else -want
    q = quaternion(rot)
    assert np.abs(q - want).max() <= 1e-15 * 10 and q[0] > 0
