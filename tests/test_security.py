"""The security model of docs/security.md: the compile cache loads only libraries it wrote
itself into a folder only this user can write (a planted or swapped library never runs: the
function is compiled anew and answers right), and user text that reaches generated C or
YAML cannot change what the file means."""

import json
import os
import shutil
import stat
import subprocess
import sys
import warnings
from pathlib import Path

import casadi as ca
import pytest

from sc_casadi.solve.compile import (
    LAYOUT,
    CacheWarning,
    cache_dir,
    compile_function,
    find_compiler,
    folder_problem,
    library_path,
)

ROOT = Path(__file__).resolve().parents[1]
needs_c_compiler = pytest.mark.skipif(find_compiler() is None,
                                      reason="no C compiler ($CC, cc, gcc or clang)")


@pytest.fixture
def cache(tmp_path, monkeypatch):
    folder = tmp_path / "cache"
    monkeypatch.setenv("SC_CASADI_CACHE", str(folder))
    return folder


def cubic(name, offset=1.0):
    x = ca.SX.sym("x")
    return ca.Function(name, [x], [x * x * x + offset])


def plant(path, name, marker, offset=42.0):
    """A shared library at ``path`` defining the CasADi function ``name`` as x^3 + offset
    and a constructor that writes ``marker`` the moment the library is loaded."""
    cg = ca.CodeGenerator(name + ".c", {"with_header": False})
    cg.add(cubic(name, offset))
    src = path.parent / f"planted-{name}.c"
    src.write_text(cg.dump() + (
        "\n#include <stdio.h>\n__attribute__((constructor)) static void sc_planted(void) {\n"
        f'  FILE *f = fopen("{marker}", "w"); if (f) {{ fputs("ran", f); fclose(f); }}\n}}\n'))
    path.parent.mkdir(parents=True, exist_ok=True)
    done = subprocess.run([*find_compiler(), "-shared", "-fPIC", str(src), "-o", str(path),
                           "-lm"], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    src.unlink()


def record_of(lib):
    return lib.with_name(lib.name + ".json")


def forge_record(lib, key_source):
    """A record claiming ``lib``'s present bytes, in the format of ``key_source``'s record."""
    import hashlib

    entry = json.loads(record_of(key_source).read_text()) if key_source else {}
    entry.update(library=lib.name, sha256=hashlib.sha256(lib.read_bytes()).hexdigest())
    record_of(lib).write_text(json.dumps(entry))


@needs_c_compiler
def test_a_library_planted_under_a_kernels_name_never_runs_and_the_kernel_is_compiled_anew(
        cache, tmp_path):
    f = cubic("sc_sec_planted")
    lib = library_path(f)
    assert lib.parent == cache / LAYOUT
    marker = tmp_path / "planted-ran"
    plant(lib, f.name(), marker)
    compiled = compile_function(f)
    assert compiled is not None and float(compiled(2.0)) == 9.0
    assert not marker.exists()
    record = json.loads(record_of(lib).read_text())
    import hashlib
    assert record["sha256"] == hashlib.sha256(lib.read_bytes()).hexdigest()


@needs_c_compiler
def test_a_planted_library_with_a_record_of_another_key_never_runs(cache, tmp_path):
    other = library_path(cubic("sc_sec_other"))
    compile_function(cubic("sc_sec_other"))
    f = cubic("sc_sec_forged")
    lib = library_path(f)
    marker = tmp_path / "forged-ran"
    plant(lib, f.name(), marker)
    forge_record(lib, other)  # the right hash of the planted bytes, another library's key
    assert float(compile_function(f)(2.0)) == 9.0
    assert not marker.exists()


@needs_c_compiler
def test_another_models_library_with_its_record_under_this_models_name_is_not_loaded(cache):
    # Two models whose kernels share a name: the library of x^3 + 42, copied with its
    # record under the name of x^3 + 1's library, is detected (the record's key is not this
    # function's) and x^3 + 1 is compiled anew.
    mine, theirs = cubic("sc_sec_swap", 1.0), cubic("sc_sec_swap", 42.0)
    assert float(compile_function(theirs)(2.0)) == 50.0
    src, dst = library_path(theirs), library_path(mine)
    assert src != dst
    shutil.copy(src, dst)
    shutil.copy(record_of(src), record_of(dst))
    compiled = compile_function(mine)
    assert float(compiled(2.0)) == 9.0
    assert json.loads(record_of(dst).read_text())["key"] in dst.name


@needs_c_compiler
def test_a_library_edited_after_it_was_written_is_compiled_anew(cache):
    f = cubic("sc_sec_edited")
    compile_function(f)
    lib = library_path(f)
    stamp = lib.read_bytes()
    with open(lib, "ab") as handle:
        handle.write(b"\0")
    assert float(compile_function(f)(2.0)) == 9.0
    assert lib.read_bytes() == stamp  # rebuilt: the same bytes as the first build


def _shared_folder(path, mode=None, owner=None):
    (path / LAYOUT).mkdir(parents=True)
    for p in (path, path / LAYOUT):
        if mode is not None:
            os.chmod(p, mode)
        if owner is not None:
            os.chown(p, owner, -1)


@needs_c_compiler
@pytest.mark.parametrize("how", ["world-writable", "group-writable", "another user's"])
def test_an_unsafe_cache_folder_named_by_the_environment_is_refused_with_a_warning(
        cache, tmp_path, how):
    if how == "another user's":
        if os.getuid() != 0:
            pytest.skip("giving a folder to another user needs root")
        _shared_folder(cache, owner=65534)
    else:
        _shared_folder(cache, mode=0o777 if how == "world-writable" else 0o770)
    assert folder_problem(cache / LAYOUT)
    f = cubic("sc_sec_shared")
    # What another user would leave there: a library and a record that match each other.
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        compile_function(f)  # learn the record's format and key (in a private folder)
        private = library_path(f)
    assert any(issubclass(w.category, CacheWarning) and "refused" in str(w.message)
               for w in caught)
    planted = cache / LAYOUT / private.name
    marker = tmp_path / "shared-ran"
    plant(planted, f.name(), marker)
    forge_record(planted, private)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", CacheWarning)
        assert float(compile_function(f)(2.0)) == 9.0
        assert cache not in cache_dir().parents
    assert not marker.exists()


def test_an_uncreatable_cache_folder_gives_a_private_folder_of_the_process(tmp_path,
                                                                           monkeypatch):
    blocker = tmp_path / "a-file"
    blocker.write_text("")
    monkeypatch.setenv("SC_CASADI_CACHE", str(blocker / "cache"))
    code = ("import warnings; warnings.simplefilter('ignore')\n"
            "from sc_casadi.solve.compile import cache_dir\nprint(cache_dir())\n")
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    folders = []
    for _ in range(2):
        done = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                              text=True, timeout=60)
        assert done.returncode == 0, done.stderr
        folders.append(done.stdout.strip())
    assert folders[0] != folders[1]  # a fresh random folder each, never a fixed name
    with pytest.warns(CacheWarning, match="cannot be created"):
        folder = cache_dir()
    assert stat.S_IMODE(folder.stat().st_mode) == 0o700 and folder.stat().st_uid == os.getuid()
    assert not folder_problem(folder)


def test_a_folder_under_a_shared_folder_without_the_sticky_bit_is_refused(tmp_path):
    shared = tmp_path / "shared"
    (shared / "mine").mkdir(parents=True)
    os.chmod(shared, 0o777)
    assert "above it" in folder_problem(shared / "mine")
    os.chmod(shared, 0o1777)  # sticky, as /tmp: others cannot rename what is not theirs
    assert folder_problem(shared / "mine") == ""
