"""The persistent compile cache: CasADi functions as C, compiled once per machine.

:func:`compile_function` generates the C code of a ``casadi.Function``, compiles it with the
system C compiler into a shared library and loads it with ``casadi.external``. The library is
kept in the user cache folder (``platformdirs.user_cache_dir("sc_casadi")``, e.g.
``~/.cache/sc_casadi`` on Linux; ``$SC_CASADI_CACHE`` overrides it), in the subfolder of
this layout (:data:`LAYOUT`: libraries of older layouts are ignored), named by a hash of
everything the binary depends on (:func:`library_key`): the generated code, the CasADi
version, the compiler's path and ``--version`` text, and the flags. A second process that
needs the same kernel loads it at once, without compiling. The flags are an optimisation
level (:func:`flags_for`) and, on a CPU that runs them, :data:`V3_FLAGS`
(:func:`machine_flags`: vector instructions, no fused multiply-add, so the answers stay the
virtual machine's bit for bit).

The cache trusts nothing it did not write (``docs/security.md``):

- **The folder**: used only if it and every folder above it is owned by this user (or
  root) and not writable by others (a shared folder above it needs the sticky bit, as
  ``/tmp`` has). A folder that fails this is refused with a :class:`CacheWarning` and never
  read; kernels then go to a private folder of this process (``tempfile.mkdtemp``: mode
  0700, a fresh random name, removed at exit), never to a fixed name others could create.
- **Each library**: when it is written, a record ``<library>.json`` beside it holds its
  SHA-256 and the key it was built for; before a library is loaded, its bytes are hashed
  and must match the record, the record's key must be this function's key and both files
  must be regular files of this user that no one else may write. A library that fails
  (planted, swapped for another model's, truncated, edited) is never loaded: the function
  is compiled anew (and the pair rewritten), else it runs in CasADi's virtual machine.

Several processes may compile at once: each writes its own uniquely named temporary files
and moves the finished library and then its record into place with atomic renames, under a
per-library lock file where the platform has ``fcntl`` (so the second process waits for the
first rather than compiling again). A reader that sees a library without its record (or a
record of an older library) waits for the lock and checks again.

Without a working C compiler nothing fails: :func:`compile_function` returns ``None`` and
the caller keeps CasADi's virtual machine; :func:`compiler_note` says why.

``sc-casadi cache info`` prints :func:`cache_info`, ``sc-casadi cache clear`` calls
:func:`clear_disk_cache`.

Examples
--------
>>> from sc_casadi.solve.compile import cache_info
>>> sorted(cache_info())
['bytes', 'compiler', 'compiler_version', 'folder', 'libraries', 'note', 'refused']
"""

import atexit
import contextlib
import hashlib
import json
import os
import re
import shlex
import shutil
import stat
import subprocess
import sys
import tempfile
import threading
import time
import warnings
from collections.abc import Sequence
from pathlib import Path

import casadi as ca
import platformdirs

from ..cache import cached

try:  # POSIX: a lock file makes a second compiler wait for the first
    import fcntl
except ImportError:  # pragma: no cover - Windows: unique names and the atomic rename only
    fcntl = None

__all__ = ["compile_function", "compile_code", "compile_later", "PendingLibrary", "cache_dir",
           "cache_info", "clear_disk_cache", "find_compiler", "compiler_version", "compiler_note",
           "library_key", "library_path", "folder_problem",
           "CacheWarning", "DEFAULT_FLAGS", "ENV", "LAYOUT", "LARGE_SOURCE", "LARGE_FLAGS",
           "HUGE_SOURCE", "HUGE_FLAGS", "flags_for", "V3_FLAGS", "cpu_supported",
           "machine_flags"]

