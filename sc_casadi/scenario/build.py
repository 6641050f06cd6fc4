"""Gate 4: cross references and construction: a validated file becomes the model objects.

Cross references (points on existing frames, loads on existing points and frames, joint names
of ``initial``) are checked by the model constructors; their
:class:`~sc_casadi.errors.ModelError` and :class:`~sc_casadi.errors.LoadError` become scenario
errors at the key path and line.

Every default of a key the file leaves out is the schema's
(:func:`~sc_casadi.scenario.schema.default` of its key path): the schema is the one place
the format's keys and defaults are written. Elements, loads and points are built from their
schema fragments (:func:`constructor_arguments`): each key of the fragment reaches the
constructor argument of its name through the builder's table (:data:`ELEMENT_ARGUMENTS`,
:data:`LOAD_ARGUMENTS`, :data:`POINT_ARGUMENTS`: only how its value is converted), so a key
added to the format and not to a table stops the build. The analyses' options are
completed by their kinds (:mod:`sc_casadi.scenario.options`).
"""

import numbers
from dataclasses import dataclass, field

import numpy as np

from ..errors import ScCasadiError, ScenarioError
from ..model.assembly import Chain, Point
from ..model.constraints import Circle, Closure, Contact, HalfPlane, Polygon
from ..model.contact_along import StripContact
from ..model.flexure import Flexure
from ..model.links import Link, Pin
from ..model.loads import Force, Gravity, Moment, Tendon, check_loads
from ..model.mechanism import Mechanism, Spring
from ..model.se2 import Pose
from .messages import did_you_mean
from .options import References, complete_options, perturbation_options
from .schema import ELEMENT, LOAD, POINT, default
from .spatial import build_spatial, is_spatial
from .yamlio import format_path, raise_all

__all__ = ["Analysis", "MECHANISM_KEYS", "Scenario", "Variant", "build_scenario",
           "element_paths", "point_or_frame", "constructor_arguments", "constructor",
           "ELEMENT_ARGUMENTS", "LOAD_ARGUMENTS", "POINT_ARGUMENTS"]


# -- gate 4: cross references and construction ----------------------------------------------

def _items(seq):
    """``(index, kind, options)`` of a list of single-key items."""
    for i, item in enumerate(seq):
        (kind, options), = item.items()
        yield i, kind, ({} if options is None else options)


@dataclass(frozen=True)
class Analysis:
    """One analysis of a scenario, with its options completed by the defaults."""

    index: int
    kind: str
    options: dict
    path: str
    line: int | None


@dataclass(frozen=True)
class Scenario:
    """A validated scenario: the file's data, the built chain and loads, the analyses.

    ``chain``, ``loads`` and ``analyses`` are those of the file as written; with a
    ``variants`` key, ``variants`` holds one :class:`Variant` per item, each with its own
    built scenario (and :func:`run_scenario` runs those instead).
    """

    file: str
    name: str
    description: str
    units: dict
    data: dict = field(repr=False)
    chain: Chain = field(repr=False)
    loads: tuple = field(repr=False)
    analyses: tuple = ()
    lines: dict = field(default_factory=dict, repr=False)
    variants: tuple = ()
    auto_n: dict = field(default_factory=dict)  # flexure name -> tolerance, for n: auto
    contacts: dict = field(default_factory=dict)  # contacts along flexures: StripContact
    text: str = field(default="", repr=False)  # the file's text (a variant: its base file's)


@dataclass(frozen=True)
class Variant:
    """One item of ``variants``: the scenario with the overrides of ``set`` applied.

    Attributes
    ----------
    set : dict
        The overrides as written, key path text -> value, in file order.
    scenario : Scenario
        The variant's own validated scenario (its chain, loads and analyses).
    """

    index: int
    name: str
    description: str
    set: dict
    scenario: Scenario = field(repr=False)
    line: int | None = None



def _element_desc(e):
    if isinstance(e, Flexure):
        detail = {"smooth_curvature": f"n={e.n}", "discrete": f"segments={e.segments}",
                  "prbm": "1 coordinate"}[e.model]
        return f"flexure {e.name!r} ({e.model}, {detail})"
    return f"{e.kind} {e.name!r}"


