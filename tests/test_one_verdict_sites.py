"""One verdict: every factorisation and eigen-decomposition in the package is listed with
what it is for, so a new one that decides stability outside the one rule, or solves for a
reported number outside ``solve/linalg.py``, fails here.

The rule is :func:`sc_casadi.solve.verify.stability` (stable above ``-EIGEN_TOL``,
neutral within ``EIGEN_TOL`` of zero, unstable below) and its factorised forms in
``solve/verify.py`` (``definite``, ``definite_pivot``, ``factored_stability``,
``accepted``, ``unstable_directions``, ``neutral_margin``), built from the symbolic
factorisations of ``solve/linalg.py``. Those two modules, and the independent references
of ``sc_casadi/reference/``, are the rule and its yardsticks; every other site is one of:

- ``verdict``: it decides stability, and does so through the rule (a call to it, or the
  factorisation the rule's call reads: the sparse formulation's banded Cholesky);
- ``step``: a Newton or KKT step, or its guard in the rule's bands (no stability verdict);
- ``reported``: a reported quantity (eigenvalues, modes, margins, compliances, buckling
  roots and their inertia counts, multipliers), which decides no stability.

A reported quantity's linear solve or factorisation is one of ``solve/linalg.py``'s
``REPORTED_HELPERS`` (``solve_reported`` for every solve and inverse, numpy, CasADi or
scipy.sparse; ``compliance_of`` on it; ``negative_count`` for an inertia count;
``log_determinant``; ``sparse_lu``), listed here at each call; what a reported site calls
directly is an eigen-decomposition (a spectrum, a mode), never a solve or a factorisation
(:func:`test_a_reported_quantity_is_solved_or_factorised_only_in_solve_linalg`). So each
formulation has one factorisation for its steps (the nested one: ``newton.cholesky_step``;
with closures: ``newton.kkt_step``; the sparse one: its compiled ``kkt_step``), one for its
verdict (``solve/verify.py`` on ``solve/linalg.py``'s symbolic LDL and Cholesky; the sparse
one: the banded Cholesky of ``solve/sparse.py: _eliminate``), and its reported numbers go
through ``solve/linalg.py``.

A new site fails :func:`test_every_factorisation_and_eigen_site_is_listed_with_its_role`:
route a stability decision through ``solve.verify``, a reported solve through
``solve.linalg``, and list the call here.
"""

import ast
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1] / "sc_casadi"
# The rule, its symbolic factorisations and the independent references.
EXEMPT = ("sc_casadi.solve.verify", "sc_casadi.solve.linalg", "sc_casadi.reference")
NUMERIC_ROOTS = {"np", "numpy", "scipy", "ca", "casadi"}
FACTORS = {"eigvalsh", "eigh", "eigvals", "eig", "eigsh", "eigs", "cholesky", "chol", "ldl",
           "solve", "spsolve", "splu", "lu_factor", "cho_factor", "slogdet", "det", "inv"}
# The rule's names (solve/verify.py), its factorisations (solve/linalg.py) and the sparse
# formulation's factorised test.
RULE = {"definite", "definite_pivot", "stability", "factored_stability", "accepted",
        "unstable_directions", "neutral_margin", "ldl_pivots", "cholesky_forward",
        "reduced_definite"}
# solve/linalg.py's solves and factorisations of reported quantities.
REPORTED_HELPERS = {"solve_reported", "compliance_of", "negative_count", "log_determinant",
                    "sparse_lu"}
# Linear solves and factorisations (the rest of FACTORS are eigen-decompositions).
LINEAR = {"cholesky", "chol", "ldl", "solve", "spsolve", "splu", "lu_factor", "cho_factor",
          "slogdet", "det", "inv"}
# Thresholds whose comparison is a definiteness decision.
TOLS = {"EIGEN_TOL"}

