r"""Named entries of the parameter vector and of the load values: the design vocabulary.

Every number of an assembly is an entry of its parameter vector ``p``
(:meth:`~sc_casadi.model.assembly.Chain.parameters`) and every number of a load list an
entry of its stacked values (:func:`~sc_casadi.model.loads.load_values`). This module names
them with the key paths of the results,

============================================ ===============================================
name                                         entry
============================================ ===============================================
``base.x``, ``base.y``, ``base.angle``       the ground (a chain's base) pose (angle in rad)
``chains.C.x`` ``.y`` ``.angle``             the base pose of chain ``C`` of a mechanism
``elements.F.length`` ``.EI``                flexure ``F``; also ``.mass_per_length``
``elements.K.length`` ``.angle``             link ``K`` (angle in rad); ``.mass``,
                                             ``.com_x``, ``.com_y``
``elements.P.stiffness`` ``.rest_angle``     pin ``P`` (rest angle in rad)
``points.N.at_x`` ``.at_y`` (``.s``)         point ``N``'s local ``at`` (its arc length)
``springs.S.stiffness`` ``.rest_length``     spring ``S`` of a mechanism
``constraints.C.0`` ...                      constraint ``C``'s parameters, in order
``loads.I.fx`` ``.fy``                       force ``I`` (its index in the load list)
``loads.I.value`` / ``.tension`` / ``.gx``   a moment / a tendon / gravity (``.gy``)
============================================ ===============================================

A spatial assembly (``space == "spatial"``) names its numbers alike: ``base.x`` ``.y`` ``.z``
``.roll`` ``.pitch`` ``.yaw`` (rad), a flexure's ``.length`` ``.GJ`` ``.EI_y`` ``.EI_z``
``.rest_twist`` ``.rest_curvature_y`` ``.rest_curvature_z`` ``.mass_per_length``, a link's
``.d`` ``.theta`` ``.a`` ``.alpha`` ``.mass`` ``.com_x`` ``.com_y`` ``.com_z``, a pin's
``.axis_x`` ``.axis_y`` ``.axis_z`` ``.stiffness`` ``.rest_angle``, a point's ``.at_x``
``.at_y`` ``.at_z`` (``.s``), a force's ``loads.I.fx`` ``.fy`` ``.fz``, a moment's ``.mx``
``.my`` ``.mz``, gravity's ``.gx`` ``.gy`` ``.gz``; :func:`with_parameters` rebuilds its
elements, points, springs and bases from ``p`` (a constraint's numbers must keep their
values).

and maps them back: :func:`with_parameters` rebuilds the assembly that a parameter vector
describes (the inverse of ``parameters()``), as
:func:`~sc_casadi.model.loads.with_values` rebuilds loads.

Examples
--------
>>> from sc_casadi import Chain, Flexure, Point, Tendon
>>> from sc_casadi.model.parameters import load_value_names, parameter_index, with_parameters
>>> chain = Chain([Flexure("beam", length=1.0, EI=2.0)], points={"tip": Point("beam")})
>>> i = parameter_index(chain, "elements.beam.EI")
>>> float(chain.parameters()[i])
2.0
>>> p = chain.parameters(); p[i] = 5.0
>>> with_parameters(chain, p).element("beam").EI
5.0
>>> load_value_names([Tendon(3.0, ("tip", "base_pt"))])
('loads.0.tension',)
"""

import math
from dataclasses import replace

import numpy as np

from ..errors import ModelError
from .assembly import Chain, Point
from .flexure import Flexure
from .links import Link, Pin
from .mechanism import Mechanism
from .se2 import Pose

__all__ = ["parameter_names", "parameter_index", "load_value_names", "load_value_index",
           "with_parameters"]

_ELEMENT_FIELDS = {
    "flexure": ("length", "EI", "mass_per_length"),
    "link": ("length", "angle", "mass", "com_x", "com_y"),
    "pin": ("stiffness", "rest_angle"),
}
_LOAD_FIELDS = {"force": ("fx", "fy"), "moment": ("value",), "tendon": ("tension",),
                "gravity": ("gx", "gy")}


_SPATIAL_FIELDS = {
    "flexure": ("length", "GJ", "EI_y", "EI_z", "rest_twist", "rest_curvature_y",
                "rest_curvature_z", "mass_per_length"),
    "link": ("d", "theta", "a", "alpha", "mass", "com_x", "com_y", "com_z"),
    "pin": ("axis_x", "axis_y", "axis_z", "stiffness", "rest_angle"),
}
_SPATIAL_LOAD_FIELDS = {"force": ("fx", "fy", "fz"), "moment": ("mx", "my", "mz"),
                        "tendon": ("tension",), "gravity": ("gx", "gy", "gz")}
_SPATIAL_BASE = ("x", "y", "z", "roll", "pitch", "yaw")


def _spatial(assembly):
    return getattr(assembly, "space", "planar") == "spatial"


