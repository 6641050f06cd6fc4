"""Default options of the analyses, importable without the solvers.

The analysis functions use them as their keyword defaults and the scenario format
(:mod:`sc_casadi.scenario.schema`) states them, so that a scenario and a Python call mean
the same thing without the number being written twice, and validating a file does not
import the solvers.
"""

__all__ = ["PERTURBATION_MODE", "PERTURBATION_AMPLITUDE", "PATH_NUM"]

# buckled_guess: the buckling mode to displace rest along, and its amplitude (rad).
PERTURBATION_MODE = 1
PERTURBATION_AMPLITUDE = 0.2
# buckling_path: load factors along the path.
PATH_NUM = 50
