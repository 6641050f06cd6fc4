r"""The one place that picks the formulation of a problem: nested, sparse or constrained.

Every analysis (equilibrium, sweeps, stiffness, buckling, the batch kernel) asks
:func:`problem_for` for its compiled problem, so a long chain solved sparse is also
verified, stiffened and buckled sparse. Each formulation offers the same interface, the
:class:`Formulation` protocol: ``minimise``, ``verify`` (a
:class:`~sc_casadi.solve.verify.Verification`), ``projection`` (the reduced Hessian
:math:`K` with :math:`Z^T K Z` the stiffness on the allowed motions :math:`Z`),
``rest_pencil`` (:math:`K_0 + \lambda K_1` about rest, for buckling), ``potential``,
``gradient``, ``model``, ``reactions``, ``weights`` (each coordinate's yardstick),
``newton_path`` (the compiled Newton fast path, :mod:`~sc_casadi.solve.newton`, where the
formulation has one) and ``configuration``.

A formulation with a compiled Newton path is built from one compiled, stateless pair:

``increment``
    Its one Newton step, a ``casadi.Function`` ``(x, p, loads) -> (x_next, step, pivot,
    factor)`` (guarded: Cholesky, :func:`~sc_casadi.solve.newton.newton_step`, ``factor``
    its upper Cholesky factor; or the KKT system of its closures,
    :func:`~sc_casadi.solve.newton.kkt_step`, without ``factor``), and beside it ``chord``,
    the chord step on that factor (:func:`~sc_casadi.solve.newton.chord_step`) where a
    Newton step costs many of them (:func:`~sc_casadi.solve.newton.chord_pays`: a spatial
    flexure's exact Hessian), else None. Every compiled path is strung from the two by
    :func:`~sc_casadi.solve.newton.newton_path`: the single solve's kernels, the batch
    path's ``map`` (:mod:`~sc_casadi.solve.batch`), the C export's ``generate``
    (:mod:`~sc_casadi.solve.export`); IPOPT's answer is polished by the increment.
the answer
    What the verification reads of a configuration in one evaluation (the nested
    ``sc_answer``: gradient against the one yardstick, stiffness, poses, energies,
    definiteness), and its compiled verdict part, ``answer_verdict: (q, p, loads, scale)
    -> (relative, pivot)``, which :func:`~sc_casadi.solve.verify.accepted` decides on as
    :func:`~sc_casadi.solve.verify.verdict` does for a single solve.

A problem is cached and shared (:mod:`sc_casadi.cache`), so it keeps nothing of a call: what
a solve learns of its answer is a :class:`~sc_casadi.solve.verify.Known` that ``minimise``
and ``newton_path`` return and the caller hands back (``known=``) to ``verify``,
``configuration``, ``reactions``, ``projection`` and the next ``newton_path``.

Examples
--------
>>> from sc_casadi import Chain, Flexure
>>> from sc_casadi.solve.formulation import problem_for
>>> short = Chain([Flexure("beam", length=1.0, EI=1.0)])
>>> long = Chain([Flexure(f"f{i}", length=0.1, EI=1.0) for i in range(30)])
>>> type(problem_for(short, [])).__name__, type(problem_for(long, [])).__name__
('EquilibriumProblem', 'SparseEquilibriumProblem')
"""

from collections.abc import Mapping, Sequence
from typing import Protocol, runtime_checkable

import numpy as np

from ..errors import ModelError
from ..model.assembly import Assembly
from ..model.protocols import Load
from .constrained import ConstrainedProblem
from .nested import EquilibriumProblem
from .pencil import RestPencil
from .settings import FORMULATIONS
from .sparse import SparseEquilibriumProblem
from .verify import Known, Verification

__all__ = ["Formulation", "problem_for", "is_long", "has_gravity", "FORMULATIONS", "SPARSE_ABOVE",
           "SPARSE_ABOVE_NQ"]

# Above this many elements or coordinates "auto" picks the sparse formulation (measured
# crossover, benchmarks/scaling.py): nested Hessians of long chains are dense.
SPARSE_ABOVE = 24
SPARSE_ABOVE_NQ = 64


