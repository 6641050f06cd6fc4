r"""The one step controller of every walk along the load factor.

The load path (:meth:`LoadPath.advance <sc_casadi.solve.path.LoadPath.advance>`: the
Newton phase and the adaptive IPOPT phase of a load step) and the continuation of a branch
through buckling and past it (:meth:`Branch.step <sc_casadi.solve.continuation.Branch.step>`,
which :func:`sc_casadi.buckling_path` walks) are one engine, :func:`walk`: from where the
walk stands, a trial position one :class:`Stepper` step ahead (never past the target); the
walker's ``attempt`` predicts, corrects and checks the step there (its own formulation's
solve and checks: Newton or IPOPT on the minimum, Newton on the stationary point, the
motion of the frames, the count of unstable directions) and says whether it is accepted
and whether the next step may grow; the stepper doubles the step after an accepted one
(up to its largest), halves it after a refused one, and the walk stalls where a refused
step is already the smallest. A walker keeps its own state; the walk and the stepper keep
only the position and the step.

Examples
--------
>>> stepper = Stepper(1.0, smallest=1 / 8)
>>> tried = []
>>> def attempt(at, trial):          # refuses any step longer than 0.3
...     tried.append(trial)
...     return trial - at <= 0.3, True
>>> walk(stepper, 0.0, 1.0, attempt)
(1.0, True)
>>> [round(t, 4) for t in tried]
[1.0, 0.5, 0.25, 0.75, 0.5, 1.0, 0.75, 1.0]
"""

import math

__all__ = ["Stepper", "walk", "along"]


class Stepper:
    """The step size of a walk: doubled after an accepted step (up to ``largest``), halved
    after a refused one, and the walk stalled where a refused step is at most ``smallest``.

    Parameters
    ----------
    size : float
        The first step (in the walk's units: a fraction of a span, or the load factor).
    smallest, largest : float
    """

    def __init__(self, size, smallest, largest=math.inf):
        self.size, self.smallest, self.largest = float(size), float(smallest), float(largest)

    def succeeded(self, grow=True):
        """After an accepted step: double the next (where ``grow``), at most ``largest``."""
        if grow:
            self.size = min(2 * self.size, self.largest)

    def failed(self):
        """After a refused step: False where it was already the smallest (the walk stalls),
        else True with the step halved."""
        if self.size <= self.smallest:
            return False
        self.size /= 2
        return True


def along(at, size, target, direction):
    """The trial position ``size`` from ``at`` towards ``target``, the target itself where
    that is no farther (the default rule of :func:`walk`)."""
    return target if size >= abs(target - at) else at + size * direction


def walk(stepper, start, target, attempt, *, stop=None, position=along):
    """Walk from ``start`` to ``target`` in the steps of ``stepper``.

    ``attempt(at, trial) -> (accepted, grow)`` tries the step from ``at`` to ``trial`` (the
    walker's predictor, corrector and checks; an accepted step is the walker's new point);
    ``stop()``, asked before each step, ends the walk where it is True;
    ``position(at, size, target, direction)`` gives the trial position (:func:`along`).
    Returns ``(at, reached)``: where the walk stands and whether it reached ``target``
    (False: it stalled, its smallest step refused, or was stopped).
    """
    at = start
    direction = 1.0 if target >= start else -1.0
    while (at - target) * direction < 0:
        if stop is not None and stop():
            return at, False
        trial = position(at, stepper.size, target, direction)
        accepted, grow = attempt(at, trial)
        if accepted:
            at = trial
            stepper.succeeded(grow)
        elif not stepper.failed():
            return at, False
    return at, True
