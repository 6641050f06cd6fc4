r"""Self-contained C of one chain's solver, poses and stiffness, for a robot's controller.

:func:`export_c` generates, for one chain structure and load pattern, three C functions
that need neither Python nor CasADi at run time (CasADi's code generator writes plain C99;
link with ``-lm``):

``<name>_equilibrium(q0, p, loads, loads0, warm) -> (q, relative_gradient, min_pivot, jump,
ok, iterations)``
    The single solve's compiled Newton path (:mod:`~sc_casadi.solve.newton`), the very
    kernel :func:`sc_casadi.solve_equilibrium` and the batch path evaluate: from ``q0``, an
    equilibrium at the load values ``loads0`` (``warm`` = 1; the rest configuration at
    ``loads0`` = 0, or the last control cycle's answer at its loads) or a guess at
    ``loads0 = loads`` (``warm`` = 0), the loads walk to ``loads`` in ``substeps`` equal
    increments, a secant predictor and at most ``iterations`` damped, Cholesky-guarded
    Newton steps each (:math:`q \leftarrow q - \alpha K^{-1} \nabla V`, no step where
    :math:`K` is not positive definite, none moving a coordinate more than 0.5 rad; an
    increment stops once a step is below 0.05 rad, the last below 1e-8). A caller that
    leaves ``loads0`` and ``warm`` unset (null) walks from no load. Then the one verdict
    (:func:`~sc_casadi.solve.verify.accepted`): ``relative_gradient`` = max over
    coordinates of :math:`|g_i| / d_i` (:math:`d_i` each coordinate's own stiffness, the
    yardstick of :func:`~sc_casadi.solve.verify.coordinate_stiffness`: elastic, or the
    load's for a free or soft pin), ``min_pivot`` the definiteness margin of
    :math:`D^{-1/2} K D^{-1/2}` (:func:`~sc_casadi.solve.verify.definite_pivot`, in the one
    rule's bands: above 1e-9 stable, within 1e-9 of zero neutral, NaN unstable), ``jump``
    the largest frame motion within one increment (rad, or fraction of the chain's
    length), and ``ok`` = 1 when every increment converged with ``jump <= 0.35``,
    ``relative_gradient <= 1e-7`` and ``min_pivot > -1e-9``, neutral points included (else
    0: do not use ``q``; solve again from rest, or with more substeps); ``iterations`` the
    Newton steps taken.
``<name>_poses(q, p) -> (tip, frames, points)``
    World poses ``(x, y, angle)``: the last frame, every frame, every named point.
``<name>_stiffness(q, p, loads) -> (compliance, stiffness)``
    At one point (or frame): :math:`C = J K^{-1} J^T` and :math:`C^{-1}` (3 x 3), as
    :func:`sc_casadi.analysis.stiffness.tangent_stiffness` (which also handles the singular
    cases this function does not: there the outputs are not finite). A spatial model's are
    6 x 6 and its stiffness is by ``tangent_stiffness``'s rule where :math:`C` is singular
    too: :math:`C^{-1}` where :math:`C` has full rank (the magnitudes of its eigenvalues
    above ``RANK_TOL`` times the largest), else the pseudo-inverse over its range, zero
    along the rigid directions (a straight inextensible strip's axis); both not finite
    where :math:`K` is not positive definite.

A spatial chain (:class:`~sc_casadi.model.spatial.SpatialChain`) is exported from small
Functions, each generated once: one Magnus step composed onto the pose before it and its
derivative Functions, accumulated over a flexure's steps by a loop (``mapaccum``, so the C
hardly grows with the steps), a moment's unwound angle by a loop over the stations, the
load potential's gradient, one column of its Hessian evaluated
in a loop over the coordinates (a serial map), and the dense algebra of the guarded step
and of the one verdict on the matrices they give (above ``LOOP_ALGEBRA_ABOVE``
coordinates with its factorisations as loops too); its size is measured on the generated C
(:func:`c_size`, :data:`MAX_EXPORT_C_CHARACTERS`, :data:`MAX_EXPORT_C_FUNCTION`). A
spatial mechanism with closures (:class:`~sc_casadi.model.spatial_mechanism.SpatialMechanism`)
likewise: the closures' residual, its Jacobian by columns and the closures' part of the
Lagrangian Hessian by a column of its own, the KKT step and verdict below on them.

A :class:`~sc_casadi.model.mechanism.Mechanism` exports too, a tree of chains, springs and
closures (not contacts: an inequality's active set is IPOPT's to decide, and IPOPT has no
self-contained C form). With closures the equilibrium is Newton on their KKT system, the
step :func:`~sc_casadi.solve.newton.kkt_step` the single solve takes, from ``q0`` meeting
them (a loop open at rest is closed first: ``ConstrainedProblem.assemble``) with the
multipliers from zero, and the verdict the closures' compiled checks (KKT residual,
violation, the reduced Hessian's definiteness), both calling one generated function of the
Lagrangian's terms (:func:`~sc_casadi.solve.newton.kkt_terms`); it returns the
multipliers (the constraint forces, as ``reactions`` reports them) after ``iterations``, and
the stiffness takes them as a fourth input.

Every number of the chain is an entry of the parameter vector ``p`` (``Chain.parameters()``
order, listed in the header with its values), so one generated file serves every
dimension and stiffness of the structure. ``loads`` holds the load pattern's values
(``load_values`` order, listed likewise). Matrices are column-major, as CasADi stores them.

Examples
--------
>>> import tempfile
>>> from sc_casadi import Force
>>> from sc_casadi.reference.studies import cantilever
>>> out = export_c(cantilever(n=3), [Force("tip", (0.0, 1.0))], tempfile.mkdtemp(), "beam")
>>> [f.name() for f in out.functions]
['beam_equilibrium', 'beam_poses', 'beam_stiffness']
>>> out.parameter_names[:5]
('base.x', 'base.y', 'base.angle', 'beam.length', 'beam.EI')
>>> sorted(p.name for p in out.files)
['beam.c', 'beam.h']
"""

import dataclasses
import re
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import casadi as ca
import numpy as np
import numpy.polynomial.legendre as npleg

from ..cache import cached, cached_part
from ..errors import ModelError
from ..model.assembly import Assembly, SerialChain
from ..model.flexure import Flexure
from ..model.links import Link, Pin
from ..model.loads import Force, Gravity, Moment, Tendon, load_potential, load_values
from ..model.protocols import Load
from ..model.spatial import (
    MAGNUS_NODES,
    SpatialFlexure,
    SpatialLink,
    SpatialPin,
    magnus_advance,
    twist_jacobian,
)
from ..model.spatial_loads import (
    SpatialForce,
    SpatialGravity,
    SpatialMoment,
    SpatialTendon,
    turn_angle,
)
from .constrained import ConstrainedProblem, closure_verdict
from .formulation import problem_for
from .linalg import RANK_TOL, compliance_of, solve_reported
from .newton import (
    MAX_STEP_MOTION,
    STEP_OUTPUTS,
    called,
    cholesky_step,
    chord_pays,
    code_instructions,
    damped,
    kkt_step,
    newton_path,
    newton_step,
    with_common_subexpressions,
)
from .verify import EIGEN_TOL, GRADIENT_TOL, accepted, coordinate_stiffness, definite_pivot

__all__ = ["CExport", "export_c", "c_identifier", "c_prefix", "c_comment_text",
           "export_size", "parameter_names", "load_names", "MAX_EXPORT_COORDINATES",
           "MAX_EXPORT_INSTRUCTIONS", "MAX_EXPORT_UNROLLED", "MAX_EXPORT_C_CHARACTERS",
           "MAX_EXPORT_C_FUNCTION", "c_size"]

# Size limits of the generated C (docs/security.md). The Newton step is one straight-line
# expression (the symbolic factorisation of the Hessian): ~62 bytes of C per instruction,
# and `gcc -O2` needs ~10 s for 16,000 instructions (1 MB), 5 minutes for 98,000 (6.4 MB:
# ten flexures with a tip force). Beyond these the export is refused before it is built.
MAX_EXPORT_COORDINATES = 48  # beyond this even counting the step's instructions takes seconds
# The step's and the checks' (~2.5 MB of C), each Function they call counted once (the
# closures' KKT terms, generated once: the welded stage at n = 6 is 28.7k, 1.3 MB of C,
# 55 s at -O2 on a loaded two-core machine, where two copies were 43k).
MAX_EXPORT_INSTRUCTIONS = 40_000
MAX_EXPORT_UNROLLED = 1024     # substeps x iterations: each is one call site in the C
# A spatial chain's C is made of small Functions (the structured export, below), so its
# size is measured on the generated code itself: its characters, and those of its largest
# function (gcc -O2's time grows faster than linearly in one function's size: a single
# straight-line function of 5 MB takes it minutes). Measured (CPU time of gcc -O2 on a
# loaded two-core machine), total / largest function / time: a strip at n = 4 and 12
# Magnus steps under a force, 0.68 MB / 0.11 MB / 8.5 s, with a moment too 0.93 / 0.29 /
# 13.1 s; the shipped blade flexure at n = 6, 0.97 / 0.15 / 12.8 s, with a moment too
# 1.22 / 0.32 / 16.1 s: some 13 s a MB while no function is large; the shipped continuum
# robot (40 coordinates, its factorisations as loops: LOOP_ALGEBRA_ABOVE), 1.86 / 0.46 /
# 38.9 s (written out, its 40 x 40 Cholesky alone was a function of 1.34 MB). Four strips
# at n = 4 (48 coordinates, 48 Magnus steps) under a force and a moment are 4.1 / 1.55 MB:
# refused. Since a flexure's Magnus steps are one looped Function (_magnus_walk), at the
# shipped n and steps (docs/export.md has the table): the blade (18 steps) 0.87 / 0.15 /
# 8.0 s, the continuum robot 1.66 / 0.46 / 27.4 s, the welded stage (42 steps a blade)
# 0.92 / 0.18 / 10.9 s, the cross-axis hinge (30, a moment) 1.28 / 0.28 / 16.6 s (its
# moment's angle since accumulated inside the Magnus loop: 1.08 / 0.11 MB); the four
# strips 2.7 / 0.67 MB (the 48 x 48 elimination step): still refused.
MAX_EXPORT_C_CHARACTERS = 2_000_000
MAX_EXPORT_C_FUNCTION = 600_000
_PREFIX = re.compile(r"^[a-z][a-z0-9]*(_[a-z0-9]+)*$")
MAX_PREFIX = 64