@runtime_checkable
class Formulation(Protocol):
    """What every compiled equilibrium problem offers, whichever way it is formulated.

    ``q`` are the joint coordinates, ``p`` :meth:`Chain.parameters`, ``lv`` the load values
    already multiplied by the load factor, ``scale`` :meth:`Chain.stiffness_scale`.

    Attributes
    ----------
    model : the chain's symbolic model (kinematics, energy, ``evaluate``)
    potential : casadi.Function
        ``(q, p, loads) -> (V, U)``, the total potential and the elastic energy.
    gradient : casadi.Function
        ``(q, p, loads) -> grad V`` in the joint coordinates.
    sparse : bool
        Frame poses are variables (the sparse formulation): an analysis on top avoids
        dense symbolic graphs in ``q`` (the nested Hessian, every frame's stacked Jacobian).
    """

    model: object
    potential: object
    gradient: object
    sparse: bool

    def minimise(self, q0: np.ndarray, p: np.ndarray, lv: np.ndarray, scale: float,
                 method: str = "auto", known: Known | None = None
                 ) -> tuple[np.ndarray, str, int, bool, Known | None]:
        """One solve from ``q0``: ``(q, status, iterations, success, known)``;
        ``method="auto"`` tries the Newton path first where there is one, ``"ipopt"``
        IPOPT alone; ``known`` what the solve learned of ``q`` (the argument: of ``q0``)."""

    def newton_path(self, q0: np.ndarray, p: np.ndarray, lv0: np.ndarray, lv1: np.ndarray,
                    scale: float, warm: bool = False, known: Known | None = None
                    ) -> tuple[np.ndarray, bool, int, Known | None]:
        """The compiled Newton path (:mod:`~sc_casadi.solve.newton`) from ``q0`` at loads
        ``lv0`` to ``lv1``: ``(q, ok, iterations, known)``, ``ok`` False where it failed or
        the formulation has none (the sparse one, contacts)."""

    def configuration(self, q: np.ndarray, p: np.ndarray, lv: np.ndarray,
                      scale: float, known: Known | None = None
                      ) -> tuple[Mapping, Mapping, float, float]:
        """``(frames, points, V, U)`` at ``q``: world poses by name (read-only mappings,
        the result's own), total and elastic energy."""

    def verify(self, q: np.ndarray, p: np.ndarray, lv: np.ndarray, scale: float,
               eigenvalues: bool = True, known: Known | None = None) -> Verification:
        """The post-solve checks of ``q``, turned into a verdict by
        :func:`~sc_casadi.solve.verify.verdict`."""

    def projection(self, q: np.ndarray, p: np.ndarray, lv: np.ndarray,
                   scale: float, known: Known | None = None
                   ) -> tuple[np.ndarray, np.ndarray | None]:
        """``(K, Z)``: the (Lagrangian) Hessian in the joint coordinates and an orthonormal
        basis of the motions the constraints allow (None: every motion); the tangent
        stiffness is :math:`Z^T K Z`."""

    def rest_pencil(self, q: np.ndarray, p: np.ndarray, v: np.ndarray,
                    scale: float) -> RestPencil:
        """The pencil :math:`K_0 + \\lambda K_1` of buckling about rest ``q`` for the load
        pattern ``v``."""

    def reactions(self, q: np.ndarray, p: np.ndarray, lv: np.ndarray, scale: float,
                  known: Known | None = None) -> dict:
        """Per constraint, the force it applies at ``q`` (empty without constraints)."""

    def weights(self, q: np.ndarray, p: np.ndarray, lv: np.ndarray, scale: float):
        """``(w, d, K_el diagonal)`` at ``q``: each coordinate's yardstick ``d``, the
        verification's (:func:`~sc_casadi.solve.verify.coordinate_stiffness` of the load's
        measure from its gradient and its Hessian diagonal), and ``w = sqrt(d / scale)``;
        what a design divides its equilibrium rows by."""


def is_long(chain):
    """Whether ``formulation="auto"`` takes the sparse formulation for ``chain``: many
    elements, or many coordinates spread over several joints (one joint's own Hessian is
    dense in either formulation, so a single finely divided flexure stays nested). Only
    serial chains have a sparse formulation (planar ones: a spatial chain is nested)."""
    if not chain.serial or getattr(chain, "space", "planar") == "spatial":
        return False
    return len(chain.elements) > SPARSE_ABOVE or (chain.nq > SPARSE_ABOVE_NQ
                                                  and len(chain.joints) > 1)


def has_gravity(loads):
    """Whether a load of ``loads`` is gravity (the sparse formulation has none yet)."""
    return any(getattr(load, "kind", "") == "gravity" for load in loads)


def problem_for(chain: Assembly, loads: Sequence[Load],
                options: Mapping[str, object] | None = None, formulation: str = "auto", *,
                hessian: bool = False) -> Formulation:
    """The compiled problem of ``chain`` and ``loads`` in the chosen formulation.

    Parameters
    ----------
    chain : Chain or Mechanism
    loads : sequence of loads
    options : dict, optional
        IPOPT options.
    formulation : {"auto", "nested", "sparse"}
        ``"auto"``: sparse for a long serial chain without gravity (:func:`is_long`), the
        constrained problem for a mechanism with constraints, else nested.
    hessian : bool
        The caller needs the dense Hessian of the potential as a CasADi Function (Newton
        continuation on :math:`\\nabla V = 0`, determinants along the load factor):
        ``"auto"`` then never takes the sparse formulation.

    Returns
    -------
    Formulation
    """
    if formulation not in FORMULATIONS:
        raise ModelError(f"formulation must be one of {', '.join(FORMULATIONS)}, "
                         f"got {formulation!r}")
    if formulation == "auto":
        formulation = "sparse" if not hessian and is_long(chain) and not has_gravity(loads) \
            else "nested"
    if formulation == "sparse":
        gravity = has_gravity(loads)
        if hessian:
            raise ModelError("this analysis needs the dense Hessian of the nested "
                             "formulation; use formulation='nested' (or 'auto')")
        if not chain.serial:
            raise ModelError("the sparse formulation takes a serial Chain; a Mechanism (tree, "
                             "springs, constraints) is solved nested: use formulation='auto'")
        if gravity:
            raise ModelError("the sparse formulation has no gravity yet; use "
                             "formulation='nested' (or 'auto') with a Gravity load")
        return SparseEquilibriumProblem.of(chain, loads, options)
    if chain.constraints:
        return ConstrainedProblem.of(chain, loads, options)
    return EquilibriumProblem.of(chain, loads, options)
