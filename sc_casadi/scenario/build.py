"""Gate 4: cross references and construction: a validated file becomes the model objects.

Cross references (points on existing frames, loads on existing points and frames, joint names
of ``initial``) are checked by the model constructors; their
:class:`~sc_casadi.errors.ModelError` and :class:`~sc_casadi.errors.LoadError` become scenario
errors at the key path and line.

Every default of a key the file leaves out is the schema's
(:func:`~sc_casadi.scenario.schema.default` of its key path): the schema is the one place
the format's keys and defaults are written. Every item of a file (elements, points, bases,
branches, springs, closures, contacts and their surfaces, loads) is built from its schema
fragment (:func:`constructor_arguments`): each key of the fragment reaches the constructor
argument of its name through the builder's table (:data:`ELEMENT_ARGUMENTS`,
:data:`LOAD_ARGUMENTS`, ... and the spatial format's ``SPATIAL_*_ARGUMENTS``: only how its
value is converted), so a key added to the format and not to a table stops the build.
Planar and spatial files are built by the one construction, from the fragments, tables and
model classes of their space (:data:`SPACES`). The analyses' options are completed by their
kinds (:mod:`sc_casadi.scenario.options`).
"""

import numbers
import re
from dataclasses import dataclass, field

import numpy as np

from ..errors import ScCasadiError, ScenarioError
from ..model import spatial as spatial_model
from ..model import spatial_constraints as spatial_joins
from ..model import spatial_loads
from ..model.assembly import Chain, Point, frame_bodies
from ..model.constraints import Circle, Closure, Contact, HalfPlane, Polygon
from ..model.contact_along import StripContact, start_problem, weight_refusal
from ..model.flexure import Flexure
from ..model.links import Link, Pin
from ..model.loads import Force, Gravity, Moment, Tendon, check_loads
from ..model.mechanism import Mechanism, Spring
from ..model.se2 import Pose
from ..model.spatial import FIELDS
from ..model.spatial_mechanism import SpatialMechanism
from . import schema as fmt
from . import spatial as spatial_fmt
from .messages import did_you_mean
from .options import References, complete_options, perturbation_options
from .schema import contact_analyses, contact_refused, default, mechanism_keys
from .spatial import is_spatial
from .yamlio import format_path, raise_all

__all__ = ["Analysis", "Scenario", "Variant", "build_scenario",
           "element_paths", "point_or_frame", "ground_names", "check_span", "is_span_unit",
           "span_kinds", "span_unit", "beyond_span", "MAX_LOAD_TURN", "LOAD_TURN_RULE",
           "load_turns", "largest_load_turn", "flexure_stiffness",
           "constructor_arguments", "constructor",
           "Space", "SPACES", "RESERVED"]  # and every table, *_ARGUMENTS (at the end)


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
    path of the item a :class:`ModelError` is about (``subjects``: ``(kind, name) -> path``),
    and at the item's key the message is about where the file gives it (the core words its
    errors ``pin 'wrist': axis is zero``, ``base.rpy_deg needs ...``: reported at
    ``....pin.axis``)."""
    try:
        return make()
    except ScenarioError:
        raise
    except (ScCasadiError, ValueError, TypeError) as exc:
        subject = getattr(exc, "subject", ())
        if subjects and subject[:2] in subjects:
            path = subjects[subject[:2]] + subject[2:]
        else:
            about = _ABOUT_KEY.match(str(exc))
            if about and tuple(path) + (about.group(1),) in doc.lines:
                path = tuple(path) + (about.group(1),)
        raise doc.error(path, str(exc)) from None


# The key a core error is about: after its item's words ("pin 'wrist': axis ...", "closure
# 'a'-'b': axis ...") or "base.", or quoted after the item's kind ("plane 'normal' is ...").
_ABOUT_KEY = re.compile(r"^(?:[a-z_]+ '[^']*'(?:-'[^']*')?: |base\.|[a-z_]+ '(?=[a-z_]+' ))"
                        r"([A-Za-z_][A-Za-z0-9_]*)(?![A-Za-z0-9_])")


def build_scenario(data, doc):
    """The :class:`Scenario` of a validated file (planar or ``model.space: spatial``): every
    element, point, branch, spring, closure, contact and load built from its schema fragment
    (:func:`constructor_arguments`), by the one construction of both spaces (:data:`SPACES`),
    errors at their key paths."""
    space = SPACES["spatial" if is_spatial(data) else "planar"]
    model = data["model"]
    errors = []
    check_span(data, doc)

    # Elements and names: the main chain, then the branches (a tree).
    chains = _named_chains(model, doc, errors)
    for _, _, _, elements in chains:
        for _, kind, _, opts, path in elements:
            if kind != "flexure" or "allowable_stress" not in opts:
                continue
            if space.name == "planar" and "EI" in opts and not ("E" in opts and "c" in opts):
                errors.append(doc.error(path + ("allowable_stress",), (
                    "an allowable stress needs the flexure's stress, and EI alone gives "
                    "none: give E with width and thickness instead of EI, or E and c (the "
                    "outer-fibre distance) beside EI, or remove allowable_stress")))
            elif space.name == "spatial" and "E" not in opts:
                errors.append(doc.error(path + ("allowable_stress",), (
                    "an allowable stress needs the flexure's stress, and EI_y, EI_z and GJ "
                    "give none: give the rectangle (E, width, thickness and G or nu) instead, "
                    "or remove allowable_stress")))
    raise_all(errors)
    per_chain = [(cname, cpath, spec, [
        _wrap(doc, path, lambda k=kind, n=name, o=opts: space.element(k, n, o))
        for _, kind, name, opts, path in elements]) for cname, cpath, spec, elements in chains]
    built = [e for *_, mine in per_chain for e in mine]
    frames = ["base"]  # then each chain's: a branch's base frame takes the branch's name
    for cname, cpath, spec, mine in per_chain:
        if spec is not None:
            mount = spec.get("mount", space.branch["properties"]["mount"]["default"])
            if mount not in frames:  # a frame of the chains listed before it
                errors.append(doc.error(cpath[:-1] + ("mount",),
                                        _unknown("frame", mount, frames)))
            frames.append(cname)
        frames += [e.name for e in mine]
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
        points[pname] = _wrap(doc, path, lambda s=spec: space.point(
            **constructor_arguments(space.point_fragment, POINT_ARGUMENTS, "point", s)))
    raise_all(errors)
    point_names = list(points)

    base = _wrap(doc, ("model", "base"), lambda: space.base(model.get("base") or {}))
    if not any(model.get(k) for k in mechanism_keys()):
        chain = _wrap(doc, ("model",), lambda: space.chain(built, points=points, base=base),
                      _point_paths(points))
    else:
        chain = _mechanism(model, per_chain, points, frames, base, space, doc, errors)
    strip_contacts = _strip_contacts(model, by_name, frames, space, doc, errors, chain)
    raise_all(errors)
    loads = _loads(data, chain, points, frames, space, doc, errors)
    for name, contact in strip_contacts.items():  # what the contact solver cannot take
        i = next((i for i, load in enumerate(loads) if load.kind == "gravity"), None)
        why = weight_refusal(name, by_name[contact.flexure], loads)
        if why is not None:
            raise doc.error(("loads", i, "gravity"), why)
    return finish(data, doc, chain, loads, joints, by_name, points, point_names, frames,
                  strip_contacts)


def _spans(value, sub, path, length=False):
    """``(key path, |number|)`` of every position and length of ``value`` (the file's data
    under schema ``sub``; :func:`~sc_casadi.scenario.schema.is_span_key`)."""
    if isinstance(value, dict):
        props, extra = sub.get("properties", {}), sub.get("additionalProperties")
        for key, v in value.items():
            s = props.get(key) or (extra if isinstance(extra, dict) else None)
            if s is not None:
                yield from _spans(v, s, path + (key,), fmt.is_span_key(key, s))
    elif isinstance(value, list) and isinstance(sub.get("items"), dict):
        for i, v in enumerate(value):
            yield from _spans(v, sub["items"], path + (i,), length)
    elif length and isinstance(value, numbers.Real) and not isinstance(value, bool):
        yield path, abs(float(value))


def is_span_unit(path, kinds):
    """Whether the key ``path`` is the length of an element of ``kinds`` (``("flexure",)``,
    or ``("link", "dh")`` in a model without flexures): a length :func:`check_span` measures
    the model's spans in (the shortest such one)."""
    return (len(path) > 1 and path[-1] in ("length", "a", "d") and path[-2] in kinds
            and "chain" in path)