def _wrap(doc, path, make, subjects=None):
    """Call a core constructor; its errors become scenario errors at ``path``, or at the key
    path of the item a :class:`ModelError` is about (``subjects``: ``(kind, name) -> path``)."""
    try:
        return make()
    except ScenarioError:
        raise
    except (ScCasadiError, ValueError, TypeError) as exc:
        subject = getattr(exc, "subject", ())
        if subjects and subject[:2] in subjects:
            path = subjects[subject[:2]] + subject[2:]
        raise doc.error(path, str(exc)) from None


def build_scenario(data, doc):
    if is_spatial(data):  # model.space: spatial (scenario/spatial.py)
        return finish(data, doc, *build_spatial(data, doc, _wrap, _unknown))
    model = data["model"]
    errors = []

    # Elements and names: the main chain, then the branches (a tree).
    names = {}  # frame name -> key path of where it is defined
    chains = [("main", None, ("model", "chain"), model["chain"], None)]
    for b, spec in enumerate(model.get("branches") or []):
        path = ("model", "branches", b)
        bname = spec["name"]
        if bname in ("base", "main") or bname in names:
            errors.append(doc.error(path + ("name",), f"the name {bname!r} is already used "
                                    f"{'(reserved)' if bname in ('base', 'main') else ''}; "
                                    "branch and element names must be unique"))
            continue
        names[bname] = path
        mount = spec.get("mount", default("model.branches[].mount"))
        chains.append((bname, mount, path + ("chain",), spec["chain"], spec.get("base", {})))
    built_chains = []
    for cname, mount, cpath, items, cbase in chains:
        elements = []
        for i, kind, opts in _items(items):
            path = cpath + (i, kind)
            name = opts.get("name", f"{kind}_{i}" if cname == "main" else f"{cname}_{kind}_{i}")
            npath = path + ("name",) if "name" in opts else path
            if name in ("base", "main"):
                errors.append(doc.error(npath, f"the name {name!r} is reserved for the base "
                                               "frame; choose another name"))
                continue
            if name in names:
                errors.append(doc.error(npath, f"the name {name!r} is already used by "
                                               f"{format_path(names[name])}; element names "
                                               f"must be unique (they name frames)"))
                continue
            names[name] = cpath + (i,)
            if (kind == "flexure" and "allowable_stress" in opts and "EI" in opts
                    and not ("E" in opts and "c" in opts)):
                errors.append(doc.error(path + ("allowable_stress",), (
                    "an allowable stress needs the flexure's stress, and EI alone gives none: "
                    "give E with width and thickness instead of EI, or E and c (the outer-fibre "
                    "distance) beside EI, or remove allowable_stress")))
            elements.append((i, kind, name, opts, path))
        built_chains.append((cname, mount, cpath, elements, cbase))
    raise_all(errors)

    built, per_chain = [], []
    for cname, mount, cpath, elements, cbase in built_chains:
        mine = [_wrap(doc, path, lambda k=kind, n=name, o=opts: _element(k, n, o))
                for _, kind, name, opts, path in elements]
        built += mine
        per_chain.append((cname, mount, cpath, mine, cbase))
    frames = ["base"]  # then each chain's: a branch's base frame takes the branch's name
    for k, (cname, _, _, mine, _) in enumerate(per_chain):
        frames += ([cname] if k else []) + [e.name for e in mine]
    for _, mount, cpath, _, _ in per_chain[1:]:
        if mount not in frames:
            errors.append(doc.error(cpath[:-1] + ("mount",), _unknown("frame", mount, frames)))
    raise_all(errors)
    joints = {e.name: e for e in built if e.nq > 0}
    by_name = {e.name: e for e in built}

    # Points.
    points = {}
    for pname, spec in (model.get("points") or {}).items():
        path = ("model", "points", pname)
        if spec["frame"] not in frames:
            errors.append(doc.error(path + ("frame",), _unknown("frame", spec["frame"], frames)))
            continue
        points[pname] = _wrap(doc, path, lambda s=spec: constructor("point")(
            **constructor_arguments(POINT, POINT_ARGUMENTS, "point", s)))
    raise_all(errors)
    point_names = list(points)

    base_pose = _pose(model.get("base", {}), "model.base")
    if not any(model.get(k) for k in MECHANISM_KEYS):
        chain = _wrap(doc, ("model",), lambda: Chain(
            [e for e in built], points=points, base=base_pose), _point_paths(points))
    else:
        chain = _mechanism(model, per_chain, points, frames, base_pose, doc, errors)
    strip_contacts = _strip_contacts(model, by_name, frames, doc, errors)
    raise_all(errors)
    # Loads.
    loads = []
    for i, kind, opts in _items(data.get("loads") or []):
        path = ("loads", i, kind)
        if kind == "force":
            if opts["at"] not in points:
                errors.append(doc.error(path + ("at",), _unknown("point", opts["at"],
                                                                 point_names)))
                continue
            loads.append(_wrap(doc, path, lambda o=opts: _load("force", o)))
        elif kind == "gravity":
            gravity = _wrap(doc, path, lambda o=opts: _load("gravity", o))
            _wrap(doc, path, lambda g=gravity: g.check(chain))  # at its own key path
            loads.append(gravity)
        elif kind == "moment":
            if not point_or_frame(opts["frame"], points, frames, path + ("frame",), doc,
                                  errors, "frame"):
                continue
            loads.append(_wrap(doc, path, lambda o=opts: _load("moment", o)))
        else:
            route = opts["route"]
            bad = False
            for j, pt in enumerate(route):
                if pt not in points:
                    errors.append(doc.error(path + ("route", j),
                                            _unknown("point", pt, point_names)))
                    bad = True
                elif j and route[j - 1] == pt:
                    errors.append(doc.error(path + ("route", j),
                                            f"the route passes {pt!r} twice in a row; "
                                            f"remove one"))
                    bad = True
            if not bad:
                loads.append(_wrap(doc, path, lambda o=opts: _load("tendon", o)))
    raise_all(errors)
    _wrap(doc, ("loads",), lambda: check_loads(loads, chain))

    return finish(data, doc, chain, loads, joints, by_name, points, point_names, frames,
                  strip_contacts)


