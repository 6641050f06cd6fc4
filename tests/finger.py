"""Kept only for benchmarks/throughput.py, which imports it from tests/ (through
benchmarks/common.import_tests_module): the tests themselves take the finger from
sc_casadi.validation.paper. Remove it once the benchmark imports the library."""

from sc_casadi.validation import paper
from sc_casadi.validation.paper import finger

__all__ = ["finger", "finger_loads"]


def finger_loads(pad_force=True):
    """The paper's tendon and, by default, its pad force (paper.finger_loads)."""
    return paper.finger_loads(pad_force)