def span_kinds(model):
    """The element kinds whose lengths are a ``model``'s unit of :func:`check_span`: its
    flexures', or without flexures its links' (``("link", "dh")``)."""
    kinds = {kind for *_, elements in _chain_elements(model) for _, kind, *_ in elements}
    return ("flexure",) if "flexure" in kinds else ("link", "dh")


def check_span(data, doc):
    """The one rule of positions and lengths (:data:`~sc_casadi.scenario.schema.SPAN_RULE`)
    of a file's ``data`` (planar or spatial): each at most
    :data:`~sc_casadi.scenario.schema.MAX_SPAN` times the shortest flexure's length
    (without flexures, the shortest link's); an error at each key path beyond it."""
    spans = list(_spans(data["model"], spatial_fmt.SPATIAL_MODEL if is_spatial(data)
                        else fmt.MODEL, ("model",)))
    unit = _span_unit(spans)
    raise_all([doc.error(p, beyond_span(v, unit, doc)) for p, v in spans
               if unit is not None and v > fmt.MAX_SPAN * unit[0]])


def _span_unit(spans):
    for kinds in (("flexure",), ("link", "dh")):
        sizes = [(v, p) for p, v in spans if is_span_unit(p, kinds) and v > 0]
        if sizes:
            return min(sizes, key=lambda size: size[0])
    return None


def span_unit(data):
    """``(length, key path)`` of the shortest flexure of a file's ``data`` (without
    flexures, of its shortest link): the unit of :func:`check_span`; None without either."""
    return _span_unit(list(_spans(data["model"], spatial_fmt.SPATIAL_MODEL
                                  if is_spatial(data) else fmt.MODEL, ("model",))))


def beyond_span(size, unit, doc):
    """The reason of :func:`check_span` for a position or length of ``size`` past
    :data:`~sc_casadi.scenario.schema.MAX_SPAN` times ``unit`` (:func:`span_unit`), or
    None within it."""
    if not size > fmt.MAX_SPAN * unit[0]:
        return None
    length, where = unit
    return (f"its size {size:g} is {size / length:.3g} times the shortest "
            f"{where[-2] if where[-2] != 'dh' else 'link'}'s length ({format_path(where)} = "
            f"{length:g}, line {doc.line(where)}), beyond the {fmt.MAX_SPAN:g} a model may "
            f"span: the round-off of its poses would pass {fmt.MAX_SPAN * 1.1e-16:.2g} of that "
            f"length; check the number (a mistyped exponent, a unit slip?) or model the parts "
            f"apart")


def _chain_elements(model):
    """``[(chain name, key path of its elements, its branch entry or None, [(index, kind,
    element name, options, key path)])]`` of the main chain and the branches: the one naming
    step (an element's ``name``, else its kind and index, ``flexure_0``, prefixed in a
    branch by the branch's name, ``finger_flexure_0``), unchecked."""
    chains = [("main", ("model", "chain"), None)] + [
        (spec["name"], ("model", "branches", b, "chain"), spec)
        for b, spec in enumerate(model.get("branches") or [])]
    return [(cname, cpath, spec, [
        (i, kind, opts.get("name", f"{kind}_{i}" if spec is None else f"{cname}_{kind}_{i}"),
         opts, cpath + (i, kind))
        for i, kind, opts in _items(model["chain"] if spec is None else spec["chain"])])
        for cname, cpath, spec in chains]