def finish(data, doc, chain, loads, joints, by_name, points, point_names, frames,
           strip_contacts=()):
    """The analyses and the :class:`Scenario` of a built chain and its loads (planar or
    spatial), with its contacts along flexures (planar only)."""
    errors = []
    model = data["model"]
    # Analyses.
    analyses = []
    specs = data.get("analyses", default("analyses"))
    refs = References(point_names, frames, data.get("loads") or [],
                      lambda name, where: point_or_frame(name, points, frames, where, doc,
                                                         errors))
    for i, kind, opts in _items(specs):
        path = ("analyses", i, kind)
        if strip_contacts:
            _check_contact_analysis(kind, opts, path, model, doc, errors)
        starts = {}  # where the solver starts: the joints named, a mode
        if "initial" in opts:
            starts["initial"] = _initial(opts["initial"], joints, by_name,
                                         path + ("initial",), doc, errors)
        if "perturbation" in opts:
            if "initial" in opts:
                errors.append(doc.error(path + ("perturbation",),
                                        "give initial or perturbation, not both: both choose "
                                        "where the solver starts"))
            starts["perturbation"] = perturbation_options(kind, opts["perturbation"])
        # The kind's own options (scenario/options.py).
        full = complete_options(kind, opts, path, refs)
        full.update(starts)
        analyses.append(Analysis(i, kind, full, format_path(path), doc.line(path)))
    raise_all(errors)
    _check_load_scale(chain, loads, analyses, doc)

    units = {key: default("units." + key) for key in ("length", "force")}
    units.update(data.get("units", {}))
    return Scenario(
        file=doc.file,
        name=data["name"],
        description=data.get("description", default("description")),
        units=units,
        data=data,
        chain=chain,
        loads=tuple(loads),
        analyses=tuple(analyses),
        lines=dict(doc.lines),
        auto_n=_auto_n(model),
        contacts=strip_contacts,
    )


