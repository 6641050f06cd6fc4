"""Counting the evaluations of a Function inside a compiled kernel: a ``casadi.Callback``
that evaluates it numerically and counts, wrapped as an MX Function of the same names
(:func:`~sc_casadi.solve.newton.newton_path` strings an MX step as it strings an SX one)."""

import casadi as ca


class Counted(ca.Callback):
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
    counts (keep ``counter`` alive while ``g`` is used)."""
    counter = Counted(f)
    ins = [ca.MX.sym(f.name_in(i), f.sparsity_in(i)) for i in range(f.n_in())]
    return counter, ca.Function(f.name(), ins, counter(*ins), f.name_in(), f.name_out())
