"""sc_casadi: large-deflection statics of flexure-jointed mechanisms.

The smooth curvature model (Odhner & Dollar) in CasADi: flexures as joints with a few
Legendre curvature coordinates, composed with rigid links and pins in SE(2) chains;
equilibrium by IPOPT with exact derivatives, stiffness, buckling, and a YAML runner.
"""

from .analysis.buckling import (
    BucklingResult,
    CriticalPoint,
    PathResult,
    buckled_guess,
    buckling_loads,
    buckling_path,
    stiffness_curve,
)
from .analysis.equilibrium import solve_equilibrium, sweep_equilibrium
from .analysis.stiffness import StiffnessResult, tangent_stiffness
from .cache import clear_caches
from .errors import LoadError, ModelError, ScCasadiError, ScenarioError
from .model.assembly import Chain, Point
from .model.constraints import Circle, Closure, Contact, HalfPlane
from .model.flexure import FLEXURE_MODELS, Flexure
from .model.links import Link, Pin
from .model.loads import Force, Gravity, Moment, Tendon
from .model.mechanism import Mechanism, Spring
from .model.se2 import Pose
from .model.symbolic import SymbolicModel
from .reference.elastica import (
    ElasticaError,
    ElasticaSolution,
    solve_elastica,
    solve_elastica_for_tip_angle,
)
from .solve.batch import BatchResult, BatchSolver
from .solve.nested import EquilibriumProblem
from .solve.path import LoadPath
from .solve.result import EquilibriumResult, SolverReport, SweepResult
from .version import __version__

__all__ = [
    "BatchResult",
    "BatchSolver",
    "BucklingResult",
    "CriticalPoint",
    "ElasticaError",
    "ElasticaSolution",
    "PathResult",
    "StiffnessResult",
    "buckled_guess",
    "buckling_loads",
    "buckling_path",
    "solve_elastica",
    "solve_elastica_for_tip_angle",
    "stiffness_curve",
    "tangent_stiffness",
    "Chain",
    "SymbolicModel",
    "LoadPath",
    "clear_caches",
    "Circle",
    "Closure",
    "Contact",
    "Gravity",
    "HalfPlane",
    "Mechanism",
    "Spring",
    "EquilibriumProblem",
    "EquilibriumResult",
    "FLEXURE_MODELS",
    "Flexure",
    "Force",
    "Link",
    "LoadError",
    "ModelError",
    "Moment",
    "Pin",
    "Point",
    "Pose",
    "ScCasadiError",
    "ScenarioError",
    "SolverReport",
    "Tendon",
    "__version__",
    "SweepResult",
    "solve_equilibrium",
    "sweep_equilibrium",
]
