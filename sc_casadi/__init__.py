"""sc_casadi: large-deflection statics of flexure-jointed mechanisms.

The smooth curvature model (Odhner & Dollar) in CasADi: flexures as joints with a few
Legendre curvature coordinates, composed with rigid links and pins in SE(2) chains;
equilibrium by IPOPT with exact derivatives, stiffness, buckling, and a YAML runner.
"""

from .batch import BatchResult, BatchSolver
from .buckling import (
    BucklingResult,
    CriticalPoint,
    PathResult,
    buckled_guess,
    buckling_loads,
    buckling_path,
    stiffness_curve,
)
from .chain import Chain, ChainModel, Point, Pose
from .constraints import Circle, Closure, Contact, HalfPlane
from .elastica import ElasticaError, ElasticaSolution, solve_elastica, solve_elastica_for_tip_angle
from .equilibrium import (
    EquilibriumProblem,
    EquilibriumResult,
    SolverReport,
    SweepResult,
    solve_equilibrium,
    sweep_equilibrium,
)
from .errors import LoadError, ModelError, ScCasadiError, ScenarioError
from .flexure import FLEXURE_MODELS, Flexure
from .links import Link, Pin
from .loads import Force, Gravity, Moment, Tendon
from .mechanism import Mechanism, Spring
from .stiffness import StiffnessResult, tangent_stiffness

__version__ = "0.1.0"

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
    "ChainModel",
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