# Names of each element kind's entries of the parameter vector (Chain.parameters() order).
_ELEMENT_PARAMETERS = {
    Flexure: ("length", "EI", "mass_per_length"),
    Link: ("length", "angle_rad", "mass", "com_x", "com_y"),
    Pin: ("stiffness", "rest_angle_rad"),
    SpatialFlexure: ("length", "GJ", "EI_y", "EI_z", "rest_twist", "rest_curvature_y",
                     "rest_curvature_z", "mass_per_length"),
    SpatialLink: ("d", "theta_rad", "a", "alpha_rad", "mass", "com_x", "com_y", "com_z"),
    SpatialPin: ("axis_x", "axis_y", "axis_z", "stiffness", "rest_angle_rad"),
}
# Each elastic element kind's scale (its elastic_scale, energy per rad^2) from its entries
# of p: a flexure EI / L, a spatial flexure max(GJ, EI_y, EI_z) / L, a pin its spring.
_ELASTIC_SCALE = {
    Flexure: lambda pe: pe[1] / pe[0],
    SpatialFlexure: lambda pe: ca.fmax(ca.fmax(pe[1], pe[2]), pe[3]) / pe[0],
    Pin: lambda pe: pe[0],
    SpatialPin: lambda pe: pe[3],
}


def c_identifier(text: str) -> str:
    """``text`` lower-cased with every character other than ASCII letters and digits made
    ``_`` (``two-link-finger`` gives ``two_link_finger``); :func:`c_prefix` checks it."""
    return re.sub(r"[^A-Za-z0-9]", "_", text).lower()


def c_prefix(name: str, what: str = "the export name") -> str:
    """``name`` as the C prefix of the exported functions (:func:`c_identifier`), or a
    :class:`ModelError` giving the rule: a prefix starts with a letter, has letters, digits
    and single underscores only (CasADi's rule for function names: ``<prefix>_poses`` must
    not hold ``__``), does not end with ``_`` and has at most 64 characters."""
    prefix = c_identifier(name)
    if _PREFIX.match(prefix) and len(prefix) <= MAX_PREFIX:
        return prefix
    fixed = re.sub(r"_+", "_", prefix).strip("_")[:MAX_PREFIX].rstrip("_")
    fixed = fixed if fixed and fixed[0].isalpha() else f"model_{fixed}".rstrip("_")
    raise ModelError(f"{what} {name!r} gives the C prefix {prefix!r}, which is not allowed: a "
                     f"C prefix starts with a letter and has only letters, digits and single "
                     f"underscores ('-', '.' and other characters become '_'), not ending "
                     f"with '_', at most {MAX_PREFIX} characters (the generated functions are "
                     f"<prefix>_equilibrium, ..., which CasADi and C must accept); give "
                     f"another, e.g. {fixed!r}")


def c_comment_text(text: str) -> str:
    r"""One line of ``text`` safe inside a C block comment, with C's escapes: a backslash
    is written ``\\``, a character outside printable ASCII ``\xNN``, ``\uNNNN`` or
    ``\UNNNNNNNN`` (newlines too: the caller splits lines first), and the second character
    of ``*/``, ``/*`` and ``??`` (a trigraph's start) gets a backslash before it, so the
    text can neither end the comment, open another nor form a trigraph.

    Examples
    --------
    >>> print(c_comment_text("a */ int x; /* ??/ \\ \u00e9"))
    a *\/ int x; /\* ?\?/ \\ \xe9
    """
    out, last = [], ""
    for ch in text:
        code = ord(ch)
        if ch == "\\":
            piece = "\\\\"
        elif 0x20 <= code < 0x7F:
            piece = "\\" + ch if (last + ch) in ("*/", "/*", "??") else ch
        elif code <= 0xFF:
            piece = f"\\x{code:02x}"
        elif code <= 0xFFFF:
            piece = f"\\u{code:04x}"
        else:
            piece = f"\\U{code:08x}"
        out.append(piece)
        last = piece[-1]
    return "".join(out)


def _layout(chain):
    """The entries of ``chain.parameters()`` in order, as ``(names, element or None)``
    blocks: a chain's base pose, its elements and points; for a mechanism the ground's pose,
    then per chain its base, elements and points, then the other points, the springs and
    the constraints (:meth:`Mechanism.parameters`). A spatial pose is ``x, y, z, roll,
    pitch, yaw`` (rad), a spatial point's ``at_x, at_y, at_z`` (and ``s``)."""
    spatial = getattr(chain, "space", "") == "spatial"
    pose = ("x", "y", "z", "roll", "pitch", "yaw") if spatial else ("x", "y", "angle")
    at = ("at_x", "at_y", "at_z", "s") if spatial else ("at_x", "at_y", "s")

    def element(e):
        fields = _ELEMENT_PARAMETERS.get(type(e))
        if fields is None or len(fields) != e.parameters().size:
            fields = tuple(f"p{k}" for k in range(e.parameters().size))
        return [f"{e.name}.{f}" for f in fields], e

    def point(pname, pt):
        return [f"{pname}.{f}" for f in at[:pt.parameters().size]], None

    if isinstance(chain, SerialChain):
        return ([([f"base.{f}" for f in pose], None)] + [element(e) for e in chain.elements]
                + [point(n, pt) for n, pt in chain.points.items()])
    blocks, own = [([f"base.{f}" for f in pose], None)], set()
    for cname, sub in chain.chains.items():
        blocks.append(([f"{cname}.base.{f}" for f in pose], None))
        blocks += [element(e) for e in sub.elements]
        blocks += [point(n, pt) for n, pt in sub.points.items()]
        own.update(sub.points)
    blocks += [point(n, pt) for n, pt in chain.points.items() if n not in own]
    blocks += [([f"{n}.stiffness", f"{n}.rest_length"] if s.parameters().size == 2 else
                [f"{n}.p{k}" for k in range(s.parameters().size)], None)
               for n, s in chain.springs.items()]
    for n, con in chain.constraints.items():
        size = con.parameters().size
        blocks.append(([f"{n}.angle_rad"] if size == 1 else
                       [f"{n}.p{k}" for k in range(size)], None))
    return blocks


def parameter_names(chain: Assembly) -> tuple[str, ...]:
    """One name per entry of ``chain.parameters()``: ``base.x``, ``<element>.<field>``,
    ``<point>.at_x``... (for a mechanism also ``<chain>.base.x``, ``<spring>.stiffness``,
    ``<closure>.angle_rad``)."""
    return tuple(name for names, _ in _layout(chain) for name in names)


def load_names(loads: Sequence[Load]) -> tuple[str, ...]:
    """One name per entry of ``load_values(loads)``."""
    names = []
    for i, load in enumerate(loads):
        if isinstance(load, SpatialForce):
            names += [f"force at {load.at}: f{a}" for a in "xyz"]
        elif isinstance(load, SpatialMoment):
            names += [f"moment on {load.frame}: m{a}" for a in "xyz"]
        elif isinstance(load, SpatialTendon):
            names.append(f"tendon {i} tension")
        elif isinstance(load, SpatialGravity):
            names += [f"gravity g{a}" for a in "xyz"]
        elif isinstance(load, Force):
            names += [f"force at {load.at}: fx", f"force at {load.at}: fy"]
        elif isinstance(load, Moment):
            names.append(f"moment on {load.frame}")
        elif isinstance(load, Tendon):
            names.append(f"tendon {i} tension")
        elif isinstance(load, Gravity):
            names += ["gravity gx", "gravity gy"]
        else:
            names += [f"load {i}[{k}]" for k in range(load.values().size)]
    return tuple(names)


def _stiffness_scale(chain, p):
    """``chain.stiffness_scale()`` as a function of the parameter vector ``p`` (SX)."""
    total, o = 0, 0
    for names, e in _layout(chain):
        scale = _ELASTIC_SCALE.get(type(e))
        if scale is not None:
            total = total + scale(p[o:o + len(names)])
        elif e is not None and not isinstance(e, (Link, SpatialLink)):
            total = total + e.elastic_scale()  # an element kind without a known layout
        o += len(names)
    return ca.if_else(total > 0, total, chain.spare_stiffness())


def equilibrium_function(chain: Assembly, loads: Sequence[Load], name: str = "equilibrium",
                         *, substeps: int = 16, iterations: int = 4) -> ca.Function:
    """The single solve's path kernel with its verdict, ``(q0, p, loads, loads0, warm) ->
    (q, relative_gradient, min_pivot, jump, ok, iterations)`` (see the module docstring),
    and ``multipliers`` after them for a mechanism with closures: the formulation's one
    increment (the KKT step with closures) strung by
    :func:`~sc_casadi.solve.newton.newton_path` and its compiled verdict
    (``answer_verdict``, decided by :func:`~sc_casadi.solve.verify.accepted`), the very
    Functions the single solve and the batch path evaluate. The multipliers start at zero,
    as a single solve's from rest."""
    problem = _compiled(chain, loads)
    frames, length = problem.motion_functions()
    chord = problem.chord and with_common_subexpressions(problem.chord)
    kernel = newton_path(with_common_subexpressions(problem.increment), chain.nq, frames,
                         length, substeps, iterations,
                         with_common_subexpressions(problem.answer_verdict), chord=chord)
    n_p, nl = problem.model.p.numel(), load_values(loads).size
    nx = problem.increment.nnz_in(0)
    mq, mp = ca.MX.sym("q0", chain.nq), ca.MX.sym("p", n_p)
    ml, ml0, warm = ca.MX.sym("loads", nl), ca.MX.sym("loads0", nl), ca.MX.sym("warm")
    x0 = ca.vertcat(mq, ca.MX.zeros(nx - chain.nq))
    x, ok, count, jump, rel, pivot = kernel(x0, mp, ml0, ml, warm, _stiffness_scale(chain, mp))
    outs = [x[:chain.nq], rel, pivot, jump, accepted(ok, rel, pivot), count]
    names = ["q", "relative_gradient", "min_pivot", "jump", "ok", "iterations"]
    if nx > chain.nq:
        outs, names = outs + [x[chain.nq:]], names + ["multipliers"]
    return ca.Function(name, [mq, mp, ml, ml0, warm], outs,
                       ["q0", "p", "loads", "loads0", "warm"], names)