VERDICT, STEP, REPORTED = "verdict", "step", "reported"
SITES = {
    # -- the single solve's checks, per formulation ------------------------------------
    ("sc_casadi.solve.nested", "EquilibriumProblem.__init__", "definite_pivot"): VERDICT,
    # the compiled verdict's expressions: answer_verdict's, verdict_factor's (the same
    # verdict with its factor, which a sweep's next case takes chord steps on) and the
    # merged step_and_verdict's of a compiled sweep
    ("sc_casadi.solve.nested", "EquilibriumProblem._verdict_outputs", "definite_pivot"):
        VERDICT,
    ("sc_casadi.solve.nested", "EquilibriumProblem._verify", "definite"): VERDICT,
    ("sc_casadi.solve.nested", "EquilibriumProblem._verify", "np.linalg.eigvalsh"): VERDICT,
    ("sc_casadi.solve.nested", "EquilibriumProblem._verify", "stability"): VERDICT,
    ("sc_casadi.solve.nested", "EquilibriumProblem._verify", "np.linalg.eigh"): REPORTED,
    ("sc_casadi.solve.nested", "EquilibriumProblem.spectrum", "np.linalg.eigh"): REPORTED,
    # the closures' compiled verdict (ConstrainedProblem.answer_verdict's, and the exported
    # C's of a spatial mechanism), and the weighted least-squares multipliers it is taken at
    ("sc_casadi.solve.constrained", "closure_verdict", "definite_pivot"): VERDICT,
    ("sc_casadi.solve.constrained", "closure_verdict", "solve_reported"): REPORTED,
    ("sc_casadi.solve.constrained", "ConstrainedProblem.verify", "np.linalg.eigh"): VERDICT,
    ("sc_casadi.solve.constrained", "ConstrainedProblem.verify", "stability"): VERDICT,
    ("sc_casadi.solve.constrained", "ConstrainedProblem.verify",
     "np.linalg.eigvalsh"): REPORTED,
    ("sc_casadi.solve.sparse", "SparseEquilibriumProblem.verify",
     "factored_stability"): VERDICT,
    ("sc_casadi.solve.sparse", "SparseEquilibriumProblem.verify.definite",
     "definite"): VERDICT,
    ("sc_casadi.solve.sparse", "SparseEquilibriumProblem.verify.definite",
     "reduced_definite"): VERDICT,
    # the banded Cholesky reduced_definite reads (numpy elimination; compiled recursion)
    ("sc_casadi.solve.sparse", "_eliminate", "np.linalg.cholesky"): VERDICT,
    ("sc_casadi.solve.sparse", "_eliminate", "np.linalg.solve"): VERDICT,
    ("sc_casadi.solve.sparse", "_recursion_kernels", "cholesky_forward"): VERDICT,
    # above the dense size, at an unstable point: how many scaled eigenvalues lie in the
    # rule's unstable and neutral bands, counted in the rule's terms (the shifted banded
    # matrix's inertia: the compiled recursion's L D L^T pivots, or _eliminate's blocks by
    # their eigenvalues; the dense eigenvalues where a load couples distant elements)
    ("sc_casadi.solve.sparse", "_eliminate", "np.linalg.eigh"): VERDICT,
    ("sc_casadi.solve.sparse", "_inertia_kernel", "ca.ldl"): VERDICT,
    ("sc_casadi.solve.sparse", "SparseEquilibriumProblem._bands", "np.linalg.eigvalsh"): VERDICT,
    ("sc_casadi.solve.sparse", "SparseEquilibriumProblem._bands",
     "unstable_directions"): VERDICT,
    ("sc_casadi.solve.sparse", "SparseEquilibriumProblem._bands", "neutral_margin"): VERDICT,
    # what a result reports up to DENSE_CHECK_MAX: eigenvalues, margin, a saddle's mode
    ("sc_casadi.solve.sparse", "SparseEquilibriumProblem.verify", "np.linalg.eigh"): REPORTED,
    ("sc_casadi.solve.sparse", "SparseEquilibriumProblem.verify",
     "np.linalg.eigvalsh"): REPORTED,
    # multipliers and the tangent of the joint constraints
    ("sc_casadi.solve.sparse", "SparseEquilibriumProblem._lagrangian",
     "solve_reported"): REPORTED,
    ("sc_casadi.solve.sparse", "SparseEquilibriumProblem._reduced", "solve_reported"): REPORTED,
    ("sc_casadi.solve.sparse", "SparseEquilibriumProblem.rest_pencil",
     "solve_reported"): REPORTED,
    # -- the batch path, the C export, continuation --------------------------------------
    ("sc_casadi.solve.batch", "BatchSolver.solve", "accepted"): VERDICT,
    ("sc_casadi.solve.batch", "BatchSolver.sweep", "accepted"): VERDICT,
    ("sc_casadi.solve.batch", "BatchSolver._resumed", "accepted"): VERDICT,
    # a sweep's case hands its verdict's factor on only where the case passed
    ("sc_casadi.solve.batch", "_predicted", "accepted"): VERDICT,
    ("sc_casadi.solve.batch", "BatchSolver._segmented", "accepted"): VERDICT,
    # a later segment's start from rest (and its retry in stages) passes or not
    ("sc_casadi.solve.batch", "BatchSolver._starts", "accepted"): VERDICT,
    ("sc_casadi.solve.batch", "BatchResult.neutral", "neutral_margin"): VERDICT,
    ("sc_casadi.solve.batch", "BatchResult.measures", "np.linalg.eigvalsh"): REPORTED,
    ("sc_casadi.solve.export", "equilibrium_function", "accepted"): VERDICT,
    ("sc_casadi.solve.export", "stiffness_function", "compliance_of"): REPORTED,
    ("sc_casadi.solve.export", "stiffness_function", "solve_reported"): REPORTED,
    # the structured spatial export (one Magnus step Function, the Hessian by columns): the
    # same guarded step and verdict rule, its factorisations written as called Functions
    ("sc_casadi.solve.export", "_StructuredChain.answer_verdict", "definite_pivot"): VERDICT,
    ("sc_casadi.solve.export", "_factor.build", "ca.chol"): STEP,
    ("sc_casadi.solve.export", "_substitution.build", "ca.solve"): STEP,
    # a spatial mechanism's compliance on the motions its closures allow (the KKT matrix)
    ("sc_casadi.solve.export", "_StructuredMechanism.compliance", "compliance_of"): REPORTED,
    ("sc_casadi.solve.continuation", "Branch.unstable", "np.linalg.eigvalsh"): VERDICT,
    ("sc_casadi.solve.continuation", "Branch.unstable", "unstable_directions"): VERDICT,
    # the reduced Hessian's eigenvalues and modes with closures: the roots a critical
    # point is found at and the mode it switches along (the count is Branch.unstable);
    # Branch.eig reads the load path's, which a stalled path's message reads too
    ("sc_casadi.solve.path", "LoadPath.modes", "np.linalg.eigh"): REPORTED,
    # -- Newton and KKT steps, guarded in the rule's bands -------------------------------
    ("sc_casadi.solve.newton", "cholesky_step.solve", "ca.solve"): STEP,
    # the chord step: substitution with a Newton step's factor (no stability decision)
    ("sc_casadi.solve.newton", "chord_step", "ca.solve"): STEP,
    ("sc_casadi.solve.newton", "cholesky_step", "compare EIGEN_TOL"): STEP,
    ("sc_casadi.solve.newton", "kkt_step", "ca.solve"): STEP,
    ("sc_casadi.solve.newton", "newton_path", "compare EIGEN_TOL"): STEP,
    ("sc_casadi.solve.nested", "EquilibriumProblem.polish_answer", "compare EIGEN_TOL"): STEP,
    # the sparse formulation's compiled KKT step (its multipliers, then the banded KKT solve)
    ("sc_casadi.solve.sparse", "SparseEquilibriumProblem.kkt_step", "ca.solve"): STEP,
    # the contact design's Levenberg-Marquardt step over verified contact solves
    ("sc_casadi.analysis.design.contact", "_gauss_newton", "np.linalg.solve"): STEP,
    # -- analyses: reported quantities -----------------------------------------------------
    # the compliance J K^-1 J^T; whether it exists (K singular) is the formulation's verify
    # (neutral by the one rule; at a saddle a scaled eigenvalue in its band), the unstable
    # note the equilibrium's verdict
    ("sc_casadi.analysis.stiffness", "tangent_stiffness", "neutral_margin"): VERDICT,
    ("sc_casadi.analysis.stiffness", "tangent_stiffness", "np.linalg.eigvalsh"): REPORTED,
    ("sc_casadi.analysis.stiffness", "tangent_stiffness", "compliance_of"): REPORTED,
    ("sc_casadi.analysis.stiffness", "tangent_stiffness", "solve_reported"): REPORTED,
    ("sc_casadi.analysis.contact_stiffness", "_sliding", "compliance_of"): REPORTED,
    ("sc_casadi.analysis.contact_stiffness", "_sliding", "solve_reported"): REPORTED,
    ("sc_casadi.analysis.design.quantities", "CaseFunctions._compliance",
     "compliance_of"): REPORTED,
    # a design's requested stability margin as smooth NLP constraints; its verdict is each
    # case's solve (design.driver._verify_cases)
    ("sc_casadi.analysis.design.nlp", "DesignProblem._margin_rows", "ldl_pivots"): REPORTED,
    # the branch test of a re-solved case: the gap along its neutral directions (the rule's
    # band, on the scaled Hessian's spectrum) is a free motion, not another branch
    ("sc_casadi.analysis.design.driver", "_branch_gap", "neutral_margin"): VERDICT,
    ("sc_casadi.analysis.design.driver", "_branch_gap", "np.linalg.eigh"): REPORTED,
    # buckling about rest: the elastic pencil's free modes, roots, modes, inertia counts
    ("sc_casadi.analysis.buckling", "_Linear._finish", "np.linalg.eigvalsh"): REPORTED,
    ("sc_casadi.analysis.buckling", "_Linear._finish", "np.linalg.eigh"): REPORTED,
    ("sc_casadi.analysis.buckling", "_negatives", "negative_count"): REPORTED,
    ("sc_casadi.analysis.buckling", "_null_vector", "np.linalg.eigh"): REPORTED,
    ("sc_casadi.analysis.buckling", "_refine", "np.linalg.eigh"): REPORTED,
    ("sc_casadi.analysis.buckling", "_one_side", "np.linalg.eigvalsh"): REPORTED,
    ("sc_casadi.analysis.buckling", "_eigen_route", "np.linalg.eigvals"): REPORTED,
    ("sc_casadi.analysis.buckling", "_eigen_route", "solve_reported"): REPORTED,
    ("sc_casadi.analysis.buckling", "stiffness_curve", "np.linalg.eigvalsh"): REPORTED,
    ("sc_casadi.analysis.buckling", "stiffness_curve", "log_determinant"): REPORTED,
    ("sc_casadi.analysis.buckling_sparse", "bisect_det.sign", "sparse_lu"): REPORTED,
    ("sc_casadi.analysis.buckling_sparse", "inertia_changes.negatives",
     "negative_count"): REPORTED,
    ("sc_casadi.analysis.buckling_sparse", "sparse_roots", "sparse_lu"): REPORTED,
    ("sc_casadi.analysis.buckling_sparse", "sparse_roots", "scipy.sparse.linalg.eigs"): REPORTED,
    # the stiffness ellipse of a plot; a stress peak's location (polynomial roots)
    ("sc_casadi.plotting.stiffness", "stiffness_figure.ellipse", "np.linalg.eigh"): REPORTED,
    ("sc_casadi.scenario.batchrun", "_series_candidates", "np.linalg.eigvals"): REPORTED,
}
# Reported solves still written at their sites, in modules other work owned in this pass:
# each is to call solve.linalg (solve_reported, compliance_of) as the rest do.


