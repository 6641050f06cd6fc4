"""The ``design`` analysis: optimal statics (:func:`~sc_casadi.analysis.design.optimize_design`)
of the scenario's mechanism under its load cases (load factors of its loads), verified by
loading the optimum from rest; its figures (the shapes before and after, the iterations) and
the optimised scenario, written beside results.json (:meth:`DesignKind.outputs`).

One module per idea: :mod:`~sc_casadi.scenario.analyses.design.spec` reads the analysis from
the file (the variables' key paths mapped to the model's names, every key checked where the
file writes it), :mod:`~sc_casadi.scenario.analyses.design.kind` runs it (the results entry
in the file's words and units, the summary, the figures) and
:mod:`~sc_casadi.scenario.analyses.design.optimised` writes the optimised scenario.
"""

from .kind import DESIGN_VARIANTS_LIMIT, DesignKind, file_words
from .optimised import optimised_text, refined_n_sets, scenario_sets
from .spec import DesignSpec, design_keys, design_spec, engine_values

__all__ = ["DesignKind", "DesignSpec", "design_keys", "design_spec", "engine_values",
           "scenario_sets", "refined_n_sets", "optimised_text", "file_words",
           "DESIGN_VARIANTS_LIMIT"]