def _named_chains(model, doc, errors):
    """:func:`_chain_elements` with the names checked: a branch or element name reserved or
    used before is an error, noted in ``errors`` (and left out)."""
    names = {}  # frame name -> key path of where it is defined
    chains = []
    for cname, cpath, spec, elements in _chain_elements(model):
        if spec is not None:
            path = cpath[:-1]
            if cname in RESERVED or cname in names:
                errors.append(doc.error(path + ("name",), f"the name {cname!r} is " + (
                    "reserved" if cname in RESERVED else f"already used by "
                    f"{format_path(names[cname])}") + "; branch and element names must be "
                    "unique (they name frames)"))
                continue
            names[cname] = path
        chains.append((cname, cpath, spec, elements))
    out = []
    for cname, cpath, spec, named in chains:
        elements = []
        for i, kind, name, opts, path in named:
            npath = path + ("name",) if "name" in opts else path
            if name in RESERVED:
                errors.append(doc.error(npath, f"the name {name!r} is reserved for the base "
                                               "frame; choose another name"))
            elif name in names:
                errors.append(doc.error(npath, f"the name {name!r} is already used by "
                                               f"{format_path(names[name])}; element names "
                                               f"must be unique (they name frames)"))
            else:
                names[name] = cpath + (i,)
                elements.append((i, kind, name, opts, path))
        out.append((cname, cpath, spec, elements))
    return out


#: Frame names no element or branch may take: the base frame's, and the main chain's.
RESERVED = ("base", "main")


def _loads(data, chain, points, frames, space, doc, errors):
    """The loads of ``data``, each from its schema fragment, at their key paths."""
    loads = []
    gravity = None  # the key path of the first gravity load
    for i, kind, opts in _items(data.get("loads") or []):
        path = ("loads", i, kind)
        if kind == "gravity":
            if gravity is not None:
                errors.append(doc.error(path, (
                    f"a second gravity load: {format_path(gravity)} (line "
                    f"{doc.line(gravity)}) already gives gravity, and two would add up; give "
                    f"one gravity load with their sum as g, or remove one")))
                continue
            gravity = path
        if kind == "force" and opts["at"] not in points:
            errors.append(doc.error(path + ("at",), _unknown("point", opts["at"], list(points))))
            continue
        if kind == "moment" and not point_or_frame(opts["frame"], points, frames,
                                                   path + ("frame",), doc, errors, "frame"):
            continue
        if kind == "tendon" and not _route(opts["route"], points, path, doc, errors):
            continue
        load = _wrap(doc, path, lambda k=kind, o=opts: space.loads[k](**constructor_arguments(
            space.load["properties"][k], space.load_arguments[k], k, o)))
        _wrap(doc, path, lambda x=load: x.check(chain))  # at its own key path
        loads.append(load)
    raise_all(errors)
    _wrap(doc, ("loads",), lambda: check_loads(loads, chain))
    return loads


def _route(route, points, path, doc, errors):
    """Whether a tendon's route names points, none twice in a row (else errors noted)."""
    good = True
    for j, pt in enumerate(route):
        if pt not in points:
            errors.append(doc.error(path + ("route", j), _unknown("point", pt, list(points))))
            good = False
        elif j and route[j - 1] == pt:
            errors.append(doc.error(path + ("route", j),
                                    f"the route passes {pt!r} twice in a row; remove one"))
            good = False
    return good


def finish(data, doc, chain, loads, joints, by_name, points, point_names, frames,
           strip_contacts=()):
    """The analyses and the :class:`Scenario` of a built chain and its loads (planar or
    spatial), with its contacts along flexures (planar only)."""
    errors = []
    model = data["model"]
    # Analyses.
    analyses = []
    specs = data.get("analyses", default("analyses"))
    ground = ground_names(chain, points)
    refs = References(point_names, frames, data.get("loads") or [],
                      lambda name, where: point_or_frame(name, points, frames, where, doc,
                                                         errors),
                      lambda name, where, why: _check_moving(name, ground, points, frames,
                                                             where, why, doc, errors))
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


#: The largest dimensionless size of a load (:func:`load_turns`): the turn, in radians, it asks
#: of the flexures under it at their rest stiffness (a moment's M L/EI, a force's F L^2/EI, a
#: tendon's tension x offset x L/EI, gravity's weight x lever x L/EI, L/EI summed over the
#: flexures from the base to the load, each its softest of EI_y, EI_z and GJ in 3-D),
#: at the largest load factor the file applies. It is the angle rule's bound,
#: :data:`~sc_casadi.scenario.schema.MAX_ANGLE_RAD` (17,453 rad, 2,778 turns): a flexure
#: rolled further carries its angles with a round-off above the smallest tolerance, so no
#: answer there means anything (a joint's start, ``initial``, is refused beyond it too), and a
#: run spends minutes before it fails. Physical large deflections stay far below, a hundred
#: times and more: a strip rolled into ten full turns is M L/EI = 63 rad, a tip force of
#: F L^2/EI = 300 already lines a cantilever up with it. For forces, moments and gravity the
#: measure only overstates the real turn (it takes each flexure's softest direction, the
#: longest lever, and ignores what stiffens as it bends and what holds the chain in
#: parallel: closures, springs, contacts), so the bound is lenient; a tendon's lever is its
#: guides' offset, the moment it makes on a straight strip at rest.
MAX_LOAD_TURN = fmt.MAX_ANGLE_RAD

