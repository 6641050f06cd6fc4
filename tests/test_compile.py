"""The persistent compile cache: keyed, shared between processes, safe when they race, and
the virtual machine (with a note) when there is no C compiler."""

import os
import subprocess
import sys
import tempfile
from pathlib import Path

import casadi as ca
import pytest

from sc_casadi.cli import main
from sc_casadi.model.loads import Force
from sc_casadi.reference.studies import cantilever
from sc_casadi.solve.batch import BatchSolver
from sc_casadi.solve.compile import (
    cache_dir,
    cache_info,
    clear_disk_cache,
    compile_function,
    compiler_note,
    find_compiler,
    flags_for,
    library_key,
    library_path,
)

ROOT = Path(__file__).resolve().parents[1]
needs_c_compiler = pytest.mark.skipif(find_compiler() is None,
                                      reason="no C compiler ($CC, cc, gcc or clang)")


def square():
    x = ca.SX.sym("x")
    return ca.Function("sc_test_square", [x], [x * x + 1])


def test_the_key_changes_with_the_code_the_compiler_its_version_and_the_flags():
    base = library_key("int f;", ["/usr/bin/cc"], "cc 12", ["-O2"])
    assert base == library_key("int f;", ["/usr/bin/cc"], "cc 12", ["-O2"])
    for other in (library_key("int g;", ["/usr/bin/cc"], "cc 12", ["-O2"]),
                  library_key("int f;", ["/usr/bin/clang"], "cc 12", ["-O2"]),
                  library_key("int f;", ["/usr/bin/cc"], "cc 13", ["-O2"]),
                  library_key("int f;", ["/usr/bin/cc"], "cc 12", ["-O3"])):
        assert other != base


@needs_c_compiler
def test_c_source_above_large_source_compiles_with_the_large_flags_under_its_own_key(
        empty_cache, monkeypatch):
    import sc_casadi.solve.compile as compile_module

    assert flags_for("int f;") == compile_module.DEFAULT_FLAGS
    assert flags_for("x" * (compile_module.LARGE_SOURCE + 1)) == compile_module.LARGE_FLAGS
    f = square()
    optimised = library_path(f)
    monkeypatch.setattr(compile_module, "LARGE_SOURCE", 10)  # the square's C is larger
    plain = library_path(f)
    assert plain != optimised  # the flags are part of the key
    assert float(compile_function(f)(3.0)) == 10.0
    assert plain.exists() and not optimised.exists()


def test_sc_casadi_cache_overrides_the_user_cache_folder(empty_cache):
    assert cache_dir() == empty_cache / "v2" and empty_cache.is_dir()


@needs_c_compiler
def test_a_compiled_function_is_kept_on_disk_and_reused(empty_cache):
    f = compile_function(square())
    assert float(f(3.0)) == 10.0
    libs = sorted((empty_cache / "v2").glob("*.so"))
    assert len(libs) == 1
    stamp = libs[0].stat().st_mtime_ns
    assert float(compile_function(square())(2.0)) == 5.0
    assert libs[0].stat().st_mtime_ns == stamp  # loaded, not compiled again
    info = cache_info()
    assert info["folder"] == str(empty_cache / "v2") and info["libraries"] == 1
    assert info["bytes"] == libs[0].stat().st_size and info["note"] == ""


@needs_c_compiler
def test_processes_compiling_the_same_kernel_at_once_all_get_it(empty_cache):
    code = ("import casadi as ca\nfrom sc_casadi.solve.compile import compile_function\n"
            "x = ca.SX.sym('x')\n"
            "f = compile_function(ca.Function('sc_test_race', [x], [ca.sin(x) + x]))\n"
            "print(float(f(0.5)))\n")
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    procs = [subprocess.Popen([sys.executable, "-c", code], env=env, stdout=subprocess.PIPE,
                              stderr=subprocess.PIPE, text=True) for _ in range(4)]
    outs = [p.communicate(timeout=120) for p in procs]
    assert all(p.returncode == 0 for p in procs), [e for _, e in outs]
    assert {float(o) for o, _ in outs} == {float(ca.sin(0.5)) + 0.5}
    assert len(list((empty_cache / "v2").glob("*.so"))) == 1
    assert not [p for p in (empty_cache / "v2").iterdir() if p.name.startswith("sc-build-")]


def test_without_a_c_compiler_the_vm_is_used_with_a_note(empty_cache, monkeypatch):
    monkeypatch.setenv("CC", str(empty_cache / "no-such-compiler"))
    assert find_compiler() is None
    assert compile_function(square()) is None
    assert "no C compiler" in compiler_note()
    batch = BatchSolver(cantilever(n=2), [Force("tip", (0.0, 1.0))])
    assert batch.backend == "vm" and "no C compiler" in batch.note
    assert batch.solve([[0.0, 0.5]]).converged.all()


@needs_c_compiler
def test_a_cache_folder_that_cannot_be_written_means_the_vm_not_a_failure(empty_cache,
                                                                          monkeypatch):
    def refuse(*args, **kwargs):
        raise PermissionError(13, "Permission denied")

    monkeypatch.setattr(tempfile, "TemporaryDirectory", refuse)
    assert compile_function(square()) is None
    batch = BatchSolver(cantilever(n=2), [Force("tip", (0.0, 1.0))])
    assert batch.backend == "vm" and "compiling the kernel failed" in batch.note


@needs_c_compiler
def test_cache_info_and_clear_on_the_command_line(empty_cache, capsys):
    compile_function(square())
    (empty_cache / "notes.txt").write_text("not ours")
    assert main(["cache", "info"]) == 0
    out = capsys.readouterr().out
    assert f"folder:    {empty_cache / 'v2'}" in out and "libraries: 1 (" in out
    assert main(["cache", "clear"]) == 0
    assert "removed 1 compiled library" in capsys.readouterr().out
    assert not list(empty_cache.rglob("*.so")) and (empty_cache / "notes.txt").exists()
    assert clear_disk_cache() == 0