#: The largest dimensionless load a file may ask for: the loads' work over the chain's
#: length (times the largest load factor of its analyses) per unit of its elastic stiffness
#: (``Chain.stiffness_scale``). A strip at F L^2/EI = 1e3 already winds a few turns; beyond
#: this the products of the model's numbers reach the overflow of floating point (NaN bounds
#: in IPOPT) long before anything physical is computed.
MAX_LOAD_SCALE = 1e20


def load_scale(chain, loads, factor=1.0):
    """``sum |load| x lever / stiffness_scale``: forces and tendons times the chain's length
    (its elements' and its points' offsets), moments as they are, gravity times the chain's
    mass and length; all times ``factor``."""
    points = getattr(chain, "points", {}) or {}
    length = chain.characteristic_length() + max(
        (float(np.linalg.norm(getattr(pt, "at", (0.0, 0.0)))) for pt in points.values()),
        default=0.0)
    mass = sum(float(getattr(e, "mass", 0.0) or 0.0)
               + float(getattr(e, "mass_per_length", 0.0) or 0.0) * e.extent()
               for e in chain.elements)
    work = 0.0
    for load in loads:  # planar or spatial: a force's or moment's value is a vector there
        if load.kind == "force":
            work += float(np.linalg.norm(load.value)) * length
        elif load.kind == "moment":
            work += float(np.linalg.norm(load.value))
        elif load.kind == "tendon":
            work += abs(float(load.tension)) * length
        elif load.kind == "gravity":
            work += float(np.linalg.norm(load.g)) * mass * length
    return work * abs(factor) / chain.stiffness_scale()


def _check_load_scale(chain, loads, analyses, doc):
    factors = [1.0]
    for a in analyses:
        o = a.options
        factors += list(o.get("load_factors") or ()) + [(o.get("path") or {}).get("max_factor")]
        if a.kind in ("equilibrium", "stiffness"):
            factors.append(o.get("load_factor"))
    factor = max(abs(float(f)) for f in factors if f is not None)
    with np.errstate(over="ignore", invalid="ignore"):
        scale = load_scale(chain, loads, factor)
    if not scale <= MAX_LOAD_SCALE:  # nan included
        raise doc.error(("loads",) if loads else ("model",), (
            f"the loads are {scale:.3g} times the chain's elastic stiffness (load x length / "
            f"(EI/L), at the largest load factor {factor:g}), beyond the {MAX_LOAD_SCALE:g} "
            f"the model computes with: no material bends that far, and the products of these "
            f"numbers overflow floating point; check the magnitudes (lengths, EI, forces, "
            f"gravity, masses and load factors), or rescale the units (e.g. mm and N)"))


def element_paths(model):
    """``{element name: (key path of its options, kind, options)}`` of a file's ``model``,
    every element named as :func:`build_scenario` names it."""
    out = {}
    chains = [("main", ("model", "chain"), model["chain"])] + [
        (b["name"], ("model", "branches", j, "chain"), b["chain"])
        for j, b in enumerate(model.get("branches") or [])]
    for cname, cpath, items in chains:
        for i, kind, opts in _items(items):
            name = opts.get("name", f"{kind}_{i}" if cname == "main" else f"{cname}_{kind}_{i}")
            out[name] = (cpath + (i, kind), kind, opts)
    return out


def _auto_n(model):
    """``{flexure name: tolerance}`` of the flexures given ``n: auto``."""
    return {name: float(opts.get("tolerance", default("model.chain[].flexure.tolerance")))
            for name, (_, kind, opts) in element_paths(model).items()
            if kind == "flexure" and opts.get("n") == "auto"}


MECHANISM_KEYS = ("branches", "springs", "closures", "contacts")