#: The largest dimensionless load a file may ask for: the loads' work over the chain's
#: length (times the largest load factor of its analyses) per unit of its elastic stiffness
#: (``Chain.stiffness_scale``). Beyond this the products of the model's numbers reach the
#: overflow of floating point (NaN bounds in IPOPT). It catches what :data:`MAX_LOAD_TURN`
#: measures as no turn (a load at no lever: on the ground, along a tendon's straight route).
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


def flexure_stiffness(element):
    """The softest rest stiffness of an element, energy per rad^2 (None for a rigid link or
    a free pin): a planar flexure's EI/L, a spatial one's smallest of EI_y/L, EI_z/L and
    GJ/L, a pin's spring."""
    if element.kind == "flexure":
        return min(float(getattr(element, key)) for key in ("EI", "EI_y", "EI_z", "GJ")
                   if getattr(element, key, None) is not None) / element.length
    stiffness = float(getattr(element, "stiffness", 0.0) or 0.0)
    return stiffness if element.kind == "pin" and stiffness > 0 else None


def _load_paths(chain):
    """``{frame name: (compliance, softest, reach)}`` of a chain or a tree of chains (planar
    or spatial), over the elements from the base to that frame (those a load on its body
    loads), in one walk: their rest compliance in series, ``sum 1 / k`` over the elastic
    ones (:func:`flexure_stiffness`; rad per unit moment), ``(k, element)`` of the softest
    of them (None if none is elastic), and their lengths plus the branches' base offsets on
    the way (the longest lever at rest)."""
    paths = {"base": (0.0, None, 0.0)}
    for frame, mount, sub in chain.subchains():
        compliance, softest, reach = paths[mount]
        if frame is not None:  # a branch: its base pose on its mount
            base = sub.base
            reach += float(np.linalg.norm([base.x, base.y, getattr(base, "z", 0.0)]))
            paths[frame] = (compliance, softest, reach)
        for e in sub.elements:
            k = flexure_stiffness(e)
            if k is not None:
                compliance += 1.0 / k
                softest = (k, e) if softest is None or k < softest[0] else softest
            reach += float(e.extent())
            paths[e.name] = (compliance, softest, reach)
    return paths


def load_turns(chain, loads, factor=1.0):
    r"""``[(measure, turn, element)]`` per load: the turn [rad] it asks at rest stiffness of
    the elastic elements under it (those from the base to where it acts, in series; a
    flexure's softest bending or twist, :func:`flexure_stiffness`), times ``factor``;
    ``measure`` names the quotient, ``element`` is the softest of them.

    .. math::

        |M|\, C, \quad |F|\, r\, C, \quad T\, d\, C, \quad
        \sum_b m_b |g|\, r_b\, C_b, \qquad C = \sum \frac{L}{EI}

    with ``C`` the rest compliance of the elements under the load (a tendon: under the
    farthest of its points; gravity: under each mass ``b``; where none is elastic, that of
    the chain's softest element), ``r`` the lever at rest (the lengths from the base to the
    point, plus its offset) and ``d`` a tendon's largest guide offset (its route points'
    ``at``; with every guide on the centre line, its points' levers). For one flexure
    ``C = L / EI``: a moment's M L/EI, a force's F L^2/EI. One walk over the chain.

    Examples
    --------
    >>> from sc_casadi import Chain, Flexure, Moment
    >>> chain = Chain([Flexure("a", 1.0, 0.5), Flexure("b", 1.0, 0.125)])
    >>> [(m, round(t, 9)) for m, t, _ in load_turns(chain, [Moment("b", 1.0)], 3.0)]
    [('M L/EI', 30.0)]
    """
    paths = _load_paths(chain)
    points = chain.points
    spare = min(((k, e) for e in chain.elements if (k := flexure_stiffness(e)) is not None),
                key=lambda size: size[0], default=(chain.stiffness_scale(), None))

    def under(frame):  # (compliance, softest element, reach) of a frame's body
        compliance, softest, reach = paths[frame]
        if softest is None:  # no elastic element under it: the chain's softest
            return 1.0 / spare[0], spare[1], reach
        return compliance, softest[1], reach

    def at(name):  # the same of a point, its reach its lever
        pt = points[name]
        compliance, softest, reach = under(pt.frame)
        return compliance, softest, reach + float(np.linalg.norm(pt.at))

    out = []
    for load in loads:
        if load.kind == "force":
            c, e, lever = at(load.at)
            out.append(("F L^2/EI", float(np.linalg.norm(load.value)) * lever * c, e))
        elif load.kind == "moment":
            c, e, _ = at(load.frame) if load.frame in points else under(load.frame)
            out.append(("M L/EI", float(np.linalg.norm(load.value)) * c, e))
        elif load.kind == "tendon":
            route = [at(name) for name in load.route]
            offset = max(float(np.linalg.norm(points[name].at)) for name in load.route)
            c, e, _ = max(route, key=lambda r: r[0])
            out.append(("T d L/EI", abs(float(load.tension)) * (
                offset or max(lever for *_, lever in route)) * c, e))
        elif load.kind == "gravity":
            turn, softest = 0.0, None
            for element in chain.elements:
                mass = (float(element.mass_per_length) * element.extent()
                        if element.kind == "flexure" else float(getattr(element, "mass", 0.0)))
                if mass > 0:
                    c, e, reach = under(element.name)
                    turn += mass * float(np.linalg.norm(load.g)) * reach * c
                    if e is not None and (softest is None or flexure_stiffness(e)
                                          < flexure_stiffness(softest)):
                        softest = e
            out.append(("m g L^2/EI", turn, softest))
    return [(m, t * abs(factor), e) for m, t, e in out]


#: The ``rule`` of the ScenarioError of :data:`MAX_LOAD_TURN` (a design's box of bounds
#: tells it from the other errors of its corner).
LOAD_TURN_RULE = "load turn"