ENV = "SC_CASADI_CACHE"
#: The subfolder of this cache layout (libraries with their SHA-256 records): a library of
#: an older layout (no record) is never loaded, and ``cache clear`` removes it.
LAYOUT = "v2"
DEFAULT_FLAGS = ("-O2",)
# C source above this many characters is compiled with LARGE_FLAGS, above HUGE_SOURCE with
# HUGE_FLAGS: gcc's optimising passes grow faster than the code. The spatial n = 4 Newton
# increment as it was (218,000 SX instructions by casadi.hessian, 5 MB of C; the chain rule
# through the steps has since cut it to 141,000) compiled in 54 s of CPU at -O1 (about 40 s
# at -O0; the spatial sweep kernel of 10 MB had not compiled at -O2 in ten minutes), and
# -O1 runs it twice as fast as -O0 (153 against 325 us, benchmarks/spatial.py). The
# largest planar kernels are under 1 MB.
LARGE_SOURCE = 2_000_000
LARGE_FLAGS = ("-O1",)
HUGE_SOURCE = 8_000_000
HUGE_FLAGS = ("-O0",)
# Added to every library's flags where the CPU runs x86-64-v3 code (AVX2, FMA, BMI: Haswell
# and Zen on) and the compiler takes them (machine_flags): the same operations in the same
# order, in wider registers and vector instructions where gcc finds them; -ffp-contract=off
# keeps every a * b + c two roundings (no fused multiply-add, which -march=x86-64-v3 alone
# allows), so the library's answers stay the virtual machine's bit for bit. The spatial
# n = 4 path kernel at -O2: 512 against 619 us a call (1.21x; 606 against 715 us, 1.18x, in
# another run, four workers loading two cores), its outputs the same bit for bit. Part of
# the key like every flag: a CPU without them computes other flags, so it never finds
# (and never loads) a library built with them, even in a shared cache.
V3_FLAGS = ("-march=x86-64-v3", "-ffp-contract=off")
# The instructions -march=x86-64-v3 may emit (/proc/cpuinfo's names; lzcnt is abm on AMD).
_V3_CPU = ("avx", "avx2", "bmi1", "bmi2", "f16c", "fma", "movbe", "xsave")
SUFFIX = ".dll" if sys.platform == "win32" else ".so"
# What this module writes: <function name>_<20 hex digits>.so, its .json record, its .lock,
# and temporaries.
_LIBRARY = re.compile(r"^.+_[0-9a-f]{20}\.(so|dylib|dll)$")
_SCRATCH = re.compile(r"^(.+_[0-9a-f]{20}\.(so|dylib|dll)\.(lock|json)|sc-build-.+)$")
_RECORD_FORMAT = "sc_casadi compiled library 2"


class CacheWarning(UserWarning):
    """A cache folder refused (shared or not this user's): kernels go to a private folder."""


def folder_problem(path) -> str:
    """Why ``path`` is no safe folder for code this process will load ('' when it is).

    Safe: ``path`` is a directory owned by this user, not writable by group or others, and
    every folder above it is owned by this user or root and not writable by others unless
    its sticky bit is set (others may then not rename or remove what is not theirs). Always
    '' where the platform has no owners (Windows).
    """
    if not hasattr(os, "getuid"):  # pragma: no cover - Windows
        return ""
    uid = os.getuid()
    try:
        path = Path(os.path.abspath(path))
        st = os.stat(path)
    except OSError as exc:
        return f"it cannot be read ({exc.strerror or exc})"
    if not stat.S_ISDIR(st.st_mode):
        return "it is not a folder"
    if st.st_uid != uid:
        return f"it belongs to user id {st.st_uid}, not to you (user id {uid})"
    if st.st_mode & 0o022:
        return (f"others may write into it (mode {stat.S_IMODE(st.st_mode):04o}; "
                f"chmod go-w {path} to use it)")
    for parent in path.resolve().parents:
        try:
            pst = os.stat(parent)
        except OSError as exc:
            return f"the folder {parent} above it cannot be read ({exc.strerror or exc})"
        if pst.st_uid not in (uid, 0):
            return f"the folder {parent} above it belongs to user id {pst.st_uid}"
        if pst.st_mode & 0o022 and not pst.st_mode & stat.S_ISVTX:
            return (f"others may write into the folder {parent} above it (mode "
                    f"{stat.S_IMODE(pst.st_mode):04o}, no sticky bit)")
    return ""


