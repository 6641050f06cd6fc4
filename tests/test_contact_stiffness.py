"""The tangent stiffness of a strip in contact (sc_casadi/analysis/contact_stiffness.py), the
contact layout held, against central differences of the contact solve's load-displacement,
where every region end and point contact is solved anew (the region moving): equal to first
order, as the free-boundary condition makes them."""

import functools

import numpy as np
import pytest

from sc_casadi import Chain, Flexure, Force, Moment, Point
from sc_casadi.analysis.contact_stiffness import contact_stiffness
from sc_casadi.errors import ModelError
from sc_casadi.model.constraints import Circle, HalfPlane, Polygon
from sc_casadi.model.contact_along import StripContact
from sc_casadi.solve.contact import solve_contact


def beam(n):
    return Chain([Flexure("beam", length=1.0, EI=1.0, n=n)], points={"tip": Point("beam")})
APEX = (0.6, -0.2)
SURFACES = {
    "mandrel": Circle((0.0, -0.8), 0.8),
    "wedge": Polygon([APEX, (APEX[0] - 0.3, APEX[1] - 0.5), (APEX[0] + 0.3, APEX[1] - 0.5)]),
    "disc": Circle((0.45, -0.38), 0.3),
    "stop": HalfPlane((0.0, -0.3), (0.0, 1.0)),
}
H = 1e-4  # the step of the differences, over EI / L^2 (and EI / L for the moment)


def loads(push, dw=(0.0, 0.0, 0.0)):
    return [Force("tip", (0.0, -push)), Force("tip", (dw[0], dw[1])), Moment("beam", dw[2])]


@functools.cache
def solved(surface, push, n=6):
    return solve_contact(beam(n), loads(push), {"c": StripContact("beam", SURFACES[surface])})


def tip_pose(res):
    t = res.points["tip"]
    return np.array([t.x, t.y, t.angle])


def moving_region_compliance(surface, push, columns=(0, 1, 2), n=6, h=H):
    """Columns of d(x, y, angle)_tip / d(fx, fy, m)_tip by central differences of two contact
    solves each (from the equilibrium's layout, every region end solved anew)."""
    H = h
    base = solved(surface, push, n)
    contacts = {"c": StripContact("beam", SURFACES[surface])}
    out = {}
    for j in columns:
        dw = np.zeros(3)
        dw[j] = H
        ends = []
        for sign in (1.0, -1.0):
            r = solve_contact(beam(n), loads(push, sign * dw), contacts, start=base)
            assert r.converged and r.method == "split", r.message
            ends.append((tip_pose(r), r.layouts["c"]))
        out[j] = (ends[0][0] - ends[1][0]) / (2 * H)
        # the region moved between the two solves: the difference is the moving-region one
        out.setdefault("moved", 0.0)
        out["moved"] = max(out["moved"], max(
            abs(a.end - b.end) for a, b in zip(ends[0][1].pieces, ends[1][1].pieces)))
    return out


def gap(surface, push, n=6, columns=(0, 1, 2), points="held", h=H):
    """``(stiffness, moving, largest difference over the largest compliance)`` at the tip."""
    res = solved(surface, push, n)
    assert res.converged and res.method == "split", res.message
    st = contact_stiffness(res, at="tip", points=points)
    assert st.converged and not st.singular and st.message == ""
    fd = moving_region_compliance(surface, push, columns, n, h)
    c = st.cartesian_compliance
    return st, fd, max(np.max(np.abs(c[:, j] - fd[j])) for j in columns) / np.max(np.abs(c))


def test_held_layout_stiffness_on_a_mandrel_is_the_moving_regions_to_truncation():
    # F = 3 EI/L^2 lays the strip on the mandrel to s* = 0.42 L; its end moves with the load.
    # Exactly equal for the exact strip: at n = 8 the series' gap is 3.8e-9 (4.5e-6 at n = 6)
    st, fd, diff = gap("mandrel", 3.0, n=8)
    assert fd["moved"] > 1e-7  # the region end did move between the two solves
    assert diff < 1e-8
    # and the contact stiffens it: less compliant than the same strip free at that load
    free = solve_contact(beam(8), loads(3.0), {"c": StripContact("beam", Circle((0, -50), 1))})
    assert st.cartesian_compliance[1, 1] < 0.5 * contact_stiffness(free, "tip") \
        .cartesian_compliance[1, 1]


@pytest.mark.slow
def test_held_layout_stiffness_on_a_mandrel_falls_to_the_moving_regions_with_n():
    diffs = [gap("mandrel", 3.0, n=n)[2] for n in (4, 6, 8)]
    assert diffs[0] > 10 * diffs[1] > 100 * diffs[2]


@pytest.mark.slow
def test_held_layout_stiffness_of_a_strip_wrapped_far_is_the_moving_regions():
    # F = 30 EI/L^2: on the mandrel to s* = 0.9 L, in tension
    assert gap("mandrel", 30.0, n=8)[2] < 1e-7


def test_held_corner_differs_from_the_sliding_one_by_the_constraints_curvature_term():
    # the strip passes the wedge's apex: the section touching it moves along the strip with
    # the load. Held at a fixed section the constraint keeps the vertex on its tangent,
    # missing the sliding gap's curvature term: 6.0e-5 of the compliance, for every n
    _, fd, diff6 = gap("wedge", 3.0, n=6)
    assert fd["moved"] > 1e-7
    assert 3e-5 < diff6 < 1e-4


