"""Ctrl-C during a solve: deferred to a safe point, then raised as KeyboardInterrupt.

CasADi's IPOPT interface catches the KeyboardInterrupt that SIGINT raises inside a solve and
only returns a failed status (``NonIpopt_Exception_Thrown``), so a sweep would go on and the
run end as if nothing had happened; and a KeyboardInterrupt raised inside one of CasADi's
conversions comes out as a ``SystemError``. So while a solve or a load path runs
(:class:`deferred`), SIGINT only notes itself, and :func:`check` (after every IPOPT solve and
every load step) raises the KeyboardInterrupt. Only in the main thread, and only over
Python's own handler (a program that installed its own keeps it).

Examples
--------
>>> from sc_casadi.solve.interrupt import check, deferred
>>> with deferred():
...     check()  # nothing pending: returns
"""

import _signal  # signal's C module: the same calls without the enum conversions (~10 us)
import signal
import threading

__all__ = ["deferred", "check"]

SIGINT = int(signal.SIGINT)


class _Pending:
    """Whether a SIGINT arrived inside :class:`deferred` and has not been raised yet."""

    signalled = False


def _note(signum, frame):
    _Pending.signalled = True


def check():
    """Raise KeyboardInterrupt if Ctrl-C was pressed since the last check."""
    if _Pending.signalled:
        _Pending.signalled = False
        raise KeyboardInterrupt


class deferred:  # noqa: N801 - used as a function: ``with deferred():``
    """Within, SIGINT is noted rather than raised where it lands; :func:`check` raises it,
    and so does leaving the block (a class, not a generator: it wraps every solve, and
    contextlib's machinery cost more than the rest of it)."""

    __slots__ = ("owned",)

    def __enter__(self):
        # Not ours to change outside the main thread, over another program's handler, or
        # inside an enclosing block (the handler is already ours).
        self.owned = (threading.current_thread() is threading.main_thread()
                      and _signal.getsignal(SIGINT) is signal.default_int_handler)
        if self.owned:
            _Pending.signalled = False
            _signal.signal(SIGINT, _note)
        return self

    def __exit__(self, kind, value, traceback):
        if self.owned:
            _signal.signal(SIGINT, signal.default_int_handler)
            if kind is None:
                check()
        return False