_PRIVATE: dict = {}       # root -> this process's private folder, where the root is refused
_WARNED: set = set()
_CHOICE_LOCK = threading.Lock()


def _root():
    return Path(os.environ.get(ENV) or platformdirs.user_cache_dir("sc_casadi",
                                                                    appauthor=False))


def _private_folder(root):
    """This process's private library folder (0700, random name, removed at exit)."""
    path = _PRIVATE.get(root)
    if path is None or not path.is_dir():
        path = _PRIVATE[root] = Path(tempfile.mkdtemp(prefix="sc_casadi-cache-"))
        atexit.register(shutil.rmtree, path, ignore_errors=True)
    return path


def cache_dir(create: bool = True) -> Path:
    """The folder of compiled libraries: ``$SC_CASADI_CACHE/v2``, else the user cache
    folder's ``v2``.

    With ``create``, the folder is made if missing (mode 0700) and checked, on every call
    (:func:`folder_problem`); if it cannot be made or is refused, a private folder of this
    process (``tempfile.mkdtemp``) is used instead, with a :class:`CacheWarning` (once per
    folder and reason). Without ``create``, the configured folder, unchecked.
    """
    root = _root()
    folder = root / LAYOUT
    if not create:
        return folder
    try:
        root.mkdir(mode=0o700, parents=True, exist_ok=True)
        folder.mkdir(mode=0o700, exist_ok=True)
    except OSError as exc:
        problem = f"it cannot be created ({exc.strerror or exc})"
    else:
        problem = folder_problem(folder)
    if not problem:
        return folder
    with _CHOICE_LOCK:
        chosen = _private_folder(str(root))
        if (str(root), problem) not in _WARNED:
            _WARNED.add((str(root), problem))
            named = f"${ENV} = {root}" if os.environ.get(ENV) else str(folder)
            warnings.warn(f"the compile cache folder {named} is refused: {problem}; compiled "
                          f"kernels go to the private folder {chosen} of this process instead "
                          f"(compiled anew in each process)", CacheWarning, stacklevel=2)
    return chosen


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


def cpu_supported() -> bool:
    """Whether this CPU runs ``-march=x86-64-v3`` code (``/proc/cpuinfo``'s flags; False
    where there is none to read, as on macOS and Windows: the plain flags are kept)."""
    try:
        with open("/proc/cpuinfo") as handle:
            text = handle.read()
    except OSError:
        return False
    found = re.search(r"^flags\s*:(.*)$", text, re.M)
    if found is None:
        return False
    flags = set(found.group(1).split())
    return all(f in flags for f in _V3_CPU) and bool({"abm", "lzcnt"} & flags)


def machine_flags(compiler: Sequence[str]) -> tuple:
    """``V3_FLAGS`` where this CPU runs them (:func:`cpu_supported`) and ``compiler`` knows
    them (its ``--version`` line: gcc 11 or later, clang 12 or later), else ``()``: added
    to the flags of every library generated from a function. Read from the version, not
    probed by a compile, so nothing waits on the compiler before a build run apart; a
    compiler that claims the version and refuses the flags fails its builds, and the
    kernels stay in the virtual machine (the same answers, slower).

    >>> machine_flags(["/no/such/cc"])
    ()
    """
    if not cpu_supported():
        return ()
    line = compiler_version(compiler)
    found = re.findall(r"(\d+)\.\d+", line or "")
    if not found:
        return ()
    # gcc's line ends on its version ("gcc (Debian 12.2.0-14) 12.2.0"), clang's begins so
    clang = "clang" in line.lower()
    major = int(found[0] if clang else found[-1])
    return V3_FLAGS if major >= (12 if clang else 11) else ()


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