def poses_function(chain: Assembly, name: str = "poses") -> ca.Function:
    """``(q, p) -> (tip, frames, points)``, each a pose column (``model.pose_rows`` rows:
    ``x, y, angle``; in space ``x, y, z`` and the rotation matrix row-major, 12): the last
    frame's, every frame's (rows x n_frames), every point's (rows x n_points)."""
    structured = chain.with_elements(_with_called_steps) if _structured(chain) else chain
    model = structured.model()
    frames, points, _ = model.kinematics(model.q, model.p)
    return ca.Function(name, [model.q, model.p], [frames[:, -1], frames, points],
                       ["q", "p"], ["tip", "frames", "points"])


def stiffness_function(chain: Assembly, loads: Sequence[Load], at: str,
                       name: str = "stiffness") -> ca.Function:
    r"""``(q, p, loads) -> (compliance, stiffness)`` at the point (else frame) ``at``; with
    closures ``(q, p, loads, multipliers) -> ...``, the compliance on the motions the
    closures allow, :math:`J Z (Z^T H Z)^{-1} Z^T J^T`, from the KKT matrix
    (:math:`Z (Z^T H Z)^{-1} Z^T` is the coordinates' block of its inverse). :math:`J` is
    the Jacobian of ``(x, y, angle)`` (3 x 3); in space the twist Jacobian of ``x, y, z``
    and the world rotations ``rx, ry, rz``
    (:func:`~sc_casadi.model.spatial.twist_jacobian`: 6 x 6, as
    :func:`~sc_casadi.analysis.stiffness.tangent_stiffness` reports it)."""
    model = chain.model()
    if at in chain.points:
        pose = model.points[at]
    elif at in chain.frame_names:
        pose = model.frames[at]
    else:
        raise ModelError(f"stiffness at {at!r}: no such point or frame; points are "
                         f"{', '.join(chain.point_names) or '(none)'}, frames are "
                         f"{', '.join(chain.frame_names)}")
    if _structured(chain):
        return _compiled(chain, loads).compliance(at, name)
    problem = problem_for(chain, loads, hessian=True)
    q, p = model.q, model.p
    lv = ca.SX.sym("loads", load_values(loads).size)
    jac = twist_jacobian(model, at) if getattr(chain, "space", "") == "spatial" else \
        ca.jacobian(ca.vertcat(*pose), q)
    ins, in_names = [q, p, lv], ["q", "p", "loads"]
    if chain.constraints:
        nu = ca.SX.sym("multipliers", problem.nc)
        k = problem.lagrangian_hessian(q, p, lv, nu)
        closures = problem.constraint(q, p)[1]
        ins, in_names = ins + [nu], in_names + ["multipliers"]
    else:
        k, closures = problem.hessian(q, p, lv), None
    compliance = compliance_of(0.5 * (k + k.T), jac, closures)
    compliance = 0.5 * (compliance + compliance.T)
    stiffness = solve_reported(compliance)
    stiffness = 0.5 * (stiffness + stiffness.T)
    return ca.Function(name, ins, [compliance, stiffness], in_names,
                       ["compliance", "stiffness"])


@dataclass(frozen=True)
class CExport:
    """What :func:`export_c` wrote.

    Attributes
    ----------
    name : str
        The C prefix of every function.
    files : tuple of Path
        ``<name>.c`` and ``<name>.h``.
    functions : tuple of casadi.Function
        The generated functions (equilibrium, poses, stiffness), evaluable in Python too.
    parameter_names, load_names, frame_names, point_names : tuple of str
        The layout of ``p``, of ``loads`` and of the pose outputs' columns.
    parameters, load_values : ndarray
        The chain's parameter vector and the load pattern's values.
    at : str
        Where the stiffness is taken.
    """

    name: str
    files: tuple
    functions: tuple
    parameter_names: tuple
    load_names: tuple
    frame_names: tuple
    point_names: tuple
    parameters: np.ndarray
    load_values: np.ndarray
    at: str


def export_size(chain: Assembly, loads: Sequence[Load], substeps: int = 16, iterations: int = 4,
                *, check: bool = False) -> dict:
    """The work of exporting ``chain``: ``{"coordinates", "instructions", "unrolled",
    "bytes"}``, ``instructions`` those of the symbolic Newton step and checks (the C is
    about 62 bytes an instruction, plus some 500 bytes a call site, ``unrolled`` =
    ``substeps * iterations`` of them; a Function both call is counted once, as the C
    holds it once: :func:`~sc_casadi.solve.newton.code_instructions`). With ``check``, a
    :class:`ModelError` (with the sizes and the fix) where a limit (:data:`MAX_EXPORT_COORDINATES`,
    :data:`MAX_EXPORT_INSTRUCTIONS`) is passed: the coordinates are counted before anything
    is built, the instructions from the step's expression (seconds at most).

    A spatial chain or mechanism is exported from small Functions (its Magnus step, its
    derivatives, one Hessian column in a loop: :class:`_StructuredChain`; with closures
    their residual and Jacobian and Hessian columns too: :class:`_StructuredMechanism`);
    its size is that
    of the generated C, measured (:func:`c_size`: ``characters``, ``largest_function``,
    ``functions``; ``bytes`` = ``characters``), and ``check`` holds it to
    :data:`MAX_EXPORT_C_CHARACTERS` and :data:`MAX_EXPORT_C_FUNCTION`."""
    nq = chain.nq
    fix = ("export a smaller model (a lower n, fewer flexures, a discrete or prbm model for "
           "the stiff ones) or solve it from Python (solve_equilibrium, BatchSolver)")
    if check and nq > MAX_EXPORT_COORDINATES:
        raise ModelError(f"export of {nq} coordinates refused: the Newton step's exact "
                         f"factorisation grows as nq^3 in the C (10 flexures at n = 3, 30 "
                         f"coordinates, are already 6 MB that gcc -O2 needs minutes for), at "
                         f"most {MAX_EXPORT_COORDINATES} coordinates; {fix}")
    if _structured(chain):
        # Made of small Functions: measured on the generated C itself.
        functions, cg = _generated(chain, tuple(loads), "size", chain.frame_names[-1],
                                   substeps, iterations)
        size = c_size(cg.dump())
        size.update(coordinates=nq, instructions=code_instructions(*functions),
                    unrolled=substeps * iterations, bytes=size["characters"])
        if check:
            _check_c_size(chain, size)
        return size
    problem = problem_for(chain, loads, hessian=True)
    # The exported kernel strings the formulation's one increment and its verdict: their
    # instructions are what the C repeats.
    instructions = code_instructions(problem.increment, problem.answer_verdict)
    unrolled = substeps * iterations
    size = {"coordinates": nq, "instructions": instructions, "unrolled": unrolled,
            "bytes": 62 * instructions + 500 * unrolled}
    if check and instructions > MAX_EXPORT_INSTRUCTIONS:
        raise ModelError(f"export refused: the Newton step of these {nq} coordinates is "
                         f"{instructions:,} instructions, about {size['bytes'] / 1e6:.1f} MB "
                         f"of C (gcc -O2 takes minutes beyond ~2.5 MB); at most "
                         f"{MAX_EXPORT_INSTRUCTIONS:,}; {fix}")
    return size


def export_c(chain: Assembly, loads: Sequence[Load], folder: str | Path, name: str, *,
             at: str | None = None, substeps: int = 16, iterations: int = 4,
             description: str = "") -> CExport:
    """Write ``folder/<name>.c`` and ``folder/<name>.h``: the chain's equilibrium solver,
    poses and Cartesian stiffness as self-contained C (see the module docstring).

    Parameters
    ----------
    chain : Chain or Mechanism
        A chain, or a mechanism of chains, springs and closures (not contacts); planar, or
        spatial: a :class:`~sc_casadi.model.spatial.SpatialChain` at its own ``n`` and
        Magnus ``steps`` where its generated C fits :data:`MAX_EXPORT_C_CHARACTERS` and
        :data:`MAX_EXPORT_C_FUNCTION`, or a spatial mechanism with closures where its C
        fits them likewise (the poses are then SE(3) columns and the stiffness 6 x 6).
    loads : sequence of Force, Moment, Tendon, Gravity (or their spatial kinds)
        The load pattern; its values are an input of the C functions.
    folder : path
        Created if missing.
    name : str
        The C prefix (made a C identifier by :func:`c_identifier`; :func:`c_prefix` refuses
        one CasADi or C would not take, e.g. with a leading digit or ``__``).
    at : str, optional
        The point or frame of the stiffness (default: the last frame).
    substeps, iterations : int
        Homotopy increments and Newton steps per increment of the equilibrium solver.
    description : str
        Lines for the header comment (every user text of the comment, names too, is
        escaped by :func:`c_comment_text`).

    Raises
    ------
    ModelError
        Before anything is built or written: a bad name, non-finite numbers, or a model
        whose C would be too large (:func:`export_size`).
    """
    if not isinstance(chain, Assembly):
        raise ModelError(f"export takes a Chain or Mechanism, planar or spatial; got a "
                         f"{type(chain).__name__}")
    if any(not getattr(c, "equality", True) for c in chain.constraints.values()):
        raise ModelError("export takes closures but not contacts: a contact is an inequality "
                         "whose active set (touching or not) IPOPT decides, and IPOPT has no "
                         "self-contained C form; export the mechanism without its contacts")
    if chain.nq == 0:
        raise ModelError("export needs a chain with at least one coordinate (a flexure or pin)")
    nc = getattr(chain, "constraint_size", 0)
    if chain.constraints and nc >= chain.nq:
        raise ModelError(f"export refused: the closures' {nc} rows are as many as the "
                         f"{chain.nq} coordinates, so no motion is left to solve for (a "
                         f"locked loop, e.g. a weld across strips of one term each); give "
                         f"the flexures more terms (a higher n) or free what the closure "
                         f"locks")
    for label, v in (("substeps", substeps), ("iterations", iterations)):
        if not isinstance(v, int) or isinstance(v, bool) or not 1 <= v <= MAX_EXPORT_UNROLLED:
            raise ModelError(f"export {label} must be a whole number from 1 to "
                             f"{MAX_EXPORT_UNROLLED}, got {v!r}")
    if substeps * iterations > MAX_EXPORT_UNROLLED:
        raise ModelError(f"export substeps x iterations is {substeps} x {iterations} = "
                         f"{substeps * iterations}, beyond {MAX_EXPORT_UNROLLED}: each Newton "
                         f"step is written out in the C, so the file would grow with it; "
                         f"give fewer (the default 16 x 4 solves a cold start, 1 x 6 a warm "
                         f"start in a control loop)")
    loads = tuple(loads)
    name = c_prefix(name)
    at = chain.frame_names[-1] if at is None else at
    numbers = np.concatenate([chain.parameters(), load_values(loads), chain.rest()])
    if not np.all(np.isfinite(numbers)):
        raise ModelError("export needs finite parameters, load values and rest configuration "
                         "(they are written into the C as numbers)")
    structured = _structured(chain)
    if not structured or chain.nq > MAX_EXPORT_COORDINATES:
        export_size(chain, loads, substeps, iterations, check=True)  # refused, sized
    functions, cg = _generated(chain, loads, name, at, substeps, iterations)
    if structured:
        _check_c_size(chain, c_size(cg.dump()))
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    cg.generate(str(folder) + "/")
    out = CExport(name, (folder / f"{name}.c", folder / f"{name}.h"), functions,
                  parameter_names(chain), load_names(loads), tuple(chain.frame_names),
                  tuple(chain.point_names), chain.parameters(), load_values(loads), at)
    comment = _comment(out, chain, substeps, iterations, description)
    for path in out.files:
        path.write_text(comment + path.read_text())
    return out


