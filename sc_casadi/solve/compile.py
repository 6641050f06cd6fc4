"""The persistent compile cache: CasADi functions as C, compiled once per machine.

:func:`compile_function` generates the C code of a ``casadi.Function``, compiles it with the
system C compiler into a shared library and loads it with ``casadi.external``. The library is
kept in the user cache folder (``platformdirs.user_cache_dir("sc_casadi")``, e.g.
``~/.cache/sc_casadi`` on Linux; ``$SC_CASADI_CACHE`` overrides it), named by a hash of
everything the binary depends on: the generated code, the CasADi version, the compiler's
path and ``--version`` text, and the flags. A second process that needs the same kernel
loads it at once, without compiling.

Several processes may compile at once: each writes its own uniquely named temporary files
and moves the finished library into place with one atomic rename, under a per-library lock
file where the platform has ``fcntl`` (so the second process waits for the first rather
than compiling again). A reader never sees half a library.

Without a working C compiler nothing fails: :func:`compile_function` returns ``None`` and
the caller keeps CasADi's virtual machine; :func:`compiler_note` says why.

``sc-casadi cache info`` prints :func:`cache_info`, ``sc-casadi cache clear`` calls
:func:`clear_disk_cache`.

Examples
--------
>>> from sc_casadi.solve.compile import cache_info
>>> sorted(cache_info())
['bytes', 'compiler', 'compiler_version', 'folder', 'libraries', 'note']
"""

import contextlib
import hashlib
import os
import re
import shlex
import shutil
import subprocess
import sys
import tempfile
import time
from collections.abc import Sequence
from pathlib import Path

import casadi as ca
import platformdirs

from ..cache import cached

try:  # POSIX: a lock file makes a second compiler wait for the first
    import fcntl
except ImportError:  # pragma: no cover - Windows: unique names and the atomic rename only
    fcntl = None

__all__ = ["compile_function", "cache_dir", "cache_info", "clear_disk_cache", "find_compiler",
           "compiler_version", "compiler_note", "library_key", "DEFAULT_FLAGS", "ENV"]

ENV = "SC_CASADI_CACHE"
DEFAULT_FLAGS = ("-O2",)
SUFFIX = ".dll" if sys.platform == "win32" else ".so"
# What this module writes: <function name>_<20 hex digits>.so, its .lock, and temporaries.
_LIBRARY = re.compile(r"^.+_[0-9a-f]{20}\.(so|dylib|dll)$")
_SCRATCH = re.compile(r"^(.+_[0-9a-f]{20}\.(so|dylib|dll)\.lock|sc-build-.+)$")


def cache_dir(create: bool = True) -> Path:
    """The folder of compiled libraries: ``$SC_CASADI_CACHE``, else the user cache folder.

    With ``create``, the folder is made if missing; if it cannot be, a folder in the system's
    temporary directory is used instead.
    """
    root = Path(os.environ.get(ENV) or platformdirs.user_cache_dir("sc_casadi", appauthor=False))
    if not create:
        return root
    try:
        root.mkdir(parents=True, exist_ok=True)
        return root
    except OSError:
        path = Path(tempfile.gettempdir()) / "sc_casadi_cache"
        path.mkdir(exist_ok=True)
        return path


def find_compiler() -> list[str] | None:
    """The C compiler command: ``$CC`` (may carry words, e.g. ``ccache gcc``), else ``cc``,
    ``gcc`` or ``clang`` on the path; ``None`` when there is none."""
    cc = os.environ.get("CC")
    if cc and cc.strip():
        words = shlex.split(cc)
        exe = shutil.which(words[0])
        return [exe, *words[1:]] if exe else None
    for name in ("cc", "gcc", "clang"):
        exe = shutil.which(name)
        if exe:
            return [exe]
    return None


def compiler_version(compiler: Sequence[str]) -> str | None:
    """The first line of ``compiler --version`` (``None`` if it does not run): part of the
    key, so an upgraded compiler builds anew."""

    def build():
        try:
            done = subprocess.run([*compiler, "--version"], capture_output=True, text=True,
                                  timeout=30)
        except (OSError, subprocess.SubprocessError):
            return None
        if done.returncode != 0:
            return None
        lines = (done.stdout or done.stderr).strip().splitlines()
        return lines[0] if lines else ""

    return cached("compile.compiler_version", tuple(compiler), build)


