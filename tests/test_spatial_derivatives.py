"""The chain rule through a spatial chain's product of exponentials
(sc_casadi.model.spatial_derivatives) gives the same Hessian as casadi.hessian of the same
work, to rounding, on every kind of path a point has: flexure steps, pins, links and
Denavit-Hartenberg links between, rest curvature, split strips, points inside a strip and
off its centreline; and it costs fewer instructions where a flexure's steps are on the path."""

import casadi as ca
import numpy as np
import pytest

from sc_casadi.model.loads import load_derivatives
from sc_casadi.model.spatial import (
    SpatialChain,
    SpatialFlexure,
    SpatialLink,
    SpatialPin,
    SpatialPoint,
)
from sc_casadi.model.spatial_derivatives import force_work_derivatives, has_product
from sc_casadi.model.spatial_loads import (
    SpatialForce,
    SpatialGravity,
    SpatialMoment,
    SpatialTendon,
)


def _flex(name, n=(2, 3, 2), **kw):
    return SpatialFlexure(name, 0.8, 0.7, 1.3, 0.9, n=n, **kw)


CHAINS = {
    "cantilever": SpatialChain([_flex("f", n=(4, 4, 4))],
                               points={"tip": SpatialPoint("f")}),
    "rest curvature, off the centreline": SpatialChain(
        [_flex("f", rest_curvature=(0.3, -0.4, 1.1))],
        points={"tip": SpatialPoint("f", at=(0.1, -0.2, 0.05))}),
    "pin, link, flexure, DH link, pin, flexure": SpatialChain(
        [SpatialPin("p1", axis=(0.2, 0.3, 1.0), stiffness=2.0), SpatialLink("l1", length=0.3),
         _flex("f1"), SpatialLink("l2", dh=(0.1, 30.0, 0.2, 45.0)),
         SpatialPin("p2", axis=(1.0, 0.0, 0.0), stiffness=1.0), _flex("f2", n=(1, 2, 3))],
        points={"tip": SpatialPoint("f2", at=(0.05, 0.0, 0.1)),
                "mid": SpatialPoint("f1", s=0.3)}),
    "a point inside a strip (split)": SpatialChain(
        [_flex("f", n=(3, 3, 3))],
        points={"inside": SpatialPoint("f", s=0.35, at=(0.0, 0.05, 0.0)),
                "tip": SpatialPoint("f")}),
    "two points inside a strip (two splits)": SpatialChain(
        [SpatialLink("l", length=0.2), _flex("f", n=(2, 2, 2))],
        points={"a": SpatialPoint("f", s=0.2), "b": SpatialPoint("f", s=0.6),
                "tip": SpatialPoint("f")}),
}


def _random_q(chain, seed):
    rng = np.random.default_rng(seed)
    return rng.normal(scale=0.6, size=chain.nq)


@pytest.mark.parametrize("name", CHAINS)
def test_chain_rule_hessian_of_a_force_equals_casadi_hessian(name):
    chain = CHAINS[name]
    model, p = chain.model(), chain.parameters()
    force = ca.SX.sym("F", 3)
    for point in chain.points:
        assert has_product(model, point)
        grad, hess = force_work_derivatives(model, [(point, force)])
        ref_hess, ref_grad = ca.hessian(ca.dot(force, model.points[point][1]), model.q)
        f = ca.Function("f", [model.q, model.p, force], [hess, grad, ref_hess, ref_grad])
        for seed in range(3):
            h, g, rh, rg = (np.array(x) for x in f(_random_q(chain, seed), p,
                                                   [0.4, -1.1, 0.7]))
            scale = np.abs(rh).max()
            np.testing.assert_allclose(h, h.T, rtol=0, atol=1e-15 * scale)
            np.testing.assert_allclose(h, rh, rtol=0, atol=2e-14 * scale)
            np.testing.assert_allclose(g, rg, rtol=0, atol=2e-14 * np.abs(rg).max())


MIXES = {
    "forces alone": [SpatialForce("tip", (0.1, 1.0, 0.3)), SpatialForce("mid", (0.0, -0.4, 0.2))],
    "forces, a moment and gravity": [
        SpatialForce("tip", (0.1, 1.0, 0.3)), SpatialMoment("tip", (0.2, 0.0, 0.5)),
        SpatialForce("mid", (0.0, -0.4, 0.2)), SpatialGravity((0.0, 0.0, -9.8))],
    "a force and a moment": [SpatialForce("tip", (0.1, 1.0, 0.3)),
                             SpatialMoment("tip", (0.2, 0.0, 0.5))],
    "a force and a tendon": [SpatialForce("tip", (0.1, 1.0, 0.3)),
                             SpatialTendon(2.0, ("mid", "tip"))],
}


def _count(*exprs):
    return ca.Function("n", ca.symvar(ca.veccat(*exprs)), list(exprs)).n_instructions()


