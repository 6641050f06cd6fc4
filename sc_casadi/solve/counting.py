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

import casadi as ca

__all__ = ["CountedFunction", "counted"]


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
