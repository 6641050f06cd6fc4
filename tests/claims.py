"""Numbers in prose, checked: the ``check:`` lines of a scenario file's header and the rule
that a quoted number's digits set its tolerance (docs/claims.md, "Numbers in prose").

A header line ``#   check: EXPR = VALUE`` claims that EXPR, evaluated on the scenario's
results.json, rounds to VALUE at VALUE's last written digit (``0.2408`` means the run lies in
[0.24075, 0.24085]; ``1.4e-7`` means [1.35e-7, 1.45e-7]). ``EXPR = VALUE ~ TOL`` claims
``|EXPR - VALUE| <= TOL`` instead; ``<``, ``<=``, ``>``, ``>=`` claim bounds.
``#   let NAME = EXPR`` names a value for the lines below it.

EXPR is arithmetic (``+ - * / **``, parentheses, numbers) on
  * key paths into results.json, starting at ``analyses`` or ``variants``: ``.key``,
    ``[i]`` (negative counts from the end) and ``[name=NAME]`` (the list item whose
    ``name`` is NAME), e.g. ``variants[name=sc3].analyses[0].points.pad.x``;
  * names set by ``let``, with the same ``.key`` / ``[i]`` steps after them;
  * the functions and constants of :data:`FUNCTIONS` (math, and the independent references
    of the tests: the exact elastica, the coupled stage elastica, the finger through the
    Python API).
"""

import ast
import math
import operator
import re
from decimal import ROUND_HALF_EVEN, Decimal
from functools import cache
from types import SimpleNamespace

__all__ = ["Claim", "header", "parse_claims", "evaluate", "check", "matches_digits",
           "matches_order", "matches_relative", "ROUNDOFF", "NOISE_FLOOR", "FUNCTIONS"]

#: A relative number (an error over its reference's scale) below this is at round-off level:
#: its last digits are the solver's and the reference's round-off (their tolerances reach
#: 1e-12 to 1e-14), they change with the platform and the library versions, and a quoted
#: value of it claims its order of magnitude only (docs/claims.md, "Round-off level").
ROUNDOFF = 1e-9
#: Below this a number is double-precision noise of sums of order 1 (a few hundred ulps of
#: 1): its order-of-magnitude claim is an upper bound only (the run may give 0).
NOISE_FLOOR = 1e-13

NUMBER = r"[-+]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][-+]?[0-9]+)?"
_CHECK = re.compile(rf"^(?P<expr>.+)\s(?P<op><=|>=|~=|=|<|>)\s+(?P<value>{NUMBER})"
                    rf"(?:\s+~\s+(?P<tol>{NUMBER}))?\s*$")
_LET = re.compile(r"^(?P<name>[A-Za-z_][A-Za-z0-9_]*)\s+=\s+(?P<expr>.+?)\s*$")
_STEP = r"(?:\.[A-Za-z_][A-Za-z0-9_]*|\[-?[0-9]+\]|\[name=[^\]]+\])"


class Claim:
    """One ``check:`` line: ``expr op value [~ tol]``, with its line number."""

    def __init__(self, line, expr, op, value, tol=None):
        self.line, self.expr, self.op, self.value, self.tol = line, expr, op, value, tol

    def __repr__(self):
        tol = f" ~ {self.tol}" if self.tol else ""
        return f"line {self.line}: {self.expr} {self.op} {self.value}{tol}"


def header(text):
    """The leading comment block of a YAML file, as (line number, text after '#') pairs."""
    out = []
    for i, line in enumerate(text.splitlines(), start=1):
        if not line.startswith("#"):
            break
        out.append((i, line[1:]))
    return out


def parse_claims(text):
    """The ``let`` and ``check`` lines of a header, in order: ("let", line, name, expr) or
    ("check", line, Claim). A line starting ``check:`` or ``let`` that does not parse raises
    ``ValueError`` (a typo must not pass silently)."""
    out = []
    for number, line in header(text):
        body = line.strip()
        if body.startswith("check:"):
            m = _CHECK.match(body[len("check:"):].strip())
            if not m:
                raise ValueError(f"line {number}: not 'check: EXPR = VALUE [~ TOL]': {body}")
            out.append(("check", number, Claim(number, m["expr"].strip(), m["op"], m["value"],
                                               m["tol"])))
        elif body.startswith("let "):
            m = _LET.match(body[len("let "):].strip())
            if not m:
                raise ValueError(f"line {number}: not 'let NAME = EXPR': {body}")
            out.append(("let", number, m["name"], m["expr"]))
    return out


# -- evaluation -------------------------------------------------------------------------------

def _step(obj, step, where):
    if step.startswith("."):
        key = step[1:]
        if isinstance(obj, dict):
            if key not in obj:
                raise KeyError(f"{where}: no key {key!r} (keys: {sorted(obj)})")
            return obj[key]
        if key.startswith("_") or not hasattr(obj, key):
            raise KeyError(f"{where}: no attribute {key!r}")
        return getattr(obj, key)
    inner = step[1:-1]
    if inner.startswith("name="):
        name = inner[len("name="):]
        hits = [item for item in obj if isinstance(item, dict) and item.get("name") == name]
        if len(hits) != 1:
            raise KeyError(f"{where}: {len(hits)} items named {name!r}")
        return hits[0]
    return obj[int(inner)]


