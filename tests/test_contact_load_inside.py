"""Loads along a contacted strip: a point force on the stretch that lies on a mandrel, or on
the free stretch beside it, against the exact answer (reference/mandrel.py,
solve_mandrel_with_load: the tension jumping at the load, the mandrel's concentrated force
under it; or the strip lifting off short of it)."""

import math

import numpy as np
import pytest

from sc_casadi import Chain, Flexure, Force, Point
from sc_casadi.model.constraints import Circle
from sc_casadi.model.contact_along import StripContact, surface_gap, surface_normal
from sc_casadi.model.se2 import Pose
from sc_casadi.reference.mandrel import solve_mandrel_with_load
from sc_casadi.solve.contact import solve_contact, sweep_contact

R = 0.8
MANDREL = Circle((0.0, -R), R)
CONTACTS = {"mandrel": StripContact("beam", MANDREL)}


def beam(at, n=8):
    return Chain([Flexure("beam", length=1.0, EI=1.0, n=n)],
                 points={"tip": Point("beam"), "guide": Point("beam", s=at)})


def on_wrap(g_normal, g_tangent, at):
    th = at / R
    nu, t = np.array([math.sin(th), math.cos(th)]), np.array([math.cos(th), -math.sin(th)])
    return tuple(-g_normal * nu + g_tangent * t)


def check_against(res, ref, tol_s=1e-5):
    assert res.converged, res.message
    c = res.contacts["mandrel"]
    tip = res.points["tip"]
    assert math.hypot(tip.x - ref.tip[0], tip.y - ref.tip[1]) < 1e-7
    regions = [(r["from_s"], r["to_s"]) for r in c["regions"] if r["to_s"] > r["from_s"]]
    assert len(regions) == len(ref.regions)
    for (a, b), (ra, rb) in zip(regions, ref.regions):
        assert a == pytest.approx(ra, abs=tol_s) and b == pytest.approx(rb, abs=tol_s)
    assert c["tension"] == pytest.approx(list(ref.tensions), rel=1e-5, abs=1e-6)
    conc = sorted((f["s"], math.hypot(*f["force"])) for f in c["forces"]
                  if f["kind"] == "concentrated")
    assert len(conc) == len(ref.concentrated)
    for (s, p), (rs, rp) in zip(conc, ref.concentrated):
        assert s == pytest.approx(rs, abs=tol_s) and p == pytest.approx(rp, rel=1e-4, abs=1e-6)
    assert c["force"] == pytest.approx(list(ref.resultant), rel=1e-4, abs=1e-6)
    # no penetration anywhere along the strip (dense), and never a pull
    s, xy, _, _ = res.strip("mandrel", 2000)
    assert float(np.min(surface_gap(MANDREL, xy, Pose()))) > -1e-9
    assert np.max(np.abs(xy - ref.position(s))) < 1e-6
    for f in c["forces"]:
        nu = surface_normal(MANDREL, xy[int(np.argmin(np.abs(s - f["s"])))][None, :], Pose())[0]
        assert float(np.dot(f["force"], nu)) >= -1e-9


def test_a_force_pressing_on_the_wrapped_stretch_splits_the_region_at_it_tension_jumping():
    # F = 3 EI/L^2 at the tip wraps the strip to s* = 0.4227 L; a force at s = 0.2 L pressing
    # (0.5 EI/L^2) and pulling along the strip (0.3): the region is [0, 0.2] and [0.2, s*],
    # the tension T1 = T2 + 0.3, the mandrel's concentrated force 0.5 under the load
    g = on_wrap(0.5, 0.3, 0.2)
    ref = solve_mandrel_with_load(3.0, g, 0.2, radius=R)
    assert ref.case == "pressed"
    res = solve_contact(beam(0.2), [Force("tip", (0.0, -3.0)), Force("guide", g)], CONTACTS)
    check_against(res, ref)
    assert res.contacts["mandrel"]["tension"][0] - res.contacts["mandrel"]["tension"][1] == \
        pytest.approx(0.3, rel=1e-6)


def test_a_force_at_mid_length_presses_the_strip_on_to_short_of_it():
    # no tip force: 6 EI/L^2 down at s = 0.5 L wraps the strip to s* = 0.2703 L, the free
    # stretch beyond the load straight
    ref = solve_mandrel_with_load(0.0, (0.0, -6.0), 0.5, radius=R)
    assert ref.case == "lifted"
    res = solve_contact(beam(0.5), [Force("guide", (0.0, -6.0))], CONTACTS)
    check_against(res, ref)


def test_a_force_on_the_free_stretch_beside_a_wrap_against_the_exact_answer():
    ref = solve_mandrel_with_load(3.0, (0.0, -1.5), 0.7, radius=R)
    assert ref.case == "lifted"
    res = solve_contact(beam(0.7), [Force("tip", (0.0, -3.0)), Force("guide", (0.0, -1.5))],
                        CONTACTS)
    check_against(res, ref)


def test_a_closing_grasp_whose_wrap_grows_past_the_load_crosses_it():
    # the tip force grows and the wrap's end moves from short of the load (at 0.3 L) to past
    # it: the region is rebuilt across the load and split there
    factors = [0.5, 0.8, 1.0]
    cases = sweep_contact(beam(0.3), [Force("tip", (0.0, -3.0)), Force("guide", (0.0, -0.3))],
                          CONTACTS, factors)
    kinds = []
    for lam, res in zip(factors, cases):
        ref = solve_mandrel_with_load(3.0 * lam, (0.0, -0.3 * lam), 0.3, radius=R)
        kinds.append(ref.case)
        check_against(res, ref)
    assert kinds[0] == "lifted" and kinds[-1] == "pressed"