def _generated(chain, loads, name, at, substeps, iterations):
    """The three exported Functions and their code generator (nothing written yet)."""
    functions = (
        equilibrium_function(chain, loads, f"{name}_equilibrium", substeps=substeps,
                             iterations=iterations),
        poses_function(chain, f"{name}_poses"),
        stiffness_function(chain, loads, at, f"{name}_stiffness"),
    )
    cg = ca.CodeGenerator(name, {"with_header": True})
    for f in functions:
        cg.add(f)
    return functions, cg


_C_FUNCTION = re.compile(r"^\S[^;]*\)\s*\{\s*$")


def c_size(code: str) -> dict:
    r"""The size of generated C ``code``: ``{"characters", "largest_function", "functions"}``,
    ``largest_function`` the characters of its longest function (what ``gcc -O2``'s time
    grows with faster than linearly: its register allocation and scheduling work on one
    function at a time).

    Examples
    --------
    >>> c_size("int f(void) {\n  return 1;\n}\n")
    {'characters': 28, 'largest_function': 28, 'functions': 1}
    """
    largest, current, count = 0, None, 0
    for line in code.splitlines(keepends=True):
        if current is None:
            if _C_FUNCTION.match(line):
                current, count = len(line), count + 1
        else:
            current += len(line)
            if line.rstrip() == "}":
                largest, current = max(largest, current), None
    return {"characters": len(code), "largest_function": largest, "functions": count}


def _c_size_refusal(chain, size):
    """Why the generated C of ``chain`` (its :func:`c_size` ``size``) is not written
    (empty: it fits :data:`MAX_EXPORT_C_CHARACTERS` and :data:`MAX_EXPORT_C_FUNCTION`)."""
    if (size["characters"] <= MAX_EXPORT_C_CHARACTERS
            and size["largest_function"] <= MAX_EXPORT_C_FUNCTION):
        return ""
    return (f"export refused: the generated C of these {chain.nq} coordinates is "
            f"{size['characters']:,} characters, its largest function "
            f"{size['largest_function']:,} (measured), above the "
            f"{MAX_EXPORT_C_CHARACTERS:,} and {MAX_EXPORT_C_FUNCTION:,} the export takes "
            f"(gcc -O2 would need minutes; the dense algebra of the Newton step and its "
            f"checks grows with the coordinates, the Hessian's column with the points the "
            f"loads reach and a moment's with the Magnus steps its angle is taken over); "
            f"give the flexures fewer terms (a lower n), "
            f"fewer Magnus steps or fewer "
            f"flexures, or solve it with sc-casadi run or the Python API (solve_equilibrium, "
            f"and a sweep for many loads)")


def _check_c_size(chain, size):
    why = _c_size_refusal(chain, size)
    if why:
        raise ModelError(why)


def _numbers(values):
    return ", ".join(repr(float(v)) for v in values)


def _comment(out, chain, substeps, iterations, description):
    """The README of the generated files, as a C comment."""
    n, upper = out.name, out.name.upper()
    nc = getattr(chain, "constraint_size", 0)
    rows = chain.model().pose_rows
    if getattr(chain, "space", "") == "spatial":
        poses, k = ("x, y, z, then the rotation R row-major", "x, y, z, rx, ry, rz"), 6
    else:
        poses, k = ("x, y, angle", "x, y, angle"), 3
    lines = [
        f"{n}: generated by sc_casadi (the smooth curvature model) with CasADi "
        f"{ca.__version__}.",
        *(description.splitlines() if description else []),
        "Self-contained C99: no CasADi or Python at run time; compile this file with your",
        "controller and link with -lm. Do not edit: regenerate with sc-casadi export.",
        "",
        f"Sizes: nq = {chain.nq} coordinates, np = {out.parameters.size} parameters, "
        f"nl = {out.load_values.size} load values,",
        f"       {len(out.frame_names)} frames, {len(out.point_names)} points.",
        "",
        "Functions (CasADi's calling convention: int f(const casadi_real** arg,",
        "casadi_real** res, casadi_int* iw, casadi_real* w, int mem); size the work arrays",
        "with f_work(&n_arg, &n_res, &n_iw, &n_w); returns 0 on success):",
        "",
        f"  {n}_equilibrium(q0[nq], p[np], loads[nl], loads0[nl], warm)",
        "      -> q[nq], relative_gradient, min_pivot, jump, ok, iterations"
        + (f", multipliers[{nc}]" if nc else ""),
        *(["      Closures: Newton on their KKT system from q0 meeting them (a loop open "
           "at rest",
           "      must be closed first), the multipliers (constraint forces) from zero."]
          if nc else []),
        "      Guarded Newton from q0 (an equilibrium at loads0 with warm = 1, rest at "
        "loads0 = 0;",
        f"      or a guess at loads0 = loads, warm = 0) to loads, {substeps} increments x "
        f"{iterations} steps.",
        f"      ok = 1.0 when relative_gradient <= {GRADIENT_TOL:g}, min_pivot > "
        f"{-EIGEN_TOL:g} (stable; neutral where min_pivot <= {EIGEN_TOL:g})",
        f"      and jump <= {MAX_STEP_MOTION:g} (no branch jump); else 0.0: do not use q.",
        f"  {n}_poses(q[nq], p[np]) -> tip[{rows}], frames[{rows} x {len(out.frame_names)}], "
        f"points[{rows} x {len(out.point_names)}]",
        f"      World poses ({poses[0]}),",
        f"      column-major: frame i at frames[{rows}*i .. {rows}*i+{rows - 1}].",
        f"  {n}_stiffness(q[nq], p[np], loads[nl]"
        + (f", multipliers[{nc}]" if nc else "") + f") -> compliance[{k}x{k}], "
        f"stiffness[{k}x{k}]",
        f"      Cartesian compliance C = J K^-1 J^T and stiffness C^-1 at {out.at!r},",
        *([f"      for ({poses[1]}); not finite where K or C is singular."] if k == 3 else
          [f"      for ({poses[1]}); where C is singular (rank by its eigenvalues, above "
           f"{RANK_TOL:g} of",
           "      the largest) its pseudo-inverse, zero along the rigid directions; not "
           "finite where",
           "      K is not positive definite."]),
        "",
        f"Frames: {', '.join(out.frame_names)}.",
        f"Points: {', '.join(out.point_names) or '(none)'}.",
        "",
        "Parameter vector p (Chain.parameters() order; lengths in the scenario's units,",
        "angles in rad) with this model's values:",
        *[f"  p[{i}] {nm} = {v!r}" for i, (nm, v) in
          enumerate(zip(out.parameter_names, map(float, out.parameters)))],
        "Load values (load_values order) with the scenario's values:",
        *([f"  loads[{i}] {nm} = {v!r}" for i, (nm, v) in
           enumerate(zip(out.load_names, map(float, out.load_values)))] or ["  (none)"]),
        "Rest configuration (a cold start's q0):",
        f"  {_numbers(chain.rest())}",
    ]
    body = "\n".join((" * " + c_comment_text(line)).rstrip() for line in lines)
    defines = "\n".join([
        f"#define {upper}_NQ {chain.nq}",
        f"#define {upper}_NP {out.parameters.size}",
        f"#define {upper}_NL {out.load_values.size}",
        f"#define {upper}_NFRAMES {len(out.frame_names)}",
        f"#define {upper}_NPOINTS {len(out.point_names)}",
        f"#define {upper}_PARAMETERS {{{_numbers(out.parameters)}}}",
        f"#define {upper}_LOADS {{{_numbers(out.load_values) or '0'}}}",
        f"#define {upper}_REST {{{_numbers(chain.rest())}}}",
    ])
    return f"/*\n{body}\n */\n{defines}\n\n"


