r"""Many load cases of one model at compiled speed: Newton in C, IPOPT as the fallback.

Design studies and force-deflection sweeps solve the same structure thousands of times.
The batch path is the single solve's compiled path ``map``-ped over the cases: the kernel
of one case is :func:`~sc_casadi.solve.newton.newton_path` strung from the formulation's
one increment (``problem.increment``, :func:`~sc_casadi.solve.newton.newton_step`: a
Cholesky factorisation, so no step is taken where :math:`K` is not positive definite),

.. math::

    q \leftarrow q - \alpha\, K(q)^{-1} \nabla V(q), \qquad
    \alpha = \min\left(1, \frac{\delta_{max}}{\|K^{-1}\nabla V\|_\infty}\right),

over ``substeps`` load increments of at most ``iterations`` Newton steps each, carrying the
formulation's compiled verdict (``problem.answer_verdict``: the relative gradient against
the one yardstick and the Cholesky definiteness pivot of :math:`D^{-1/2} K D^{-1/2}`) and
how far the frames moved in one increment (a jump means another branch may have been
reached); :func:`~sc_casadi.solve.verify.accepted` decides on them, as the single solve's
:func:`~sc_casadi.solve.verify.verdict` does on the same numbers. The kernel of one case is
generated as C, compiled once with the system compiler
into a disk cache (:mod:`sc_casadi.solve.compile`: the user cache folder or
``$SC_CASADI_CACHE``, shared by every process) and evaluated through CasADi's numeric
buffers with ``map`` (independent cases, over threads on the cores this process may use) or
``mapaccum`` (sweeps, each case warm-started from the last: compiled as one library of
``CHUNK`` cases; a short sweep of a heavy structure, whose padding to ``CHUNK`` would cost
more than its cases, CasADi's mapaccum over the one case's library instead), a call
covering the next power of two of the cases up to ``CHUNK``. A
long sweep (from its backend's ``SEGMENT_MIN_CASES`` cases) runs as ``SEGMENTS`` segments
(``HEAVY_SEGMENTS`` for a heavy structure, compiled ``LANES`` of them a call of a library
with SIMD lanes where it builds: ``SIMD_LANES``, :mod:`sc_casadi.solve.lanes`)
in parallel threads, each a mapaccum over its own cases, each later one started from rest and
kept only where its first answer continues the segment before it (the same equilibrium to
``CONTINUITY_TOL``), else solved again in order from it: the answers, verdicts and fallback
of the sweep in order (a start from rest that fails is tried again in ``START_STAGES``
stages; where every later start fails, the sweep runs in order at once).
Every case that fails a check is solved again by the single-solve path of
:func:`sc_casadi.solve_equilibrium` (Newton, IPOPT behind it) and flagged in ``fallback``; a
sweep then resumes the kernel from that answer (at most ``MAX_RESUMES`` times). So a free
pin (no spring), whose stiffness is zero where no load reaches it (at rest under no load:
Newton's Cholesky test refuses the step), is answered by the kernel wherever its load
stiffens it, and by the single solve where it does not. Whole turns of a free pin are wound
back as the single solve winds them (:func:`~sc_casadi.solve.path.wound_back`).

A sweep's case costs one exact Hessian where the formulation takes chord steps
(``problem.chord``, :func:`~sc_casadi.solve.newton.chord_pays`: a spatial flexure's
Hessian through its Magnus steps, some 141,000 SX instructions at n = 4 with the step
against a chord's 13,800). The verdict at case :math:`i`'s answer factors the Hessian there
anyway (its definiteness test, :math:`\tilde R^T \tilde R = D^{-1/2} K D^{-1/2} - \epsilon I`), and
``problem.verdict_factor`` hands that factor on as one of the stiffness,
:math:`R = \tilde R D^{1/2}` (:math:`R^T R = K - \epsilon D`, no other Hessian), in the
mapaccum's state (``REUSE_FACTOR``, :func:`_predicted`'s ``carry``). Case :math:`i + 1`
starts with chord steps on it (:func:`~sc_casadi.solve.newton.newton_path`'s
``carried``), by the path's own rules: the first chord taken only where it is at most
``CHORD_START``, each after it shrinking the step by ``CHORD_CONTRACTION``, settled on a
chord after a chord of at most ``CHORD_FINISH * STEP_TOL``; where a chord is refused
(a large load step: the factor is far from the answer) Newton's step follows, as without
the factor. A case that fails (the kernel's checks or the verdict) hands no factor on, so
the next takes Newton's step first. The spatial n = 4 cantilever swept to
F = (0, 1, 0.5) EI/L^2 in 64 cases: 2.0 exact Hessians a case before, 1.016 (Newton's
step in the first case alone, and each verdict) after, for some 4 to 5 chord steps a case
instead of 2 to 4 (in 2,048 cases: 2.0 or 2.7 Hessians before, 1.0005 after, 2.8 or 3.6
chord steps), the answers within 3e-15; compiled, 2,048 cases run about twice as fast
(``benchmarks/spatial.py``). Other formulations' sweeps are as they were.

A spatial model (:class:`~sc_casadi.model.spatial.SpatialChain`, a spatial mechanism) is
mapped the same way: its increment and answer are the single spatial solve's, and
:meth:`BatchResult.measures` gives its poses as the model's columns (12 rows: ``x, y, z``
and the rotation row-major).

A mechanism with closures is mapped the same way: its increment is the KKT step
(:func:`~sc_casadi.solve.newton.kkt_step`), the kernel's state the coordinates and the
closures' multipliers (from zero, a loop open at rest closed first as a single solve does),
and its compiled verdict the closures' checks (the KKT residual against the one yardstick,
the violation, the reduced Hessian's definiteness). Contacts are refused: which contacts
touch is an active set IPOPT decides, with no compiled step to map.

The numbers of the model are kernel inputs like the load values, so one compiled kernel
serves cases that differ in any number: :meth:`BatchSolver.solve` takes per-case parameter
vectors (``parameters``, shape ``(cases, np)``, :mod:`sc_casadi.model.parameters` names
the entries), each a column of the mapped call. Kernels are built and compiled on first
use only (a sweep never builds the cold-start kernel) and kept by :mod:`sc_casadi.cache`.
:meth:`BatchResult.measures` evaluates, for every case in one mapped call, what a single
solve reports: frame and point poses, the energies, the gradient norm and the smallest
eigenvalue of the tangent stiffness.

Examples
--------
>>> import numpy as np
>>> from sc_casadi import BatchSolver, Force
>>> from sc_casadi.reference.studies import cantilever
>>> batch = BatchSolver(cantilever(n=3), [Force("tip", (0.0, 1.0))], compile=False)
>>> sweep = batch.sweep(np.linspace(0.0, 2.0, 5))
>>> bool(sweep.converged.all()), round(float(sweep.points("tip")[-1, 1]), 4)
(True, 0.4935)
"""

import math
import os
import threading
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from types import MappingProxyType

import casadi as ca
import numpy as np
from numpy.typing import ArrayLike

from ..cache import cached
from ..errors import ModelError
from ..model.assembly import Assembly
from ..model.loads import load_structure, load_values, with_values
from ..model.parameters import with_parameters
from ..model.protocols import Load
from .compile import cache_dir, compile_function, compiler_note
from .formulation import problem_for
from .lanes import LANES, lane_library, same_outputs
from .newton import (
    COMPILE_MAX_INSTRUCTIONS,
    HEAVY_STEP_INSTRUCTIONS,
    MAX_STEP_MOTION,
    Kernel,
    code_instructions,
    first_increments,
    newton_path,
    split_calls,
    with_common_subexpressions,
)
from .path import LoadPath, wound_back
from .result import STATUSES
from .verify import accepted, neutral_margin

__all__ = ["BatchSolver", "BatchResult"]