def _chain(node):
    """``["np", "linalg", "eigh"]`` of a dotted call target, or None."""
    parts = []
    while isinstance(node, ast.Attribute):
        parts.append(node.attr)
        node = node.value
    if isinstance(node, ast.Name):
        return [node.id] + parts[::-1]
    return None


def sites_of(source):
    """``{(enclosing function, callee)}``: the factorisation and eigen calls of one module's
    ``source``, the rule's names it calls (through any import alias) and the comparisons
    with a definiteness threshold."""
    tree = ast.parse(source)
    alias = {a.asname or a.name: a.name for node in ast.walk(tree)
             if isinstance(node, ast.ImportFrom) and node.module
             and node.module.split(".")[-1] in ("verify", "linalg", "sparse")
             for a in node.names}
    found = set()

    def visit(node, scope):
        for child in ast.iter_child_nodes(node):
            if isinstance(child, ast.FunctionDef | ast.AsyncFunctionDef | ast.ClassDef):
                visit(child, scope + (child.name,))
                continue
            where = ".".join(scope) or "<module>"
            if isinstance(child, ast.Call):
                c = _chain(child.func)
                if c and len(c) > 1 and c[0] in NUMERIC_ROOTS and c[-1] in FACTORS:
                    found.add((where, ".".join(c)))
                elif c and len(c) == 1 and alias.get(c[0], c[0]) in RULE | REPORTED_HELPERS:
                    found.add((where, alias.get(c[0], c[0])))
            if isinstance(child, ast.Compare):
                names = {n.id for n in ast.walk(child) if isinstance(n, ast.Name)} & TOLS
                if names:
                    found.add((where, "compare " + "/".join(sorted(names))))
            visit(child, scope)

    visit(tree, ())
    return found


