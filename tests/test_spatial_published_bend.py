"""Issue 27's must-show on the Bathe-Bolourchi 45-degree bend, at each of its three loads.

The bend: radius 100, a square 1 x 1 section, E = 1e7, nu = 0, clamped at one end, a tip
load out of its plane. Simo and Vu-Quoc (1986, "A three-dimensional finite-strain rod
model. Part II: computational aspects", Comput. Methods Appl. Mech. Eng. 58, 79-116)
publish the tip, from their finite elements, at P = 300, 450 and 600. The issue asks for
the smooth-curvature tip within 1 % of the arc length of each (tests/test_spatial.py holds
P = 600 and the
convergence in n against the Kirchhoff-rod shooting reference at all three loads); this file
holds P = 300 and 450 against the published numbers, in this model's axes (the plane of
the bend x-y, the load along z), the order the issue quotes at P = 600.
"""

import math

import numpy as np
import pytest

from sc_casadi import solve_equilibrium
from sc_casadi.model.spatial import SpatialChain, SpatialFlexure, SpatialPoint
from sc_casadi.model.spatial_loads import SpatialForce
from sc_casadi.reference.rod import solve_rod

RADIUS = 100.0
LENGTH = RADIUS * math.pi / 4
# Simo and Vu-Quoc's tip positions (x, y, z) in this model's axes.
SIMO_VU_QUOC = {300.0: (58.84, 22.33, 40.08), 450.0: (52.32, 18.62, 48.39)}


def bend(n):
    f = SpatialFlexure.from_section("bend", LENGTH, E=1e7, width=1.0, thickness=1.0, nu=0.0,
                                    n=n, rest_curvature=(0.0, 0.0, 1.0 / RADIUS))
    return SpatialChain([f], points={"tip": SpatialPoint("bend")}), f


@pytest.mark.parametrize("load", sorted(SIMO_VU_QUOC))
def test_bathe_bolourchi_bend_tip_is_within_1_percent_of_simo_vu_quoc_at_p300_and_p450(load):
    chain, f = bend(5)
    res = solve_equilibrium(chain, [SpatialForce("tip", (0.0, 0.0, load))])
    assert res.converged and res.stable
    tip = res.points["tip"].position
    assert np.abs(tip - np.array(SIMO_VU_QUOC[load])).max() < 0.01 * LENGTH
    # The independent Kirchhoff-rod shooting agrees with the model far closer than with the
    # published finite-element numbers: the 1 % is theirs, not this model's error.
    rod = solve_rod(LENGTH, (f.GJ, f.EI_y, f.EI_z), force=(0.0, 0.0, load),
                    rest=f.rest_curvature)
    assert rod.success
    assert np.abs(tip - rod.tip).max() < 1e-4 * LENGTH