# Cases per mapped call: the next power of two up to CHUNK (a call costs its columns); a
# compiled sweep is one library of CHUNK cases (its mapaccum is compiled, not mapped after),
# or of SEGMENT_CHUNK cases a segment, or a short heavy sweep's loop of its one case.
CHUNK = 2048
# Independent Newton solves are spread over this many threads at most (CasADi's "thread"
# map); a sweep, each case from the last, runs in one.
MAX_THREADS = 4
# A sweep's kernel resumes after a case the single-solve path answered at most this many
# times (each resume is another mapped call over the cases left); then that path goes on.
MAX_RESUMES = 8
# A sweep's secant predictor (_predicted) is used where the load step is at most this many
# times the step before it.
PREDICTOR_MAX_RATIO = 2.0
# Where the formulation has a chord step (problem.chord: a spatial flexure's exact Hessian),
# a sweep's case hands the factor of its verdict's Hessian on to the next case, which starts
# with chord steps on it (_predicted's ``carry``): one exact Hessian a case, not two.
REUSE_FACTOR = True
# A long sweep runs as this many segments of its cases in parallel threads (_segmented): a
# fixed number, so the answers do not depend on the machine's cores (the threads do:
# min(SEGMENTS, cores)); a compiled call covers SEGMENT_CHUNK cases of each segment (a
# 2,048-case sweep two calls of 257 for its four segments of 513 with their overlaps; a
# call in the virtual machine the power of two of a sixteenth of a segment's cases).
SEGMENTS = 4
# A heavy structure's sweep (above HEAVY_STEP_INSTRUCTIONS) runs as this many, on either
# backend and whether or not its lane library builds (fixed too): compiled, its lane
# library (SIMD_LANES) takes LANES = 4 segments a call, two calls for two cores (a
# 2,048-case sweep one call of 257 a segment).
HEAVY_SEGMENTS = 8
SEGMENT_CHUNK = CHUNK // 8 + 1
# A compiled segmented sweep of a heavy structure (above HEAVY_STEP_INSTRUCTIONS) runs its
# segments LANES at a time in one call of a library with SIMD lanes (solve.lanes: the
# scalar library's answers bit for bit, checked on the first call, _Trusted), where that
# library builds (else, and with this False, the scalar library's segments in threads).
SIMD_LANES = True
# Sweeps of fewer cases than SEGMENT_MIN_CASES[backend] run as one segment (all of them on
# a backend it lacks). Measured (benchmarks/sweep_segments.py, 2 cores): compiled, segments
# are faster from 16 cases on (the sweep in order pads its call to CHUNK cases); in the
# virtual machine, where the sweep in order pads to a power of two only, the three starts
# from rest and the threads cost more than they save below some hundreds of cases.
SEGMENT_MIN_CASES = {"compiled": 64, "vm": 512}
# A segment's first answer continues the one before it where it agrees with that
# segment's own answer at the same load to this, on every coordinate, relative to
# max(1, |q|): both answers end on a Newton step below STEP_TOL (1e-8), so each is within
# round-off of its equilibrium (quadratic convergence; the segments' answers and the sweep
# in order's differ by 5e-15 at most in tests/test_sweep_segments.py and
# benchmarks/sweep_segments.py); two equilibria of
# one load closer than this are a bifurcation within 1e-18 of its load (the branches part
# as the root of the load's distance), which doubles do not resolve. With closures the
# multipliers too, by the same rule in the stiffness scale's units (BatchSolver._continues:
# the shipped four-bar, guiding stage and cross-axis hinge differ by 3e-14 at most there).
CONTINUITY_TOL = 1e-9
# A later segment's start from rest that fails the kernel's checks (load increments too
# large for its load) is tried again in this many stages of the cold kernel (each from the
# last stage's answer: this many times ``substeps`` increments); where every later start
# still fails, the sweep runs in order at once (its segments would all be solved again).
START_STAGES = 4


