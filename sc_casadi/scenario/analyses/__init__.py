"""The analysis kinds: one module per kind (its options, run, results entry, summary lines and
plots in one :class:`AnalysisKind` class), registered on import, kept in the schema's order.

Examples
--------
>>> from sc_casadi.scenario.analyses import REGISTRY, kind
>>> list(REGISTRY)
['equilibrium', 'stiffness', 'buckling', 'sweep', 'design']
>>> kind("buckling").result_schema["properties"]["type"]["const"]
'buckling'
"""

from . import buckling, design, equilibrium, stiffness, sweep  # noqa: F401 - each registers
from .base import (
    REGISTRY,
    AnalysisKind,
    check_analyses,
    kind,
    note_lines,
    register,
    state_word,
)
from .buckling import BucklingKind
from .design import DesignKind
from .equilibrium import EquilibriumKind
from .stiffness import StiffnessKind
from .sweep import SweepKind

__all__ = ["AnalysisKind", "REGISTRY", "register", "kind", "state_word", "note_lines",
           "check_analyses",
           "EquilibriumKind", "StiffnessKind", "BucklingKind", "SweepKind", "DesignKind"]
