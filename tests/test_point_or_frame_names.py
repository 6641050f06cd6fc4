"""One rule for a name that is both a point and a frame, in the Python API as in a scenario.

A moment read such a name as the frame (``model.frames.get(name) or model.points[name]``)
while ``tangent_stiffness(at=...)`` and a design's ``compliance.NAME`` read it as the point;
the scenario layer refuses it at every key that takes either (build.point_or_frame,
tests/test_design_hostile.py). The API refuses it too, with a ModelError naming both and
the fix; an unambiguous name keeps its one reading.
"""

import pytest

from sc_casadi import (
    Chain,
    Flexure,
    Force,
    Mechanism,
    ModelError,
    Moment,
    Point,
    Target,
    optimize_design,
    solve_equilibrium,
    tangent_stiffness,
)
from sc_casadi.model.checks import point_or_frame

BOTH = "names both a point and a frame (the point 'beam' and the frame 'beam')"
FIX = "rename the point"


def _chain(point_name):
    """Two unit flexures ``beam`` and ``outer`` in series (EI 1), ``tip`` at the end of the
    outer one and a point ``point_name`` 0.5 beyond it on the same rigid end."""
    return Chain([Flexure("beam", 1.0, 1.0, n=4), Flexure("outer", 1.0, 1.0, n=4)],
                 points={"tip": Point("outer"), point_name: Point("outer", (0.5, 0.0))})


def test_a_moment_on_a_name_that_is_both_a_point_and_a_frame_is_refused_naming_both():
    for assembly in (_chain("beam"), Mechanism({"arm": _chain("beam")})):
        with pytest.raises(ModelError) as exc:
            solve_equilibrium(assembly, [Moment("beam", 0.5)])
        assert BOTH in str(exc.value) and FIX in str(exc.value)
        assert "moment on 'beam'" in str(exc.value)


def test_the_renamed_point_and_the_frame_each_keep_their_one_reading():
    # Frame 'beam' (the end of the first flexure): the moment bends only that flexure,
    # uniformly, by M L / EI = 0.5 rad; the tip turns with it. The point on the outer body:
    # the moment bends both flexures, the tip turns M (L1 + L2) / EI = 1.0 rad.
    on_frame = solve_equilibrium(_chain("mid"), [Moment("beam", 0.5)])
    on_point = solve_equilibrium(_chain("mid"), [Moment("mid", 0.5)])
    assert on_frame.frames["beam"].angle == pytest.approx(0.5, rel=1e-12)
    assert on_frame.points["tip"].angle == pytest.approx(0.5, rel=1e-12)
    assert on_point.points["tip"].angle == pytest.approx(1.0, rel=1e-12)


def test_stiffness_at_a_name_that_is_both_is_refused_naming_both():
    chain = _chain("beam")
    res = solve_equilibrium(chain, [Force("tip", (0.0, 0.01))])
    assert res.converged
    with pytest.raises(ModelError) as exc:
        tangent_stiffness(res, at="beam")
    assert BOTH in str(exc.value) and FIX in str(exc.value)
    # renamed, each has its linear-beam compliance along y at rest: the frame 'beam' ends a
    # cantilever of L = 1, L^3 / 3 EI; the point sits a = 0.5 beyond the tip of L = 2 on the
    # rigid body there, (L^3 / 3 + a L^2 + a^2 L) / EI
    res = solve_equilibrium(_chain("mid"), [Force("tip", (0.0, 0.0))])
    at_frame = tangent_stiffness(res, at="beam").cartesian_compliance[1, 1]
    at_point = tangent_stiffness(res, at="mid").cartesian_compliance[1, 1]
    assert at_frame == pytest.approx(1.0 / 3.0, rel=1e-9)
    assert at_point == pytest.approx(8.0 / 3.0 + 0.5 * 4.0 + 0.25 * 2.0, rel=1e-9)


def test_a_design_compliance_at_a_name_that_is_both_is_refused_naming_both():
    with pytest.raises(ModelError) as exc:
        optimize_design(_chain("beam"), [Force("tip", (0.0, 0.01))],
                        {"elements.beam.EI": (0.5, 2.0)}, [], minimize="compliance.beam.y")
    assert BOTH in str(exc.value) and FIX in str(exc.value)
    with pytest.raises(ModelError) as exc:
        optimize_design(_chain("beam"), [Force("tip", (0.0, 0.01))],
                        {"elements.beam.EI": (0.5, 2.0)},
                        [Target.bound("stiffness.beam.y", lower=1.0)])
    assert BOTH in str(exc.value)


def test_point_or_frame_reads_a_name_that_is_one_of_them_and_none_otherwise():
    assert point_or_frame("tip", {"tip": 0}, ("base", "beam"), "x") == "point"
    assert point_or_frame("beam", {"tip": 0}, ("base", "beam"), "x") == "frame"
    assert point_or_frame("nope", {"tip": 0}, ("base", "beam"), "x") is None
    with pytest.raises(ModelError, match=FIX):
        point_or_frame("beam", {"beam": 0}, ("base", "beam"), "x")