def _mechanism(model, per_chain, points, frames, base_pose, doc, errors):
    """The model as a :class:`Mechanism`: the main chain, branches, springs, constraints
    (``frames``: the frame names a scenario may refer to)."""
    chains, mounts = {}, {}
    for cname, mount, cpath, elements, cbase in per_chain:
        pose = Pose() if cbase is None else _pose(cbase, "model.branches[].base")
        chains[cname] = _wrap(doc, cpath, lambda e=elements, p=pose: Chain(e, base=p))
        mounts[cname] = mount or "base"
    names = set(points)

    def check_points(path, pnames):
        ok = True
        for j, pname in enumerate(pnames):
            if pname not in names:
                where = path + (j,) if len(pnames) > 1 else path
                errors.append(doc.error(where, _unknown("point", pname, sorted(names))))
                ok = False
        return ok

    springs, constraints, used = {}, {}, set()

    def claim(path, name):
        if name in used:
            errors.append(doc.error(path, f"the name {name!r} is used by another spring, "
                                          "closure or contact; give each its own name"))
            return False
        used.add(name)
        return True

    # Springs and closures both join two points: [a, b] under 'between'.
    pairs = (
        ("springs", "spring", springs,
         lambda a, b, s: Spring(a, b, float(s["stiffness"]), s.get("rest_length"))),
        ("closures", "closure", constraints,
         lambda a, b, s: Closure(
             a, b, s.get("kind", default("model.closures[].kind")),
             float(s.get("angle_deg", default("model.closures[].angle_deg"))))),
    )
    for key, prefix, into, make in pairs:
        for i, spec in enumerate(model.get(key) or []):
            path = ("model", key, i)
            name = spec.get("name", f"{prefix}_{i}")
            if check_points(path + ("between",), spec["between"]) and claim(path, name):
                into[name] = _wrap(doc, path, lambda s=spec, m=make: m(*s["between"], s))
    for i, spec in enumerate(model.get("contacts") or []):
        path = ("model", "contacts", i)
        name = spec.get("name", f"contact_{i}")
        if "flexure" in spec:  # a contact along a flexure: solved by solve_contact
            claim(path, name)
            continue
        if not (check_points(path + ("point",), [spec["point"]]) and claim(path, name)):
            continue
        surface = _surface(spec, path, frames, doc, errors)
        if surface is not None:
            constraints[name] = Contact(spec["point"], surface)
    raise_all(errors)
    subjects = _point_paths(points)
    for key in ("springs", "closures", "contacts"):
        for i, spec in enumerate(model.get(key) or []):
            prefix = {"springs": "spring", "closures": "closure", "contacts": "contact"}[key]
            subjects[("constraint", spec.get("name", f"{prefix}_{i}"))] = ("model", key, i)
    return _wrap(doc, ("model",), lambda: Mechanism(
        chains, mounts={c: m for c, m in mounts.items() if c != "main"}, points=points,
        springs=springs, constraints=constraints, base=base_pose), subjects)


def _surface(spec, path, frames, doc, errors):
    """The rigid surface of a contact entry (None, with the error noted, if its frame is
    unknown)."""
    shape = next(s for s in ("circle", "half_plane", "polygon") if s in spec)
    surf = spec[shape]
    frame = surf.get("frame", default(f"model.contacts[].{shape}.frame"))
    if frame not in frames:
        errors.append(doc.error(path + (shape, "frame"), _unknown("frame", frame, frames)))
        return None
    if shape == "circle":
        return _wrap(doc, path + (shape,), lambda: Circle(
            tuple(surf["center"]), float(surf["radius"]), frame))
    if shape == "half_plane":
        return _wrap(doc, path + (shape,), lambda: HalfPlane(
            tuple(surf["through"]), tuple(surf["normal"]), frame))
    return _wrap(doc, path + (shape,), lambda: Polygon(
        tuple(tuple(v) for v in surf["vertices"]), frame))


def _check_contact_analysis(kind, opts, path, model, doc, errors):
    """With contacts along flexures the analyses of ``CONTACT_ANALYSES`` run, each loaded
    by the contact solver (from rest; a sweep each step from the last)."""
    where = next(i for i, c in enumerate(model.get("contacts") or []) if "flexure" in c)
    if kind not in CONTACT_ANALYSES:
        errors.append(doc.error(path, (
            f"a model with a contact along a flexure (model.contacts[{where}]) runs the "
            f"{', '.join(CONTACT_ANALYSES[:-1])} and {CONTACT_ANALYSES[-1]} analyses, not "
            f"{kind}; remove this analysis or the contact")))
        return
    for key in ("initial", "perturbation", "load_steps"):
        if key in opts:
            errors.append(doc.error(path + (key,), (
                f"with a contact along a flexure (model.contacts[{where}]) the {kind} "
                f"is loaded by the contact solver, which takes no {key}; remove it")))