# -- The structured export of a spatial chain ------------------------------------------
# A spatial chain's exact Hessian through its Magnus steps, written out as one SX
# expression, is some 120,000 instructions for one flexure at n = 1 and 12 steps (220,000 at
# n = 4), which gcc -O2 needs minutes for. The export builds the same numbers from small
# Functions the C holds once: one Magnus step (the model's magnus_advance) looped
# over a flexure's steps (mapaccum: nested blocks of calls, so the C grows by some 1 kB a
# step where one step's copy was 20 to 60 kB: the shipped stage at its 42 steps a blade was
# 4.8 MB, now 0.92), its derivative Functions, the load potential's gradient, one column of
# its Hessian (a directional derivative) evaluated in a loop over the coordinates (a serial
# map: a for loop in the C), and the dense algebra of the step and the checks on the
# matrices these give. A moment's unwound angle over a flexure's stations is accumulated
# inside that loop too (_magnus_turn: the angle comes out with the tip pose), so it does
# not grow with the steps either: passed out station by station (each rotation composed
# onto its frame's, in the model) it was some 9 kB of C a station in the Hessian's column
# (the hinge at its 30 steps: 0.28 MB, now 0.11; a moment-loaded strip at 120 steps 0.73
# MB, now 0.08); the increments between other stations are looped (_turn_loop).


def _magnus_walk(n, steps, whole=True):
    r"""``(walk, tip)``, MX Functions built once per ``n``, ``steps`` and ``whole``: the
    poses at the ends of ``steps`` equal Magnus steps of a spatial flexure of ``n`` terms
    per field, its coordinates ``q`` and numbers ``p``
    (:meth:`~sc_casadi.model.spatial.SpatialFlexure.parameters`), over the whole strip
    (``whole``: ``sc_magnus_walk_<n>_<steps>: (q, p) -> poses``) or over ``[0, s]``
    (``sc_magnus_walk_along_...: (q, p, s) -> poses``, a point along it), as the columns
    :math:`(\mathrm{vec}\,R_k, x_k)` of a ``12 x steps`` matrix, and the last of them
    (``sc_magnus_tip_...``). One step (the curvature
    :meth:`~sc_casadi.model.spatial.SpatialFlexure.curvature` at the step's three Gauss
    points, the model's :func:`~sc_casadi.model.spatial.magnus_advance`) is
    accumulated over the steps by ``casadi.Function.mapaccum``: the C holds that step and
    its derivatives once and calls them in nested blocks, so it hardly grows with the steps
    (the shipped stage's blades, 42 steps, gave 4.8 MB of C unrolled). Over the whole strip
    the Gauss points' Legendre arguments are constants: the step takes their basis values
    (a column of numbers per step) where over ``[0, s]`` it evaluates the series at
    ``fractions * s`` (some 30 % more operations in the step's derivatives)."""
    def build():
        step, data, label = _magnus_step(n, steps, whole)
        walk = step.mapaccum(f"sc_magnus_walk_{label}_steps", steps, [0], [0])
        mq, mp, ms = ca.MX.sym("q", step.size1_in(1)), ca.MX.sym("p", 8), ca.MX.sym("s")
        start = ca.DM(np.r_[np.eye(3).ravel(order="F"), np.zeros(3)])
        fixed = [ca.repmat(mq, 1, steps), ca.repmat(mp, 1, steps)] + (
            [] if whole else [ca.repmat(ms, 1, steps)])
        poses = walk(start, *fixed, data)
        outer, outer_names = [mq, mp] + ([] if whole else [ms]), ["q", "p"] + (
            [] if whole else ["s"])
        return (ca.Function(f"sc_magnus_walk_{label}", outer, [poses], outer_names,
                            ["poses"]),
                ca.Function(f"sc_magnus_tip_{label}", outer, [poses[:, -1]], outer_names,
                            ["pose"]))

    return cached("export.magnus_walk", (n, steps, whole), build)


def _magnus_step(n, steps, whole):
    """``(step, data, label)``: :func:`_magnus_walk`'s one step (SX, ``(pose, q, p[, s],
    basis or fractions) -> pose_next``: the curvature at the step's Gauss points, then the
    model's :func:`~sc_casadi.model.spatial.magnus_advance` inlined, the one Magnus step a
    flexure of many steps calls), the numbers it takes per step (a column each) and the
    label of its name."""
    def build():
        strip = SpatialFlexure("walk", 1.0, 1.0, 1.0, 1.0, n=n, steps=steps)
        pose, q = ca.SX.sym("pose", 12), ca.SX.sym("q", strip.nq)
        p, s = ca.SX.sym("p", 8), ca.SX.sym("s")
        label = "_".join(str(k) for k in (*n, steps)) + ("" if whole else "_along")
        nodes = [[(i + c) / steps for c in MAGNUS_NODES] for i in range(steps)]
        if whole:
            top = max(n)
            given = ca.SX.sym("basis", top, 3)  # P_k(xi) at the step's three Gauss points
            parts = strip.split(q)
            us = [ca.vertcat(*[p[4 + f] + ca.dot(parts[f], given[:n[f], j]) / p[0]
                               for f in range(3)]) for j in range(3)]
            length = p[0]
            data = ca.DM(np.hstack([npleg.legvander(2 * np.array(fr) - 1, top - 1).T
                                    for fr in nodes]))
        else:
            given = ca.SX.sym("fractions", 3)
            us = [strip.curvature(q, p, given[j] * s) for j in range(3)]
            length = s
            data = ca.DM(np.array(nodes).T)
        # the model's one Magnus step (inlined: the same operations as its copies)
        rot, pos = magnus_advance()(ca.reshape(pose[:9], 3, 3), pose[9:], *us, length / steps)
        ins, names = [pose, q, p] + ([] if whole else [s]) + [given], \
            ["pose", "q", "p"] + ([] if whole else ["s"]) + (["basis"] if whole else ["fractions"])
        step = ca.Function(f"sc_magnus_step_{label}", ins, [ca.vertcat(ca.vec(rot), pos)],
                           names, ["pose_next"])
        return step, data, label

    return cached("export.magnus_step", (n, steps, whole), build)


def _magnus_turn(n, steps):
    r"""``sc_magnus_turn_<n>_<steps>: (q, p, a_body, n_local) -> angle`` (MX, built once per
    ``n`` and ``steps``): the unwound angle
    (:func:`~sc_casadi.model.spatial_loads.turn_angle`) about ``n_local`` of the body
    direction ``a_body`` over a whole flexure's Magnus stations, from its proximal frame to
    its tip, in that frame's axes (a rotation ``R_0`` of both leaves each increment as it
    is: the world angle about ``n`` is this one about ``R_0^T n``). One Magnus step of
    :func:`_magnus_walk` and the increment from the pose before it to its pose, their sum
    carried along (mapaccum): the loop returns the angle with the tip pose, so neither the
    stations nor their derivatives leave it and the C hardly grows with the steps."""
    def build():
        step, data, label = _magnus_step(n, steps, True)
        state = ca.SX.sym("state", 13)  # the pose and the angle so far
        q, p = ca.SX.sym("q", step.size1_in(1)), ca.SX.sym("p", 8)
        basis = ca.SX.sym("basis", step.size1_in(3), 3)
        a_body, axis = ca.SX.sym("a_body", 3), ca.SX.sym("n_local", 3)
        pose = step(state[:12], q, p, basis)
        turn = _turn_increment()(state[:9], pose[:9], a_body, axis)
        advance = ca.Function(f"sc_magnus_turn_step_{label}", [state, q, p, basis, a_body, axis],
                              [ca.vertcat(pose, state[12] + turn)],
                              ["state", "q", "p", "basis", "a_body", "n_local"], ["state_next"])
        loop = advance.mapaccum(f"sc_magnus_turn_{label}_steps", steps, [0], [0])
        mq, mp = ca.MX.sym("q", q.numel()), ca.MX.sym("p", 8)
        ma, mn = ca.MX.sym("a_body", 3), ca.MX.sym("n_local", 3)
        start = ca.DM(np.r_[np.eye(3).ravel(order="F"), np.zeros(4)])
        out = loop(start, ca.repmat(mq, 1, steps), ca.repmat(mp, 1, steps), data,
                   ca.repmat(ma, 1, steps), ca.repmat(mn, 1, steps))
        return ca.Function(f"sc_magnus_turn_{label}", [mq, mp, ma, mn], [out[12, -1]],
                           ["q", "p", "a_body", "n_local"], ["angle"])

    return cached("export.magnus_turn", (n, steps), build)


# A flexure's run of stations as the export's model holds them (_CalledFlexure.stations):
# one stand-in "rotation" between its proximal frame and its tip, whose first column is
# _RUN_MARK * angle * (that frame's first column), the angle _magnus_turn's over the run
# about the body direction _RUN_BODY and the local axis _RUN_AXIS; _CalledMoment finds it
# (it depends on _RUN_MARK), reads the angle off it (_RUN_MARK = 1, against the frame before)
# and puts in its own a_body and R_0^T n. A composition onto a frame (the chain's, a
# mechanism's mount) keeps that form.
_RUN_MARK, _RUN_BODY, _RUN_AXIS = ca.SX.sym("run_mark"), ca.SX.sym("run_body", 3), \
    ca.SX.sym("run_axis", 3)


class _WalkedFlexure(SpatialFlexure):
    """The same spatial flexure, its Magnus steps one call of :func:`_magnus_walk` (the
    same operations, so the same poses to rounding) instead of copies of the step; its
    structure is marked, so its model is cached apart from the plain flexure's."""

    def structure(self):
        return super().structure() + ("called steps",)

    def _walk(self, q, p, s=None, tip_only=False):
        """The poses at the ends of ``steps`` equal Magnus steps over ``[0, s]`` (default
        the whole strip): the last from a call of :func:`_magnus_walk`'s tip Function, the
        others (unless ``tip_only``) from a call of its walk, which a graph holds only where
        it reads them (a moment's unwound angle), so a load at the tip does not carry every
        station's pose and its derivatives."""
        walk, tip = _magnus_walk(self.n, self.steps, s is None)
        args = (q, p) if s is None else (q, p, s)
        last = called(tip, *args)[0]
        out = [(ca.reshape(last[:9], 3, 3), last[9:])]
        if tip_only or self.steps == 1:
            return out
        poses = called(walk, *args)[0]
        return [(ca.reshape(poses[:9, k], 3, 3), poses[9:, k])
                for k in range(self.steps - 1)] + out

    def stations(self, q, p):
        return super().stations(q, p) if self.splits else self._walk(q, p)

    def transform(self, q, p):
        return super().transform(q, p) if self.splits else self._walk(q, p, tip_only=True)[0]

    def pose_at(self, q, p, s, stretch=None):
        if self.splits:
            return super().pose_at(q, p, s, stretch)
        return self._walk(q, p, s, tip_only=True)[0]