def _spatial_chain_names(chain, base):
    names = [f"{base}.{f}" for f in _SPATIAL_BASE]
    for e in chain.elements:
        names += [f"elements.{e.name}.{f}" for f in _SPATIAL_FIELDS[e.kind]]
    for pname, pt in chain.points.items():
        names += [f"points.{pname}.{f}" for f in ("at_x", "at_y", "at_z", "s")[:pt.n_parameters]]
    return names


def _spatial_names(assembly):
    if not hasattr(assembly, "chains"):
        return tuple(_spatial_chain_names(assembly, "base"))
    names = [f"base.{f}" for f in _SPATIAL_BASE]
    for cname, chain in assembly.chains.items():
        names += _spatial_chain_names(chain, f"chains.{cname}")
    for pname, pt in assembly.points.items():
        if pname not in assembly.own_points:
            names += [f"points.{pname}.{f}"
                      for f in ("at_x", "at_y", "at_z", "s")[:pt.n_parameters]]
    for sname in assembly.springs:
        names += [f"springs.{sname}.stiffness", f"springs.{sname}.rest_length"]
    for cname, con in assembly.constraints.items():
        names += [f"constraints.{cname}.{i}" for i in range(con.n_parameters)]
    return tuple(names)


def _spatial_rebuilt(assembly, p):
    """The spatial assembly with its flexures' and points' numbers from ``p``; any other
    number of ``p`` must equal the assembly's (a ModelError naming it)."""
    names, old = _spatial_names(assembly), assembly.parameters()
    values = dict(zip(names, (float(x) for x in p)))
    before = dict(zip(names, (float(x) for x in old)))
    kept = [n for n, a, b in zip(names, old, p) if a != b and n.startswith("constraints.")]
    if kept:
        raise ModelError(f"{kept[0]!r} is not a number a spatial design can vary (move the "
                         "points the constraint joins instead)")

    def flexure(e):
        v = [values[f"elements.{e.name}.{f}"] for f in _SPATIAL_FIELDS[e.kind]]
        if e.kind == "pin":
            return replace(e, axis=tuple(v[:3]), stiffness=v[3],
                           rest_angle_deg=math.degrees(v[4]))
        if e.kind == "link":  # its length or DH numbers; a default com follows them
            d, th, a, al, mass, *com = v
            default = e.com is None and all(abs(c - before[f"elements.{e.name}.com_{x}"])
                                            <= 1e-15 * max(1.0, abs(c))
                                            for c, x in zip(com, "xyz"))
            dh = None if e.dh is None and d == th == al == 0.0 else (
                d, math.degrees(th), a, math.degrees(al))
            return replace(e, length=a if dh is None else None, dh=dh, mass=mass,
                           com=None if default else tuple(com))
        return replace(e, length=v[0], GJ=v[1], EI_y=v[2], EI_z=v[3],
                       rest_curvature=(v[4], v[5], v[6]), mass_per_length=v[7], splits=())

    def base(b, prefix):
        v = [values[f"{prefix}.{f}"] for f in _SPATIAL_BASE]
        return replace(b, x=v[0], y=v[1], z=v[2], rpy_deg=tuple(math.degrees(a) for a in v[3:]))

    def spring(sname, sp):
        k, rest = values[f"springs.{sname}.stiffness"], values[f"springs.{sname}.rest_length"]
        return replace(sp, stiffness=k, rest_length=None if sp.rest_length is None
                       and rest == 0.0 else rest)

    def point(pname, pt):
        v = [values.get(f"points.{pname}.{f}") for f in ("at_x", "at_y", "at_z", "s")]
        return replace(pt, at=(v[0], v[1], v[2]), s=v[3] if pt.s is not None else None)

    def chain(c, prefix):
        return type(c)([flexure(e) for e in c.elements], base=base(c.base, prefix),
                       points={n: point(n, pt) for n, pt in c.points.items()})

    if not hasattr(assembly, "chains"):
        return chain(assembly, "base")
    return type(assembly)(
        {c: chain(ch, f"chains.{c}") for c, ch in assembly.chains.items()},
        mounts=dict(assembly.mounts),
        points={n: point(n, pt) for n, pt in assembly.points.items()
                if n not in assembly.own_points},
        springs={n: spring(n, sp) for n, sp in assembly.springs.items()},
        constraints=dict(assembly.constraints), base=base(assembly.base, "base"))


def _spatial_elements(assembly):
    if not hasattr(assembly, "chains"):
        return assembly.elements
    return tuple(e for c in assembly.chains.values() for e in c.elements)


def _chain_names(chain, base):
    names = [f"{base}.x", f"{base}.y", f"{base}.angle"]
    for e in chain.elements:
        names += [f"elements.{e.name}.{f}" for f in _ELEMENT_FIELDS[e.kind]]
    for pname, pt in chain.points.items():
        names += [f"points.{pname}.{f}" for f in ("at_x", "at_y", "s")[:pt.n_parameters]]
    return names


