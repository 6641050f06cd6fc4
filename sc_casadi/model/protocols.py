"""The interfaces every element, load and constraint implements (``typing.Protocol``).

The symbolic builder, the solvers and the scenario layer talk to these methods only, never
to a concrete class: a new element, load or constraint is one module implementing its
protocol plus a registration where the scenario format names it.
"""

from typing import Protocol, runtime_checkable

__all__ = ["Element", "Load", "Constraint"]


@runtime_checkable
class Element(Protocol):
    """A chain element: maps its proximal frame to the frame at its far end (its ``name``).

    ``transform(q, p)`` is the SE(2) pose ``(x, y, angle)`` of the far frame in the proximal
    one, ``energy(q, p)`` the elastic energy, ``first_moment(q, p)`` the mass and its first
    moment in the proximal frame; ``q`` the element's ``nq`` coordinates, ``p`` its
    ``n_parameters`` numbers in the order of :meth:`parameters`.
    """

    name: str
    kind: str
    nq: int
    n_parameters: int
    has_length: bool  # its first parameter is a length (counts in the mechanism's size)

    def structure(self): ...

    def parameters(self): ...

    def rest(self): ...

    def transform(self, q, p): ...

    def energy(self, q, p): ...

    def first_moment(self, q, p): ...

    def elastic_scale(self) -> float:
        """Energy per rad^2 of its coordinates (0 for a rigid or free element)."""

    def extent(self) -> float:
        """Its length along the chain (0 for a pin)."""


@runtime_checkable
class Load(Protocol):
    """A conservative load: ``potential(model, v)`` is its potential energy in the symbolic
    model for load values ``v`` (the numbers of :meth:`values`, scaled by the load factor)."""

    kind: str

    @property
    def points_used(self):
        """Names it refers to that may be points (a moment's frame may name one)."""

    def check(self, assembly): ...

    def values(self): ...

    def with_values(self, v):
        """The same load with new values ``v`` (the inverse of :meth:`values`)."""

    def structure(self): ...

    def potential(self, model, v): ...


@runtime_checkable
class Constraint(Protocol):
    """A closure or contact between two points: ``size`` residuals, equalities or not."""

    size: int
    equality: bool
    n_parameters: int

    @property
    def points_used(self): ...

    @property
    def frames_used(self): ...

    def structure(self): ...

    def parameters(self): ...

    def partner(self, frames, points): ...

    def residual(self, pa, pb, p): ...

    def is_angle(self): ...

    def reaction_entry(self, residual, force, active) -> dict:
        """The kind-specific part of its ``reactions`` entry."""
