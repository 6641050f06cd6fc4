"""Why a spatial cantilever under a conservative tip moment stops short of its load: the
load path's stall names the critical point it stopped at (a limit point ahead, or a
bifurcation it crossed) and its load factor, each checked against the Kirchhoff rod's
shooting (sc_casadi.reference.rod, the same moment: conservative_moment=True), whose
Jacobian d(m(L) - M_eff)/d m(0) turns singular at the same load factor.

An isotropic cantilever (EI = GJ, L = 1) under the moment of SpatialMoment loses its
stability at |M| = pi/2 EI/L, twisted straight (Greenhill) or bent into its arc alike; a
tip force moves the critical point, and random loads of up to 3 EI/L^2 and 2 GJ/L met it
as a fold in 15 of 40 cases (no stable equilibrium was found beyond any of them: rod
shooting from 60 base moments and IPOPT from 16 starts each), reported as the generic
"IPOPT could not take a step" before."""

import re

import numpy as np
import pytest
from scipy.optimize import brentq, root

from sc_casadi import Chain, Flexure, Force, Point, SpatialForce, SpatialMoment, solve_equilibrium
from sc_casadi.reference.rod import axis_moment, integrate_rod
from sc_casadi.reference.studies import spatial_cantilever
from sc_casadi.solve.path import LoadPath

STIFF = (1.0, 1.0, 1.0)


def _residual(force, moment, lam):
    """The rod's shooting residual at load factor ``lam``: m(L) - M_eff(R(L))."""
    tip_moment = axis_moment(lam * np.asarray(moment), np.eye(3))

    def residual(m0):
        _, _, rots, ms = integrate_rod(1.0, STIFF, m0, lam * np.asarray(force), num=2)
        return ms[:, -1] - tip_moment(rots[-1])
    return residual


def _shooting_det(force, moment, lam, m0, h=1e-6):
    r = _residual(force, moment, lam)
    jac = np.column_stack([(r(m0 + h * e) - r(m0 - h * e)) / (2 * h) for e in np.eye(3)])
    return float(np.linalg.det(jac))


def _rod_branch(force, moment, lams):
    """The rod's base moments along its branch from rest (each root from the last)."""
    m0, out = np.zeros(3), []
    for lam in lams:
        sol = root(_residual(force, moment, lam), m0, method="hybr", options={"xtol": 1e-13})
        assert np.max(np.abs(_residual(force, moment, lam)(sol.x))) < 1e-10
        m0 = sol.x
        out.append(m0)
    return out


def _critical_of(message):
    found = re.search(r"(?:extrapolates to zero at|past [^;]*? at) load factor ([0-9.]+)",
                      message)
    assert found, message
    return float(found.group(1))


# Two of the 15 stalled random cases (seeded draws, loads rounded to 3 decimals): a nearly
# pure moment tilted off the bending axis, and a moment beside a force of 2.7 EI/L^2.
FOLDS = [((0.018, 0.046, -0.005), (0.01, 0.276, -1.855)),
         ((-0.72, -2.19, -1.33), (0.02, 0.43, 0.95))]


@pytest.mark.parametrize("force, moment", FOLDS)
def test_spatial_cantilever_stalled_at_a_fold_names_the_limit_point_at_the_rods_fold(force,
                                                                                     moment):
    res = solve_equilibrium(spatial_cantilever(),
                            [SpatialForce("tip", force), SpatialMoment("tip", moment)])
    assert not res.converged
    assert f"stalled at load factor {res.load_factor:.6g}, at a limit point" in res.message
    critical = _critical_of(res.message)
    assert res.load_factor <= critical <= res.load_factor + 1e-3
    # The rod's own fold: its shooting determinant goes to zero as sqrt(critical - lam).
    lams = list(np.linspace(0.0, critical - 0.01, 30)[1:]) + [critical - 3e-3, critical - 1e-3]
    m_a, m_b = _rod_branch(force, moment, lams)[-2:]
    d_a = _shooting_det(force, moment, lams[-2], m_a)
    d_b = _shooting_det(force, moment, lams[-1], m_b)
    assert 0 < d_b < d_a
    rod_fold = lams[-1] + d_b ** 2 * (lams[-1] - lams[-2]) / (d_a ** 2 - d_b ** 2)
    assert abs(rod_fold - critical) <= 2e-4      # 0.81463 both (n = 4 truncation below)


def test_spatial_cantilever_under_a_moment_past_its_bifurcation_names_it_at_the_rods():
    # A pure moment normal to the strip bends it into a circular arc about the moment's
    # axis (the rod's base moment is the moment itself); the arc buckles out of its plane
    # at |M| = pi/2 EI/L, where the path crossed it onto the unstable arc and stalled.
    moment = (0.0, 0.3, -1.9)
    res = solve_equilibrium(spatial_cantilever(), [SpatialMoment("tip", moment)])
    assert not res.converged
    assert "past a bifurcation" in res.message
    critical = _critical_of(res.message)
    assert critical < res.load_factor
    m = np.asarray(moment)
    rod = brentq(lambda lam: _shooting_det((0, 0, 0), moment, lam, lam * m), 0.8, 0.84,
                 xtol=1e-12)
    assert abs(rod - critical) <= 1e-5                                  # 0.816618 both
    assert abs(rod * np.linalg.norm(m) - np.pi / 2) <= 1e-7             # Greenhill's torque


def test_spatial_cantilever_under_torque_past_greenhill_is_reported_crossing_the_rods():
    # Twisted straight by a torque of 2 GJ/L (u_x = 2 throughout: an equilibrium at every
    # torque), the strip buckles at the rod's Greenhill torque of this moment, pi/2 EI/L;
    # beyond it the straight state is a saddle and no stable branch was found along its
    # mode: the answer is that saddle, reported unstable, with the crossing as its note.
    torque = np.array([2.0, 0.0, 0.0])
    res = solve_equilibrium(spatial_cantilever(), [SpatialMoment("tip", tuple(torque))])
    assert res.converged and not res.stable
    assert np.allclose(res.q_vector, np.r_[2.0, np.zeros(11)], atol=1e-9)
    note = [e for e in res.events if e.startswith("crossed a bifurcation")]
    assert len(note) == 1, res.events
    critical = float(re.search(r"at load factor ([0-9.]+) onto", note[0]).group(1))
    rod = brentq(lambda lam: _shooting_det((0, 0, 0), torque, lam, lam * torque), 0.7, 0.9,
                 xtol=1e-12)
    assert abs(rod - np.pi / 4) <= 1e-9 and abs(critical - rod) <= 1e-6   # 0.785398 both


def test_a_stall_on_a_stiff_path_is_not_put_down_to_a_critical_point():
    # A planar cantilever well within its range: its stiffness far from singular at the
    # last two points, a stall there is IPOPT's, not the path's.
    chain = Chain([Flexure("beam", length=1.0, EI=1.0, n=3)],
                  points={"tip": Point("beam", (0.0, 0.0))})
    path = LoadPath(chain, [Force("tip", (0.0, 1.0))])
    path.solve(load_factor=0.5)
    path.advance(0.6)
    assert len(path.trail) == 2 and path.critical_point(1e-4) is None
    assert path.stalled(1e-4).endswith("could not take a step of 0.0001")