def compiler_note() -> str:
    """Empty when a C compiler is found; else why kernels run in CasADi's virtual machine."""
    compiler = find_compiler()
    if compiler is None:
        return ("no C compiler found ($CC, cc, gcc or clang): compiled kernels run in "
                "CasADi's virtual machine instead (slower, same answers)")
    if compiler_version(compiler) is None:
        return (f"the C compiler {shlex.join(compiler)} does not run: compiled kernels run in "
                "CasADi's virtual machine instead (slower, same answers)")
    return ""


def library_key(code: str, compiler: Sequence[str], version: str, flags: Sequence[str]) -> str:
    """The hash naming a library: code, CasADi version, compiler path and version, flags."""
    text = "\0".join([code, ca.__version__, shlex.join(compiler), version, shlex.join(flags)])
    return hashlib.sha256(text.encode()).hexdigest()[:20]


@contextlib.contextmanager
def _locked(path):
    """Hold an exclusive lock on ``path`` (a lock file) where ``fcntl`` exists."""
    if fcntl is None:
        yield
        return
    with open(path, "a") as handle:
        fcntl.flock(handle, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(handle, fcntl.LOCK_UN)


def compile_function(f: ca.Function, flags: Sequence[str] = DEFAULT_FLAGS) -> ca.Function | None:
    """``f`` as C, compiled into a shared library of the disk cache and loaded.

    Returns the compiled ``casadi.external`` Function, or ``None`` when no C compiler works
    (the caller then keeps the CasADi virtual machine; :func:`compiler_note` says why).
    """
    compiler = find_compiler()
    if compiler is None:
        return None
    version = compiler_version(compiler)
    if version is None:
        return None
    cg = ca.CodeGenerator(f.name() + ".c", {"with_header": False})
    cg.add(f)
    code = cg.dump()
    try:
        folder = cache_dir()
        lib = folder / f"{f.name()}_{library_key(code, compiler, version, flags)}{SUFFIX}"
        if not lib.exists():
            with _locked(lib.with_name(lib.name + ".lock")):
                if not lib.exists():  # another process may have built it while we waited
                    if not _build(code, f.name(), lib, compiler, flags):
                        return None
        return ca.external(f.name(), str(lib))
    except (OSError, RuntimeError):  # an unwritable folder, a library that does not load
        return None


def _build(code, name, lib, compiler, flags):
    """Compile ``code`` into ``lib`` through a unique temporary folder and one rename."""
    with tempfile.TemporaryDirectory(prefix="sc-build-", dir=lib.parent) as tmp:
        src = Path(tmp) / f"{name}.c"
        src.write_text(code)
        out = Path(tmp) / lib.name
        cmd = [*compiler, *flags, "-shared", "-fPIC", str(src), "-o", str(out), "-lm"]
        try:
            done = subprocess.run(cmd, capture_output=True, text=True)
        except OSError:
            return False
        if done.returncode != 0 or not out.exists():
            return False
        os.replace(out, lib)  # atomic: concurrent builders never see half a library
    return True


def _libraries(folder):
    if not folder.is_dir():
        return []
    return [p for p in folder.iterdir() if p.is_file() and _LIBRARY.match(p.name)]


def cache_info() -> dict:
    """The disk cache: its ``folder``, the number of ``libraries`` and their ``bytes``, the
    ``compiler`` command and ``compiler_version`` (``None`` without one) and a ``note``
    (empty when kernels can be compiled)."""
    folder = cache_dir(create=False)
    libs = _libraries(folder)
    compiler = find_compiler()
    return {
        "folder": str(folder),
        "libraries": len(libs),
        "bytes": sum(p.stat().st_size for p in libs),
        "compiler": shlex.join(compiler) if compiler else None,
        "compiler_version": compiler_version(compiler) if compiler else None,
        "note": compiler_note(),
    }


def clear_disk_cache() -> int:
    """Delete the compiled libraries (and leftover lock and build files) of the disk cache;
    returns how many libraries went. Other files in the folder are left alone. A process
    that has a library loaded keeps using it; the next one compiles anew."""
    folder = cache_dir(create=False)
    removed = 0
    for p in _libraries(folder):
        with contextlib.suppress(FileNotFoundError):
            p.unlink()
            removed += 1
    if folder.is_dir():
        stale = time.time() - 3600  # a build folder this old is no running compile's
        for p in folder.iterdir():
            if _SCRATCH.match(p.name) and (p.is_file() or p.stat().st_mtime < stale):
                with contextlib.suppress(OSError):
                    shutil.rmtree(p) if p.is_dir() else p.unlink()
    return removed
