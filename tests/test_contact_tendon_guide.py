"""A tendon guided along a contacted strip: a guide on the wrapped stretch of a strip pressed
on a mandrel, against the exact statics of the wrapped strip (the guide's force adds to the
mandrel's concentrated force there, the free stretch an exact elastica under the tip's loads,
solved here by shooting), and a tendon whose straight run along the strip folds the strip
up like a bowstring: a failure that says so, where and what to change."""

import math

import numpy as np
import pytest
import scipy.optimize

from sc_casadi import Chain, Flexure, Force, Point, Tendon
from sc_casadi.model.constraints import Circle
from sc_casadi.model.contact_along import StripContact, surface_gap, surface_normal
from sc_casadi.model.se2 import Pose
from sc_casadi.reference.mandrel import integrate_rod
from sc_casadi.solve.contact import solve_contact

R, PULLEY, TIP_FORCE = 0.8, np.array([0.3, -2.0]), np.array([0.0, -3.0])
MANDREL = Circle((0.0, -R), R)


def on_arc(s):
    th = s / R
    return (np.array([R * math.sin(th), R * math.cos(th) - R]),
            np.array([math.cos(th), -math.sin(th)]), np.array([math.sin(th), math.cos(th)]))


def exact_guided_wrap(tension, at):
    """The strip (L = EI = 1) on the mandrel with the tip force and a tendon from the pulley
    through a guide at ``at`` (centre line, on the wrap) to the tip: unknowns ``s*`` and the
    tip position, so that the free elastica from the arc at ``s*`` under the tip's loads
    (the force and the tendon's pull towards the guide) is straight at the tip and ends
    where the pull was aimed from."""
    guide, t_g, nu_g = on_arc(at)

    def tip_force(tip):
        u = guide - tip
        return TIP_FORCE + tension * u / np.linalg.norm(u)

    def shoot(s_star, force):
        r, _, _ = on_arc(s_star)
        return integrate_rod([-s_star / R, -1.0 / R, r[0], r[1]], s_star, 1.0, tuple(force), 1.0)

    def residual(x):
        s_star, tip = x[0], x[1:]
        end = shoot(s_star, tip_force(tip))
        return [end[1], end[2] - tip[0], end[3] - tip[1]]

    x = scipy.optimize.fsolve(residual, [0.43, 0.82, -0.5], xtol=1e-13)
    assert np.max(np.abs(residual(x))) < 1e-11
    s_star, tip = x[0], x[1:]
    f = tip_force(tip)
    e_pulley, e_tip = PULLEY - guide, tip - guide
    g = tension * (e_pulley / np.linalg.norm(e_pulley) + e_tip / np.linalg.norm(e_tip))
    r_star, t_star, nu_star = on_arc(s_star)
    t2 = float(f @ t_star)  # the tension on [at, s*]; no shear on the arc
    t1 = t2 + float(g @ t_g)  # and on [0, at]: it jumps by the guide's force along the strip
    p_guide, p_star = -float(g @ nu_g), -float(f @ nu_star)
    return dict(s_star=s_star, tip=tip, tip_force=f, guide_force=g, tensions=(t1, t2),
                concentrated=((at, p_guide), (s_star, p_star)),
                shape=lambda s: integrate_rod([-s_star / R, -1.0 / R, *r_star], s_star, s,
                                              tuple(f), 1.0))