class _CalledFlexure(_WalkedFlexure):
    """:class:`_WalkedFlexure` whose stations, as the model reads them for a moment's
    unwound angle, are its tip after a stand-in for the run before it (``_RUN_MARK``), its
    increments accumulated inside the Magnus loop (:func:`_magnus_turn`)."""

    def stations(self, q, p):
        """The tip pose after a stand-in for the run of stations before it (see
        ``_RUN_MARK``): what a moment's unwound angle reads, one call of
        :func:`_magnus_turn`; the stations themselves serve the self weight
        (:meth:`first_moment`)."""
        if self.splits or self.steps == 1:
            return super().stations(q, p) if self.splits else self._walk(q, p)
        angle = called(_magnus_turn(self.n, self.steps), q, p, _RUN_BODY, _RUN_AXIS)[0]
        stand_in = ca.SX.zeros(3, 3)
        stand_in[0, 0] = _RUN_MARK * angle
        return [(stand_in, ca.SX.zeros(3)), *self._walk(q, p, tip_only=True)]

    def first_moment(self, q, p):
        if self.splits:
            return super().first_moment(q, p)
        walked = _WalkedFlexure(**{f.name: getattr(self, f.name)
                                   for f in dataclasses.fields(self)})
        return walked.first_moment(q, p)


def _turn_increment():
    r"""``sc_turn_increment: (R_prev, R, a_body, n) -> angle`` (SX, built once): the model's
    :func:`~sc_casadi.model.spatial_loads.turn_angle` of the pair of rotations
    :math:`(\mathrm{vec}\,R_{prev}, \mathrm{vec}\,R)`, the one increment both loops of the
    export's moment take (:func:`_magnus_turn` inside the Magnus loop, :func:`_turn_loop`
    over other stations)."""
    def build():
        prev, rot = ca.SX.sym("R_prev", 9), ca.SX.sym("R", 9)
        a_body, n = ca.SX.sym("a_body", 3), ca.SX.sym("n", 3)
        step = turn_angle([ca.reshape(prev, 3, 3), ca.reshape(rot, 3, 3)], a_body, n)
        return ca.Function("sc_turn_increment", [prev, rot, a_body, n], [step],
                           ["R_prev", "R", "a_body", "n"], ["angle"])

    return cached("export.turn_increment", (), build)


def _turn_loop(count):
    r"""``sc_turn_angle_<count>: (rotations, a_body, n) -> angle`` (MX, built once per
    ``count``): :func:`~sc_casadi.model.spatial_loads.turn_angle` of the ``count`` rotations
    (the columns of ``rotations``, each :math:`\mathrm{vec}\,R`, ``9 x count``), its
    ``count - 1`` increments (:func:`_turn_increment`) mapped over the consecutive pairs (a
    loop in the C), summed."""
    def build():
        increment = _turn_increment()
        rs, ma, mn = ca.MX.sym("rotations", 9, count), ca.MX.sym("a_body", 3), ca.MX.sym("n", 3)
        steps = increment.map(count - 1, "serial")(rs[:, :-1], rs[:, 1:],
                                                   ca.repmat(ma, 1, count - 1),
                                                   ca.repmat(mn, 1, count - 1))
        return ca.Function(f"sc_turn_angle_{count}", [rs, ma, mn], [ca.sum2(steps)],
                           ["rotations", "a_body", "n"], ["angle"])

    return cached("export.turn_loop", count, build)


def _turns(rotations, a_body, n):
    """:func:`~sc_casadi.model.spatial_loads.turn_angle` of ``rotations``, from three of
    them one call of :func:`_turn_loop`."""
    if len(rotations) < 3:
        return turn_angle(rotations, a_body, n)
    stacked = ca.horzcat(*[ca.vec(r) for r in rotations])
    return called(_turn_loop(len(rotations)), stacked, a_body, n)[0]


class _CalledMoment(SpatialMoment):
    """The same moment, the unwound angle of its potential (one increment per pair of
    stations, :func:`~sc_casadi.model.spatial_loads.turn_angle`) as loops: over a
    flexure's run of stations the angle its Magnus loop accumulated
    (:func:`_magnus_turn`, read off the run's stand-in, ``_RUN_MARK``), over the other
    stations one call of :func:`_turn_loop` a stretch between runs (the same increments,
    so the same potential to rounding)."""

    @staticmethod
    def turn_angle(rotations, a_body, n):
        total, stretch = 0, []
        marks = ca.vertcat(_RUN_MARK, _RUN_BODY, _RUN_AXIS)
        for k, rot in enumerate(rotations):
            if not ca.depends_on(ca.vec(rot), _RUN_MARK):
                stretch.append(rot)
                continue
            # a run from the frame before it (R_0) to the tip after it: its angle is the
            # loop's about R_0^T n, its stand-in's first column R_0's times the angle
            start = rotations[k - 1]
            column = ca.substitute(rot[:, 0], _RUN_MARK, ca.SX(1.0))
            angle = ca.substitute(ca.dot(start[:, 0], column), marks,
                                  ca.vertcat(1.0, a_body, ca.mtimes(start.T, n)))
            total = total + _turns(stretch, a_body, n) + angle
            stretch = []
        return total + _turns(stretch, a_body, n)


def _with_called_turns(load):
    if type(load) is SpatialMoment:
        return _CalledMoment(load.frame, load.value)
    return load


# Above this many coordinates the dense algebra of the structured export's step and
# verdict (two Cholesky factorisations each, n^3 / 3 operations written out: 1.3 MB of C at
# 40 coordinates) is written as loops: one elimination step, generated once, called n times.
LOOP_ALGEBRA_ABOVE = 24


def _loop_cholesky(n):
    r"""``A -> R`` (MX), the upper Cholesky factor :math:`R^T R = A` of a symmetric ``n x n``
    ``A`` by ``n`` calls of one elimination step ``sc_cholesky_step`` (row ``j``:
    :math:`R_{jj} = \sqrt{A_{jj}}`, :math:`R_{jk} = A_{jk} / R_{jj}` and
    :math:`A_{kl} \mathrel{-}= R_{jk} R_{jl}` for :math:`k, l > j`); a pivot that is not
    positive is NaN (the root of a negative number) and makes every later one NaN, as
    ``casadi.chol``'s do."""
    def build():
        a, r = ca.SX.sym("A", n, n), ca.SX.sym("R", n, n)
        e, after = ca.SX.sym("e", n), ca.SX.sym("after", n)
        column = ca.mtimes(a, e)
        root = ca.sqrt(ca.dot(e, column))
        row = column * after / root
        step = ca.Function("sc_cholesky_step", [a, r, e, after],
                           [a - ca.mtimes(row, row.T), r + ca.mtimes(e, (root * e + row).T)],
                           ["A", "R", "e", "after"], ["A_next", "R_next"])
        am = ca.MX.sym("A", n, n)
        cur, rm = am, ca.MX.zeros(n, n)
        for j in range(n):
            e_j, after_j = np.zeros(n), np.zeros(n)
            e_j[j], after_j[j + 1:] = 1.0, 1.0
            cur, rm = step(cur, rm, ca.DM(e_j), ca.DM(after_j))
        return ca.Function(f"sc_cholesky_{n}", [am], [rm], ["A"], ["R"])

    f = cached("export.loop_cholesky", n, build)
    return lambda a: f(a)


def _factor(n):
    """``A -> R`` (MX), the upper Cholesky factor of a symmetric ``n x n`` ``A``:
    ``casadi.chol`` written out (an SX Function) up to ``LOOP_ALGEBRA_ABOVE``, else
    :func:`_loop_cholesky`; NaN where ``A`` is not positive definite."""
    if n > LOOP_ALGEBRA_ABOVE:
        return _loop_cholesky(n)

    def build():
        a = ca.SX.sym("A", n, n)
        return ca.Function(f"sc_cholesky_{n}", [a], [ca.densify(ca.chol(a))], ["A"], ["R"])

    f = cached("export.cholesky", n, build)
    return lambda a: f(a)


def _substitution(n, k, back=True):
    """``(R, B) -> R^{-1} R^{-T} B`` (MX; without ``back`` only ``R^{-T} B``) for an upper
    triangular ``n x n`` ``R`` (its lower part ignored) and ``B`` of ``k`` columns: forward
    (and back) substitution, an SX Function of some ``n^2 k`` operations (a zero or NaN
    pivot gives non-finite entries, where CasADi's linear solvers would stop the call)."""
    def build():
        r, b = ca.SX.sym("R", n, n), ca.SX.sym("B", n, k)
        upper = ca.triu(r)
        y = ca.solve(upper.T, b)
        out = ca.solve(upper, y) if back else y
        return ca.Function(f"sc_substitution_{n}x{k}{'' if back else '_forward'}", [r, b],
                           [ca.densify(out)], ["R", "B"], ["X"])

    f = cached("export.substitution", (n, k, back), build)
    return lambda r, b: f(r, b)


def _guarded_step(x, k, g, chol):
    """The guarded, damped Newton step of :func:`~sc_casadi.solve.newton.newton_step` (MX):
    :func:`~sc_casadi.solve.newton.cholesky_step`'s rule, its factorisations by ``chol``
    and its solves by substitution with their factors; ``(x_next, step, pivot, factor)``."""
    step, pivot, factor = cholesky_step(k, g, chol=chol, solve=_substitution(k.shape[0], 1),
                                        factor=True)
    return [*damped(x, step), pivot, factor]


def _with_called_steps(e):
    if isinstance(e, SpatialFlexure) and not isinstance(e, _CalledFlexure):
        return _CalledFlexure(**{f.name: getattr(e, f.name) for f in dataclasses.fields(e)})
    return e


def _columns(column, nq, *args):
    """The ``nq`` columns of ``column(*args, e_j)`` side by side, evaluated by a serial
    map (one loop in the C over one copy of ``column``)."""
    return column.map(nq, "serial")(*[ca.repmat(a, 1, nq) for a in args], ca.MX.eye(nq))