def flags_for(code: str, flags: Sequence[str] | None = None) -> tuple:
    """The optimisation flags for the C source ``code``: ``flags`` where given, else
    ``DEFAULT_FLAGS``, ``LARGE_FLAGS`` above ``LARGE_SOURCE`` characters, ``HUGE_FLAGS``
    above ``HUGE_SOURCE``. A library generated from a function is built with these and
    :func:`machine_flags`.

    >>> flags_for("int f;"), flags_for("x" * (LARGE_SOURCE + 1)), flags_for("", ["-O3"])
    (('-O2',), ('-O1',), ('-O3',))
    >>> flags_for("x" * (HUGE_SOURCE + 1))
    ('-O0',)
    """
    if flags is not None:
        return tuple(flags)
    if len(code) > HUGE_SOURCE:
        return HUGE_FLAGS
    return LARGE_FLAGS if len(code) > LARGE_SOURCE else DEFAULT_FLAGS


def library_path(f: ca.Function, flags: Sequence[str] | None = None) -> Path | None:
    """Where :func:`compile_function` keeps ``f``'s library (its record: the same name with
    ``.json`` added); ``None`` without a working C compiler. ``flags``: as for
    :func:`compile_function`."""
    found = _code_and_key(f, flags)
    return None if found is None else cache_dir() / _file_name(f.name(), found[1])


def _code_and_key(f, flags):
    compiler = find_compiler()
    if compiler is None:
        return None
    version = compiler_version(compiler)
    if version is None:
        return None
    cg = ca.CodeGenerator(f.name() + ".c", {"with_header": False})
    cg.add(f)
    code = cg.dump()
    flags = flags_for(code, flags) + machine_flags(compiler)
    return code, library_key(code, compiler, version, flags), compiler, flags


def _file_name(name, key):
    return f"{name}_{key}{SUFFIX}"


def compile_function(f: ca.Function, flags: Sequence[str] | None = None) -> ca.Function | None:
    """``f`` as C, compiled into a shared library of the disk cache and loaded.

    ``flags``: the compiler's optimisation flags; by default :func:`flags_for` the code
    (``DEFAULT_FLAGS``, or ``LARGE_FLAGS`` for C above ``LARGE_SOURCE`` characters).

    A library already in the cache is loaded only if its bytes hash to the SHA-256 its
    record holds for this key (see the module docstring); else ``f`` is compiled anew.
    Returns the compiled ``casadi.external`` Function, or ``None`` when no C compiler works
    or the library cannot be written or verified (the caller then keeps the CasADi virtual
    machine; :func:`compiler_note` says why where it is the compiler).
    """
    found = _code_and_key(f, flags)
    if found is None:
        return None
    code, key, compiler, flags = found
    return _load(f.name(), code, key, compiler, flags)


def compile_code(name: str, code: str, flags: Sequence[str], salt: str = "") -> ca.Function | None:
    """The C ``code`` exporting the CasADi function ``name`` (its calling convention),
    compiled with ``flags`` into the disk cache and loaded, as :func:`compile_function`
    does with a function's generated code; ``salt`` goes into the key too (the version of
    whatever wrote ``code``). None without a working compiler, where the compile fails or
    the library cannot be written, verified or loaded."""
    compiler = find_compiler()
    version = None if compiler is None else compiler_version(compiler)
    if version is None:
        return None
    flags = tuple(flags)
    key = library_key(code + "\0" + salt, compiler, version, flags)
    return _load(name, code, key, compiler, flags)


def _load(name, code, key, compiler, flags):
    """The library of ``code`` under ``key`` from the cache, built first where it is not
    there (or not verified), loaded; None where that fails."""
    try:
        folder = cache_dir()
        lib = folder / _file_name(name, key)
        if not _verified(lib, key):
            if not _build_locked(code, name, lib, key, compiler, flags):
                return None
            if folder_problem(folder) or not _verified(lib, key):
                return None
        return ca.external(name, str(lib))
    except (OSError, RuntimeError):  # an unwritable folder, a library that does not load
        return None