def largest_load_turn(scenario):
    """The largest turn [rad] of :func:`load_turns` over a built scenario's loads, at the
    largest load factor of its analyses (0 without loads)."""
    factor, _ = _largest_factor(scenario.analyses)
    return max((turn for _, turn, _ in load_turns(scenario.chain, scenario.loads, factor)),
               default=0.0)


def _largest_factor(analyses):
    """``(factor, key path or None)``: the largest load factor any analysis applies (a
    sweep's ends, a buckling path's ``max_factor``, a design's ``cases``, an equilibrium's or
    a stiffness's ``load_factor``), 1 (the loads as written) at least; the key path where the
    file gives it."""
    best = (1.0, None)
    for a in analyses:
        o, here = a.options, ("analyses", a.index, a.kind)
        found = []
        sweep = list(o.get("load_factors") or ())
        if sweep:
            found += [(sweep[0], here + ("load_factor", "from")),
                      (sweep[-1], here + ("load_factor", "to"))]
        if (o.get("path") or {}).get("max_factor") is not None:
            found.append((o["path"]["max_factor"], here + ("path", "max_factor")))
        if a.kind == "design":  # its load cases are load factors too
            found += [(f, here + ("cases", j)) for j, f in enumerate(o.get("cases") or ())]
        if a.kind in ("equilibrium", "stiffness") and o.get("load_factor") is not None:
            found.append((o["load_factor"], here + ("load_factor",)))
        for f, path in found:
            if abs(float(f)) > best[0]:
                best = (abs(float(f)), path)
    return best


def _check_load_scale(chain, loads, analyses, doc):
    """Each load within :data:`MAX_LOAD_TURN` (:func:`load_turns`) and all within
    :data:`MAX_LOAD_SCALE` (:func:`load_scale`), at the largest load factor of the analyses;
    else a ScenarioError at the load's key path (at the load factor's, where the load as
    written is within the rule), with the measured size and the fix."""
    factor, source = _largest_factor(analyses)
    with np.errstate(over="ignore", invalid="ignore"):
        turns = load_turns(chain, loads, factor)
        scale = load_scale(chain, loads, factor)
    for i, (load, (measure, turn, element)) in enumerate(zip(loads, turns)):
        if turn <= MAX_LOAD_TURN:  # nan refused
            continue
        where = ("loads", i, load.kind)
        # The factor's key is at fault where the load as written is within the rule.
        blame = source if source is not None and turn / factor <= MAX_LOAD_TURN else where
        at_factor = ("as written" if source is None else f"at load factor {factor:.3g}" + (
            "" if blame == source else f" ({format_path(source)}, line {doc.line(source)})"))
        under = ("" if element is None else
                 f" of the elements under it (at rest stiffness, in series; the softest "
                 f"{element.kind} {element.name!r}, EI/L = {flexure_stiffness(element):.3g})")
        load_text = ("it" if blame == where else
                     f"the {load.kind} of {format_path(where)} (line {doc.line(where)})")
        fix = ("lower the load factor" if blame == source else
               "check the load's value, the flexures' EI and lengths" +
               ("" if source is None else " and the load factor"))
        error = doc.error(blame, (
            f"{load_text} asks a turn {measure} = {turn:.3g} rad{under} {at_factor}, beyond "
            f"the {MAX_LOAD_TURN:,.0f} rad ({MAX_LOAD_TURN / (2 * np.pi):,.0f} turns) of the "
            f"angle rule: no flexure rolls that far (a strip rolled into ten turns is "
            f"M L/EI = 63 rad), and the solver would spend minutes before it fails; {fix} (a "
            f"mistyped exponent, a unit slip?), or rescale the units (e.g. mm and N)"))
        error.rule = LOAD_TURN_RULE
        raise error
    if not scale <= MAX_LOAD_SCALE:  # nan included
        raise doc.error(("loads",) if loads else ("model",), (
            f"the loads are {scale:.3g} times the chain's elastic stiffness (load x length / "
            f"(EI/L), at the largest load factor {factor:g}), beyond the {MAX_LOAD_SCALE:g} "
            f"the model computes with: no material bends that far, and the products of these "
            f"numbers overflow floating point; check the magnitudes (lengths, EI, forces, "
            f"gravity, masses and load factors), or rescale the units (e.g. mm and N)"))


def element_paths(model):
    """``{element name: (key path of its options, kind, options)}`` of a file's ``model``,
    every element named by :func:`build_scenario`'s naming step (:func:`_chain_elements`)."""
    return {name: (path, kind, opts) for *_, elements in _chain_elements(model)
            for _, kind, name, opts, path in elements}


def _auto_n(model):
    """``{flexure name: tolerance}`` of the flexures given ``n: auto``."""
    return {name: float(opts.get("tolerance", default("model.chain[].flexure.tolerance")))
            for name, (_, kind, opts) in element_paths(model).items()
            if kind == "flexure" and opts.get("n") == "auto"}