class _StructuredChain:
    """A spatial chain's compiled pieces for the export, built from small Functions (see
    above): its increment (the guarded Cholesky Newton step of
    :func:`~sc_casadi.solve.newton.newton_step`), its verdict (the relative gradient
    against the one yardstick, :func:`~sc_casadi.solve.verify.coordinate_stiffness`, and
    the definiteness margin, :func:`~sc_casadi.solve.verify.definite_pivot`, as the nested
    formulation's ``answer_verdict``), its motion check's pieces and its Hessian."""

    nc = 0

    def __init__(self, chain, loads):
        self.chain = chain.with_elements(_with_called_steps)
        self.model = model = self.chain.model()
        q, p, nq = model.q, model.p, chain.nq
        self.nq = nq
        lv = ca.SX.sym("loads", load_values(loads).size)
        loads = [_with_called_turns(load) for load in loads]
        work = load_potential(loads, model, lv) if lv.numel() else ca.SX(0.0)
        k_el, g_el = ca.hessian(model.energy, q)  # the closed-form energy's: small
        g_w = ca.densify(ca.gradient(work, q))
        v = ca.SX.sym("v", nq)
        self._gradient = ca.Function(
            "sc_gradient_parts", [q, p, lv],
            [ca.densify(g_el), g_w, ca.densify(k_el)], ["q", "p", "loads"],
            ["grad_elastic", "grad_load", "K_elastic"])
        self._column = ca.Function("sc_load_hessian_column", [q, p, lv, v],
                                   [ca.densify(ca.jtimes(g_w, q, v))],
                                   ["q", "p", "loads", "v"], ["K_load_v"])
        self._lv = lv
        mq, mp = ca.MX.sym("q", nq), ca.MX.sym("p", p.numel())
        ml = ca.MX.sym("loads", lv.numel())
        g_el, g_w, k_el = self._gradient(mq, mp, ml)
        k_w = _columns(self._column, nq, mq, mp, ml)
        self.terms = ca.Function(
            "sc_structured_terms", [mq, mp, ml],
            [g_el + g_w, k_el + k_w, ca.diag(k_el), ca.sqrt(g_w ** 2 + ca.diag(k_w) ** 2)],
            ["q", "p", "loads"], ["grad", "K", "K_elastic_diag", "load_measure"])

    def _sx_call(self, f, name, in_names, out_names):
        """An SX Function whose body is one call of the MX Function ``f`` (what
        :func:`~sc_casadi.solve.newton.newton_path` strings takes SX Functions)."""
        ins = [ca.SX.sym(n, f.sparsity_in(i)) for i, n in enumerate(in_names)]
        return ca.Function(name, ins, called(f, *ins), in_names, out_names)

    @cached_part
    def increment(self):
        """The guarded Newton step of :func:`~sc_casadi.solve.newton.newton_step` on the
        structured gradient and Hessian: up to ``LOOP_ALGEBRA_ABOVE`` coordinates that very
        Function (its symbolic Cholesky written out), above it the same step with the
        factorisations written as loops (:func:`_guarded_step`)."""
        nq, npar, nl = self.nq, self.model.p.numel(), self._lv.numel()
        mx, mp, ml = ca.MX.sym("x", nq), ca.MX.sym("p", npar), ca.MX.sym("loads", nl)
        g, k, _, _ = self.terms(mx, mp, ml)
        if nq > LOOP_ALGEBRA_ABOVE:
            outs = _guarded_step(mx, 0.5 * (k + k.T), g, _loop_cholesky(nq))
        else:
            x, packed = ca.SX.sym("x", nq), ca.SX.sym("terms", nq * nq + nq)
            kp = ca.reshape(packed[:nq * nq], nq, nq)
            algebra = newton_step(x, packed, ca.SX(0, 1), None, 0.5 * (kp + kp.T),
                                  packed[nq * nq:])
            outs = algebra(mx, ca.vertcat(ca.vec(k), g), ca.MX(0, 1))
        step = ca.Function("sc_structured_step", [mx, mp, ml], outs)
        return self._sx_call(step, "sc_newton_step", ["x", "p", "loads"], list(STEP_OUTPUTS))

    @cached_part
    def chord(self):
        """The chord step of :func:`~sc_casadi.solve.newton.chord_step` on the structured
        gradient (its solves by substitution), where it pays beside :attr:`increment`
        (:func:`~sc_casadi.solve.newton.chord_pays`); None elsewhere (the KKT step of a
        mechanism has no factor to reuse)."""
        if "factor" not in self.increment.name_out():
            return None
        nq, npar, nl = self.nq, self.model.p.numel(), self._lv.numel()
        mx, mp, ml = ca.MX.sym("x", nq), ca.MX.sym("p", npar), ca.MX.sym("loads", nl)
        r = ca.MX.sym("factor", ca.Sparsity.upper(nq))
        g_el, g_w, _ = self._gradient(mx, mp, ml)
        step = ca.Function("sc_structured_chord", [mx, mp, ml, r],
                           damped(mx, _substitution(nq, 1)(r, g_el + g_w)))
        chord = self._sx_call(step, "sc_chord_step", ["x", "p", "loads", "factor"],
                              ["x_next", "step"])
        # The work of a call, not its code (whose Magnus steps are calls): the Hessian is nq
        # columns, each a Hessian-vector product of at least a gradient's work.
        return chord if chord_pays(nq, 1) else None

    @cached_part
    def answer_verdict(self):
        nq, npar, nl = self.nq, self.model.p.numel(), self._lv.numel()
        mq, mp, ml = ca.MX.sym("q", nq), ca.MX.sym("p", npar), ca.MX.sym("loads", nl)
        scale = ca.MX.sym("scale")
        loop = nq > LOOP_ALGEBRA_ABOVE
        sym = ca.MX.sym if loop else ca.SX.sym
        g, k = sym("grad", nq), sym("K", nq, nq)
        diag, load = sym("K_elastic_diag", nq), sym("load_measure", nq)
        d = coordinate_stiffness(diag, load)
        s = 1.0 / ca.sqrt(d)
        scaled = 0.5 * (k + k.T) * ca.mtimes(s, s.T)
        pivot = (definite_pivot(scaled, _loop_cholesky(nq)) if loop else
                 definite_pivot(scaled))[1]
        algebra = ca.Function("sc_verdict_algebra", [g, k, diag, load],
                              [ca.mmax(ca.fabs(g) / d), pivot])
        verdict = ca.Function("sc_structured_verdict", [mq, mp, ml, scale],
                              algebra(*self.terms(mq, mp, ml)))
        return self._sx_call(verdict, "sc_verdict", ["q", "p", "loads", "scale"],
                             ["relative", "pivot"])

    def motion_functions(self):
        model = self.model
        frames = ca.Function("sc_frames", [model.q, model.p],
                             [model.kinematics(model.q, model.p)[0]])
        return frames, ca.Function("sc_length", [model.p], [model.length])

    def compliance(self, at, name):
        """``(q, p, loads) -> (compliance, stiffness)`` at ``at``: :math:`J K^{-1} J^T`,
        ``J`` the twist Jacobian (:func:`~sc_casadi.model.spatial.twist_jacobian`) from the
        pose's directional derivatives, one per coordinate in a loop, :math:`K^{-1}` by its
        Cholesky factor (so the outputs are not finite where :math:`K` is not positive
        definite: the stiffness of a stable equilibrium)."""
        nq = self.nq
        mq, mp = ca.MX.sym("q", nq), ca.MX.sym("p", self.model.p.numel())
        ml = ca.MX.sym("loads", self._lv.numel())
        jac = self._twist_jacobian(at, mq, mp)
        k = self.terms(mq, mp, ml)[1]
        # C = Y^T Y, Y = R^-T J^T with K = R^T R (not finite where K is not positive
        # definite), and its inverse or pseudo-inverse (_stiffness_of, 6 x 6)
        y = _substitution(nq, 6, back=False)(_factor(nq)(0.5 * (k + k.T)), jac.T)
        out = _with_inverse(ca.mtimes(y.T, y))
        return ca.Function(name, [mq, mp, ml], out, ["q", "p", "loads"],
                           ["compliance", "stiffness"])

    def _twist_jacobian(self, at, mq, mp):
        """The twist Jacobian (6 x nq, MX) at the point or frame ``at``, from the pose's
        directional derivatives, one per coordinate in a loop."""
        model, nq = self.model, self.nq
        rot, pos = model.points[at] if at in model.points else model.frames[at]
        q, p, v = model.q, model.p, ca.SX.sym("v", nq)
        pose = ca.vertcat(ca.vec(rot), pos)
        column = ca.Function("sc_pose_column", [q, p, v], [ca.jtimes(pose, q, v)])
        dpose = _columns(column, nq, mq, mp)
        r, dr = ca.SX.sym("R", 3, 3), ca.SX.sym("dpose", 12, nq)
        rows = []
        for i in range(nq):
            w = ca.mtimes(ca.reshape(dr[:9, i], 3, 3), r.T)
            rows.append(ca.vertcat(w[2, 1], w[0, 2], w[1, 0]))
        jacobian = ca.Function("sc_twist_jacobian", [r, dr],
                               [ca.vertcat(dr[9:, :], ca.horzcat(*rows))])
        here = ca.Function("sc_rotation_at", [q, p], [rot])
        return jacobian(here(mq, mp), dpose)


# Cyclic Jacobi sweeps of the 6 x 6 compliance's eigendecomposition (_jacobi_sweep: each
# rotates every pair of axes once); measured on 300 random symmetric 6 x 6 (indefinite, of
# condition up to 1e12, singular), at most 7 took the off-diagonal below 1e-15 of the
# matrix's norm, the eigenvalues numpy's eigvalsh's to 1e-14 of the largest; 10 for margin.
JACOBI_SWEEPS = 10