class PendingLibrary:
    """A compile :func:`compile_later` started: the library of ``f`` built by a thread of its
    own. :attr:`ready` once the build has ended (or was not needed: the disk cache held the
    library); :meth:`load` then gives the compiled Function (``casadi.external``, on the
    caller's thread), or None where it failed."""

    def __init__(self, name, lib, key, done):
        self._name, self._lib, self._key, self._done = name, lib, key, done

    @property
    def ready(self) -> bool:
        return self._done.is_set()

    def wait(self, timeout: float | None = None) -> bool:
        """Wait up to ``timeout`` seconds (None: until it ends) for the build; whether it
        ended."""
        return self._done.wait(timeout)

    def load(self) -> ca.Function | None:
        """The compiled Function once :attr:`ready` and the library verified, else None."""
        if not self.ready or self._lib is None:
            return None
        try:
            if folder_problem(self._lib.parent) or not _verified(self._lib, self._key):
                return None
            return ca.external(self._name, str(self._lib))
        except (OSError, RuntimeError):
            return None


def compile_later(f: ca.Function, flags: Sequence[str] | None = None) -> PendingLibrary:
    """:func:`compile_function` with the compiler run apart: the C code is generated and its
    key found here (every CasADi call stays on the caller's thread), the library built into
    the disk cache by a daemon thread (a library the cache already holds is not built
    again). Returns the :class:`PendingLibrary`, to :meth:`~PendingLibrary.load` once
    :attr:`~PendingLibrary.ready`."""
    done = threading.Event()
    found = _code_and_key(f, flags)
    if found is None:
        done.set()
        return PendingLibrary(f.name(), None, None, done)
    code, key, compiler, flags = found
    try:
        lib = cache_dir() / _file_name(f.name(), key)
    except OSError:
        done.set()
        return PendingLibrary(f.name(), None, None, done)

    def build():
        try:
            _build_locked(code, f.name(), lib, key, compiler, flags, apart=True)
        except OSError:
            pass
        finally:
            done.set()

    if _verified(lib, key):
        done.set()
    else:
        threading.Thread(target=build, name=f"sc-compile-{f.name()}", daemon=True).start()
    return PendingLibrary(f.name(), lib, key, done)


def _own_file(path):
    """The ``os.stat`` of ``path`` if it is a regular file (not a link) of this user that no
    one else may write; else ``None``."""
    try:
        st = os.lstat(path)
    except OSError:
        return None
    if not stat.S_ISREG(st.st_mode) or st.st_mode & 0o022:
        return None
    if hasattr(os, "getuid") and st.st_uid != os.getuid():
        return None
    return st


