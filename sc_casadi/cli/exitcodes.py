"""The exit status of ``sc-casadi``: one table, from which the ``--help`` epilog and the
command-line module's docstring are both written (so the two cannot disagree)."""

import textwrap
from collections import namedtuple

__all__ = ["ExitCode", "EXIT_CODES", "EXIT_OK", "EXIT_FAILED", "EXIT_INVALID", "EXIT_INTERNAL",
           "EXIT_INTERRUPTED", "exit_status_text"]

ExitCode = namedtuple("ExitCode", "code name meaning")

EXIT_CODES = (
    ExitCode(0, "EXIT_OK", "every analysis succeeded (validate: the file is valid)"),
    ExitCode(1, "EXIT_FAILED", "the input is valid but an analysis failed (results.json and "
                               "stderr say which and why)"),
    ExitCode(2, "EXIT_INVALID", "invalid input: the scenario file (the message names the file, "
                                "the key path, the line and what is expected) or a command-line "
                                "argument"),
    ExitCode(3, "EXIT_INTERNAL", "internal error: a bug in sc_casadi (one line on stderr; "
                                 "SC_CASADI_DEBUG=1 shows the traceback); results.json is still "
                                 "written when the analyses ran"),
    ExitCode(130, "EXIT_INTERRUPTED", "interrupted (Ctrl-C)"),
)

EXIT_OK, EXIT_FAILED, EXIT_INVALID, EXIT_INTERNAL, EXIT_INTERRUPTED = (
    c.code for c in EXIT_CODES)


def exit_status_text(indent="", width=96):
    """The table as aligned text lines (``0    every analysis ...``), wrapped at ``width``."""
    lines = []
    for c in EXIT_CODES:
        head = f"{indent}{c.code:<4} "
        lines += textwrap.wrap(c.meaning, width, initial_indent=head,
                               subsequent_indent=" " * len(head), break_on_hyphens=False)
    return "\n".join(lines)