def _jacobi_sweep(n):
    r"""``sc_jacobi_sweep_<n>: (A, V) -> (A', V')`` (built once per ``n``): one cyclic sweep
    of Jacobi rotations of the symmetric ``A``, :math:`A' = G^T A G`, :math:`V' = V G`, each
    rotation :math:`G` in the plane of axes ``i < j`` annihilating :math:`A_{ij}` by the
    smaller root :math:`t = \tan\phi` of :math:`t^2 + 2 t \theta - 1 = 0`,
    :math:`\theta = (A_{jj} - A_{ii}) / (2 A_{ij})`, in a form without a division by zero
    (:math:`t = 0` where :math:`A_{ij} = 0`)."""
    def build():
        a0, v0 = ca.SX.sym("A", n, n), ca.SX.sym("V", n, n)
        a, v = a0, v0
        for i in range(n):
            for j in range(i + 1, n):
                d, off = a[j, j] - a[i, i], a[i, j]
                size = ca.fabs(d) + ca.sqrt(d * d + 4 * off * off)
                tan = ca.if_else(size > 0, 2 * off * ca.if_else(d >= 0, 1.0, -1.0)
                                 / ca.if_else(size > 0, size, 1.0), 0.0)
                cos = 1.0 / ca.sqrt(1.0 + tan * tan)
                g = ca.SX.eye(n)
                g[i, i], g[j, j], g[i, j], g[j, i] = cos, cos, tan * cos, -tan * cos
                a, v = ca.mtimes([g.T, a, g]), ca.mtimes(v, g)
        return ca.Function(f"sc_jacobi_sweep_{n}", [a0, v0], [ca.densify(a), ca.densify(v)],
                           ["A", "V"], ["A_next", "V_next"])

    return cached("export.jacobi_sweep", n, build)


def _stiffness_of(n):
    r"""``sc_stiffness_<n>: C -> K`` (MX, built once per ``n``): the Cartesian stiffness of
    the symmetric compliance ``C`` by the rule of
    :func:`~sc_casadi.analysis.stiffness.tangent_stiffness`: :math:`C^{-1}` where ``C``
    has full rank, else its pseudo-inverse over its range, the rank counted on the
    magnitudes of its eigenvalues against ``RANK_TOL`` times the largest (its singular
    values): :math:`K = V \operatorname{diag}(k_i) V^T`, :math:`k_i = 1/\lambda_i` where
    :math:`|\lambda_i| > 	exttt{RANK\_TOL} \max_j |\lambda_j|`, else 0, from
    ``JACOBI_SWEEPS`` sweeps of :func:`_jacobi_sweep` (so zero along a rigid direction, an
    inextensible strip's axis, where the plain inverse was of order 1e16 / |C|; NaN where
    ``C`` is, as where ``K`` is not positive definite)."""
    def build():
        lam, vs = ca.SX.sym("lambda", n), ca.SX.sym("V", n, n)
        kept = ca.fabs(lam) > RANK_TOL * ca.mmax(ca.fabs(lam))
        inverse = ca.if_else(kept, 1.0 / ca.if_else(kept, lam, 1.0), 0.0)
        k = ca.mtimes([vs, ca.diag(inverse), vs.T])
        spectral = ca.Function(f"sc_spectral_inverse_{n}", [lam, vs], [0.5 * (k + k.T)],
                               ["lambda", "V"], ["K"])
        c = ca.MX.sym("C", n, n)
        a, v = c, ca.MX(ca.DM.eye(n).full())
        for _ in range(JACOBI_SWEEPS):
            a, v = _jacobi_sweep(n)(a, v)
        return ca.Function(f"sc_stiffness_{n}", [c], [spectral(ca.diag(a), v)], ["C"], ["K"])

    return cached("export.stiffness_of", n, build)


def _with_inverse(c):
    """``[C, K]`` for the 6 x 6 compliance ``C`` (MX), ``K`` its Cartesian stiffness
    (:func:`_stiffness_of`: the inverse, or the pseudo-inverse over its range, as
    :func:`~sc_casadi.analysis.stiffness.tangent_stiffness` reports it)."""
    return [c, _stiffness_of(6)(c)]


class _StructuredMechanism(_StructuredChain):
    r"""A spatial mechanism with closures, by the same structure: the closures' residual
    :math:`c(q)` (``sc_closure``) and its Jacobian by columns
    (``sc_closure_jacobian_column``) over the structured poses, the Lagrangian Hessian
    :math:`H = \nabla^2 V - \sum_i \nu_i \nabla^2 c_i` by columns (the closed-form
    elastic Hessian, the load's column ``sc_load_hessian_column`` and the closures'
    ``sc_closure_hessian_column``, each mapped over the coordinates), these four
    as the KKT terms of :func:`~sc_casadi.solve.newton.kkt_terms` (``sc_kkt_terms``, MX),
    the step :func:`~sc_casadi.solve.newton.kkt_step` on them (its KKT matrix solved by
    CasADi's QR) and the verdict of the constrained single solve,
    :func:`~sc_casadi.solve.constrained.closure_verdict` (the reduced Hessian's
    definiteness by :func:`_factor`), at the yardstick of
    :meth:`~sc_casadi.solve.constrained.ConstrainedProblem.yardstick`."""

    def __init__(self, chain, loads):
        super().__init__(chain, loads)
        model, nq = self.model, self.nq
        q, p, lv = model.q, model.p, self._lv
        r = model.residual
        self.nc = m = r.numel()
        self.angle = model.angle
        nu, v = ca.SX.sym("nu", m), ca.SX.sym("v", nq)
        residual = ca.Function("sc_closure", [q, p], [ca.densify(r)], ["q", "p"],
                               ["residual"])
        jacobian = ca.Function("sc_closure_jacobian_column", [q, p, v],
                               [ca.densify(ca.jtimes(r, q, v))], ["q", "p", "v"], ["A_v"])
        # the closures' part of H: one reverse sweep for nu . c, then its directional
        # derivative (a full Jacobian of c first, then its derivative, is 1 MB of C); the
        # load's part is the chain's column, generated once
        column = ca.Function("sc_closure_hessian_column", [q, p, nu, v],
                             [ca.densify(ca.jtimes(ca.gradient(ca.dot(nu, r), q), q, v))],
                             ["q", "p", "nu", "v"], ["H_closure_v"])
        mq, mp = ca.MX.sym("q", nq), ca.MX.sym("p", p.numel())
        ml, mnu = ca.MX.sym("loads", lv.numel()), ca.MX.sym("nu", m)
        g_el, g_w, k_el = self._gradient(mq, mp, ml)
        h = (k_el + _columns(self._column, nq, mq, mp, ml)
             - _columns(column, nq, mq, mp, mnu))
        self.kkt_terms = ca.Function(
            "sc_kkt_terms", [mq, mp, ml, mnu],
            [g_el + g_w, residual(mq, mp), _columns(jacobian, nq, mq, mp), h],
            ["q", "p", "loads", "nu"], ["grad", "residual", "jacobian", "H"])

    @cached_part
    def increment(self):
        """The KKT Newton step :func:`~sc_casadi.solve.newton.kkt_step` on
        ``sc_kkt_terms``, in ``x = (q, nu)``."""
        return self._sx_call(kkt_step(self.kkt_terms), "sc_structured_kkt_step",
                             ["x", "p", "loads"], ["x_next", "step", "pivot"])

    @cached_part
    def answer_verdict(self):
        nq, npar, nl = self.nq, self.model.p.numel(), self._lv.numel()
        mq, mp, ml = ca.MX.sym("q", nq), ca.MX.sym("p", npar), ca.MX.sym("loads", nl)
        scale = ca.MX.sym("scale")
        diag, load = self.terms(mq, mp, ml)[2:]
        ds, ls, ss = ca.SX.sym("diag", nq), ca.SX.sym("load", nq), ca.SX.sym("scale")
        yardstick = ca.Function("sc_yardstick", [ds, ls, ss],
                                [ConstrainedProblem.yardstick(ds, ls, ss)])
        length = self.motion_functions()[1](mp)
        rel, pivot = closure_verdict(self.kkt_terms, mq, mp, ml, yardstick(diag, load, scale),
                                     self.angle, length, _factor(nq - self.nc))
        verdict = ca.Function("sc_structured_verdict", [mq, mp, ml, scale], [rel, pivot])
        return self._sx_call(verdict, "sc_verdict", ["q", "p", "loads", "scale"],
                             ["relative", "pivot"])

    def compliance(self, at, name):
        r"""``(q, p, loads, multipliers) -> (compliance, stiffness)`` at ``at``: the
        compliance on the motions the closures allow,
        :func:`~sc_casadi.solve.linalg.compliance_of` of the Lagrangian Hessian, the twist
        Jacobian and the closures' (its KKT matrix solved by CasADi's QR), and its inverse."""
        nq, m = self.nq, self.nc
        mq, mp = ca.MX.sym("q", nq), ca.MX.sym("p", self.model.p.numel())
        ml, mnu = ca.MX.sym("loads", self._lv.numel()), ca.MX.sym("multipliers", m)
        _, _, closures, h = self.kkt_terms(mq, mp, ml, mnu)
        c = compliance_of(0.5 * (h + h.T), self._twist_jacobian(at, mq, mp), closures)
        return ca.Function(name, [mq, mp, ml, mnu], _with_inverse(0.5 * (c + c.T)),
                           ["q", "p", "loads", "multipliers"], ["compliance", "stiffness"])


def _structured(chain):
    """Whether ``chain`` is exported from small Functions (:class:`_StructuredChain`): a
    spatial chain, or mechanism whose constraints are closures (:class:`_StructuredMechanism`)."""
    return getattr(chain, "space", "") == "spatial" and all(
        getattr(c, "equality", True) for c in chain.constraints.values())


def _compiled(chain, loads):
    """The compiled pieces the export strings: :class:`_StructuredChain` for a spatial
    chain, else the formulation's problem (:func:`~sc_casadi.solve.formulation.problem_for`,
    its one increment and verdict)."""
    if _structured(chain):
        loads = tuple(loads)
        key = (chain.structure(), tuple(load.structure() for load in loads),
               LOOP_ALGEBRA_ABOVE)
        kind = _StructuredMechanism if chain.constraints else _StructuredChain
        return cached("export.structured", key, lambda: kind(chain, loads))
    return problem_for(chain, loads, hessian=True)