def package_sites():
    out = set()
    for path in sorted(PACKAGE.rglob("*.py")):
        module = ".".join(path.relative_to(PACKAGE.parent).with_suffix("").parts)
        module = module.removesuffix(".__init__")
        if module.startswith(EXEMPT):
            continue
        out |= {(module, where, callee) for where, callee in sites_of(path.read_text())}
    return out


def test_every_factorisation_and_eigen_site_is_listed_with_its_role():
    found = package_sites()
    new = sorted(found - set(SITES))
    assert not new, (
        "factorisation or eigen sites not listed in tests/test_one_verdict_sites.py SITES: "
        f"{new}. A stability decision goes through sc_casadi.solve.verify (stability, "
        "definite_pivot, factored_stability, accepted); a reported quantity is listed as "
        "REPORTED, a Newton step as STEP.")
    gone = sorted(set(SITES) - found)
    assert not gone, f"listed sites no longer in the package (remove them): {gone}"


def test_a_reported_quantity_is_solved_or_factorised_only_in_solve_linalg():
    # What a reported site calls directly is an eigen-decomposition or one of solve.linalg's
    # helpers; a direct solve or factorisation is a step's or a verdict's.
    direct = {site for site, role in SITES.items()
              if role == REPORTED and site[2].split(".")[-1] in LINEAR}
    assert not direct, (
        f"reported quantities solved or factorised outside solve/linalg.py: "
        f"{sorted(direct)} (call solve_reported, compliance_of, negative_count, "
        f"log_determinant or sparse_lu)")
    helpers = {site[2] for site, role in SITES.items() if site[2] in REPORTED_HELPERS}
    assert helpers == REPORTED_HELPERS
    assert all(SITES[site] == REPORTED for site in SITES if site[2] in REPORTED_HELPERS)


