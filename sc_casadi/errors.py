"""Exception hierarchy.

Every error the toolbox raises for bad input subclasses :class:`ValueError` or
:class:`TypeError`, so callers can catch the usual built-ins; trouble inside a solver
is not an exception but a result with ``converged = False`` and a reason.
"""

__all__ = ["ScCasadiError", "ModelError", "LoadError", "ScenarioError"]


class ScCasadiError(Exception):
    """Base class of every exception raised on purpose by sc_casadi."""


class ModelError(ScCasadiError, ValueError):
    """A mechanism description is physically meaningless or inconsistent.

    The message names the offending element or point, the value, and what is expected.

    Attributes
    ----------
    subject : tuple
        What it is about, when that is one named item: ``(kind, name, key...)``, e.g.
        ``("point", "mid", "s")`` or ``("constraint", "floor")``, so the scenario layer can
        report it at that item's key path and line; empty otherwise.
    """

    def __init__(self, message, *, subject=()):
        super().__init__(message)
        self.subject = tuple(subject)


class LoadError(ScCasadiError, ValueError):
    """A load refers to a point or frame that does not exist, or has an invalid value."""


class ScenarioError(ScCasadiError, ValueError):
    """A scenario file is invalid.

    Attributes
    ----------
    path : str
        The key path of the offending entry, for example ``model.chain[2].flexure.length``.
    line : int or None
        The 1-based line in the file where YAML locates the entry.
    file : str or None
        The scenario file.
    """

    def __init__(self, message, *, path="", line=None, file=None):
        self.path = path
        self.line = line
        self.file = file
        self.reason = message
        where = file or "<scenario>"
        if line is not None:
            where += f":{line}"
        if path:
            where += f": {path}"
        super().__init__(f"{where}: {message}")