def _mechanism(model, per_chain, points, frames, base, space, doc, errors):
    """The model as a mechanism (``space.mechanism``): the main chain, branches, springs and
    constraints, each from its schema fragment (``frames``: the frame names a scenario may
    refer to)."""
    chains, mounts = {}, {}
    for cname, cpath, spec, elements in per_chain:
        if spec is None:
            chains[cname] = _wrap(doc, cpath, lambda e=elements: space.chain(e))
            continue
        kw = _wrap(doc, cpath[:-1], lambda s=spec: constructor_arguments(
            space.branch, space.branch_arguments, "branch", s))
        mounts[cname] = kw.pop("mount")
        chains[cname] = _wrap(doc, cpath, lambda e=elements, k=kw: space.chain(e, **k))
    springs, constraints, used = {}, {}, set()
    subjects = _point_paths(points)
    body, frame_body = _bodies(per_chain, mounts, points)
    # Springs and closures join two points ('between'), a contact holds one ('point') or a
    # whole flexure ('flexure': a contact along it, _strip_contacts).
    for key, kind, into in (("springs", "spring", springs),
                            ("closures", "closure", constraints),
                            ("contacts", "contact", constraints)):
        fragment, convert, make = space.joins[kind]
        for i, spec in enumerate(model.get(key) or []):
            path = ("model", key, i)
            name = spec.get("name", f"{kind}_{i}")
            subjects[("spring" if kind == "spring" else "constraint", name)] = path
            good = True
            for where, pname in ([(path + ("between", j), p)
                                  for j, p in enumerate(spec["between"])] if "between" in spec
                                 else [(path + ("point",), spec["point"])] if "point" in spec
                                 else []):
                if pname not in points:
                    errors.append(doc.error(where, _unknown("point", pname, sorted(points))))
                    good = False
            if good and "between" in spec:
                good = _check_two_bodies(kind, spec["between"], body, path, doc, errors)
            if name in used:
                errors.append(doc.error(path, f"the name {name!r} is used by another spring, "
                                        "closure or contact; give each its own name"))
                good = False
            used.add(name)
            if not good or "flexure" in spec:
                continue
            kw = constructor_arguments(fragment, convert, kind, spec)
            if kind == "contact":
                surface = _surface(spec, path, frames, space, doc, errors)
                if surface is None:
                    continue
                if body[spec["point"]] == frame_body.get(surface.frame, surface.frame):
                    errors.append(doc.error(path + ("point",), (
                        f"point {spec['point']!r} is on the body the surface is fixed in "
                        f"(frame {surface.frame!r}, no joint between them), so its gap never "
                        f"changes; fix the surface in another frame (frame: base for the "
                        f"ground) or name a point on a moving body")))
                    continue
                kw["surface"] = surface
            into[name] = _wrap(doc, path, lambda k=kw, m=make: m(**k))
    raise_all(errors)
    return _wrap(doc, ("model",), lambda: space.mechanism(
        chains, mounts=mounts, points=points, springs=springs, constraints=constraints,
        base=base), subjects)


def _bodies(per_chain, mounts, points):
    """``({point name: its body}, {frame name: its body})``: a body is the frame of the
    nearest joint (a flexure, a pin) at or before the point's frame, ``"base"`` for the
    ground (links carry no coordinates: a point on a link is on the body of the joint before
    it); a point along a flexure (``s``) is on its own section, ``(flexure, s)``."""
    of, _ = frame_bodies((None if spec is None else cname, mounts.get(cname, "base"),
                          elements) for cname, _, spec, elements in per_chain)
    return {name: (pt.frame, float(pt.s)) if getattr(pt, "s", None) is not None
            else of.get(pt.frame, pt.frame) for name, pt in points.items()}, of


def _check_two_bodies(kind, between, body, path, doc, errors):
    """Whether a spring's or closure's two points are on two bodies (else an error noted):
    on one rigid body their distance and relative orientation never change, so a closure
    holds already or can never hold, and a spring adds a constant."""
    a, b = between
    if a == b:
        errors.append(doc.error(path + ("between",), (
            f"the {kind} joins point {a!r} to itself; name two different points, on two "
            f"bodies")))
        return False
    if body[a] != body[b]:
        return True
    on = repr(body[a]) if isinstance(body[a], str) else f"{body[a][0]!r} at s = {body[a][1]:g}"
    what = ("holds already or can never hold" if kind == "closure" else
            "keeps its length, a constant energy")
    errors.append(doc.error(path + ("between",), (
        f"points {a!r} and {b!r} are on one rigid body (that of {on}: no joint between "
        f"them), so the {kind} {what}; join points on two bodies that a flexure or a pin "
        f"lets move relative to each other")))
    return False


def _surface(spec, path, frames, space, doc, errors):
    """The rigid surface of a contact entry, from its schema fragment (None, with the error
    noted, if its frame is unknown)."""
    shape = next(s for s in space.surfaces if s in spec)
    fragment, convert, make = space.surfaces[shape]
    kw = constructor_arguments(fragment, convert, shape, spec[shape])
    if kw["frame"] not in frames:
        errors.append(doc.error(path + (shape, "frame"), _unknown("frame", kw["frame"], frames)))
        return None
    return _wrap(doc, path + (shape,), lambda: make(**kw))


def _check_contact_analysis(kind, opts, path, model, doc, errors):
    """With contacts along flexures the analyses of ``contact_analyses()`` run, each loaded
    by the contact solver (from rest; a sweep each step from the last)."""
    where = next(i for i, c in enumerate(model.get("contacts") or []) if "flexure" in c)
    runs = contact_analyses()
    if kind not in runs:
        errors.append(doc.error(path, (
            f"a model with a contact along a flexure (model.contacts[{where}]) runs the "
            f"{', '.join(runs[:-1])} and {runs[-1]} analyses, not "
            f"{kind}; remove this analysis or the contact")))
        return
    for key in contact_refused(kind):
        if key in opts:
            errors.append(doc.error(path + (key,), (
                f"with a contact along a flexure (model.contacts[{where}]) the {kind} "
                f"is loaded by the contact solver, which takes no {key}; remove it")))


def _strip_contacts(model, by_name, frames, space, doc, errors, assembly):
    """``{name: StripContact}`` of the contacts along flexures, each from its schema
    fragment (:data:`STRIP_CONTACT_ARGUMENTS`), each one that can hold and change in the
    unloaded ``assembly`` (:func:`~sc_casadi.model.contact_along.start_problem`)."""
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
        surface = _surface(spec, path, frames, space, doc, errors)
        if surface is None:
            continue
        name = spec.get("name", f"contact_{i}")
        other = next((c for c in out.values() if c.flexure == e.name), None)
        if other is not None and other.surface.frame != surface.frame:
            errors.append(doc.error(path + (next(k for k in space.surfaces if k in spec),
                                            "frame"), (
                f"the surfaces on flexure {e.name!r} are fixed in one frame: another contact "
                f"on it has {other.surface.frame!r}, this one {surface.frame!r}")))
            continue
        kw = constructor_arguments(fmt.CONTACT, STRIP_CONTACT_ARGUMENTS, "contact", spec)
        out[name] = _wrap(doc, path, lambda s=surface, k=kw: StripContact(surface=s, **k))
        why = start_problem(assembly, name, out[name])  # the model's rule
        if why:
            errors.append(doc.error(path + (("flexure",) if why[0] else ()), why[1]))
    return out