def test_a_scenario_with_a_force_on_the_contacting_stretch_runs_to_the_exact_answer(tmp_path):
    # before: refused at solve time (exit 1); the file's strip (L = 0.1 m, EI = 1.3333e-3 N m^2)
    # on a mandrel of R = 0.08 m, 0.4 N at the tip and a force pressing at s = 0.02 m
    import json

    from sc_casadi.cli.main import main
    ei = 2.0e11 * 0.01 * 0.0002 ** 3 / 12
    g = tuple(float(v) * ei / 0.1 ** 2 for v in on_wrap(0.5, 0.3, 0.2))
    path = tmp_path / "pressed.yaml"
    path.write_text(f"""name: pressed-on-mandrel
units: {{length: m, force: N}}
model:
  chain:
    - flexure: {{name: strip, length: 0.1, E: 2.0e11, width: 0.01, thickness: 0.0002, n: 8}}
  points:
    tip: {{frame: strip}}
    press: {{frame: strip, s: 0.02}}
  contacts:
    - name: mandrel
      flexure: strip
      circle: {{center: [0.0, -0.08], radius: 0.08}}
loads:
  - force: {{at: tip, value: [0.0, {-3.0 * ei / 0.1 ** 2!r}]}}
  - force: {{at: press, value: [{g[0]!r}, {g[1]!r}]}}
analyses:
  - equilibrium: {{}}
""")
    assert main(["run", str(path), "--no-plots", "--out", str(tmp_path / "out")]) == 0
    entry = json.loads((tmp_path / "out" / "results.json").read_text())["analyses"][0]
    ref = solve_mandrel_with_load(3.0, on_wrap(0.5, 0.3, 0.2), 0.2, radius=R)
    regions = [v / 0.1 for r in entry["contacts"]["mandrel"]["regions"]
               for v in (r["from_s"], r["to_s"])]
    assert regions == pytest.approx([v for r in ref.regions for v in r], abs=1e-5)
    assert entry["points"]["tip"]["x"] / 0.1 == pytest.approx(ref.tip[0], abs=1e-7)
    assert entry["points"]["tip"]["y"] / 0.1 == pytest.approx(ref.tip[1], abs=1e-7)


def test_the_strips_weight_along_a_contact_is_refused_at_validation_with_key_path_and_line(
        tmp_path, capsys):
    # a distributed load on a contact region (the report holds the tension constant there)
    # is not supported: refused when the file is validated (exit 2), not at solve time
    from sc_casadi.cli.main import main
    from sc_casadi.errors import ModelError
    from sc_casadi.model.loads import Gravity
    path = tmp_path / "heavy.yaml"
    path.write_text("""name: heavy-strip
units: {length: m, force: N}
model:
  chain:
    - flexure: {name: strip, length: 0.1, E: 2.0e11, width: 0.01, thickness: 0.0002,
                mass_per_length: 0.02}
  points:
    tip: {frame: strip}
  contacts:
    - name: mandrel
      flexure: strip
      circle: {center: [0.0, -0.08], radius: 0.08}
loads:
  - force: {at: tip, value: [0.0, -0.4]}
  - gravity: {g: [0.0, -9.81]}
analyses:
  - equilibrium: {}
""")
    assert main(["validate", str(path)]) == 2
    err = capsys.readouterr().err
    assert "heavy.yaml:15: loads[1].gravity: contact 'mandrel'" in err, err
    assert "set the flexure's mass_per_length to 0" in err and "Traceback" not in err
    heavy = Chain([Flexure("beam", length=1.0, EI=1.0, mass_per_length=1.0)],
                  points={"tip": Point("beam")})
    with pytest.raises(ModelError, match="its weight along a contact region is not supported"):
        solve_contact(heavy, [Gravity((0.0, -1.0))], CONTACTS)


@pytest.mark.parametrize("at", [0.423, 0.43])
def test_a_force_just_past_the_wraps_end_leaves_it_just_short_of_the_load(at):
    # the plain wrap ends at 0.42271 L; a light force (0.2 EI/L^2) 3e-4 L and 7e-3 L beyond
    # it moves the end to 0.42273 and 0.42317 L, short of the load (before: a piece kept
    # 1e-3 L off a load, so the end could not get there and the region took the load)
    ref = solve_mandrel_with_load(3.0, (0.0, -0.2), at, radius=R)
    assert ref.case == "lifted" and at - 1e-2 < ref.s_star < at
    res = solve_contact(beam(at), [Force("tip", (0.0, -3.0)), Force("guide", (0.0, -0.2))],
                        CONTACTS)
    check_against(res, ref, tol_s=1e-7)


def test_a_moment_on_the_wrapped_stretch_is_no_contact_equilibrium_and_says_why():
    # the strip's moment on the surface is EI kappa_s on both sides of a load there, so a
    # couple cannot act on the wrapped stretch: the answer that keeps it wrapped on both
    # sides is refused with the couple and where it acts, not reported as an equilibrium
    from sc_casadi import Moment
    chain = beam(0.2)
    res = solve_contact(chain, [Force("tip", (0.0, -3.0)), Moment("guide", -0.5)], CONTACTS)
    assert not res.converged
    assert "a couple of -0.5 acts at s = 0.2 where the strip lies on the surface" in \
        res.message