def test_the_site_checker_sees_a_reported_solve_written_by_hand_and_one_through_linalg():
    # Not vacuous: a compliance solved by numpy is a site in LINEAR, one through
    # solve.linalg (under any alias) a site of its helper.
    source = ("import numpy as np\n"
              "from ..solve.linalg import compliance_of as c\n"
              "def by_hand(k, j):\n"
              "    return j @ np.linalg.solve(k, j.T)\n"
              "def through(k, j):\n"
              "    return c(k, j)\n")
    assert sites_of(source) == {("by_hand", "np.linalg.solve"), ("through", "compliance_of")}


def test_the_verdict_sites_reach_the_one_rule_in_solve_verify():
    # Each module with a verdict site imports the rule from solve.verify (or, for the
    # sparse kernel, the factorisation of solve.linalg the rule's call reads).
    for module in {m for (m, _, _), role in SITES.items() if role == VERDICT}:
        tree = ast.parse((PACKAGE.parent / (module.replace(".", "/") + ".py")).read_text())
        sources = {node.module.split(".")[-1] for node in ast.walk(tree)
                   if isinstance(node, ast.ImportFrom) and node.module}
        assert "verify" in sources, module


def test_the_site_checker_sees_a_stability_decision_made_by_hand():
    # Not vacuous: a function deciding stability from numpy's eigenvalues, or comparing
    # with EIGEN_TOL, or calling the rule under another name, is a site.
    source = ("import numpy as np\n"
              "from .verify import EIGEN_TOL, stability as rule\n"
              "class Probe:\n"
              "    def stable(self, k):\n"
              "        return np.linalg.eigvalsh(k)[0] > 0\n"
              "    def guard(self, pivot):\n"
              "        return pivot > EIGEN_TOL\n"
              "def via(mu):\n"
              "    return rule(mu)\n")
    assert sites_of(source) == {("Probe.stable", "np.linalg.eigvalsh"),
                                ("Probe.guard", "compare EIGEN_TOL"), ("via", "stability")}
