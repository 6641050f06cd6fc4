"""The continuum robot against the tendon-driven Kirchhoff rod by shooting
(sc_casadi.reference.rod.solve_tendon_rod: Rucker & Webster's tendon model, straight routed):
the reference against the constant-curvature closed form, and the shipped scenario's answer
converging in n to the reference with the scenario's own disk-to-disk routes."""

import dataclasses
import math
from functools import cache
from pathlib import Path

import numpy as np
import pytest
from claims import continuum_arc

from sc_casadi import SpatialForce, solve_equilibrium
from sc_casadi.reference.rod import RodTendon, solve_tendon_rod
from sc_casadi.scenario import parse_scenario

ROBOT = Path(__file__).resolve().parents[1] / "scenarios" / "continuum-robot.yaml"
L, EI, GJ, R = 0.2, 2.945e-3, 2.214e-3, 0.005
STIFF = (GJ, EI, EI)
# the file's tendons a (3 N, at 0 deg) and b (1.5 N, at 120 deg); c is slack
TENDONS = (RodTendon(3.0, (R, 0.0)), RodTendon(1.5, (-0.0025, 0.004330127)))
PAYLOAD = (-0.05, 0.08, 0.06)


@cache
def _reference(disks, payload=(0.0, 0.0, 0.0)):
    spacing = [L * k / disks for k in range(1, disks + 1)] if disks else None
    rod = solve_tendon_rod(L, STIFF, TENDONS, disks=spacing, force=payload)
    assert rod.success, rod.residual
    return rod


def _robot(n, steps, payload=None):
    """The shipped robot with ``n`` terms per field and ``steps`` Magnus steps per disk
    stretch: its tip (m)."""
    sc = parse_scenario(ROBOT.read_text())
    chain = sc.chain.with_elements(lambda e: dataclasses.replace(e, n=n, steps=steps))
    loads = list(sc.loads) + ([SpatialForce("tip", payload)] if payload else [])
    res = solve_equilibrium(chain, loads)
    assert res.converged and res.stable
    return res.points["tip"].position


def test_tendon_rod_routed_continuously_bends_into_the_constant_curvature_arc():
    rod = _reference(0)
    moment = sum(t.tension * t.r() for t in TENDONS)   # sum T r: its direction bends it
    kappa = np.linalg.norm(moment) / EI
    bending = np.hypot(rod.u[1], rod.u[2])
    assert np.abs(bending - kappa).max() < 1e-10 * kappa
    assert np.abs(rod.u[0]).max() < 1e-10 * kappa  # no twist
    arc = continuum_arc(np.linalg.norm(moment) / R, R, EI, L,
                        math.degrees(math.atan2(moment[2], moment[1])))
    assert np.abs(rod.tip - [arc.x, arc.y, arc.z]).max() < 1e-10 * L


def test_tendon_rod_disk_routes_run_from_disk_point_to_disk_point():
    rod = _reference(8)
    for route, t in zip(rod.routes, TENDONS):
        assert route.shape == (9, 3)
        # every disk point sits at the tendon's offset in its section
        k = [int(np.argmin(np.abs(rod.s - L * i / 8))) for i in range(9)]
        for i, j in enumerate(k):
            assert np.abs(route[i] - (rod.p[:, j] + rod.R[j] @ t.r())).max() < 1e-12


def test_continuum_robot_scenario_converges_in_n_to_the_disk_routed_tendon_rod():
    """The shipped file (n = 1/2/2 per disk stretch, 2 Magnus steps) is 6.6e-4 L from the
    reference that routes the tendons as the file does (straight from disk to disk); with
    2/3/3 terms the gap falls to below 1e-7 L: the model converges to the reference."""
    ref = _reference(8).tip
    shipped = np.linalg.norm(_robot((1, 2, 2), 2) - ref) / L
    finer = np.linalg.norm(_robot((2, 3, 3), 2) - ref) / L
    assert 1e-4 < shipped < 1e-3, shipped   # measured 6.58e-4
    assert finer < 1e-7, finer              # measured 6.56e-8
    assert finer < shipped * 1e-3


@pytest.mark.slow
def test_continuum_robot_converges_in_n_to_the_tendon_rod_with_a_payload_too():
    """Tendons and a 3-D tip payload together: the gap falls with the even Legendre terms
    (the chord's lever arm is even about each stretch's middle, so the odd terms add little):
    n = 2, 3, 5 per bending field."""
    ref = _reference(8, PAYLOAD).tip
    gaps = [np.linalg.norm(_robot(n, 4, PAYLOAD) - ref) / L
            for n in ((1, 2, 2), (2, 3, 3), (3, 5, 5))]
    assert gaps[0] > 30 * gaps[1] > 30 * 5 * gaps[2], gaps
    assert gaps[2] < 1e-8, gaps


@pytest.mark.slow
def test_disk_routed_tendon_rod_approaches_the_continuous_routing_as_the_spacing_squared():
    """The reference's own disk routes against its continuous routing (8 and 12 disks): rate
    2, as the model's gap to the arc (test_shipped_scenarios). At 8 disks the converged gap
    is 0.0371 L; the shipped file's n = 1/2/2 answer reads 0.0364 L, its truncation error
    (6.6e-4 L, the test above) being part of that."""
    cont = _reference(0).tip
    gap8 = np.linalg.norm(_reference(8).tip - cont) / L
    gap12 = np.linalg.norm(_reference(12).tip - cont) / L
    rate = math.log(gap8 / gap12) / math.log(12 / 8)
    assert gap8 == pytest.approx(0.0371, abs=1e-4), gap8
    assert 1.8 < rate < 2.4, (gap8, gap12, rate)
