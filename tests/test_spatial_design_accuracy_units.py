"""A spatial design's rotation targets are held to its tolerance in rad, whatever the unit of
length (sc_casadi/analysis/design/refine.py, ``allowed_change``).

A design is accurate at its ``n`` when every target changes from ``n`` to ``n + 2`` by no
more than the tolerance allows: a position by ``tol L``, an angle by ``tol`` rad. The spatial
pose's angles (``angle_x_deg``, ``rotation_angle_deg``, ``body_angle_x_deg`` and the same
``relative_to`` another) and the entries of its rotation matrix and quaternion were held as
positions, to ``tol L``: a mechanism drawn in millimetres (L = 500) let its twist target
move by 0.5 deg at the tolerance 1e-3 (8.7 times what 1e-3 rad allows), one in metres
(L = 0.05) held it to 5e-5 deg, 1,150 times tighter (an accurate design said
not to be, refined for nothing).
"""

import math

import numpy as np
import pytest
from scipy.linalg import expm

from sc_casadi.analysis.design.refine import allowed_change
from sc_casadi.model.se3 import quaternion

ANGLES = ("points.tip.angle_x_deg", "points.tip.angle_z_deg", "frames.b.angle_y_deg",
          "points.tip.rotation_angle_deg", "points.tip.body_angle_x_deg",
          "points.tip.relative_to.knee.rotation_angle_deg",
          "frames.b.relative_to.base.body_angle_z_deg", "points.tip.angle_deg")
ENTRIES = ("points.tip.rotation[1][0]", "points.tip.quaternion[0]", "frames.b.quaternion[3]")


def _hat(v):
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


@pytest.mark.parametrize("length", [0.05, 1.0, 500.0])
def test_spatial_design_rotation_targets_are_held_to_the_tolerance_in_rad_at_any_length(length):
    tol = 1e-3
    for q in ANGLES:
        assert allowed_change(q, (30.0, 30.0), tol, length) == pytest.approx(math.degrees(tol))
    for q in ENTRIES:
        assert allowed_change(q, (0.5, 0.5), tol, length) == pytest.approx(tol)
    assert allowed_change("points.tip.z", (0.5, 0.5), tol, length) == pytest.approx(tol * length)
    # the bound an entry is held to is what a rotation by tol rad can move it by: the
    # pose estimate's angle, the one every case's verdict holds to the tolerance
    rng = np.random.default_rng(3)
    for _ in range(200):
        r = expm(_hat(rng.normal(size=3) * 1.2))
        axis = rng.normal(size=3)
        turned = r @ expm(_hat(tol * axis / np.linalg.norm(axis)))
        assert np.max(np.abs(turned - r)) <= allowed_change(ENTRIES[0], (), tol, length)
        assert np.max(np.abs(quaternion(turned) - quaternion(r))) <= allowed_change(
            ENTRIES[1], (), tol, length)