def parameter_names(assembly):
    """The name of every entry of ``assembly.parameters()``, in order (a tuple of str)."""
    if _spatial(assembly):
        return _spatial_names(assembly)
    if isinstance(assembly, Chain):
        return tuple(_chain_names(assembly, "base"))
    names, own = ["base.x", "base.y", "base.angle"], set()
    for cname, chain in assembly.chains.items():
        names += _chain_names(chain, f"chains.{cname}")
        own.update(chain.points)
    for pname, pt in assembly.points.items():
        if pname not in own:
            names += [f"points.{pname}.{f}" for f in ("at_x", "at_y", "s")[:pt.n_parameters]]
    for sname in assembly.springs:
        names += [f"springs.{sname}.stiffness", f"springs.{sname}.rest_length"]
    for cname, con in assembly.constraints.items():
        names += [f"constraints.{cname}.{i}" for i in range(con.n_parameters)]
    return tuple(names)


def _index(names, name, what):
    if name in names:
        return names.index(name)
    if not names:
        raise ModelError(f"{what} {name!r} does not exist (there are none)")
    raise ModelError(f"{what} {name!r} does not exist; the {what}s are: {', '.join(names)}")


def parameter_index(assembly, name):
    """The index of the parameter ``name`` (see the module table) in ``assembly.parameters()``;
    a ModelError naming the existing ones if there is none."""
    return _index(parameter_names(assembly), name, "parameter")


def load_value_names(loads):
    """The name of every entry of ``load_values(loads)``: ``loads.I.FIELD``."""
    return tuple(f"loads.{i}.{f}" for i, load in enumerate(loads)
                 for f in (_SPATIAL_LOAD_FIELDS if getattr(load, "size", 0) == 3 or (
                     load.kind == "tendon" and type(load).__name__.startswith("Spatial"))
                     else _LOAD_FIELDS)[load.kind])


def load_value_index(loads, name):
    """The index of the load value ``name`` (``loads.I.FIELD``) in ``load_values(loads)``."""
    return _index(load_value_names(loads), name, "load value")


def _rebuild_chain(chain, p, i):
    base = Pose(float(p[i]), float(p[i + 1]), float(p[i + 2]))
    i += 3
    elements = []
    for e in chain.elements:
        v = [float(x) for x in p[i:i + e.n_parameters]]
        i += e.n_parameters
        if isinstance(e, Flexure):
            # The splits follow the points: the rebuilt chain sets them (split_layout).
            elements.append(replace(e, length=v[0], EI=v[1], mass_per_length=v[2], splits=()))
        elif isinstance(e, Link):
            com = None if e.com is None and v[3:] == [v[0] / 2, 0.0] else (v[3], v[4])
            elements.append(replace(e, length=v[0], angle_deg=math.degrees(v[1]), mass=v[2],
                                    com=com))
        elif isinstance(e, Pin):
            elements.append(replace(e, stiffness=v[0], rest_angle_deg=math.degrees(v[1])))
        else:  # pragma: no cover - the element types are closed
            raise ModelError(f"element {e.name!r}: a {e.kind} cannot be rebuilt from parameters")
    points = {}
    for pname, pt in chain.points.items():
        points[pname], i = _point(pt, p, i)
    return Chain(elements, points=points, base=base), i


def _point(pt, p, i):
    v = [float(x) for x in p[i:i + pt.n_parameters]]
    return Point(pt.frame, (v[0], v[1]), v[2] if pt.s is not None else None), i + pt.n_parameters


def with_parameters(assembly, p):
    """The assembly whose ``parameters()`` is ``p`` (same structure and names).

    Constraint parameters are kept as they are (they must equal the entries of ``p``).
    """
    p = np.asarray(p, dtype=float).ravel()
    if p.size != assembly.parameters().size:
        raise ModelError(f"the parameter vector has {p.size} entries; the assembly has "
                         f"{assembly.parameters().size}")
    if _spatial(assembly):
        return _spatial_rebuilt(assembly, p)
    if isinstance(assembly, Chain):
        return _rebuild_chain(assembly, p, 0)[0]
    base = Pose(float(p[0]), float(p[1]), float(p[2]))
    chains, own, i = {}, set(), 3
    for cname, chain in assembly.chains.items():
        chains[cname], i = _rebuild_chain(chain, p, i)
        own.update(chain.points)
    points = {}
    for pname, pt in assembly.points.items():
        if pname not in own:
            points[pname], i = _point(pt, p, i)
    springs = {}
    for sname, s in assembly.springs.items():
        springs[sname] = replace(s, stiffness=float(p[i]), rest_length=float(p[i + 1]))
        i += 2
    return Mechanism(chains, mounts=dict(assembly.mounts), points=points, springs=springs,
                     constraints=dict(assembly.constraints), base=base)