def _resolve(root, steps, where):
    obj = root
    for step in re.findall(_STEP, steps):
        obj = _step(obj, step, where)
    return obj


_BINARY = {ast.Add: operator.add, ast.Sub: operator.sub, ast.Mult: operator.mul,
           ast.Div: operator.truediv, ast.Pow: operator.pow}
_BOUNDS = {"<": operator.lt, "<=": operator.le, ">": operator.gt, ">=": operator.ge}
_UNARY = {ast.USub: operator.neg, ast.UAdd: operator.pos}


def _eval(node, names):
    if isinstance(node, ast.Expression):
        return _eval(node.body, names)
    if isinstance(node, ast.Constant) and isinstance(node.value, (int, float, str, type(None))):
        return node.value
    if isinstance(node, ast.Name):
        if node.id not in names:
            raise NameError(f"unknown name {node.id!r}")
        return names[node.id]
    if isinstance(node, ast.BinOp) and type(node.op) in _BINARY:
        return _BINARY[type(node.op)](_eval(node.left, names), _eval(node.right, names))
    if isinstance(node, ast.UnaryOp) and type(node.op) in _UNARY:
        return _UNARY[type(node.op)](_eval(node.operand, names))
    if isinstance(node, ast.Call) and isinstance(node.func, ast.Name):
        fun = _eval(node.func, names)
        args = [_eval(a, names) for a in node.args]
        kwargs = {k.arg: _eval(k.value, names) for k in node.keywords}
        return fun(*args, **kwargs)
    if isinstance(node, ast.Attribute) and not node.attr.startswith("_"):
        return _step(_eval(node.value, names), "." + node.attr, ast.unparse(node))
    raise ValueError(f"not allowed in a claim: {ast.unparse(node)!r}")


def evaluate(expr, results, lets=None):
    """The value of ``expr`` on the results dict, with the ``let`` names in ``lets``."""
    lets = dict(lets or {})
    roots = ["analyses", "variants", *lets]
    names = dict(FUNCTIONS)
    pattern = re.compile(rf"(?<![\w.\"'])({'|'.join(map(re.escape, roots))})\b((?:{_STEP})*)")

    def replace(m):
        key = f"_p{len(names)}"
        root = results[m[1]] if m[1] in ("analyses", "variants") else lets[m[1]]
        names[key] = _resolve(root, m[2], m[0])
        return key

    code = pattern.sub(replace, expr)
    return _eval(ast.parse(code, mode="eval"), names)


def matches_digits(value, quoted):
    """Whether ``value`` rounds to the decimal literal ``quoted`` at its last written digit."""
    q = Decimal(quoted)
    exponent = q.as_tuple().exponent
    got = Decimal(float(value)).quantize(Decimal(1).scaleb(exponent), rounding=ROUND_HALF_EVEN)
    return got == q


def matches_order(value, quoted):
    """Whether ``value`` has the order of magnitude of ``quoted``: ``|value|`` within a factor
    of 10 of ``|quoted|``, the sign not claimed (round-off has none); for ``|quoted|`` below
    :data:`NOISE_FLOOR` only ``|value| <= 10 |quoted|`` (noise may vanish)."""
    q, v = abs(float(quoted)), abs(float(value))
    if not math.isfinite(v) or q == 0.0:
        return v == q
    low = 0.0 if q < NOISE_FLOOR else q / 10.0
    return low <= v <= 10.0 * q


def matches_relative(value, quoted):
    """A relative number (an error over its reference's scale, a ratio minus 1) against its
    quoted value: to its digits (:func:`matches_digits`), or, quoted below :data:`ROUNDOFF`,
    to its order of magnitude (:func:`matches_order`)."""
    if abs(float(quoted)) < ROUNDOFF:
        return matches_order(value, quoted)
    return matches_digits(value, quoted)


def check(claim, value):
    """None if ``value`` bears out ``claim``, else why not."""
    if not isinstance(value, (int, float)) or isinstance(value, bool) or \
            not math.isfinite(value):
        return f"{claim}: the expression is {value!r}, not a finite number"
    q = float(claim.value)
    if claim.op in _BOUNDS:
        ok = _BOUNDS[claim.op](value, q)
    elif claim.op == "~=":
        ok = matches_order(value, claim.value)
    elif claim.tol is not None:
        ok = abs(value - q) <= float(claim.tol)
    else:
        ok = matches_digits(value, claim.value)
    return None if ok else f"{claim}: the run gives {value!r}"


# -- the functions a claim may call -----------------------------------------------------------

@cache
def elastica(fx, fy, moment=0.0, length=1.0, EI=1.0):
    """The exact elastica cantilever: tip_x, tip_y, tip_angle_deg, base_curvature (its peak
    under a tip force)."""
    from sc_casadi.reference.elastica import solve_elastica

    sol = solve_elastica((fx, fy), moment, length=length, EI=EI)
    return SimpleNamespace(tip_x=sol.tip_x, tip_y=sol.tip_y,
                           tip_angle_deg=math.degrees(sol.tip_angle),
                           base_curvature=sol.base_curvature)


