"""The solver layer's option words and bounds, importable without the solvers.

The scenario format (:mod:`sc_casadi.scenario.schema`) states them, and validating a file
must not import IPOPT's problems or scipy's sparse solvers (``sc-casadi validate``'s
start-up time). ``solve.formulation`` takes :data:`FORMULATIONS` from here;
``solve.path.MAX_STEPS`` must equal :data:`MAX_STEPS` (``tests/test_solver_layer.py``
checks it).
"""

__all__ = ["FORMULATIONS", "MAX_STEPS"]

# The formulations problem_for picks from ("auto": by the chain's length).
FORMULATIONS = ("auto", "nested", "sparse")
# The most load steps a load path takes.
MAX_STEPS = 2000