def _point_paths(points):
    return {("point", name): ("model", "points", name) for name in points}


def _floats(v):
    return tuple(float(x) for x in v)


def _terms(v):
    return int(v)


def _field_terms(v):
    """A spatial flexure's n: one count for every field, or per field (0 where not given)."""
    return tuple(int(v.get(f, 0)) for f in FIELDS) if isinstance(v, dict) else int(v)


def _as_written(v):
    return v


def _corners(v):
    return tuple(tuple(x) for x in v)


class _Spread(dict):
    """A key whose value is several constructor arguments (``between: [a, b]``)."""


def _between(v):
    return _Spread(a=v[0], b=v[1])


def _planar_base(spec):
    """The :class:`Pose` of a planar ``base`` mapping, missing keys at the schema's defaults."""
    return Pose.from_deg(**constructor_arguments(fmt.BASE, BASE_ARGUMENTS, "base", spec))


def _spatial_base(spec):
    """The :class:`SpatialBase` of a spatial ``base`` mapping."""
    return spatial_model.SpatialBase(**constructor_arguments(
        spatial_fmt.SPATIAL_BASE, SPATIAL_BASE_ARGUMENTS, "base", spec))


def _dh(spec):
    """A spatial link's Denavit-Hartenberg tuple, in :data:`DH_ARGUMENTS`' order."""
    kw = constructor_arguments(spatial_fmt.SPATIAL_LINK["properties"]["dh"], DH_ARGUMENTS,
                               "dh", spec)
    return tuple(kw[k] for k in DH_ARGUMENTS)


# How each key of an item's options (its schema fragment: schema.ELEMENT, schema.LOAD, ...,
# and the spatial format's) reaches its constructor: the key is the constructor's argument of
# that name, its value converted by the function (a _Spread value: several arguments); None:
# not an argument, the builder reads it elsewhere (an element's or a spring's name, a branch's
# chain; a flexure's tolerance is n: auto's, see _auto_n; a contact's surface, built from its
# own fragment by _surface; a point contact's stations and a contact along a flexure's point,
# each the other kind's). A key the schema has and its table does not stops every build of
# that kind (:func:`constructor_arguments`): a key added to the format cannot be forgotten here.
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
POINT_ARGUMENTS = {"frame": _as_written, "at": _floats, "s": float}  # planar and spatial
BASE_ARGUMENTS = {"x": float, "y": float, "angle_deg": float}
BRANCH_ARGUMENTS = {"name": None, "mount": _as_written, "base": _planar_base, "chain": None}
SPRING_ARGUMENTS = {"name": None, "between": _between, "stiffness": float,  # and spatial
                    "rest_length": float}
CLOSURE_ARGUMENTS = {"name": None, "between": _between, "kind": _as_written,
                     "angle_deg": float}
_SURFACE = {"circle": None, "half_plane": None, "polygon": None}
CONTACT_ARGUMENTS = {"name": None, "point": _as_written, "flexure": None, "stations": None,
                     **_SURFACE}
STRIP_CONTACT_ARGUMENTS = {"name": None, "point": None, "flexure": _as_written,
                           "stations": int, **_SURFACE}
CIRCLE_ARGUMENTS = {"center": tuple, "radius": float, "frame": _as_written}  # and sphere
HALF_PLANE_ARGUMENTS = {"through": tuple, "normal": tuple, "frame": _as_written}  # and plane
POLYGON_ARGUMENTS = {"vertices": _corners, "frame": _as_written}

SPATIAL_ELEMENT_ARGUMENTS = {
    "flexure": {"name": None, "length": float, "EI_y": float, "EI_z": float, "GJ": float,
                "E": float, "G": float, "nu": float, "width": float, "thickness": float,
                "allowable_stress": float, "n": _field_terms, "tolerance": None,
                "rest_curvature": _floats, "mass_per_length": float, "steps": int},
    "link": {"name": None, "length": float, "dh": _dh, "mass": float, "com": _floats},
    "pin": {"name": None, "axis": _floats, "stiffness": float, "rest_angle_deg": float},
}
DH_ARGUMENTS = {"d": float, "theta_deg": float, "a": float, "alpha_deg": float}  # in order
SPATIAL_LOAD_ARGUMENTS = dict(LOAD_ARGUMENTS, moment={"frame": _as_written, "value": tuple})
SPATIAL_BASE_ARGUMENTS = {"x": float, "y": float, "z": float, "rpy_deg": _floats}
SPATIAL_BRANCH_ARGUMENTS = dict(BRANCH_ARGUMENTS, base=_spatial_base)
SPATIAL_CLOSURE_ARGUMENTS = {"name": None, "between": _between, "kind": _as_written,
                             "axis": _floats}
SPATIAL_CONTACT_ARGUMENTS = {"name": None, "point": _as_written, "plane": None, "sphere": None}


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
        value = how(value)
        if isinstance(value, _Spread):
            kw.update(value)
        else:
            kw[key] = value
    return kw


def _element(kind, name, o):
    if o.get("n") == "auto":  # n: auto starts at the default n
        o = {k: v for k, v in o.items() if k != "n"}
    kw = constructor_arguments(fmt.ELEMENT["properties"][kind], ELEMENT_ARGUMENTS[kind], kind, o)
    if kind == "flexure" and "EI" not in kw:
        return Flexure.from_section(name, kw.pop("length"), kw.pop("E"), kw.pop("width"),
                                    kw.pop("thickness"), **kw)
    return constructor(kind)(name, **kw)