# The differences of contact solves resolve their own compliance to some 1e-8 with a step of
# 1e-3 (with 1e-4 the point contacts' own tolerance, 1e-9 L, shows at 7e-7).
SLIDE_H = 1e-3


@pytest.mark.parametrize("surface", ["wedge", "disc"])
def test_sliding_point_contact_stiffness_is_the_contact_paths_at_every_n(surface):
    # the held section misses 6e-5 (wedge) and 4.6e-2 (disc) of the path's compliance; with
    # the contact point free to slide the stiffness is the contact path's, to the
    # differences' own accuracy, at n = 4 and 6 alike
    for n in (4, 6):
        st, fd, diff = gap(surface, 3.0, n=n, points="sliding", h=SLIDE_H)
        assert fd["moved"] > 1e-6 and diff < 1e-7, (n, diff)
        held = contact_stiffness(solved(surface, 3.0, n), at="tip", points="held")
        c = st.cartesian_compliance
        assert np.max(np.abs(held.cartesian_compliance - c)) > 100 * diff * np.max(np.abs(c))
        assert np.allclose(st.cartesian_stiffness @ c, np.eye(3), atol=1e-9)


@pytest.mark.slow
def test_sliding_point_contact_compliance_converges_in_n():
    # the n = 4 and 6 compliances at the disc differ by more than 100 times the n = 6 and 8
    c = {n: contact_stiffness(solved("disc", 3.0, n), at="tip").cartesian_compliance
         for n in (4, 6, 8)}
    assert np.max(np.abs(c[4] - c[8])) > 100 * np.max(np.abs(c[6] - c[8]))
    assert gap("disc", 3.0, n=8, points="sliding", h=SLIDE_H)[2] < 1e-7


def test_contact_stiffness_refuses_an_unknown_points_mode():
    with pytest.raises(ModelError, match="'sliding' or 'held'"):
        contact_stiffness(solved("wedge", 3.0), at="tip", points="slide")


@pytest.mark.slow
def test_a_tip_on_a_flat_stop_is_rigid_across_the_stop_and_compliant_along_it():
    res = solved("stop", 3.0)
    st = contact_stiffness(res, at="tip")
    c = st.cartesian_compliance
    fd = moving_region_compliance("stop", 3.0, columns=(0,))
    assert np.allclose(c[:, 0], fd[0], rtol=0, atol=1e-6 * np.max(np.abs(c)))
    # across the stop the tip cannot move: the compliance has rank 2 and the note says so
    assert abs(c[1, 1]) < 1e-12 * np.max(np.abs(c)) and "rank 2" in st.message


def test_contact_stiffness_names_a_point_of_the_mechanism_given():
    res = solved("mandrel", 3.0)
    with pytest.raises(ModelError, match="'c~0.3'"):
        contact_stiffness(res, at="c~0.3")  # a station is not a point of the mechanism
    with pytest.raises(ModelError, match="needs a ContactResult"):
        contact_stiffness(res.equilibrium)


SCENARIO = """name: held
model:
  chain:
    - flexure: {name: beam, length: 1.0, EI: 1.0, n: 6}
  points: {tip: {frame: beam}}
  contacts:
    - name: c
      flexure: beam
      circle: {center: [0, -0.8], radius: 0.8}
loads:
  - force: {at: tip, value: [0.0, -3.0]}
analyses:
  - stiffness: {at: tip}
accuracy: {estimate: false}
"""


def test_the_stiffness_analysis_of_a_contact_model_is_the_held_layouts():
    from sc_casadi.scenario import parse_scenario, run_scenario
    from sc_casadi.scenario.analyses import kind
    from sc_casadi.scenario.results import validate_results

    sc = parse_scenario(SCENARIO)
    out = run_scenario(sc)
    (entry,) = out.results["analyses"]
    assert entry["converged"] and entry["layout_held"] and validate_results(out.results) is None
    api = contact_stiffness(solved("mandrel", 3.0), at="tip")
    assert np.allclose(entry["cartesian_compliance"], api.cartesian_compliance, rtol=1e-9,
                       atol=1e-12)
    eq = entry["equilibrium"]
    assert eq["contacts"]["c"]["regions"][0]["to_s"] == pytest.approx(0.4227, abs=1e-4)
    lines = kind("stiffness").summary_lines(entry, "m", "N")
    assert any("region ends held" in ln and "point contacts free to slide" in ln
               for ln in lines)
    (make,) = kind("stiffness").plots(sc, entry, "held")
    assert "region ends held" in make().axes[0].get_title()


def test_sliding_terms_solve_the_held_layouts_with_the_callers_solver_options(monkeypatch):
    # the held solves of the sliding terms take the options the contact was solved with
    # (before: the default solver options, whatever the caller gave)
    import sc_casadi.solve.contact as contact
    options = {"tol": 1e-11}
    res = solve_contact(beam(6), loads(3.0), {"c": StripContact("beam", SURFACES["wedge"])},
                        options=options)
    assert res.converged and res.options == options
    seen = []
    real = contact.LoadPath

    def spy(mech, loads, options=None, **kw):
        seen.append(options)
        return real(mech, loads, options, **kw)

    monkeypatch.setattr(contact, "LoadPath", spy)
    d, ecc = contact.sliding_terms(res, "tip")
    assert d.shape == (3, 1) and seen and all(o == options for o in seen)
