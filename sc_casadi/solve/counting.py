"""Counting a Function's evaluations inside a compiled kernel: how many exact Hessians a
Newton path takes (:func:`~sc_casadi.solve.newton.newton_path` strings an MX step as it
strings an SX one), for the tests and ``benchmarks/spatial.py``.

:func:`counted` wraps a Function in a ``casadi.Callback`` that evaluates it numerically and
counts its calls, as an MX Function of the same names and sparsities: a kernel built from
it runs in CasADi's virtual machine, each call through Python (a measurement of the count,
not of the time).

Examples
--------
>>> import casadi as ca
>>> x = ca.SX.sym("x")
>>> counter, square = counted(ca.Function("square", [x], [x ** 2], ["x"], ["y"]))
>>> y = ca.MX.sym("y")
>>> twice = ca.Function("twice", [y], [square(square(y))])
>>> float(twice(3.0)), counter.calls
(81.0, 2)
"""

import contextlib

import casadi as ca

from ..cache import clear_caches

__all__ = ["CountedFunction", "counted", "counting_kernels"]


class CountedFunction(ca.Callback):
    """``f`` evaluated numerically, its calls counted in :attr:`calls`."""

    def __init__(self, f):
        ca.Callback.__init__(self)
        self.f, self.calls = f, 0
        self.construct(f"counted_{f.name()}", {})

    def get_n_in(self):
        return self.f.n_in()

    def get_n_out(self):
        return self.f.n_out()

    def get_sparsity_in(self, i):
        return self.f.sparsity_in(i)

    def get_sparsity_out(self, i):
        return self.f.sparsity_out(i)

    def get_name_in(self, i):
        return self.f.name_in(i)

    def get_name_out(self, i):
        return self.f.name_out(i)

    def eval(self, args):
        self.calls += 1
        return self.f.call(args)


def counted(f):
    """``(counter, g)``: ``g`` an MX Function of ``f``'s names whose calls ``counter``
    (:class:`CountedFunction`) counts; keep ``counter`` alive while ``g`` is used."""
    counter = CountedFunction(f)
    ins = [ca.MX.sym(f.name_in(i), f.sparsity_in(i)) for i in range(f.n_in())]
    return counter, ca.Function(f.name(), ins, counter.call(ins), f.name_in(), f.name_out())


class Tally:
    """The calls of the counted Functions a block built, by Function name (:meth:`calls`)."""

    def __init__(self):
        self.counters = {}

    def calls(self, name):
        """How often the Functions named ``name`` were evaluated so far (0: none built)."""
        return sum(c.calls for c in self.counters.get(name, ()))


@contextlib.contextmanager
def counting_kernels(module):
    """Within the block, every Function ``module`` (:mod:`~sc_casadi.solve.batch`) merges
    for a kernel (its ``with_common_subexpressions``: the increment, the verdict, the chord
    step) is built counted (:func:`counted`): yields a :class:`Tally`. The process's caches
    are cleared on entry and on exit, so the kernels built inside are of counted Functions
    and none outlives the block. (A kernel of counted Functions runs in CasADi's virtual
    machine, each call through Python: for counting, not for timing.)"""
    merge = module.with_common_subexpressions
    tally = Tally()

    def counting(f):
        counter, g = counted(merge(f))
        tally.counters.setdefault(f.name(), []).append(counter)
        return g

    clear_caches()
    module.with_common_subexpressions = counting
    try:
        yield tally
    finally:
        module.with_common_subexpressions = merge
        clear_caches()
