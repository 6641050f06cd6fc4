"""The Fin Ray-like finger of scenarios/fin-ray-finger.yaml through the Python API: the
front strip outside the object on dense samples, the object only pushing, and the global
balance of the object's push with the two clamps' reactions (forces and moments), the
reactions from the Lagrangian's derivative with respect to each clamp's pose
(sc_casadi.solve.contact.support_reactions), an independent route to them."""

import functools
from pathlib import Path

import numpy as np
import pytest

from sc_casadi.model.constraints import Circle
from sc_casadi.model.contact_along import surface_gap
from sc_casadi.model.se2 import Pose
from sc_casadi.scenario import load_scenario
from sc_casadi.solve.contact import solve_contact, support_reactions

FILE = Path(__file__).resolve().parents[1] / "scenarios" / "fin-ray-finger.yaml"
OBJECT = Circle((0.06, 0.025), 0.03)


@functools.cache
def closed():
    sc = load_scenario(FILE)
    return solve_contact(sc.chain, sc.loads, sc.contacts)


def moment_about_origin(at, force):
    return float(at[0] * force[1] - at[1] * force[0])


# one solve of some 15 s of CPU (two strips, two closures, the contact's boundary found)
@pytest.mark.slow
def test_the_fin_ray_finger_never_enters_the_object_and_the_object_only_pushes():
    res = closed()
    assert res.converged and res.stable, res.message
    for name in ("lower", "upper"):
        s, xy, _, _ = res.strip(name, 4001)
        assert float(np.min(surface_gap(OBJECT, xy, Pose()))) >= -1e-10
        for f in res.contacts[name]["forces"]:
            at = xy[np.argmin(np.abs(s - f["s"]))]
            assert np.dot(f["force"], at - np.array(OBJECT.center)) > 0.0


@pytest.mark.slow
def test_the_object_push_and_the_two_clamps_balance_in_force_and_moment():
    res = closed()
    supports = support_reactions(res)
    assert set(supports) == {"main", "back"}
    force = np.sum([r["force"] for r in supports.values()], axis=0)
    moment = sum(r["moment"] + moment_about_origin(r["at"], r["force"])
                 for r in supports.values())
    push = np.zeros(2)
    for name in ("lower", "upper"):
        s, xy, _, _ = res.strip(name, 4001)
        for f in res.contacts[name]["forces"]:
            push += f["force"]
            moment += moment_about_origin(xy[np.argmin(np.abs(s - f["s"]))], f["force"])
    size = np.linalg.norm(push)
    assert size > 1.0  # the object pushes some 4.3 N
    assert np.allclose(force + push, 0.0, atol=1e-9 * size)
    assert abs(moment) < 1e-6 * size * 0.1  # to the sampling of the arc length (0.1 m / 4000)
    # each clamp carries a share: the closed frame spreads the push over both strips
    assert all(np.linalg.norm(r["force"]) > 0.1 * size for r in supports.values())