def _chunk(cases, compiled, kind="cold", looped=False):
    """The columns of the mapped call of ``kind`` for ``cases`` cases (see ``CHUNK``; a
    segmented sweep's, each segment's columns, ``cases`` a segment's: ``SEGMENT_CHUNK``).
    A ``looped`` sweep (a heavy case: its compiled library is the one case, the mapaccum
    over it CasADi's, :func:`_kernels`) is cut as in the virtual machine: its padding costs
    what its cases cost."""
    whole = compiled and not looped  # a sweep's mapaccum compiled into its library
    if kind in _SEGMENTED.values():
        return SEGMENT_CHUNK if whole else min(
            SEGMENT_CHUNK, 1 << (max(32, -(-int(cases) // 16)) - 1).bit_length())
    if whole and kind in ("warm", "secant"):
        return CHUNK
    return min(CHUNK, 1 << max(0, int(cases) - 1).bit_length())


# The segmented kernel of each sweep kernel (_base: the one-case sweep function's mapaccum
# over each segment's cases, mapped over the segments in threads).
_SEGMENTED = {"warm": "warm_segments", "secant": "secant_segments"}
# Every sweep kernel: each case from the state the one before left.
_SWEEPS = (*_SEGMENTED, *_SEGMENTED.values())


def _carries(problem):
    """Whether a sweep's cases hand their verdict's factor on (``REUSE_FACTOR``, where the
    formulation takes chord steps): what the kernels (:func:`_base`) and the start of their
    state (``BatchSolver._state``) both follow."""
    return REUSE_FACTOR and problem.chord is not None


def _kernel(problem, substeps, iterations, shift=False, shared=False, carry=False,
            first=0):
    """The single solve's path kernel (:func:`~sc_casadi.solve.newton.newton_path`) of one
    case, strung from the formulation's one increment and carrying its compiled verdict
    (``answer_verdict``): ``(x0, p, loads0, loads1, warm, scale) -> (x, ok, iterations,
    motion, relative, pivot)`` (with ``shift``, a last input: Newton starts from
    ``x0 + shift``). Common subexpressions merged, as the single solve's kernels once
    optimised: the C is a fraction of the size; with ``shared`` (a kernel to compile), a
    large increment and verdict as calls of one function (:func:`_shared`). The
    formulation's chord step (``problem.chord``, where it pays) as the single solve's.
    With ``carry`` (a formulation with a chord), the verdict is ``problem.verdict_factor``
    (a third output, its factor of the stiffness) and the kernel takes a carried factor
    (newton_path's ``carried``: two last inputs, ``carried_factor`` and ``carried``).
    ``first``: newton_path's (a cold start's first try, :func:`~sc_casadi.solve.newton.\
first_increments`)."""
    frames, length = problem.motion_functions()
    answer = problem.verdict_factor if carry else problem.answer_verdict
    if shared:
        step, verdict = _shared(problem, carry)
    else:
        step = with_common_subexpressions(problem.increment)
        verdict = with_common_subexpressions(answer)
    chord = problem.chord and with_common_subexpressions(problem.chord)
    return newton_path(step, problem.nq, frames, length, substeps, iterations, verdict,
                       shift=shift, chord=chord, carried=carry, first=first)


def _shared(problem, carry=False):
    """``(step, verdict)``: the increment and the compiled verdict (with ``carry``:
    ``problem.verdict_factor``), each merged
    (:func:`~sc_casadi.solve.newton.with_common_subexpressions`) or, where the two together
    exceed ``COMPILE_MAX_INSTRUCTIONS`` (a spatial flexure's exact Hessian through its
    Magnus steps, some 141,000 instructions in each), both as calls (never inlined) of one
    SX function ``sc_step_verdict: (x, p, loads, scale) -> (x_next, step, pivot, ...,
    verdict_relative, verdict_pivot, ...)`` that evaluates the Hessian both read once: the
    formulation's own (``problem.step_and_verdict``, built from its expressions: 124,972
    instructions for the spatial n = 4 cantilever, against 282,313 apart), else one made
    here from the two Functions' calls, their common subexpressions merged (``casadi.cse``,
    which finds only part of the Hessian twice over). So
    the C is about half the size and compiles at ``solve.compile.LARGE_FLAGS`` instead of
    the largest sources' ``HUGE_FLAGS``. The same values, bit for bit: a step evaluates the
    verdict's few extra instructions too, unread. (The merge takes some seconds: it is
    made for a kernel to compile only.)"""
    inc = problem.increment
    ver = problem.verdict_factor if carry else problem.answer_verdict
    if code_instructions(inc, ver) <= COMPILE_MAX_INSTRUCTIONS:
        return with_common_subexpressions(inc), with_common_subexpressions(ver)
    own = problem.step_and_verdict_factor if carry else problem.step_and_verdict
    if own is not None:
        return own
    nq = problem.nq
    x, p, lv = (ca.SX.sym(inc.name_in(i), inc.sparsity_in(i)) for i in range(3))
    scale = ca.SX.sym("scale", ver.sparsity_in(3))
    outs = ca.cse(list(inc.call([x, p, lv])) + list(ver.call([x[:nq], p, lv, scale])))
    both = ca.Function("sc_step_verdict", [x, p, lv, scale], outs,
                       ["x", "p", "loads", "scale"],
                       [*inc.name_out(), *(f"verdict_{n}" for n in ver.name_out())])
    return split_calls(both, inc, ver)


def _predicted(path, nx, secant=True, carry=False):
    r"""A sweep's case with the secant predictor, from the path kernel ``path`` of one case
    (:func:`_kernel` with ``shift``): ``(state, p, loads0, loads1, ratio, scale) ->
    (state, ok, iterations, motion, relative, pivot)``, ``state`` the last answer
    :math:`x_{i-1}` and the one before it :math:`x_{i-2}` (``2 nx``: mapaccum carries it
    from case to case). Newton starts from

    .. math::

        x_i^{(0)} = x_{i-1} + r_i\,(x_{i-1} - x_{i-2}), \qquad
        r_i = rac{\Delta\lambda_i \cdot \Delta\lambda_{i-1}}{|\Delta\lambda_{i-1}|^2}

    (``ratio``, from the load values: 1 on an even sweep, 0 where there is no history), the
    frames' motion measured from :math:`x_{i-1}`. A case the kernel does not pass leaves no
    history (the next starts from its answer alone), and ``ratio = 0`` is the plain start
    exactly.

    Without ``secant`` the case starts from :math:`x_{i-1}` alone (``state`` of ``nx``;
    the fifth input is the path's ``warm``). With ``carry`` (``path`` from :func:`_kernel`
    with ``carry``) the state also holds, after the answers, a flag and the nonzeros of
    the upper factor :math:`R` of the last case's verdict (``problem.verdict_factor``:
    :math:`R^T R = K - \epsilon D` at :math:`x_{i-1}`): where the flag is 1 the case
    starts with chord steps on it (:func:`~sc_casadi.solve.newton.newton_path`'s
    ``carried``), so its only exact Hessian is its own verdict's where the chords converge.
    A case hands its factor on only where it passed: the kernel's checks, the verdict
    (:func:`~sc_casadi.solve.verify.accepted`) and a factor with a positive, finite
    diagonal (definite: the test's :math:`R_-` exists); else the flag is 0 and the factor
    zero, and the next case takes Newton's step first."""
    width = 2 * nx if secant else nx
    sparsity = path.sparsity_in(path.n_in() - 2) if carry else None
    size = width + (1 + sparsity.nnz() if carry else 0)
    state, p = ca.MX.sym("state", size), ca.MX.sym("p", path.nnz_in(1))
    l0, l1 = ca.MX.sym("loads0", path.nnz_in(2)), ca.MX.sym("loads1", path.nnz_in(3))
    ratio, scale = ca.MX.sym("ratio" if secant else "warm"), ca.MX.sym("scale")
    last = state[:nx]
    if secant:
        before = state[nx:width]
        shift = ca.if_else(ratio != 0, ratio * (last - before), ca.MX.zeros(nx))
        args = [last, p, l0, l1, 0.0, scale, shift]
    else:
        args = [last, p, l0, l1, ratio, scale]
    if carry:
        args += [ca.MX(sparsity, state[width + 1:]), state[width]]
    x, ok, count, motion, rel, pivot, *handed = path(*args)
    kept = [x]
    if secant:
        kept.append(ca.if_else(ok > 0.5, last, x))  # a failed case: no secant through it
    if carry:
        factor = handed[0].nz[:]
        usable = ca.logic_and(
            accepted(ok, rel, pivot),
            ca.mmin(ca.vertcat(ca.diag(handed[0]) > 0, ca.fabs(factor) < math.inf, 1.0)))
        kept += [usable, ca.if_else(usable, factor, ca.MX.zeros(factor.shape))]
    return ca.Function("sc_sweep_case" if secant else "sc_warm_case",
                       [state, p, l0, l1, ratio, scale],
                       [ca.vertcat(*kept), ok, count, motion, rel, pivot],
                       ["state", "p", "loads0", "loads1", "ratio" if secant else "warm",
                        "scale"],
                       ["state_next", "ok", "iterations", "motion", "relative", "pivot"])


def _ratios(values):
    """Each case's secant ratio :math:`r_i` (:func:`_predicted`) along the load values
    ``values`` (cases, n): 0 for the first two cases and where the step before is zero or
    the ratio is outside [-2, 2] (a jump in the sweep: the secant would overshoot)."""
    n = values.shape[0]
    out = np.zeros(n)
    if n < 3:
        return out
    d = np.diff(values, axis=0)
    den = np.einsum("ij,ij->i", d[:-1], d[:-1])
    num = np.einsum("ij,ij->i", d[1:], d[:-1])
    with np.errstate(divide="ignore", invalid="ignore"):
        r = np.where(den > 0, num / np.where(den > 0, den, 1.0), 0.0)
    out[2:] = np.where(np.abs(r) <= PREDICTOR_MAX_RATIO, r, 0.0)
    return out


_FAILED = ("compiling the kernel failed (the C compiler or the cache folder, see sc-casadi "
           "cache info): it runs in CasADi's virtual machine instead")


def _compiles():
    """Whether a C function can be compiled and loaded here (a one-line probe, compiled once
    per machine and loaded once per process)."""
    def build():
        x = ca.SX.sym("x")
        return compile_function(ca.Function("sc_batch_probe", [x], [2 * x])) is not None

    return cached("batch.probe", (str(cache_dir(create=False)), os.environ.get("CC")), build)


def _outputs(problem, chain, full=True):
    """``(q, p, loads) -> (frames, points, V, U, |g|max, K)`` of one case, for ``map``
    (``full=False``: the poses only)."""
    model = problem.model
    q = ca.SX.sym("q", chain.nq)
    p = ca.SX.sym("p", model.p.numel())
    lv = ca.SX.sym("loads", problem.gradient.size1_in(2))
    frames, points, _ = model.kinematics(q, p)
    if not full:
        return ca.Function("sc_batch_poses", [q, p, lv],
                           [ca.densify(ca.vec(frames)), ca.densify(ca.vec(points))],
                           ["q", "p", "loads"], ["frames", "points"])
    v, u = problem.potential(q, p, lv)
    g = problem.gradient(q, p, lv)
    gmax = ca.mmax(ca.fabs(g)) if chain.nq else ca.SX(0)
    k = problem.hessian(q, p, lv) if chain.nq else ca.SX(0, 0)
    return ca.Function("sc_batch_outputs", [q, p, lv],
                       [ca.densify(ca.vec(x)) for x in (frames, points, v, u, gmax, k)],
                       ["q", "p", "loads"],
                       ["frames", "points", "energy", "elastic_energy", "gradient_norm", "K"])


def _threads():
    """Threads of a mapped call: the cores this process may use, at most ``MAX_THREADS``."""
    try:
        cores = len(os.sched_getaffinity(0))
    except AttributeError:  # not on every platform
        cores = os.cpu_count() or 1
    return max(1, min(MAX_THREADS, cores))


def _base(chain, loads, kind, substeps, iterations, compile, chunk, looped=False):
    """The one-case function ``kind`` (:func:`_function`) compiled where ``compile``:
    ``(function, compiled?)``, once per process and machine."""

    def build():
        f = _function(chain, loads, kind, substeps, iterations, compile, chunk, looped)
        compiled = compile_function(f) if compile else None
        return (f, False) if compiled is None else (compiled, True)

    return cached("batch.kernel", _base_key(chain, loads, kind, substeps, iterations, compile,
                                            chunk, looped), build)


def _base_key(chain, loads, kind, substeps, iterations, compile, chunk, looped):
    return (chain.structure(), load_structure(loads), kind.removesuffix("_segments")
            if looped else kind, substeps, iterations, bool(compile),
            chunk if kind in _SWEEPS and not looped else None, REUSE_FACTOR, looped)


def _function(chain, loads, kind, substeps, iterations, compile, chunk, looped=False):
    """The one-case function ``kind`` (the sweep's: its mapaccum over ``chunk`` cases; a
    segmented sweep's the same over each segment's ``chunk`` cases, its own library; a
    ``looped`` sweep's the one case alone, for every ``chunk``: :func:`_kernels` loops it),
    as CasADi builds it (``compile``: merged for C, :func:`_kernel`'s ``shared``), once
    per process."""

    def build():
        problem = problem_for(chain, loads, hessian=True)
        plain = kind.removesuffix("_segments")
        tail = "_segment" if plain != kind else ""
        # a sweep hands each case's factor on where the formulation takes chord steps
        carry = plain in _SEGMENTED and _carries(problem)
        if kind in ("outputs", "poses"):
            f = _outputs(problem, chain, full=kind == "outputs")
        elif plain == "warm":
            f = _kernel(problem, 1, iterations, shared=compile, carry=carry)
            if carry:
                f = _predicted(f, problem.increment.nnz_in(0), secant=False, carry=True)
            if not looped:
                f = f.mapaccum(f"sc_sweep_{iterations}{tail}", chunk, [0], [0], {})
        elif plain == "secant":
            f = _predicted(_kernel(problem, 1, iterations, shift=True, shared=compile,
                                   carry=carry), problem.increment.nnz_in(0), carry=carry)
            if not looped:
                f = f.mapaccum(f"sc_secant_sweep_{iterations}{tail}", chunk, [0], [0], {})
        else:  # a cold start walks its span as the single solve's path does
            first = first_increments(problem.increment, problem.motion_functions()[0])
            f = _kernel(problem, substeps, iterations, shared=compile, first=first)
        return f

    return cached("batch.function", _base_key(chain, loads, kind, substeps, iterations,
                                              compile, chunk, looped), build)


def _kernels(chain, loads, kind, substeps, iterations, compile, chunk=CHUNK, looped=False,
             segments=SEGMENTS):
    """The mapped function ``kind`` (``"cold"``, ``"start"``, ``"warm"``, ``"outputs"`` or
    ``"poses"``) of this structure for ``chunk`` cases a call, built and compiled once per
    process (:mod:`sc_casadi.cache`) and once per machine (:mod:`sc_casadi.solve.compile`):
    ``(kernel, compiled?)``, the kernel a :class:`~sc_casadi.solve.newton.Kernel` (flat
    arrays in and out through CasADi's buffers: a column of a mapped input is a case, so a
    (cases, n) array's rows, C order, are its (n, cases) matrix, column-major).
    Independent cases are mapped over threads (``MAX_THREADS``); a segmented sweep's
    ``segments`` likewise (in ``min(segments, cores)`` threads: the
    library's mapaccum of ``chunk`` cases mapped over them). A ``looped`` sweep (a case
    above ``HEAVY_STEP_INSTRUCTIONS``, a spatial flexure's exact Hessian) is CasADi's
    mapaccum of ``chunk`` calls of the one case's library: a sweep of 50 cases costs 50
    cases, not ``CHUNK`` (the call of a library is some microseconds, the case 0.1 ms);
    ``looped`` is for a sweep kind only (``BatchSolver._kernel`` decides it)."""
    segmented = kind in _SEGMENTED.values()
    threads = min(segments, _threads()) if segmented else _threads()

    def build():
        f, compiled = _base(chain, loads, kind, substeps, iterations, compile, chunk, looped)
        if looped:
            f = f.mapaccum(f"{f.name()}_{chunk}", chunk, [0], [0], {})
        if segmented:
            f = f.map(segments, "thread", threads) if threads > 1 else f.map(segments)
        elif kind not in ("warm", "secant"):
            # Threads pay off on the Newton kernels; a pose read-out is too short a call.
            used = threads if kind in ("cold", "start") else 1
            f = f.map(chunk, "thread", used) if used > 1 else f.map(chunk)
        # compile_after=0: compiled here or never (the Kernel's own compile is for VM calls).
        return Kernel(f, compile_after=0), compiled

    key = (chain.structure(), load_structure(loads), kind, substeps, iterations, bool(compile),
           chunk, threads, REUSE_FACTOR, looped, segments if segmented else None)
    return cached("batch.mapped", key, build)


def _lane_kernels(chain, loads, kind, iterations, chunk, segments):
    """A compiled segmented sweep's ``segments`` as ``segments / LANES`` calls of its
    library with SIMD lanes (:func:`~sc_casadi.solve.lanes.lane_library`: each call
    ``LANES`` segments at once), mapped over ``min(calls, cores)`` threads: a
    :class:`_Trusted` kernel with the inputs and outputs of :func:`_kernels`' (``kind``,
    compiled, not looped), the lane library built on its first call (the scalar kernel
    runs where it does not build here)."""
    threads = max(1, min(segments // LANES, _threads()))

    def build():
        if segments % LANES:
            return None
        lane = lane_library(_function(chain, loads, kind, 0, iterations, True, chunk))
        if lane is None:
            return None
        calls = segments // LANES
        f = lane.map(calls, "thread", threads) if threads > 1 else lane.map(calls)
        return Kernel(f, compile_after=0)

    key = (chain.structure(), load_structure(loads), kind, iterations, chunk, threads,
           REUSE_FACTOR, segments)
    scalar, _ = _kernels(chain, loads, kind, 0, iterations, True, chunk, segments=segments)
    return _Trusted(lambda: cached("batch.lanes", key, build), scalar, key)


class _Verdict:
    """Whether a lane kernel is trusted (:class:`_Trusted`): None until its first call, then
    True where that call's outputs were the scalar kernel's, every entry; False where not,
    or where the lane library does not build (the scalar kernel runs from then on)."""

    def __init__(self):
        self.trusted = None
        self.lock = threading.Lock()


class _Trusted:
    """A lane kernel (``lanes()`` builds it, or gives None) trusted only after its first
    call: that call runs the scalar kernel too, and the lanes are used from then on only
    where their outputs were the scalar kernel's, every entry (NaN where it has NaN); else,
    and where they do not build, the scalar kernel runs. The first call returns the scalar
    kernel's outputs. The verdict is kept with the kernels (:mod:`sc_casadi.cache`, by
    ``key``)."""

    def __init__(self, lanes, scalar, key):
        self.lanes, self.scalar = lanes, scalar
        self.verdict = cached("batch.lanes_verdict", key, _Verdict)

    @property
    def trusted(self):
        """The :class:`_Verdict`'s: None before the first call."""
        return self.verdict.trusted

    def __call__(self, *args):
        verdict = self.verdict
        with verdict.lock:
            if verdict.trusted is None:
                lanes = self.lanes()
                want = self.scalar(*args)
                verdict.trusted = lanes is not None and same_outputs(lanes(*args), want)
                return want
        return (self.lanes() if verdict.trusted else self.scalar)(*args)


@dataclass(frozen=True)
class BatchResult:
    """Equilibria of many load cases, each verified.

    Attributes
    ----------
    q : ndarray, shape (cases, nq)
    converged, stable, fallback : ndarray of bool, shape (cases,)
        ``fallback`` marks cases the compiled Newton path did not pass and IPOPT solved.
    relative_gradient_norm, min_pivot : ndarray, shape (cases,)
        The verification numbers: ``max |g_i| / d_i`` (rad) and the definiteness margin
        of ``D^-1/2 K D^-1/2`` (``d_i`` each coordinate's own stiffness, elastic or the
        load's): :func:`~sc_casadi.solve.verify.definite_pivot`'s margin, in the bands of
        the one rule (:func:`~sc_casadi.solve.verify.stability`); for fallback cases the
        smallest eigenvalue.
    backend : str
        ``"compiled"`` (C) or ``"vm"`` (CasADi's virtual machine).
    values : ndarray, shape (cases, n_load_values)
        Each case's load values (already scaled by its load factor).
    parameters : ndarray, shape (cases, np)
        Each case's parameter vector.
    ipopt : mapping of int to EquilibriumResult
        The IPOPT answer of every fallback case, by case index.
    iterations : int
        Newton steps per case at most of the compiled path.
    steps : ndarray of int, shape (cases,)
        Newton steps each case took on the compiled path (the kernel's count; of a
        fallback case, those before it was handed over).
    multipliers : ndarray, shape (cases, nc)
        The closures' multipliers of every case (the constraint forces, as ``reactions``
        reports them): the KKT step's ``nu``, a fallback case's its single solve's; no
        columns without closures.
    status : ndarray of str, shape (cases,)
        Per case the word of the result contract (:mod:`sc_casadi.solve.result`): ``"ok"``,
        ``"unstable"`` or ``"failed"``; ``converged`` is likewise per case.
    segments : tuple of (int, bool)
        A sweep run as segments in parallel (``SEGMENTS`` of them, ``HEAVY_SEGMENTS`` for
        a heavy structure, from the backend's
        ``SEGMENT_MIN_CASES`` cases): each segment's first case and whether its own start
        was kept (it continued the segment before, to ``CONTINUITY_TOL``) or the segment
        was solved again from the one before (another branch, or a start that failed);
        empty for a sweep in one segment and for independent cases.
    message : str
        Empty when every case converged to a stable equilibrium; otherwise how many did not,
        and the first of them.
    """

    chain: object
    q: np.ndarray
    converged: np.ndarray
    stable: np.ndarray
    fallback: np.ndarray
    relative_gradient_norm: np.ndarray
    min_pivot: np.ndarray
    backend: str
    loads: tuple = ()
    values: np.ndarray = None
    parameters: np.ndarray = None
    ipopt: MappingProxyType = field(default_factory=lambda: MappingProxyType({}))
    iterations: int = 0
    multipliers: np.ndarray = None
    steps: np.ndarray = None
    segments: tuple = ()

    @property
    def status(self) -> np.ndarray:
        words = np.array(STATUSES)
        return words[np.where(self.converged, np.where(self.stable, 0, 1), 2)]

    @property
    def neutral(self) -> np.ndarray:
        """Per case, stable but neutral by the one rule (the single solve's "neutrally
        stable" event): ``min_pivot`` within ``EIGEN_TOL`` of zero."""
        return self.converged & self.stable & neutral_margin(self.min_pivot)

    @property
    def message(self) -> str:
        """Why some cases are not to be trusted (empty when all are ok)."""
        notes = []
        for word, what in (("failed", "did not converge"),
                           ("unstable", "converged to an unstable equilibrium")):
            bad = np.flatnonzero(self.status == word)
            if bad.size:
                notes.append(f"{bad.size} of {self.status.size} cases {what} "
                             f"(first: case {int(bad[0])})")
        return "; ".join(notes)

    def measures(self) -> dict:
        r"""What a single solve reports, for every case at once (one mapped call).

        Returns
        -------
        dict of ndarray
            ``frames`` (cases, frames, rows) and ``points`` (cases, points, rows): world
            poses in the order of ``chain.model().frame_names`` and ``point_names``, each
            the model's pose column (``model.pose_rows``: ``(x, y, angle)`` in a plane;
            ``x, y, z`` and the rotation row-major, 12 rows, in space); ``energy`` and
            ``elastic_energy`` (cases,): :math:`V` and :math:`U`; ``gradient_norm``
            (cases,): :math:`\|\nabla V\|_\infty`;
            ``min_eigenvalue`` (cases,): the smallest eigenvalue of :math:`K = \nabla^2 V`
            (NaN where not finite, or with no coordinates); of the reduced Hessian
            :math:`Z^T H Z` for a mechanism with closures (as a single solve's eigenvalues).
        """
        cases, nq = self.q.shape
        model = self.chain.model()
        nf, npt, rows = len(model.frame_names), len(model.point_names), model.pose_rows
        out = self._evaluate("outputs", (rows * nf, rows * npt, 1, 1, 1, nq * nq))
        k = out[5].reshape(cases, nq, nq)
        if self.chain.constraints:  # the reduced Hessian Z^T H Z, as a single solve's
            problem = problem_for(self.chain, self.loads, hessian=True)
            scale = self.chain.stiffness_scale()
            k = np.array([_reduced(*problem.projection(q, p, lv, scale))
                          for q, p, lv in zip(self.q, self.parameters, self.values)])
        eig = np.full(cases, np.nan)
        finite = np.isfinite(k).all(axis=(1, 2)) if k.size else np.zeros(cases, bool)
        if nq and finite.any():
            eig[finite] = np.linalg.eigvalsh(k[finite])[:, 0]
        return {"frames": out[0].reshape(cases, nf, rows),
                "points": out[1].reshape(cases, npt, rows),
                "energy": out[2][:, 0], "elastic_energy": out[3][:, 0],
                "gradient_norm": out[4][:, 0], "min_eigenvalue": eig}

    def poses(self) -> dict:
        """``frames`` and ``points`` of :meth:`measures` alone (a smaller mapped call)."""
        cases = self.q.shape[0]
        model = self.chain.model()
        nf, npt, rows = len(model.frame_names), len(model.point_names), model.pose_rows
        out = self._evaluate("poses", (rows * nf, rows * npt))
        return {"frames": out[0].reshape(cases, nf, rows),
                "points": out[1].reshape(cases, npt, rows)}

    def _evaluate(self, kind, sizes):
        """The mapped output kernel ``kind`` over every case, chunk by chunk: one array
        (cases, size) per output."""
        cases = self.q.shape[0]
        compiled = self.backend == "compiled"
        chunk = _chunk(cases, compiled)
        f, _ = _kernels(self.chain, self.loads, kind, 0, 0, compiled, chunk)
        out = [np.zeros((cases, n)) for n in sizes]
        for a in range(0, cases, chunk):
            b = min(cases, a + chunk)
            res = f(_flat(self.q[a:b], chunk), _flat(self.parameters[a:b], chunk),
                    _flat(self.values[a:b], chunk))
            for o, r in zip(out, res):
                o[a:b] = r.reshape(chunk, -1)[: b - a]
        return out

    def points(self, name: str) -> np.ndarray:
        """World pose of a named point for every case, shape (cases, rows): ``(x, y,
        angle)`` in a plane, ``x, y, z`` and the rotation row-major in space."""
        if name not in self.chain.points:
            raise ModelError(f"no point named {name!r}")
        idx = self.chain.model().point_names.index(name)
        return self.measures()["points"][:, idx, :]


def _reduced(h, z):
    """The tangent stiffness on the allowed motions, :math:`Z^T H Z` (``z`` None: ``h``)."""
    return h if z is None else z.T @ h @ z


def _flat(rows, n):
    """``rows`` (shape (m, k), m <= n) padded to n rows with copies of the last row, flat in
    C order: the (k, n) matrix of a mapped input, column-major."""
    if rows.shape[0] == n:
        return rows.ravel()
    out = np.empty((n, rows.shape[1]))
    out[: rows.shape[0]] = rows
    out[rows.shape[0]:] = rows[-1]
    return out.ravel()


class BatchSolver:
    """Compiled equilibria of one chain and load pattern for many load cases.

    Parameters
    ----------
    chain : Chain or Mechanism
        A mechanism may have closures, not contacts.
    loads : sequence of Force, Moment, Tendon
        The load pattern; :meth:`solve` takes the values per case, :meth:`sweep` scales it.
    substeps, iterations : int
        Load increments of a cold start (:meth:`solve`) and Newton steps per increment.
    warm_iterations : int
        Newton steps per case of a sweep, started from the previous case (and of a
        :meth:`solve` from given start guesses).
    compile : bool or "auto"
        Generate and compile C (``"auto"``: when a compiler is found; without one the
        kernels run in CasADi's virtual machine and :attr:`note` says so).
    predictor : bool, optional
        Start each case of a sweep from the secant through the two answers before it
        (:func:`_predicted`) instead of the last answer alone: on an even sweep about one
        step a case fewer (a Newton step; where the cases hand their factors on, a chord
        step: the same answers to rounding, each still settled by the path's rules and
        passing the same verdict). Default (None): on for a spatial
        model, whose Newton step is an exact Hessian through the Magnus steps (some
        217,000 instructions at n = 4); off for a planar one, whose sweeps keep the start
        they had (``True`` turns it on).

    Attributes
    ----------
    backend : str
        ``"compiled"`` or ``"vm"``.
    note : str
        Empty, or why the kernels are not compiled.
    """

    def __init__(self, chain: Assembly, loads: Sequence[Load], *, substeps: int = 8,
                 iterations: int = 4, warm_iterations: int = 8,
                 compile: bool | str = "auto", predictor: bool | None = None) -> None:
        self.chain, self.loads = chain, tuple(loads)
        # The kernel is dense Newton on the nested Hessian, however long the chain (on the
        # KKT system of its closures for a mechanism with closures).
        self.problem = problem_for(chain, self.loads, hessian=True)
        if chain.constraints and self.problem.increment is None:
            raise ModelError("BatchSolver takes closures but not contacts: a contact is an "
                             "inequality whose active set (touching or not) IPOPT decides, "
                             "so it has no compiled Newton step to map; solve contacts with "
                             "solve_equilibrium or sweep_equilibrium")
        # The kernel's state: the coordinates, then the closures' multipliers (the KKT
        # step's x = (q, nu)); a case starts them at zero, as a single solve from rest.
        self.nx = self.problem.increment.nnz_in(0) if chain.nq else chain.nq
        # A heavy case (a spatial flexure's exact Hessian): a short compiled sweep loops the
        # one case's library (_kernels' looped) instead of padding CHUNK cases (_kernel).
        self.looped = bool(chain.nq) and \
            self.problem.increment.n_instructions() > HEAVY_STEP_INSTRUCTIONS
        # a long sweep's segments: fixed by the structure, never the machine
        self._segments = HEAVY_SEGMENTS if self.looped else SEGMENTS
        self.p = chain.parameters()
        self.scale = chain.stiffness_scale()
        self.nl = load_values(self.loads).size
        self.substeps, self.iterations = substeps, iterations
        self.warm_iterations = warm_iterations
        self.compile = compile
        if predictor is None:  # spatial: frame poses of 12 rows (newton.frame_motion)
            predictor = chain.nq > 0 and self.problem.motion_functions()[0].size1_out(0) == 12
        self.predictor = bool(predictor and chain.nq)
        # Which backend the kernels get is decided before any is built (they are built on
        # first use): a tiny probe function shows whether compiling works at all.
        self.backend, self.note = "vm", ""
        if compile:
            if _compiles():
                self.backend = "compiled"
            else:
                self.note = compiler_note() or _FAILED
            if compile is True and self.backend == "vm":
                raise ModelError("compile=True but no working C compiler was found; "
                                 "set CC or use compile='auto'")

    def _kernel(self, kind, cases):
        """The mapped kernel ``kind`` (``"cold"``: from rest in ``substeps``; ``"start"``:
        from given guesses at full load; ``"warm"``: the sweep's mapaccum) for ``cases``
        cases, and its columns per call."""
        substeps, iterations = {"cold": (self.substeps, self.iterations),
                                "start": (1, self.warm_iterations)}.get(
                                    kind, (0, self.warm_iterations))  # the sweeps'
        compiled = self.backend == "compiled"
        whole = _chunk(cases, compiled, kind)
        # a heavy sweep loops its one case's library where the whole library's calls would
        # pad the cases to more than twice their number (a short sweep: its padding would
        # cost more than the loop's calls: the spatial n = 4 cantilever's 16 and 50 cases in
        # 5.4 and 9.5 ms, padded 354 and 243 ms; its 2,048 cases the whole library's, equal)
        looped = self.looped and compiled and kind in _SWEEPS and \
            -(-cases // whole) * whole > 2 * cases
        chunk = _chunk(cases, compiled, kind, looped)
        f, built = _kernels(self.chain, self.loads, kind, substeps, iterations, compiled, chunk,
                            looped, self._segments)
        if compiled and not built:
            self.backend, self.note = "vm", _FAILED
        elif compiled and SIMD_LANES and self.looped and not looped \
                and kind in _SEGMENTED.values():
            # a heavy structure's segments LANES at a time where the lane library builds
            f = _lane_kernels(self.chain, self.loads, kind, iterations, chunk,
                              self._segments)
        return f, chunk

    @property
    def _sweep_kind(self):
        """The sweep's kernel: ``"secant"`` with the :attr:`predictor`, else ``"warm"``."""
        return "secant" if self.predictor else "warm"

    def _run(self, kind, q0, values, parameters, scale):
        """Evaluate the kernel ``kind`` chunk by chunk; a sweep chains each chunk onto the last
        (a long one in segments, :meth:`_segmented`).

        ``q0`` is (nq, cases) for independent cases, (nq,) for a sweep's start;
        ``parameters`` (cases, np), ``scale`` (cases,). A case from rest walks the loads
        from none (``loads0`` zero, the secant predictor on), as a single solve does; one
        from a start guess, or the sweep's last answer, solves at its own loads
        (``loads0 = loads1``, as a single solve from ``initial``). Returns ``(q (nq,
        cases), motion, relative, pivot)``: the largest frame motion of an increment and the
        compiled verdict's measures, the closures' multipliers ``nu`` (nc, cases), empty
        without closures, the steps a case took, and a segmented sweep's segments
        (:meth:`_segmented`; empty otherwise). (The kernel's own ``ok`` also asks every increment to
        end on a step below ``STEP_TOL``; a case of a few fixed steps, a sweep's, is judged
        by its gradient instead, as an IPOPT answer is.)
        """
        n, nq, nx = values.shape[0], self.chain.nq, self.nx
        q0 = np.concatenate([q0, np.zeros((nx - nq,) + q0.shape[1:])])  # multipliers 0
        segments = ()
        if kind in _SEGMENTED:
            ratios = _ratios(values) if kind == "secant" else np.zeros(n)
            args = (kind, self._state(kind, q0), values, parameters, scale, ratios)
            if self._segment_count(n) > 1:
                states, *measures, segments = self._segmented(*args)
            else:
                states, *measures = self._chained(*args)
            x = states[:, :nx].T
        else:
            x, *measures = self._mapped(kind, q0, values, parameters, scale)
        motion, relative, pivot, steps = measures
        return [x[:nq], motion, relative, pivot, x[nq:], steps.astype(int), segments]

    def _mapped(self, kind, q0, values, parameters, scale, before=None):
        """Independent cases (``"cold"`` or ``"start"``) of :meth:`_run`: ``(x (nx, cases),
        motion, relative, pivot, steps)``. ``before`` (cases, n_load_values), cold only:
        each case's ``x0`` an equilibrium at those loads instead of none (the increments
        walk from them)."""
        n, nx = values.shape[0], self.nx
        kernel, chunk = self._kernel(kind, n)
        x, measures = np.zeros((nx, n)), np.zeros((4, n))
        cold = kind == "cold"
        warm = np.full(chunk, 1.0 if cold else 0.0)
        for a in range(0, n, chunk):
            b = min(n, a + chunk)
            loads = _flat(values[a:b], chunk)
            if not cold:
                first = loads
            elif before is None:
                first = np.zeros_like(loads)
            else:
                first = _flat(before[a:b], chunk)
            res = kernel(_flat(q0[:, a:b].T, chunk), _flat(parameters[a:b], chunk),
                         first, loads, warm, _flat(scale[a:b, None], chunk))
            x[:, a:b] = res[0].reshape(chunk, nx)[: b - a].T
            for k, r in enumerate((res[3], res[4], res[5], res[2])):
                measures[k, a:b] = r[: b - a]
        return x, *measures

    def _state(self, kind, x):
        """A sweep kernel's state at a start ``x`` (nx,): the last answer, and the one
        before it for the secant predictor (no history: the same); where cases hand their
        verdict's factor on (``REUSE_FACTOR``, :func:`_predicted`'s ``carry``), a flag 0
        and a zero factor after them (none yet: the first case takes Newton's step)."""
        state = np.concatenate([x, x]) if kind == "secant" else x
        if not _carries(self.problem):
            return state
        return np.concatenate([state, np.zeros(1 + self.problem.chord.sparsity_in(3).nnz())])

    def _chained(self, kind, start, values, parameters, scale, ratios):
        """A sweep's cases in order (``kind`` ``"warm"`` or ``"secant"``), each from the
        kernel's state after the one before (``start`` before the first): the sweep
        kernel's calls of ``chunk`` cases, each from the last state of the call before.
        ``ratios`` (cases,): the secant predictor's (:func:`_ratios`). Returns ``(states
        (cases, width), motion, relative, pivot, steps)``, ``width`` the state's."""
        n, width = values.shape[0], start.size
        kernel, chunk = self._kernel(kind, n)
        states, measures = np.zeros((n, width)), np.zeros((4, n))
        for a in range(0, n, chunk):
            b = min(n, a + chunk)
            warm = np.zeros(chunk)  # each case's ratio; 0 (the plain start) on the padding
            warm[: b - a] = ratios[a:b]
            loads = _flat(values[a:b], chunk)
            res = kernel(start, _flat(parameters[a:b], chunk), loads, loads, warm,
                         _flat(scale[a:b, None], chunk))
            rows = res[0].reshape(chunk, width)
            states[a:b] = rows[: b - a]
            for k, r in enumerate((res[3], res[4], res[5], res[2])):
                measures[k, a:b] = r[: b - a]
            start = rows[b - a - 1]
        return states, *measures

    def _segment_count(self, cases):
        """Segments of a sweep of ``cases`` cases: ``SEGMENTS`` (``HEAVY_SEGMENTS`` for a
        heavy structure) from the backend's ``SEGMENT_MIN_CASES`` on, else one; never the
        cores'."""
        least, m = SEGMENT_MIN_CASES.get(self.backend), self._segments
        return m if least is not None and cases >= max(least, 4 * m) else 1

    def _segmented(self, kind, start, values, parameters, scale, ratios):
        r"""A long sweep as ``SEGMENTS`` segments (``HEAVY_SEGMENTS`` for a heavy
        structure) solved at once (:meth:`_chained`'s
        answers and measures to round-off).

        Segment :math:`j` takes cases :math:`b_j \le i < b_{j+1}` and also solves
        :math:`b_{j+1}`, the next one's first, from its own last answer: the continuation,
        as the sweep in order solves it. Every segment after the first starts from its
        first case solved from rest (the cold kernel: ``substeps`` load increments; where
        that fails the kernel's checks, in ``START_STAGES`` stages, :meth:`_starts`), its
        secant history fresh (ratio 0 at its first two cases). Where every such start
        fails, no segment could be kept: the sweep runs in order at once
        (:meth:`_chained`, every later segment reported not kept). Else all run together, in calls
        of the segmented kernel (:func:`_base`) of ``SEGMENT_CHUNK`` cases of every segment
        each, the segments in threads. Then, in order,
        segment :math:`j` is kept where its start and the continuation both passed the
        kernel's checks and agree on every coordinate to ``CONTINUITY_TOL`` relative to
        :math:`\max(1, |q|_\infty)`, and on every closure's multiplier likewise
        (:meth:`_continues`: the same equilibrium, the same branch), case
        :math:`b_j` taking the continuation's answer and measures. Where not (a start
        failed, or it found another branch: a snap-through, a bifurcation or a fold passed
        between the two), segment :math:`j` is solved again in order from the state the
        segment before ended on (:meth:`_chained`), so the result is the sequential sweep's.
        Returns :meth:`_chained`'s and ``((first case, kept?), ...)``."""
        n, width, m = values.shape[0], start.size, self._segments
        cols = -(-(n + m - 1) // m)  # each segment's cases, its overlap too
        firsts = [j * (cols - 1) for j in range(m)]
        spans = [(b, min(n, b + cols)) for b in firsts]
        later = np.array(firsts[1:])
        x, started = self._starts(values[later], parameters[later], scale[later])
        if not started.any():  # every later segment would be solved again: in order now
            return (*self._chained(kind, start, values, parameters, scale, ratios),
                    ((0, True), *((int(a), False) for a in later)))
        init = np.array([start] + [self._state(kind, c) for c in x.T])
        kernel, chunk = self._kernel(_SEGMENTED[kind], cols)
        local = [ratios[a:b].copy() for a, b in spans]
        for r in local[1:]:
            r[:2] = 0.0  # a segment's own start: no history
        states = [np.zeros((b - a, width)) for a, b in spans]
        measures = [np.zeros((4, b - a)) for a, b in spans]
        for c in range(0, cols, chunk):
            picks = [np.arange(a + c, min(b, a + c + chunk)) for a, b in spans]
            rows = [i if i.size else np.array([b - 1]) for i, (a, b) in zip(picks, spans)]
            warm = np.zeros((m, chunk))
            for w, i, r, (a, _) in zip(warm, picks, local, spans):
                w[: i.size] = r[i - a]
            loads = np.concatenate([_flat(values[i], chunk) for i in rows])
            res = kernel(init.ravel(), np.concatenate([_flat(parameters[i], chunk)
                                                       for i in rows]),
                         loads, loads, warm.ravel(),
                         np.concatenate([_flat(scale[i, None], chunk) for i in rows]))
            out = res[0].reshape(m, chunk, width)
            got = [r.reshape(m, chunk) for r in (res[3], res[4], res[5], res[2])]
            for j, i in enumerate(picks):
                if i.size:
                    states[j][c: c + i.size] = out[j, : i.size]
                    measures[j][:, c: c + i.size] = [g[j, : i.size] for g in got]
                    init[j] = out[j, i.size - 1]
        all_states, all_measures = np.zeros((n, width)), np.zeros((4, n))
        kept = []
        for j, (a, b) in enumerate(spans):
            if j:
                cont, mine = states[j - 1][-1], states[j][0]
                ok = accepted(np.array([measures[j - 1][0, -1], measures[j][0, 0]])
                              <= MAX_STEP_MOTION,
                              np.array([measures[j - 1][1, -1], measures[j][1, 0]]),
                              np.array([measures[j - 1][2, -1], measures[j][2, 0]]))
                keep = bool(started[j - 1] and ok.all()
                            and self._continues(cont, mine, parameters[a], scale[a]))
                kept.append((a, keep))
                if keep:
                    states[j][0], measures[j][:, 0] = cont, measures[j - 1][:, -1]
                else:
                    states[j], *again = self._chained(kind, all_states[a - 1], values[a:b],
                                                      parameters[a:b], scale[a:b], ratios[a:b])
                    measures[j] = np.array(again)
            own = b if j == m - 1 else spans[j + 1][0]
            all_states[a:own] = states[j][: own - a]
            all_measures[:, a:own] = measures[j][:, : own - a]
        return all_states, *all_measures, ((0, True), *kept)

    def _starts(self, values, parameters, scale):
        """The later segments' first cases from rest (the cold kernel, ``substeps`` load
        increments), each that fails the kernel's checks tried again in ``START_STAGES``
        stages (the cold kernel from each stage's answer to the next fraction of its load:
        ``START_STAGES * substeps`` increments in all): ``(x (nx, cases), passed)``."""
        rest = self._rest(parameters, None, values.shape[0])
        rest = np.concatenate([rest, np.zeros((self.nx - rest.shape[0], rest.shape[1]))])
        x, motion, rel, pivot, _ = self._mapped("cold", rest, values, parameters, scale)
        passed = accepted(motion <= MAX_STEP_MOTION, rel, pivot)
        again = np.flatnonzero(~passed)
        if again.size:
            y, worst = rest[:, again], np.zeros(again.size)
            for k in range(1, START_STAGES + 1):
                y, motion, rel, pivot, _ = self._mapped(
                    "cold", y, values[again] * (k / START_STAGES), parameters[again],
                    scale[again], before=values[again] * ((k - 1) / START_STAGES))
                worst = np.maximum(worst, motion)
            ok = accepted(worst <= MAX_STEP_MOTION, rel, pivot)
            x[:, again[ok]], passed[again[ok]] = y[:, ok], True
        return x, passed

    def _continues(self, cont, mine, p, scale):
        r"""Whether a segment's first state ``mine`` is the equilibrium ``cont`` (the segment
        before's continuation to the same load), by ``CONTINUITY_TOL``: every coordinate
        within ``CONTINUITY_TOL`` of it relative to :math:`\max(1, |q|_\infty)`, and, with
        closures, every multiplier likewise in units of the stiffness scale over each row's
        yardstick, :math:`\hat\nu_i = \nu_i\, \ell_i / s` (:math:`\ell_i` the mechanism's
        length for a position row, 1 for an angle; :math:`s` the stiffness scale: the
        single solve's IPOPT multipliers, dimensionless), within ``CONTINUITY_TOL`` relative
        to :math:`\max(1, |\hat\nu|_\infty)`. Where the closures' Jacobian has full rank
        the multipliers are a function of the coordinates at an equilibrium, so the second
        test only refuses what the first would pass where that function is steep (a
        closure near a singular pose) or the answers are not yet equilibria: the reactions
        a kept segment reports are then the sweep in order's to the same tolerance."""
        nq, nx = self.chain.nq, self.nx
        size = max(1.0, float(np.max(np.abs(cont[:nq]), initial=0.0)))
        if not np.all(np.abs(cont[:nq] - mine[:nq]) <= CONTINUITY_TOL * size):
            return False
        if nx == nq:
            return True
        unit = scale / np.where(self.problem.angle, 1.0, float(self.problem.length(p)))
        a, b = cont[nq:nx] / unit, mine[nq:nx] / unit
        size = max(1.0, float(np.max(np.abs(a))))
        return bool(np.all(np.abs(a - b) <= CONTINUITY_TOL * size))

    def _case_numbers(self, parameters, n):
        """Per case ``(parameters (n, np), scale (n,), assemblies or None)``."""
        if parameters is None:
            return np.repeat(self.p[None, :], n, axis=0), np.full(n, self.scale), None
        p = np.asarray(parameters, dtype=float)
        if p.ndim == 1:
            p = np.repeat(p[None, :], n, axis=0)
        if p.shape != (n, self.p.size):
            raise ModelError(f"parameters must have shape ({n}, {self.p.size}) (one "
                             f"parameter vector per case) or ({self.p.size},), got "
                             f"{np.shape(parameters)}")
        chains = [with_parameters(self.chain, row) for row in p]
        return p, np.array([c.stiffness_scale() for c in chains]), chains

    def _rest(self, p, chains, n):
        """Each case's start from rest, (nq, n): the rest configuration, with a loop open
        at rest first closed (the constrained problem's ``assemble``, as a single solve's
        load path does), once per distinct parameter vector; a case whose loop cannot be
        closed starts open, fails the kernel's checks and goes to the single solve."""
        rest = self.chain.rest()
        if self.problem.assemble is None:
            return np.repeat(rest[:, None], n, axis=1)
        out, closed = np.empty((rest.size, n)), {}
        for i in range(n):
            row = p[i]
            key = row.tobytes()
            if key not in closed:
                start = rest if chains is None else chains[i].rest()
                q = self.problem.assemble(start, row)
                closed[key] = start if q is None else q
            out[:, i] = closed[key]
        return out

    def solve(self, values: ArrayLike, parameters: ArrayLike | None = None,
              initial: ArrayLike | None = None) -> BatchResult:
        """Equilibria for load values ``values`` (shape ``(cases, n_load_values)``), from rest.

        Each case follows the load from rest in ``substeps`` increments, like a single
        :func:`~sc_casadi.solve_equilibrium`; cases failing a check go to IPOPT.

        Parameters
        ----------
        values : array, shape (cases, n_load_values)
        parameters : array, shape (cases, np) or (np,), optional
            Each case's parameter vector (default: the chain's own). Cases then differ in
            any number of the model (lengths, stiffnesses, poses) under one compiled kernel.
        initial : array, shape (cases, nq), optional
            Start guesses: each case then starts there at full load (``warm_iterations``
            Newton steps, no load increments), as ``solve_equilibrium(initial=...)``.
        """
        values = np.atleast_2d(np.asarray(values, dtype=float))
        if values.shape[1] != self.nl:
            raise ModelError(f"each case needs {self.nl} load values, got {values.shape[1]}")
        n = values.shape[0]
        p, scale, chains = self._case_numbers(parameters, n)
        if initial is None:
            kind, q0 = "cold", self._rest(p, chains, n)
        else:
            q0 = np.atleast_2d(np.asarray(initial, dtype=float))
            if q0.shape != (n, self.chain.nq):
                raise ModelError(f"initial must have shape ({n}, {self.chain.nq}), got "
                                 f"{q0.shape}")
            kind, q0 = "start", q0.T
        q, motion, grad, pivot, nu, steps, _ = self._run(kind, q0, values, p, scale)
        ok = accepted(motion <= MAX_STEP_MOTION, grad, pivot)
        return self._finish(q, nu, grad, pivot, ok, values, p, chains, sweep=False,
                            initial=None if initial is None else q0.T, steps=steps)

    def sweep(self, load_factors: ArrayLike, initial: ArrayLike | None = None) -> BatchResult:
        """Equilibria along ``load_factors`` of the load pattern, each warm-started.

        ``initial`` (shape (nq,)): the start of the first case instead of rest, as
        ``sweep_equilibrium(initial=...)``.

        A sweep of its backend's ``SEGMENT_MIN_CASES`` cases or more runs as ``SEGMENTS``
        segments (``HEAVY_SEGMENTS`` for a heavy structure) in parallel threads (their
        number fixed by the structure, so the answers do not depend on the machine;
        ``min(segments, cores)`` threads), each later one started from rest
        and kept where it continues the one before to ``CONTINUITY_TOL``, else solved
        again from it in order: the sweep in order's answers (to round-off) and verdicts,
        one branch followed through (``BatchResult.segments`` says which were kept).
        """
        factors = np.asarray(load_factors, dtype=float).ravel()
        values = factors[:, None] * load_values(self.loads)[None, :]
        n = factors.size
        p, scale, _ = self._case_numbers(None, n)
        q0 = self._rest(p[:1], None, 1)[:, 0] if initial is None \
            else np.asarray(initial, float).ravel()
        q, motion, grad, pivot, nu, steps, segments = self._run(self._sweep_kind, q0, values,
                                                                p, scale)
        ok = accepted(motion <= MAX_STEP_MOTION, grad, pivot)
        return replace(self._finish(q, nu, grad, pivot, ok, values, p, None, sweep=True,
                                    factors=factors, initial=None if initial is None else q0,
                                    steps=steps), segments=segments)

    def _finish(self, q, nu, grad, pivot, ok, values, p, chains, *, sweep, factors=None,
                initial=None, steps=None):
        q, nu = q.T.copy(), nu.T.copy()
        fallback = ~ok
        converged, stable = ok.copy(), ok.copy()
        redone = {}
        if sweep and fallback.any():
            redone = self._resumed(q, nu, grad, pivot, fallback, values, p, factors, initial,
                                   steps)
            converged, stable = ~fallback, ~fallback
        elif fallback.any():
            for i in np.flatnonzero(fallback):
                chain = self.chain if chains is None else chains[i]
                init = None if initial is None else chain.split(initial[i])
                redone[int(i)] = LoadPath(chain, with_values(self.loads, values[i])).solve(
                    initial=init)
        if self.chain.free_pins:  # whole turns of a free pin wound back, as a single solve's
            for i in np.flatnonzero(~fallback):
                q[i] = wound_back(self.chain, self.loads, q[i])
        for i, r in redone.items():
            q[i], converged[i], stable[i] = r.q_vector, r.converged, r.stable
            if nu.shape[1]:  # the single solve's constraint forces
                nu[i] = np.concatenate([e["multipliers"] for e in r.reactions.values()])
            grad[i], pivot[i] = self._measured(r, values[i], p[i])
        return BatchResult(self.chain, q, converged, stable, fallback, grad, pivot, self.backend,
                           self.loads, values, p, MappingProxyType(redone),
                           self.warm_iterations if sweep or initial is not None
                           else self.substeps * self.iterations, nu, steps)

    def _resumed(self, q, nu, grad, pivot, fallback, values, p, factors, initial, steps):
        """A sweep's cases the kernel did not pass, each solved by the single-solve path
        from the case before it (the sweep's start for the first), and the kernel resumed
        from that answer on the cases after it, at most ``MAX_RESUMES`` times (a free pin
        at no load, singular at rest, is handed over at its first case only); after that,
        or where the single solve's answer is not a stable equilibrium, the single-solve
        path takes the rest of the sweep. ``q``, ``nu``, ``grad``, ``pivot``, ``fallback``
        and ``steps`` are updated in place; returns the single solves' results by case."""
        n, redone = factors.size, {}
        first = int(np.argmax(fallback))
        for resume in range(MAX_RESUMES + 1):
            if first == 0:
                path = LoadPath(self.chain, self.loads)
                if initial is not None:
                    path.start(initial, factors[0])
            elif first - 1 not in redone:  # from the kernel's answer before it (else the
                # path goes on from its own: a free pin's neutral rest has no tangent)
                path = LoadPath(self.chain, self.loads, q=q[first - 1], lam=factors[first - 1])
            r = path.sweep(list(factors[:first + 1]), start=first)[0]
            redone[first] = r
            if first == n - 1:
                break
            if not (r.converged and r.stable) or resume == MAX_RESUMES:
                for i, rest in enumerate(path.sweep(list(factors), start=first + 1), first + 1):
                    redone[i] = rest
                fallback[first + 1:] = True
                break
            after = slice(first + 1, n)
            scale = np.array([self.scale] * (n - first - 1))
            qa, motion, ga, pa, na, sa, _ = self._run(self._sweep_kind, r.q_vector,
                                                      values[after], p[after], scale)
            ok = accepted(motion <= MAX_STEP_MOTION, ga, pa)
            q[after], nu[after], grad[after], pivot[after] = qa.T, na.T, ga, pa
            steps[after], fallback[after] = sa, ~ok
            if ok.all():
                break
            first = first + 1 + int(np.argmax(~ok))
        return redone

    def _measured(self, result, values, p):
        """A fallback case's verification numbers on the kernel's yardstick: the relative
        gradient and the smallest eigenvalue of D^-1/2 K D^-1/2 (where the kernel reports
        its definiteness pivot: above EIGEN_TOL exactly where the eigenvalue is)."""
        check = self.problem.verify(result.q_vector, p, values,
                                    result.chain.stiffness_scale())
        return check.relative, check.margin