def _sha256(path):
    digest = hashlib.sha256()
    with open(path, "rb") as handle:
        for block in iter(lambda: handle.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def _verified(lib, key):
    """Whether ``lib`` is the library this cache wrote for ``key``: its record names the
    key and the SHA-256 of its bytes, both files are this user's and no one else's to
    write, and the folder is safe."""
    record = lib.with_name(lib.name + ".json")
    if _own_file(lib) is None or _own_file(record) is None:
        return False
    try:
        entry = json.loads(record.read_text())
        return (isinstance(entry, dict) and entry.get("format") == _RECORD_FORMAT
                and entry.get("key") == key and entry.get("library") == lib.name
                and entry.get("sha256") == _sha256(lib)
                and not folder_problem(lib.parent))
    except (OSError, ValueError):
        return False


# The compilers compile_later's threads are running: stopped when the interpreter exits
# (its daemon threads stop there, and a compiler left running would spend minutes on a
# library no one records).
_APART = set()
_APART_LOCK = threading.Lock()


def _stop_compilers_apart():
    with _APART_LOCK:
        for proc in list(_APART):
            with contextlib.suppress(OSError):
                proc.kill()


atexit.register(_stop_compilers_apart)


def _build_locked(code, name, lib, key, compiler, flags, apart=False):
    """:func:`_build` under the library's lock file, unless it is (or, once the lock is
    held, another process has meanwhile) put a verified ``lib`` in place; whether ``lib``
    is there or was built."""
    with _locked(lib.with_name(lib.name + ".lock")):
        if _verified(lib, key):
            return True
        return _build(code, name, lib, key, compiler, flags, apart=apart)


def _build(code, name, lib, key, compiler, flags, apart=False):
    """Compile ``code`` into ``lib`` through a unique temporary folder, hash it, and move the
    library and then its record into place (atomic renames). ``apart``: the compiler is one
    of :func:`compile_later`'s, stopped if the interpreter exits first."""
    with tempfile.TemporaryDirectory(prefix="sc-build-", dir=lib.parent) as tmp:
        src = Path(tmp) / f"{name}.c"
        src.write_text(code)
        out = Path(tmp) / lib.name
        cmd = [*compiler, *flags, "-shared", "-fPIC", str(src), "-o", str(out), "-lm"]
        try:
            if apart:
                with subprocess.Popen(cmd, stdout=subprocess.DEVNULL,
                                      stderr=subprocess.DEVNULL) as proc:
                    with _APART_LOCK:
                        _APART.add(proc)
                    try:
                        proc.wait()
                    finally:
                        with _APART_LOCK:
                            _APART.discard(proc)
                done = proc
            else:
                done = subprocess.run(cmd, capture_output=True, text=True)
        except OSError:
            return False
        if done.returncode != 0 or not out.exists():
            return False
        os.chmod(out, 0o700)
        entry = {"format": _RECORD_FORMAT, "library": lib.name, "key": key,
                 "sha256": _sha256(out), "bytes": out.stat().st_size,
                 "casadi": ca.__version__, "compiler": shlex.join(compiler)}
        record = Path(tmp) / (lib.name + ".json")
        record.write_text(json.dumps(entry, indent=1) + "\n")
        os.chmod(record, 0o600)
        os.replace(out, lib)  # atomic: concurrent builders never see half a library
        os.replace(record, lib.with_name(lib.name + ".json"))
    return True


def _libraries(folder):
    if not folder.is_dir():
        return []
    return [p for p in folder.iterdir() if p.is_file() and _LIBRARY.match(p.name)]


def cache_info() -> dict:
    """The disk cache: its ``folder``, the number of ``libraries`` and their ``bytes``, the
    ``compiler`` command and ``compiler_version`` (``None`` without one), a ``note``
    (empty when kernels can be compiled) and why the folder is ``refused`` ('' when it is
    used; :func:`folder_problem`)."""
    folder = cache_dir(create=False)
    libs = _libraries(folder)
    compiler = find_compiler()
    refused = folder_problem(folder) if folder.is_dir() else ""
    return {
        "folder": str(folder),
        "libraries": len(libs),
        "bytes": sum(p.stat().st_size for p in libs),
        "compiler": shlex.join(compiler) if compiler else None,
        "compiler_version": compiler_version(compiler) if compiler else None,
        "note": compiler_note(),
        "refused": refused,
    }


def clear_disk_cache() -> int:
    """Delete the compiled libraries (with their records, leftover lock and build files) of
    the disk cache, and those of older layouts in the folder above it; returns how many
    libraries went. Other files are left alone. A process that has a library loaded keeps
    using it; the next one compiles anew."""
    folder = cache_dir(create=False)
    removed = 0
    for where in (folder, folder.parent):
        for p in _libraries(where):
            with contextlib.suppress(FileNotFoundError):
                p.unlink()
                removed += 1
        if where.is_dir():
            stale = time.time() - 3600  # a build folder this old is no running compile's
            for p in where.iterdir():
                if _SCRATCH.match(p.name) and (p.is_file() or p.stat().st_mtime < stale):
                    with contextlib.suppress(OSError):
                        shutil.rmtree(p) if p.is_dir() else p.unlink()
    return removed
