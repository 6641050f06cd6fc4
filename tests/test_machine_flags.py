"""Libraries built with the CPU's vector instructions (solve.compile.machine_flags): on an
x86-64-v3 CPU every library generated from a function carries ``V3_FLAGS``, with fused
multiply-adds off, so its answers are the virtual machine's bit for bit; a CPU or compiler
without them keeps the plain flags, under another key."""

import builtins
import os

import casadi as ca
import numpy as np
import pytest

import sc_casadi.solve.compile as compile_module
from sc_casadi.cache import clear_caches
from sc_casadi.solve.compile import (
    V3_FLAGS,
    compile_function,
    cpu_supported,
    find_compiler,
    library_path,
    machine_flags,
)

needs_v3 = pytest.mark.skipif(find_compiler() is None or not cpu_supported(),
                              reason="needs a C compiler and an x86-64-v3 (AVX2, FMA) CPU")


def fused():
    """``x * y + z`` elementwise: where a compiler contracts it into a fused multiply-add
    (one rounding), most entries of random data differ from the two roundings' in the
    last bit."""
    x, y, z = (ca.SX.sym(n, 256) for n in "xyz")
    return ca.Function("sc_test_fused", [x, y, z], [x * y + z, ca.sin(x) * ca.cos(y) + z * x])


def without_v3(monkeypatch, tmp_path):
    """``/proc/cpuinfo`` as a CPU without AVX2 and FMA shows it."""
    real_open = builtins.open
    info = tmp_path / "cpuinfo"
    info.write_text("processor : 0\nflags : fpu sse2 sse4_2 avx bmi1 xsave\n")

    def fake(path, *a, **k):
        return real_open(info if path == "/proc/cpuinfo" else path, *a, **k)

    monkeypatch.setattr(builtins, "open", fake)
    clear_caches()


@needs_v3
def test_a_library_with_vector_instructions_gives_the_virtual_machines_answers_bit_for_bit(
        empty_cache):
    f = fused()
    assert machine_flags(find_compiler()) == V3_FLAGS
    assert "-ffp-contract=off" in V3_FLAGS and "-march=x86-64-v3" in V3_FLAGS
    lib = compile_function(f)
    assert lib is not None
    rng = np.random.default_rng(7)
    args = [rng.normal(size=256) for _ in range(3)]
    for got, want in zip(lib.call(args), f.call(args)):
        assert np.array_equal(np.array(got), np.array(want))


@needs_v3
def test_contraction_left_on_would_change_the_answers(empty_cache, monkeypatch):
    # The claim above can fail: the same library with fused multiply-adds allowed differs.
    f = fused()
    monkeypatch.setattr(compile_module, "V3_FLAGS", ("-march=x86-64-v3", "-ffp-contract=fast"))
    clear_caches()
    lib = compile_function(f)
    assert lib is not None
    rng = np.random.default_rng(7)
    args = [rng.normal(size=256) for _ in range(3)]
    got, want = np.array(lib.call(args)[0]), np.array(f.call(args)[0])
    assert not np.array_equal(got, want)
    assert np.max(np.abs(got - want)) < 1e-14 * np.max(np.abs(want))


@needs_v3
def test_a_cpu_without_v3_builds_with_plain_flags_under_another_key(empty_cache, monkeypatch,
                                                                    tmp_path):
    f = fused()
    with_v3 = library_path(f)
    without_v3(monkeypatch, tmp_path)
    assert not cpu_supported() and machine_flags(find_compiler()) == ()
    plain = library_path(f)
    assert plain != with_v3  # a shared cache's v3 library is never found, so never loaded
    lib = compile_function(f)
    assert lib is not None and plain.exists() and not with_v3.exists()


@needs_v3
def test_a_compiler_that_does_not_know_x86_64_v3_builds_with_plain_flags(empty_cache,
                                                                         monkeypatch,
                                                                         tmp_path):
    # An older gcc (before 11) does not know -march=x86-64-v3: its version line says so,
    # and the library builds with the optimisation flags alone (the stand-in compiler
    # refuses the flag, so a build with it would fail).
    real = find_compiler()
    fake = tmp_path / "oldcc"
    fake.write_text("#!/bin/sh\n"
                    "if [ \"$1\" = \"--version\" ]; then echo 'gcc (GCC) 10.2.1 20210130'; "
                    "exit 0; fi\n"
                    "for a in \"$@\"; do case \"$a\" in -march=x86-64-v3) "
                    "echo 'bad value for -march' >&2; exit 1;; esac; done\n"
                    f"exec {' '.join(real)} \"$@\"\n")
    os.chmod(fake, 0o755)
    monkeypatch.setenv("CC", str(fake))
    clear_caches()
    assert machine_flags(find_compiler()) == ()
    f = fused()
    lib = compile_function(f)
    assert lib is not None
    args = [np.linspace(-1, 1, 256)] * 3
    assert np.array_equal(np.array(lib.call(args)[0]), np.array(f.call(args)[0]))


def test_the_cpu_probe_reads_the_v3_instructions_from_cpuinfo(monkeypatch, tmp_path):
    real_open = builtins.open

    def cpuinfo(flags):
        def fake(path, *a, **k):
            if path == "/proc/cpuinfo":
                info = tmp_path / "cpuinfo"
                info.write_text(f"processor : 0\nflags : {flags}\n")
                return real_open(info, *a, **k)
            return real_open(path, *a, **k)
        return fake

    full = "fpu sse2 avx avx2 bmi1 bmi2 f16c fma movbe xsave abm"
    monkeypatch.setattr(builtins, "open", cpuinfo(full))
    assert cpu_supported()
    for missing in ("avx2", "fma", "bmi2", "movbe"):
        monkeypatch.setattr(builtins, "open", cpuinfo(full.replace(f" {missing}", "")))
        assert not cpu_supported()
    monkeypatch.setattr(builtins, "open", cpuinfo(full.replace(" abm", " lzcnt")))
    assert cpu_supported()  # lzcnt: Intel's name, abm: AMD's
