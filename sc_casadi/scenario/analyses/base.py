"""The analysis kind: what one key of a scenario's ``analyses`` list means, in one class.

A kind holds its scenario-file schema fragment, its results.json entry schema, how it runs,
the command line's summary lines of its entry, its lines comparing variants, and its plots.
The runner, the summary and the plots look kinds up here by the entry's ``type``.
"""

from ...errors import ScenarioError
from ...plotting.spatial import spatial_entry_figure
from ..schema import ANALYSIS
from ..yamlio import raise_all

__all__ = ["AnalysisKind", "REGISTRY", "register", "kind", "state_word", "note_lines",
           "check_analyses"]

# name -> AnalysisKind instance, in the order of the schema's ANALYSIS one-of (the summary's
# tables comparing variants come in this order), then any other kind in registration order.
REGISTRY = {}


class AnalysisKind:
    """One analysis kind. Subclass it, set the attributes, and :func:`register` an instance.

    Attributes
    ----------
    name : str
        The key in the scenario file (``equilibrium``) and the entry's ``type``.
    spec : dict
        Its options' JSON Schema fragment (from :mod:`sc_casadi.scenario.schema`).
    result_schema : dict
        Its results.json entry's JSON Schema fragment (likewise).
    plot_data_key : str or None
        The entry key whose presence means a failed analysis still has something to draw.
    options : callable or None
        Its options completed, ``options(opts, path, refs)``: the kind's function of
        :data:`sc_casadi.scenario.options.OPTIONS`, which the builder calls (None: the
        options as written).
    """

    name = None
    spec = None
    result_schema = None
    plot_data_key = None
    options = None

    def check(self, scenario, analysis):
        """Check ``analysis`` of ``scenario`` beyond what the schema and the builder check,
        without running anything (``sc-casadi validate``): raise a
        :class:`~sc_casadi.errors.ScenarioError` at the key path and line, with the fix --
        the message the analysis would fail with when run. Default: nothing to check.

        A kind that implements it marks its schema fragment ``"x-check": True``
        (:func:`~sc_casadi.scenario.schema.has_check`): ``sc-casadi validate`` imports no
        analysis machinery unless a file has such an analysis.
        """
        return None

    def run(self, runner, analysis):
        """Run ``analysis`` with ``runner`` (a :class:`~sc_casadi.scenario.run.Runner`).

        Returns
        -------
        raw : object
            The result object(s), kept in :attr:`RunResult.raw`.
        entry : dict
            The results.json entry (``type``, ``converged``, ``message``, ...); the runner
            makes it JSON-ready afterwards.
        """
        raise NotImplementedError(f"the {self.name} analysis does not run")

    def summary_lines(self, entry, length_unit, force_unit, label=None):
        """The command line's summary of ``entry``: a head line, key numbers, its note.

        ``label`` starts the head line (default the kind's name; the command line passes
        ``[1] equilibrium``). This default prints the state and the note only.
        """
        label = self.name if label is None else label
        return [f"{label}: {state_word(entry)}"] + note_lines(entry)

    def comparison_lines(self, variants, index, length_unit, force_unit):
        """Lines comparing analysis ``index`` across the results' ``variants`` (default none)."""
        return []

    def plots(self, scenario, entry, title):
        """Zero-argument callables, each making one figure of ``entry`` (or None: nothing to
        draw), one PNG file each; none for a failed analysis without data.

        The figures are made later, maybe in worker processes, hence callables; the
        callables must not need anything but what they close over.
        """
        if not entry.get("converged") and not entry.get(self.plot_data_key or ""):
            return []
        if getattr(scenario.chain, "space", "") == "spatial":  # the 3-D view, projections
            return [lambda: spatial_entry_figure(scenario, entry, title)]
        return [lambda: self.figure(scenario, entry, title)]

    def outputs(self, scenario, entry, analysis_index, stem):
        """Files to write beside results.json: ``({entry key: (file name, text)}, note)``,
        the file name starting ``stem`` (``02-design``); the runner's writer
        (:func:`~sc_casadi.scenario.outputs.write_outputs`) writes them and puts each name
        in the entry under its key; a note joins the entry's message. Default: none."""
        return {}, ""

    def figure(self, scenario, entry, title):
        """The figure of ``entry`` (a matplotlib Figure), or None if there is nothing to draw."""
        return None


def register(instance):
    """Add ``instance`` (an :class:`AnalysisKind`) to :data:`REGISTRY`; return it."""
    if not isinstance(instance, AnalysisKind) or not instance.name:
        raise TypeError(f"not a named AnalysisKind: {instance!r}")
    if instance.name in REGISTRY:
        raise ValueError(f"the analysis kind {instance.name!r} is already registered")
    REGISTRY[instance.name] = instance
    order = list(ANALYSIS["properties"])
    ranked = sorted(REGISTRY.items(),
                    key=lambda item: order.index(item[0]) if item[0] in order else len(order))
    REGISTRY.clear()
    REGISTRY.update(ranked)
    return instance


def kind(name):
    """The registered :class:`AnalysisKind` called ``name`` (a KeyError names the known)."""
    try:
        return REGISTRY[name]
    except KeyError:
        raise KeyError(f"no analysis kind {name!r}; known: {', '.join(REGISTRY)}") from None


def state_word(entry):
    """``converged`` or ``FAILED``."""
    return "converged" if entry["converged"] else "FAILED"


def note_lines(entry):
    """The entry's message as an indented note line, if it has one."""
    return [f"     note: {entry['message']}"] if entry.get("message") else []


def check_analyses(scenario):
    """Every analysis of ``scenario`` checked by its kind (:meth:`AnalysisKind.check`): the
    first problem in file order raised as a ScenarioError, the others in its ``more``."""
    errors = []
    for analysis in scenario.analyses:
        try:
            kind(analysis.kind).check(scenario, analysis)
        except ScenarioError as exc:
            errors.append(exc)
    # Every variant runs the analyses on its own data: checked as run will check it.
    for v in scenario.variants if not errors else ():
        for analysis in v.scenario.analyses:
            try:
                kind(analysis.kind).check(v.scenario, analysis)
            except ScenarioError as exc:
                errors.append(ScenarioError(f"in variant {v.name!r}: {exc.reason}",
                                            path=exc.path, line=exc.line, file=exc.file))
    raise_all(errors)