#: The analyses a model with a contact along a flexure runs.
CONTACT_ANALYSES = ("equilibrium", "sweep", "stiffness", "design")


def _strip_contacts(model, by_name, frames, doc, errors):
    """``{name: StripContact}`` of the contacts along flexures."""
    out = {}
    for i, spec in enumerate(model.get("contacts") or []):
        if "flexure" not in spec:
            continue
        path = ("model", "contacts", i)
        e = by_name.get(spec["flexure"])
        if not isinstance(e, (Flexure, Link)) or getattr(e, "model",
                                                          "smooth_curvature") != "smooth_curvature":
            what = ("no element" if e is None else f"a {e.kind}" if not isinstance(e, Flexure)
                    else f"a {e.model} flexure")
            flexures = [n for n, x in by_name.items() if isinstance(x, Flexure)]
            errors.append(doc.error(path + ("flexure",), (
                f"{spec['flexure']!r} is {what}; a contact along a flexure names a "
                "smooth-curvature flexure or a link" + (f" (flexures: {', '.join(flexures)})"
                                                        if flexures else ""))))
            continue
        surface = _surface(spec, path, frames, doc, errors)
        if surface is None:
            continue
        stations = int(spec.get("stations", default("model.contacts[].stations")))
        name = spec.get("name", f"contact_{i}")
        other = next((c for c in out.values() if c.flexure == e.name), None)
        if other is not None and other.surface.frame != surface.frame:
            errors.append(doc.error(path + (next(k for k in ("circle", "half_plane", "polygon")
                                                 if k in spec), "frame"), (
                f"the surfaces on flexure {e.name!r} are fixed in one frame: another contact "
                f"on it has {other.surface.frame!r}, this one {surface.frame!r}")))
            continue
        out[name] = _wrap(doc, path, lambda s=surface, n=stations, f=e.name:
                          StripContact(f, s, n))
    return out


def _point_paths(points):
    return {("point", name): ("model", "points", name) for name in points}


def _floats(v):
    return tuple(float(x) for x in v)


def _terms(v):
    return int(v)


def _as_written(v):
    return v


# How each key of an element's or a load's options (its schema fragment, schema.ELEMENT and
# schema.LOAD) reaches its constructor: the key is the constructor's argument of that name,
# its value converted by the function; None: not an argument, the builder reads it elsewhere
# (an element's name; a flexure's tolerance is n: auto's, see _auto_n). A key the schema has
# and this table does not stops every build of that kind (:func:`constructor_arguments`): a
# key added to the format cannot be forgotten here.
ELEMENT_ARGUMENTS = {
    "flexure": {"name": None, "length": float, "EI": float, "E": float, "width": float,
                "thickness": float, "c": float, "allowable_stress": float, "n": _terms,
                "tolerance": None, "model": str, "segments": int, "mass_per_length": float,
                "quadrature_nodes": int},
    "link": {"name": None, "length": float, "angle_deg": float, "mass": float, "com": _floats},
    "pin": {"name": None, "stiffness": float, "rest_angle_deg": float},
}
LOAD_ARGUMENTS = {
    "force": {"at": _as_written, "value": tuple},
    "moment": {"frame": _as_written, "value": _as_written},
    "tendon": {"tension": _as_written, "route": tuple},
    "gravity": {"g": tuple},
}
POINT_ARGUMENTS = {"frame": _as_written, "at": _floats, "s": float}


def constructor(kind):
    """The model class an element or load of ``kind`` is built as (looked up when called)."""
    return {"flexure": Flexure, "link": Link, "pin": Pin, "force": Force, "moment": Moment,
            "tendon": Tendon, "gravity": Gravity, "point": Point}[kind]


