"""Public names loaded on first use (PEP 562), for start-up time: ``sc-casadi validate``
should not pay for the solvers, nor ``import sc_casadi`` for the scenario layer."""

import importlib

__all__ = ["lazy_facade"]


def lazy_facade(package, table, namespace, names):
    """``(__getattr__, __dir__)`` of a package whose names ``table`` maps to the submodules
    that define them (imported on first use and kept in ``namespace``, its globals)."""

    def __getattr__(name):
        module = table.get(name)
        if module is None:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        value = getattr(importlib.import_module("." + module, package), name)
        namespace[name] = value
        return value

    def __dir__():
        return sorted(set(namespace) | set(names))

    return __getattr__, __dir__