@pytest.mark.parametrize("mix", MIXES)
def test_load_derivatives_are_casadis_and_the_cheaper_of_the_chain_rule_and_casadi(mix):
    # The values are casadi.hessian's of the same potential whichever way they are taken;
    # the way is the one of fewer instructions (the chain rule for forces alone; beside a
    # moment or a tendon over the same steps, casadi.hessian of the whole can be cheaper).
    chain = SpatialChain([SpatialLink("l", length=0.3, mass=0.2), _flex("f", n=(3, 3, 3))],
                         points={"tip": SpatialPoint("f"), "mid": SpatialPoint("f", s=0.5)})
    loads = MIXES[mix]
    model, p = chain.model(), chain.parameters()
    v = ca.SX.sym("v", sum(ld.size for ld in loads))
    potential, hess, grad = load_derivatives(loads, model, v)
    work, i, forces, rest = 0, 0, [], 0
    for ld in loads:
        part = v[i:i + ld.size]
        work, i = work + ld.potential(model, part), i + ld.size
        if isinstance(ld, SpatialForce):
            forces.append((ld.at, -part))
        else:
            rest = rest + ld.potential(model, part)
    ref_hess, ref_grad = ca.hessian(work, model.q)
    f = ca.Function("f", [model.q, model.p, v],
                    [potential, hess, grad, work, ref_hess, ref_grad])
    values = np.concatenate([ld.values() for ld in loads])
    u, h, g, ru, rh, rg = (np.array(x) for x in f(_random_q(chain, 4), p, values))
    np.testing.assert_array_equal(u, ru)
    np.testing.assert_allclose(h, rh, rtol=0, atol=2e-14 * np.abs(rh).max())
    np.testing.assert_array_equal(g, rg)  # the gradient is casadi's own reverse mode
    chain_rule = (force_work_derivatives(model, forces)[1] + ca.hessian(ca.SX(rest), model.q)[0],
                  ca.gradient(work, model.q))
    taken = _count(hess, grad)
    assert taken <= min(_count(ref_hess, ref_grad), _count(*chain_rule)), taken
    if mix == "forces alone":
        assert taken < _count(ref_hess, ref_grad)


def test_chain_rule_hessian_costs_at_most_two_thirds_of_casadi_hessian_on_a_flexure():
    chain = CHAINS["cantilever"]
    model, force = chain.model(), ca.SX.sym("F", 3)
    hess = force_work_derivatives(model, [("tip", force)])[1]
    ref = ca.hessian(ca.dot(force, model.points["tip"][1]), model.q)[0]
    mine = ca.Function("a", [model.q, model.p, force], [hess]).n_instructions()
    theirs = ca.Function("b", [model.q, model.p, force], [ref]).n_instructions()
    assert mine < 2 / 3 * theirs, (mine, theirs)


def test_a_chain_of_pins_alone_keeps_casadi_hessian():
    chain = SpatialChain([SpatialPin("a", stiffness=1.0), SpatialLink("l", length=1.0),
                          SpatialPin("b", axis=(1.0, 0.0, 0.0), stiffness=1.0)],
                         points={"tip": SpatialPoint("b", at=(0.5, 0.0, 0.0))})
    model = chain.model()
    assert not has_product(model, "tip")
    assert SpatialForce("tip", (0.0, 1.0, 0.0)).point_forces(model, ca.SX.sym("v", 3)) is None


@pytest.mark.parametrize("name", CHAINS)
def test_chain_rule_hessian_of_forces_at_every_point_at_once_equals_casadi_hessian(name):
    # One pass for all the forces: a step's terms read the sums over the points beyond it.
    chain = CHAINS[name]
    model, p = chain.model(), chain.parameters()
    points = list(chain.points)
    forces = ca.SX.sym("F", 3, len(points))
    pairs = [(pt, forces[:, i]) for i, pt in enumerate(points)]
    grad, hess = force_work_derivatives(model, pairs)
    work = sum(ca.dot(f, model.points[pt][1]) for pt, f in pairs)
    ref_hess, ref_grad = ca.hessian(work, model.q)
    f = ca.Function("f", [model.q, model.p, forces], [hess, grad, ref_hess, ref_grad])
    rng = np.random.default_rng(7)
    for seed in range(3):
        values = rng.normal(size=(3, len(points)))
        h, g, rh, rg = (np.array(x) for x in f(_random_q(chain, seed), p, values))
        np.testing.assert_allclose(h, rh, rtol=0, atol=2e-14 * np.abs(rh).max())
        np.testing.assert_allclose(g, rg, rtol=0, atol=2e-14 * np.abs(rg).max())


def test_forces_on_one_strip_share_the_chain_rule_pass():
    # A second force at the tip's frame costs its sums, not a second pass over the steps.
    chain = SpatialChain([_flex("f", n=(4, 4, 4))],
                         points={"tip": SpatialPoint("f"),
                                 "edge": SpatialPoint("f", at=(0.0, 0.05, 0.0))})
    model = chain.model()
    one, two = ca.SX.sym("a", 3), ca.SX.sym("b", 3)

    def size(pairs):
        hess = force_work_derivatives(model, pairs)[1]
        return ca.Function("h", [model.q, model.p, one, two], [hess]).n_instructions()

    single, both = size([("tip", one)]), size([("tip", one), ("edge", two)])
    assert both < 1.05 * single, (single, both)