def exact_guided_free(tension, at):
    """As :func:`exact_guided_wrap` with the guide on the free stretch (``at`` > ``s*``):
    unknowns ``s*``, the guide's and the tip's positions; the free elastica carries the tip's
    loads plus the guide's force up to the guide and the tip's beyond it."""

    def loads(guide, tip):
        u, w = guide - tip, PULLEY - guide
        f = TIP_FORCE + tension * u / np.linalg.norm(u)
        return f, tension * (w / np.linalg.norm(w) - u / np.linalg.norm(u))

    def shoot(x):
        s_star, guide, tip = x[0], x[1:3], x[3:]
        f, g = loads(guide, tip)
        r, _, _ = on_arc(s_star)
        mid = integrate_rod([-s_star / R, -1.0 / R, r[0], r[1]], s_star, at, tuple(f + g), 1.0)
        return mid, integrate_rod(mid, at, 1.0, tuple(f), 1.0)

    def residual(x):
        mid, end = shoot(x)
        return [*(mid[2:] - x[1:3]), end[1], *(end[2:] - x[3:])]

    x = scipy.optimize.fsolve(residual, [0.4, 0.65, -0.25, 0.8, -0.52], xtol=1e-13)
    assert np.max(np.abs(residual(x))) < 1e-11 and x[0] < at
    s_star, guide, tip = x[0], x[1:3], x[3:]
    f, g = loads(guide, tip)
    r_star, t_star, nu_star = on_arc(s_star)
    n1 = f + g
    mid = shoot(x)[0]

    def shape(s):
        if s <= at:
            return integrate_rod([-s_star / R, -1.0 / R, *r_star], s_star, s, tuple(n1), 1.0)
        return integrate_rod(mid, at, s, tuple(f), 1.0)
    return dict(s_star=s_star, tip=tip, tip_force=f, guide_force=g,
                tensions=(float(n1 @ t_star),), concentrated=((s_star, -float(n1 @ nu_star)),),
                regions=[0.0, s_star], shape=shape)


@pytest.mark.parametrize("at", [0.2, 0.7])
def test_a_tendon_guide_on_the_wrapped_or_the_free_stretch_against_the_exact_statics(at):
    # the guide on the wrap (0.2 L): its force adds to the mandrel's concentrated force there,
    # the tension jumping by its part along the strip; on the free stretch (0.7 L): the
    # elastica beyond the wrap carries it up to the guide
    tension = 0.5
    chain = Chain([Flexure("beam", length=1.0, EI=1.0, n=8)],
                  points={"pulley": Point("base", tuple(PULLEY)), "tip": Point("beam"),
                          "guide": Point("beam", s=at)})
    res = solve_contact(chain, [Force("tip", tuple(TIP_FORCE)),
                                Tendon(tension, ("pulley", "guide", "tip"))],
                        {"mandrel": StripContact("beam", MANDREL)})
    if at < 0.43:
        ref = exact_guided_wrap(tension, at)
        ref["regions"] = [0.0, at, at, ref["s_star"]]
    else:
        ref = exact_guided_free(tension, at)
    assert res.converged and res.method == "split", res.message
    c = res.contacts["mandrel"]
    tip = res.points["tip"]
    assert math.hypot(tip.x - ref["tip"][0], tip.y - ref["tip"][1]) < 1e-7
    regions = [v for r in c["regions"] for v in (r["from_s"], r["to_s"])]
    assert regions == pytest.approx(ref["regions"], abs=1e-5)
    assert c["tension"] == pytest.approx(list(ref["tensions"]), rel=1e-5)
    conc = sorted((f["s"], math.hypot(*f["force"])) for f in c["forces"]
                  if f["kind"] == "concentrated")
    assert len(conc) == len(ref["concentrated"])
    for (s, p), (rs, rp) in zip(conc, ref["concentrated"]):
        assert s == pytest.approx(rs, abs=1e-5) and p == pytest.approx(rp, rel=1e-4)
    # the resultant by statics of the strip beyond the clamp: the mandrel's force, the tip's
    # loads and the guide's balance the clamp's axial force (T1, 0) (the arc has no shear)
    clamp = np.array([ref["tensions"][0], 0.0])
    assert c["force"] == pytest.approx(list(clamp - ref["tip_force"] - ref["guide_force"]),
                                       rel=1e-4, abs=1e-6)
    # the free stretch is the exact elastica; no penetration anywhere (dense); no pull
    s, xy, _, _ = res.strip("mandrel", 2000)
    assert float(np.min(surface_gap(MANDREL, xy, Pose()))) > -1e-9
    free = s > ref["s_star"] + 1e-9
    exact = np.array([ref["shape"](v)[2:] for v in s[free][::40]])
    assert np.max(np.abs(xy[free][::40] - exact)) < 1e-6
    for f in c["forces"]:
        nu = surface_normal(MANDREL, xy[int(np.argmin(np.abs(s - f["s"])))][None, :], Pose())[0]
        assert float(np.dot(f["force"], nu)) >= -1e-9