@cache
def paper_tip(case, theta_deg=20.0):
    """The exact elastica of the paper's tip case: tip_x, tip_y, tip_angle_deg, force_magnitude
    (sc_casadi.reference.studies.paper_tip_load)."""
    from sc_casadi.reference.studies import paper_tip_load

    ref = paper_tip_load(case, theta_deg)
    return SimpleNamespace(tip_x=ref.tip_x, tip_y=ref.tip_y,
                           tip_angle_deg=math.degrees(ref.tip_angle),
                           force_magnitude=ref.force_magnitude)


@cache
def stage_elastica(force):
    """The parallel-guiding stage by the exact elastica of both flexures: x, y, axial."""
    from sc_casadi.reference.studies import parallel_stage_elastica

    return parallel_stage_elastica(force)


@cache
def finger_pad(segments=None, pad_force=True):
    """The paper's finger (sc_casadi.validation.paper) built through the Python API: its
    pad's x, y, angle_deg; ``segments`` rotational links per flexure, or SC-3 if None."""
    from sc_casadi import solve_equilibrium
    from sc_casadi.validation.paper import finger, finger_loads

    chain = finger() if segments is None else finger("discrete", segments=segments)
    pad = solve_equilibrium(chain, finger_loads(pad_force)).points["pad"]
    return SimpleNamespace(x=pad.x, y=pad.y, angle_deg=pad.angle_deg)


@cache
def cantilever_tip(n, fx, fy, moment=0.0):
    """The tip of the unit SC-n cantilever (L = 1, EI = 1) under a tip force and moment,
    loaded from rest: x, y, angle_deg."""
    from sc_casadi import Force, Moment, solve_equilibrium
    from sc_casadi.reference.studies import cantilever

    loads = [Force("tip", (fx, fy))] + ([Moment("beam", moment)] if moment else [])
    res = solve_equilibrium(cantilever(n=n), loads)
    assert res.converged, res.message
    tip = res.points["tip"]
    return SimpleNamespace(x=tip.x, y=tip.y, angle_deg=tip.angle_deg)


@cache
def split_strip_tip(tension, pieces=4, n=3):
    """scenarios/tendon-guided-strip.yaml's strip built through the Python API as ``pieces``
    flexures with the tendon guides at their ends (each piece carries no load along it, so
    n = 3 converges): its tip's x, y, angle_deg."""
    from sc_casadi import Chain, Flexure, Point, Pose, Tendon, solve_equilibrium

    piece = 0.08 / pieces
    flexures = [Flexure.from_section(f"f{i}", piece, 3.6e9, 0.01, 0.0006, n=n)
                for i in range(pieces)]
    points = {f"g{i}": Point(f"f{i}", (0.0, 0.004)) for i in range(pieces)}
    points.update(anchor=Point("base", (0.0, 0.004)), tip=Point(f"f{pieces - 1}"))
    chain = Chain(flexures, points=points, base=Pose.from_deg(0.0, 0.0, 90.0))
    route = ["anchor"] + [f"g{i}" for i in range(pieces)]
    tip = solve_equilibrium(chain, [Tendon(tension, route)]).points["tip"]
    return SimpleNamespace(x=tip.x, y=tip.y, angle_deg=tip.angle_deg)


def rectangle_torsion(width, thickness, terms=50):
    """Saint-Venant's torsion constant of a rectangle (Timoshenko & Goodier's series, written
    here apart from the model's): a^3 b / 3 [1 - 192 a / (pi^5 b) sum_odd tanh(k pi b/2a)/k^5]."""
    a, b = min(width, thickness), max(width, thickness)
    total = sum(math.tanh(k * math.pi * b / (2 * a)) / k ** 5 for k in range(1, 2 * terms, 2))
    return a ** 3 * b / 3 * (1 - 192 * a / (math.pi ** 5 * b) * total)


@cache
def continuum_arc(tension, offset, ei, length, phi_deg):
    """The tip of a backbone bent into a circular arc of curvature tension * offset / EI in
    the plane of a tendon at angle phi (deg, about the backbone from local y): x, y, z."""
    kappa = tension * offset / ei
    theta = kappa * length
    lateral, along = (1 - math.cos(theta)) / kappa, math.sin(theta) / kappa
    phi = math.radians(phi_deg)
    return SimpleNamespace(x=along, y=lateral * math.cos(phi), z=lateral * math.sin(phi))


FUNCTIONS = {
    "pi": math.pi, "abs": abs, "len": len, "min": min, "max": max, "sqrt": math.sqrt,
    "hypot": math.hypot, "degrees": math.degrees, "radians": math.radians,
    "sin": math.sin, "cos": math.cos, "tan": math.tan, "atan2": math.atan2,
    "elastica": elastica, "paper_tip": paper_tip, "stage_elastica": stage_elastica,
    "finger_pad": finger_pad, "cantilever_tip": cantilever_tip,
    "split_strip_tip": split_strip_tip, "rectangle_torsion": rectangle_torsion,
    "continuum_arc": continuum_arc,
}
