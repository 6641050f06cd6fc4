"""Default options of the analyses, importable without the solvers.

The analysis functions use them as their keyword defaults and the scenario format
(:mod:`sc_casadi.scenario.schema`) states them, so that a scenario and a Python call mean
the same thing without the number being written twice, and validating a file does not
import the solvers.
"""

from ..model.flexure import REFINE_BY

__all__ = ["PERTURBATION_MODE", "PERTURBATION_AMPLITUDE", "PATH_NUM", "DEFAULT_TOLERANCE",
           "MAX_AUTO_TERMS", "REFINE_BY", "ESTIMATE_FACTOR", "STRESS_SAMPLES",
           "SPATIAL_STATIONS"]

# buckled_guess: the buckling mode to displace rest along, and its amplitude (rad).
PERTURBATION_MODE = 1
PERTURBATION_AMPLITUDE = 0.2
# buckling_path: load factors along the path.
PATH_NUM = 50
# The truncation estimate (analysis/accuracy.py): positions as a fraction of the mechanism's
# length, angles in rad: 1e-3 is 0.1 % of the length and 0.057 deg, the accuracy a designer
# reads a deflection to; where n: auto stops. REFINE_BY, the terms added for the estimate,
# is the model layer's (sc_casadi.model.flexure: the contact solve refines by it too).
DEFAULT_TOLERANCE = 1e-3
MAX_AUTO_TERMS = 24
# The documented bound of estimate / true error where the error falls spectrally (tested,
# tests/test_loads_along_flexures.py): within the tolerance means this times each estimate is.
ESTIMATE_FACTOR = 2.0
# A design's stress bound (analysis/design/stress_bound.py): the sections along a flexure
# where it is imposed (ends included), and the stations along a spatial flexure where its
# verified peak is measured (as its results' max_stress).
STRESS_SAMPLES = 33
SPATIAL_STATIONS = 401
