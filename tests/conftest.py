"""Shared test helpers: unit cantilevers in the paper's nondimensional form (L = 1, EI = 1)."""

from sc_casadi.reference.studies import cantilever

__all__ = ["cantilever"]