@pytest.mark.slow  # one stalled load-stepping solve: about 15 s of CPU
def test_a_tendon_run_along_the_wrapped_finger_that_folds_it_like_a_bowstring_fails_saying_so():
    # scenarios/tendon-finger-on-cylinder.yaml's hard finger (L = 0.06 m as 1, T = 12 N as
    # 28.125 EI/L^2) with a guide at s = 0.005 m inside its wrap: the run from the guide to
    # the tip's tab compresses the strip by 28 EI/L^2, 2.4 times the stretch's Euler load; the
    # strip folds up, the run shrinks towards zero length and the load stepping stalls
    offset = 0.0004 / 0.06
    finger = Chain([Flexure("finger", length=1.0, EI=1.0, n=6)],
                   points={"pulley": Point("base", (1.2, -2.0)),
                           "guide": Point("finger", (0.0, -offset), s=1 / 12),
                           "tab": Point("finger", (0.0, -offset)), "tip": Point("finger")})
    res = solve_contact(finger, [Tendon(28.125, ("pulley", "guide", "tab"))],
                        {"object": StripContact("finger", MANDREL)})
    assert not res.converged
    message = res.message
    assert "likely cause: tendon loads[0]: its straight run from 'guide' (s = 0.0833333) to " \
        "'tab' (s = 1) along flexure 'finger' shrank from 0.9167 to" in message, message
    p_cr = math.pi ** 2 / (11 / 12) ** 2
    assert f"Euler load as a column is pi^2 EI/l^2 = {p_cr:.4g}" in message
    gap = math.pi / math.sqrt(28.125)
    assert f"lower the tension below {p_cr:.4g}, add guides between them at most " \
        f"pi sqrt(EI/T) = {gap:.4g} apart (each run below its Euler load), or route the run " \
        "to 'tab' from a point off the strip" in message
    # the advice followed: guides 0.32 L apart at most (under 0.59 L), the finger solves
    guides = {f"g{k}": Point("finger", (0.0, -offset), s=s)
              for k, s in enumerate((1 / 12, 0.4, 0.7))}
    guided = Chain([Flexure("finger", length=1.0, EI=1.0, n=6)],
                   points={**finger.points, **guides})
    res = solve_contact(guided, [Tendon(28.125, ("pulley", "g0", "g1", "g2", "tab"))],
                        {"object": StripContact("finger", MANDREL)})
    assert res.converged and res.stable, res.message


def test_a_tendon_run_that_compresses_the_wrap_beyond_its_guide_is_refused_naming_the_run():
    # the guided strip of the first test with a tendon of 6 EI/L^2: its run from the guide
    # (s = 0.2 L) to the tip compresses the wrap beyond the guide more than the tip force
    # stretches it (tension -4.0 there), which a frictionless convex surface cannot hold
    chain = Chain([Flexure("beam", length=1.0, EI=1.0, n=8)],
                  points={"pulley": Point("base", tuple(PULLEY)), "tip": Point("beam"),
                          "guide": Point("beam", s=0.2)})
    res = solve_contact(chain, [Force("tip", tuple(TIP_FORCE)),
                                Tendon(6.0, ("pulley", "guide", "tip"))],
                        {"mandrel": StripContact("beam", MANDREL)})
    assert not res.converged
    assert "compression along a contact region): not a contact equilibrium; tendon " \
        "loads[1]'s straight run from 'guide' (s = 0.2) to 'tip' (s = 1) compresses the " \
        "region [0.2, 0.5" in res.message, res.message
    assert "by its tension 6 (the strip lifts off there, a layout the split solve does not " \
        "reach yet): route it to the strip from a point off the strip, or lower it" \
        in res.message