def _spatial_element(kind, name, o):
    if o.get("n") == "auto":  # n: auto starts at the default n
        o = {k: v for k, v in o.items() if k != "n"}
    kw = constructor_arguments(spatial_fmt.SPATIAL_ELEMENT["properties"][kind],
                               SPATIAL_ELEMENT_ARGUMENTS[kind], kind, o)
    make = {"flexure": spatial_model.SpatialFlexure, "link": spatial_model.SpatialLink,
            "pin": spatial_model.SpatialPin}[kind]
    if kind == "flexure" and "GJ" not in kw:  # a rectangle: E, width, thickness, G or nu
        return make.from_section(name, **kw)
    return make(name, **kw)


@dataclass(frozen=True)
class Space:
    """What the one construction builds a planar or a spatial file with: each kind's schema
    fragment, its table of arguments (``*_ARGUMENTS``) and its model class."""

    name: str
    element: object  # (kind, name, options) -> element
    point_fragment: dict
    point: type
    base: object  # base mapping -> pose
    chain: type
    mechanism: type
    branch: dict
    branch_arguments: dict
    joins: dict  # spring, closure, contact: (fragment, table, class)
    surfaces: dict  # shape key: (fragment, table, class)
    load: dict
    load_arguments: dict
    loads: dict  # kind: class


#: The construction of each ``model.space``.
SPACES = {
    "planar": Space(
        name="planar", element=_element, point_fragment=fmt.POINT, point=Point,
        base=_planar_base, chain=Chain, mechanism=Mechanism, branch=fmt.BRANCH,
        branch_arguments=BRANCH_ARGUMENTS,
        joins={"spring": (fmt.SPRING, SPRING_ARGUMENTS, Spring),
               "closure": (fmt.CLOSURE, CLOSURE_ARGUMENTS, Closure),
               "contact": (fmt.CONTACT, CONTACT_ARGUMENTS, Contact)},
        surfaces={"circle": (fmt.CIRCLE, CIRCLE_ARGUMENTS, Circle),
                  "half_plane": (fmt.HALF_PLANE, HALF_PLANE_ARGUMENTS, HalfPlane),
                  "polygon": (fmt.POLYGON, POLYGON_ARGUMENTS, Polygon)},
        load=fmt.LOAD, load_arguments=LOAD_ARGUMENTS,
        loads={"force": Force, "moment": Moment, "tendon": Tendon, "gravity": Gravity}),
    "spatial": Space(
        name="spatial", element=_spatial_element, point_fragment=spatial_fmt.SPATIAL_POINT,
        point=spatial_model.SpatialPoint, base=_spatial_base, chain=spatial_model.SpatialChain,
        mechanism=SpatialMechanism, branch=spatial_fmt.SPATIAL_BRANCH,
        branch_arguments=SPATIAL_BRANCH_ARGUMENTS,
        joins={"spring": (spatial_fmt.SPATIAL_SPRING, SPRING_ARGUMENTS,
                          spatial_joins.SpatialSpring),
               "closure": (spatial_fmt.SPATIAL_CLOSURE, SPATIAL_CLOSURE_ARGUMENTS,
                           spatial_joins.SpatialClosure),
               "contact": (spatial_fmt.SPATIAL_CONTACT, SPATIAL_CONTACT_ARGUMENTS,
                           spatial_joins.SpatialContact)},
        surfaces={"plane": (spatial_fmt.SPATIAL_PLANE, HALF_PLANE_ARGUMENTS,
                            spatial_joins.SpatialPlane),
                  "sphere": (spatial_fmt.SPATIAL_SPHERE, CIRCLE_ARGUMENTS,
                             spatial_joins.Sphere)},
        load=spatial_fmt.SPATIAL_LOAD, load_arguments=SPATIAL_LOAD_ARGUMENTS,
        loads={"force": spatial_loads.SpatialForce, "moment": spatial_loads.SpatialMoment,
               "tendon": spatial_loads.SpatialTendon, "gravity": spatial_loads.SpatialGravity}),
}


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


def ground_names(assembly, points):
    """The names of the frames and points of ``assembly`` (a chain or mechanism, planar or
    spatial; ``points`` its named points) fixed to the ground: no joint between them and
    the base (the base, a branch mounted on it, a link before the first joint, a point on
    one of these or at the clamp, s = 0, of a flexure starting there)."""
    of, proximal = frame_bodies((f, m, c.elements) for f, m, c in assembly.subchains())
    fixed = {frame for frame, body in of.items() if body == "base"}
    for name, pt in points.items():
        s = getattr(pt, "s", None)
        frame = pt.frame if s is None else proximal.get(pt.frame) if float(s) == 0 else None
        if frame in fixed:
            fixed.add(name)
    return fixed


def _check_moving(name, ground, points, frames, path, why, doc, errors):
    """True if the point or frame ``name`` (checked already: :func:`point_or_frame`) moves,
    else an error noted at ``path``: it is fixed to the ground (``ground``:
    :func:`ground_names`), and ``why`` says what it cannot give there."""
    if name not in ground:
        return True
    moving = [n for n in list(points) + list(frames) if n not in ground]
    what = "point" if name in points else "frame"
    how = ("is the ground" if name == "base" and what == "frame" else
           "is fixed to the ground (no flexure or pin between it and the base)")
    errors.append(doc.error(path, (
        f"the {what} {name!r} {how}, so it cannot move and {why}; choose a point or frame "
        f"on a moving body: "
        f"{', '.join(moving) if moving else '(none: the model has no joint)'}")))
    return False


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


__all__ += [name for name in dict(globals()) if name.endswith("_ARGUMENTS")]