def constructor_arguments(fragment, convert, kind, opts):
    """The keyword arguments of a ``kind`` item's constructor from its options ``opts``: each
    key of its schema fragment (``fragment["properties"]``) that ``convert`` maps, its value
    given or else the schema's ``default`` (left out: neither). A key of the schema the
    table lacks raises a ``KeyError`` naming it, for every file of that kind."""
    kw = {}
    for key, sub in fragment["properties"].items():
        if key not in convert:
            raise KeyError(f"the builder does not read {kind}.{key}, a key of the scenario "
                           f"format: say in scenario/build.py how it reaches the {kind}")
        how = convert[key]
        if how is None:
            continue
        if key in opts:
            value = opts[key]
        elif "default" in sub:
            value = sub["default"]
        else:
            continue
        kw[key] = how(value)
    return kw


def _element(kind, name, o):
    if o.get("n") == "auto":  # n: auto starts at the default n
        o = {k: v for k, v in o.items() if k != "n"}
    kw = constructor_arguments(ELEMENT["properties"][kind], ELEMENT_ARGUMENTS[kind], kind, o)
    if kind == "flexure" and "EI" not in kw:
        return Flexure.from_section(name, kw.pop("length"), kw.pop("E"), kw.pop("width"),
                                    kw.pop("thickness"), **kw)
    return constructor(kind)(name, **kw)


def _load(kind, o):
    return constructor(kind)(**constructor_arguments(LOAD["properties"][kind],
                                                     LOAD_ARGUMENTS[kind], kind, o))


def _pose(spec, path):
    """The pose of a ``base`` mapping at key path ``path``, missing keys at their defaults."""
    return Pose.from_deg(*(float(spec.get(k, default(f"{path}.{k}")))
                           for k in ("x", "y", "angle_deg")))


def point_or_frame(name, points, frames, path, doc, errors, what="point or frame"):
    """The one rule of every key that takes a point or a frame (``moment.frame``,
    ``stiffness.at``, ``sweep.point``, a design's ``compliance.NAME`` / ``stiffness.NAME``):
    ``name`` is one of them, and not both -- a name that is both a point and a frame is
    refused there (the models would read it differently: a moment on the frame's body, a
    stiffness at the point), with the fix: rename the point. True if the name is good,
    else an error is appended at ``path``."""
    if name in points and name in frames:
        errors.append(doc.error(path, f"{name!r} names both a point and a frame, so this key "
                                      "would be ambiguous; rename the point (point and frame "
                                      "names are separate, but a key that takes either "
                                      "needs one of them)"))
        return False
    if name not in points and name not in frames:
        choices = frames if what == "frame" else list(points) + list(frames)
        errors.append(doc.error(path, _unknown(what, name, choices)))
        return False
    return True


def _unknown(what, name, choices):
    guess = did_you_mean(str(name), choices)
    hint = f"did you mean {guess!r}? " if guess else ""
    listing = ", ".join(choices) if choices else "(none defined)"
    plural = "points and frames" if what == "point or frame" else what + "s"
    return f"no {what} named {name!r}; {hint}the {plural} are: {listing}"


def _initial(spec, joints, by_name, path, doc, errors):
    out = {}
    for jname, values in spec.items():
        jpath = path + (jname,)
        if jname not in joints:
            if jname in by_name:
                errors.append(doc.error(jpath, f"{jname!r} is a {by_name[jname].kind}, which "
                                               f"has no coordinates; joints are: "
                                               f"{', '.join(joints) or '(none)'}"))
            else:
                errors.append(doc.error(jpath, _unknown("joint", jname, list(joints))))
            continue
        values = [float(values)] if isinstance(values, numbers.Real) else \
            [float(v) for v in values]
        size = joints[jname].nq
        if len(values) != size:
            errors.append(doc.error(jpath, f"has {len(values)} value"
                                           f"{'s' if len(values) != 1 else ''}; "
                                           f"{_element_desc(joints[jname])} has {size} "
                                           f"coordinate{'s' if size != 1 else ''}"))
            continue
        out[jname] = values
    return out
