"""A CasADi function evaluated on ``LANES`` argument sets at once: its C with SIMD lanes.

:func:`lane_library` generates a function's C with ``casadi_real`` a GCC vector of
``LANES`` doubles (``lane_t``), rewrites the few constructs whose scalar C does not carry
over to a vector lane by lane (a comparison's C int is 1 or 0, a vector comparison's lanes
-1 or 0; ``c ? x : y``, ``!``, ``&&``; a literal is broadcast; the formulation's one
value-dependent branch, ``sc_newton_choice``'s ``switch``, runs every branch some lane
takes, each lane keeping its own), and exports beside it a wrapper with the scalar calling
convention of ``f.map(LANES)`` (double arrays; the ``LANES`` columns' inputs interleaved
into lanes and the outputs back). Compiled with ``FLAGS`` (AVX2, no contraction of
``a * b + c`` into a fused multiply-add, whose single rounding the scalar library does not
have) into the disk cache (:func:`~sc_casadi.solve.compile.compile_code`) and loaded with
``casadi.external``, every lane does the scalar library's operations in its order: the
answers are the scalar library's bit for bit (the caller checks one call before trusting
it, :func:`same_outputs`).

Fail closed: a CasADi version other than ``CASADI_VERSION`` (the generated C the rewrite was
written for), any construct the rewrite does not know (a helper, a constant array, a
``switch``, a comparison or ``?:`` it does not rewrite), a CPU without the ``x86-64-v3``
instructions (:func:`~sc_casadi.solve.compile.cpu_supported`), no compiler or a compile
error: ``None``, and the caller keeps the scalar library.
"""

import re

import casadi as ca
import numpy as np

from .compile import V3_FLAGS, compile_code, cpu_supported

__all__ = ["LANES", "lane_library", "same_outputs"]

LANES = 4
# The rewrite's version: part of the library's cache key (with the code, the flags, the
# compiler and CasADi's version, compile.library_key).
REWRITE_VERSION = "lanes 2"
# The generated C the rewrite was written against (and checked on).
CASADI_VERSION = "3.8.2"
# -fno-lax-vector-conversions: a vector of another element type is not taken silently.
FLAGS = ("-O1", *V3_FLAGS, "-fno-lax-vector-conversions")
# The CasADi helpers whose generated bodies the rewrite knows (3.8.2).
_HELPERS = {"copy", "fabs", "fmax", "fmin", "mmin", "sq", "vfmin", "zeros"}

_HEADER = r"""
#include <stdint.h>
typedef double lane_t __attribute__((vector_size(8 * LANE_W)));
typedef long long lane_m __attribute__((vector_size(8 * LANE_W)));
#define LI static inline __attribute__((always_inline))
#define BC(x) ((lane_t){(x), (x), (x), (x)})
#define LANE_ZERO BC(0.)
#define LANE_ONEBITS ((lane_m){0x3ff0000000000000LL, 0x3ff0000000000000LL, \
                                0x3ff0000000000000LL, 0x3ff0000000000000LL})
/* comparisons give 1.0 / 0.0 lanes, as C's int result stored in a double */
#define LT(a, b) ((lane_t)(((a) < (b)) & LANE_ONEBITS))
#define LE(a, b) ((lane_t)(((a) <= (b)) & LANE_ONEBITS))
#define NOT(a) ((lane_t)(((a) == LANE_ZERO) & LANE_ONEBITS))
#define NE(a, b) ((lane_t)(((a) != (b)) & LANE_ONEBITS))
#define AND(a, b) ((lane_t)((((a) != LANE_ZERO) & ((b) != LANE_ZERO)) & LANE_ONEBITS))
/* c ? x : z lane by lane (C: any nonzero c, NaN included, takes x) */
LI lane_t SEL(lane_t c, lane_t x, lane_t z) {
  lane_m m = (c != LANE_ZERO);
  return (lane_t)((m & (lane_m)x) | (~m & (lane_m)z));
}
LI lane_t lfabs(lane_t a) {
  lane_m k = {0x7fffffffffffffffLL, 0x7fffffffffffffffLL, 0x7fffffffffffffffLL,
              0x7fffffffffffffffLL};
  return (lane_t)((lane_m)a & k);
}
#define LANE_MAP1(N, F) LI lane_t N(lane_t a) { lane_t r; int i; \
  for (i = 0; i < LANE_W; ++i) r[i] = F(a[i]); return r; }
#define LANE_MAP2(N, F) LI lane_t N(lane_t a, lane_t b) { lane_t r; int i; \
  for (i = 0; i < LANE_W; ++i) r[i] = F(a[i], b[i]); return r; }
LANE_MAP1(lsqrt, sqrt)
LANE_MAP1(lsin, sin)
LANE_MAP1(lcos, cos)
LANE_MAP2(lfmin, fmin)
LANE_MAP2(lfmax, fmax)
"""

_V = r"([aw]\d+)"
_SUBS = [
    (rf"=\({_V}\?{_V}:([^)]+)\);", r"=SEL(\1,\2,BC(\3));"),
    (rf"=\s*\({_V}\s*<\s*{_V}\)\s*;", r"=LT(\1,\2);"),
    (rf"=\s*\({_V}\s*<=\s*{_V}\)\s*;", r"=LE(\1,\2);"),
    (rf"=\s*\(!\s*{_V}\s*\)\s*;", r"=NOT(\1);"),
    (rf"=\s*\({_V}\s*&&\s*{_V}\)\s*;", r"=AND(\1,\2);"),
    (rf"=\s*\({_V}\s*!=\s*{_V}\)\s*;", r"=NE(\1,\2);"),
    (rf"=\s*\({_V}<\(\*cs\+\+\)\);", r"= LT(\1,(*cs++));"),
    (rf"=\s*\(\(\*cr\+\+\)<{_V}\);", r"= LT((*cr++),\1);"),
    (rf"^(\s*{_V}\s*=\s*)(-?[0-9][0-9.e+\-]*|casadi_inf|casadi_nan|-casadi_inf);",
     r"\1BC(\3);"),
    (r"\] : 0;", r"] : BC(0.);"),
    (r"\(\*rr\+\+\)\s*=\s*\((w\d+)\?cs\[i\]:0\);", r"(*rr++) = SEL(\1, cs[i], BC(0.));"),
    (r"casadi_real r = is_dense \? casadi_inf : 0;",
     r"casadi_real r = BC(is_dense ? casadi_inf : 0);"),
    (r"for \(i=0; i<n; \+\+i\) \*y\+\+ = 0\.;", r"for (i=0; i<n; ++i) *y++ = BC(0.);"),
    (r"\bsqrt\(", "lsqrt("), (r"\bsin\(", "lsin("), (r"\bcos\(", "lcos("),
    (r"\bfmin\(", "lfmin("), (r"\bfmax\(", "lfmax("), (r"\bfabs\(", "lfabs("),
]
# What may stay in a function body after the rewrite: a pointer's test (an input given or
# not) and the loops' index tests; any other comparison, ?:, !, && or || is refused.
_ALLOWED = [
    r"for\s*\([^;]*;[^;]*;[^)]*\)",
    r"if\s*\((res|arg)\[\d+\]\s*!=\s*0\)",
    r"arg\[\d+\]\s*\?\s*\*?arg\[\d+\](\s*\+\s*\d+|\[\d+\])?\s*:\s*(BC\(0\.\)|casadi_zeros|0)",
]
_FORBIDDEN = re.compile(r"[<>?!]|&&|\|\||==")
_CHOICE = re.compile(
    r"/\* (sc_newton_choice[^:]*):\(([^)]*)\)->\(([^)]*)\) \*/\n"
    r"static int (casadi_f\d+)\(const casadi_real\*\* arg, casadi_real\*\* res, "
    r"casadi_int\* iw, casadi_real\* w, int mem\) \{\n(.*?\n)\}\n", re.S)


def _size(entry):
    """The nonzeros of an output in a generated function's comment (``o1``, ``o0[12]``,
    ``o4[12x12,78nz]``, ``o2[3x4]``)."""
    m = re.fullmatch(r"o\d+(?:\[(\d+)(?:x(\d+))?(?:,(\d+)nz)?\])?", entry.strip())
    if m is None:
        return None
    rows, cols, nz = m.groups()
    if nz is not None:
        return int(nz)
    return int(rows or 1) * int(cols or 1)


def _lane_choice(body, outs, sz_res):
    """``sc_newton_choice``'s switch lane by lane, or None where its body is not the shape
    the rewrite knows (cases 0, 1, 2, ... calling one function each, default case 0's)."""
    head = "  switch (arg[0] ? casadi_to_int(*arg[0]) : 0) {\n"
    cases = re.findall(r"    case (\d+):\n    if \((casadi_f\d+)\(arg\+1, res, iw, w, 0\)\) "
                       r"return 1;\n    break;\n", body)
    default = re.findall(r"    default:\n    if \((casadi_f\d+)\(arg\+1, res, iw, w, 0\)\) "
                         r"return 1;\n    break;\n", body)
    rebuilt = head + "".join(f"    case {c}:\n    if ({fn}(arg+1, res, iw, w, 0)) return 1;\n"
                             f"    break;\n" for c, fn in cases)
    if len(default) != 1:
        return None
    rebuilt += (f"    default:\n    if ({default[0]}(arg+1, res, iw, w, 0)) return 1;\n"
                "    break;\n  }\n  return 0;\n")
    if body != rebuilt or [int(c) for c, _ in cases] != list(range(len(cases))) \
            or not cases or default[0] != cases[0][1]:
        return None
    entries = re.findall(r"o\d+(?:\[[^\]]*\])?", outs)
    sizes = [_size(o) for o in entries]
    if ",".join(entries) != outs or None in sizes:
        return None
    total, n = sum(sizes), len(sizes)
    lines = [
        "  /* lane by lane: every branch some lane takes runs on all lanes, each lane",
        "     keeps its own (a branch uses res[n_out..] as its own call space) */",
        f"  static const int no[{n}] = {{{', '.join(map(str, sizes))}}};",
        f"  casadi_real tb[{total}], ob[{total}]; casadi_real* tr[{sz_res + n}];",
        "  int i, l, k, o, br[LANE_W]; casadi_int c;",
        "  lane_t idx = arg[0] ? *arg[0] : BC(0.);",
        f"  for (o = 0; o < {total}; ++o) ob[o] = BC(0.);",
        "  for (l = 0; l < LANE_W; ++l) {",
        "    c = casadi_to_int(idx[l]);",
        f"    br[l] = (c >= 0 && c < {len(cases)}) ? (int) c : 0;  /* else: default, case 0 */",
        "  }",
        f"  for (i = 0, o = 0; i < {n}; ++i) {{ tr[i] = tb + o; o += no[i]; }}",
        f"  for (k = 0; k < {len(cases)}; ++k) {{",
        "    lane_m m; int any = 0;",
        "    for (l = 0; l < LANE_W; ++l) { m[l] = br[l] == k ? -1 : 0; any |= br[l] == k; }",
        "    if (!any) continue;",
        "    switch (k) {",
        *(f"      case {c}: if ({fn}(arg+1, tr, iw, w, 0)) return 1; break;"
          for c, fn in cases),
        "    }",
        f"    for (o = 0; o < {total}; ++o)",
        "      ob[o] = (lane_t)((m & (lane_m)tb[o]) | (~m & (lane_m)ob[o]));",
        "  }",
        f"  for (i = 0, o = 0; i < {n}; ++i) {{",
        "    if (res[i]) for (k = 0; k < no[i]; ++k) res[i][k] = ob[o + k];",
        "    o += no[i];",
        "  }",
        "  return 0;",
    ]
    return "\n".join(lines) + "\n"


class _Refused(Exception):
    """A construct the lane rewrite does not know (its message: which check)."""


def lane_code(code, name):
    """The generated C ``code`` of the function ``name`` (``casadi_real`` ``lane_t``) with
    the lane rewrite, or None where it holds a construct the rewrite does not know."""
    try:
        return _lane_code(code, name)
    except _Refused:
        return None


def _lane_code(code, name):
    """:func:`lane_code`, raising :class:`_Refused` (which check) instead of None."""
    if ca.__version__ != CASADI_VERSION:
        raise _Refused("another CasADi version")
    helpers = set(re.findall(r"^#define casadi_(\w+) CASADI_PREFIX\(\1\)$", code, re.M))
    if not {h for h in helpers if not re.fullmatch(r"[fs]\d+", h)} <= _HELPERS:
        raise _Refused("an unknown helper")
    # a constant array of values would fill lanes in turn: only the all-zero one is known
    for m in re.finditer(r"static const casadi_real (\w+)\[\d+\] =\s*(\{[^}]*\});", code):
        if m.group(1) != "casadi_zeros" or m.group(2) != "{0.}":
            raise _Refused("a constant array of values")
    # C89's fallbacks of fmin, fabs, fmax (x<y ? x : y): dropped, the C99 calls kept
    if code.count("#if __STDC_VERSION__ < 199901L") != len(helpers & {"fmin", "fabs", "fmax"}):
        raise _Refused("an unknown C89 fallback")
    for pat, rep in _SUBS:
        code = re.sub(pat, rep, code, flags=re.M)
    code = code.replace("#if __STDC_VERSION__ < 199901L", "#if 0")
    start = code.find("static int casadi_f")
    end = code.find(f"CASADI_SYMBOL_EXPORT int {name}(")
    work = re.search(rf"int {name}_work\(.*?\*sz_res = (\d+);", code, re.S)
    if start < 0 or end < start or work is None:
        raise _Refused("no function body or work sizes")
    head, body, tail = code[:start], code[start:end], code[end:]
    choices = []
    for m in _CHOICE.finditer(body):
        lane = _lane_choice(m.group(5), m.group(3), int(work.group(1)))
        if lane is None:
            raise _Refused("an unknown switch")
        choices.append((m.start(5), m.end(5), lane))
    scan = body
    for a, b, _ in reversed(choices):
        scan = scan[:a] + scan[b:]
    scan = re.sub(r"/\*.*?\*/", "", scan, flags=re.S)
    for allowed in _ALLOWED:
        scan = re.sub(allowed, "", scan)
    if _FORBIDDEN.search(scan) or re.search(r"\b(switch|while|goto)\b", scan):
        raise _Refused("a comparison, ?:, !, &&, ||, switch, while or goto unknown")
    for a, b, lane in reversed(choices):
        body = body[:a] + lane + body[b:]
    i = tail.find(f"{name}_default_in(casadi_int i)")
    j = tail.find("default: return 0;", i)
    if i < 0 or j < 0:
        raise _Refused("no default inputs")
    tail = tail[:j] + "default: return BC(0.);" + tail[j + len("default: return 0;"):]
    if head.count("#include <math.h>") != 1:
        raise _Refused("no math.h include")
    head = head.replace("#include <math.h>",
                        f"#include <math.h>\n#define LANE_W {LANES}\n{_HEADER}", 1)
    return head + body + tail


def _wrapper(f, name, wrapped):
    """C of ``wrapped``: ``f.map(LANES)``'s scalar calling convention around the lane
    function ``name`` (``f``'s inputs and outputs, each column of the map a lane)."""
    mapped = f.map(LANES)
    nin = [f.nnz_in(i) for i in range(f.n_in())]
    nout = [f.nnz_out(i) for i in range(f.n_out())]
    lines = ["", "/* the scalar calling convention of the map over the lanes */"]

    def table(kind, i, sp):
        values = ", ".join(map(str, sp.compress()))
        lines.append(f"static const casadi_int sc_lane_sp_{kind}{i}[] = {{{values}}};")

    for i in range(f.n_in()):
        table("in", i, mapped.sparsity_in(i))
    for i in range(f.n_out()):
        table("out", i, mapped.sparsity_out(i))
    lines.append(f"static const casadi_int sc_lane_nin[] = {{{', '.join(map(str, nin))}}};")
    lines.append(f"static const casadi_int sc_lane_nout[] = {{{', '.join(map(str, nout))}}};")
    n_in, n_out = f.n_in(), f.n_out()
    for what, n, names in (("in", n_in, f.name_in()), ("out", n_out, f.name_out())):
        cases = "".join(f"    case {i}: return sc_lane_sp_{what}{i};\n" for i in range(n))
        lines.append(f"CASADI_SYMBOL_EXPORT const casadi_int* {wrapped}_sparsity_{what}"
                     f"(casadi_int i) {{\n  switch (i) {{\n{cases}    default: return 0;\n"
                     "  }\n}")
        cases = "".join(f'    case {i}: return "{s}";\n' for i, s in enumerate(names))
        lines.append(f"CASADI_SYMBOL_EXPORT const char* {wrapped}_name_{what}(casadi_int i) "
                     f"{{\n  switch (i) {{\n{cases}    default: return 0;\n  }}\n}}")
        lines.append(f"CASADI_SYMBOL_EXPORT casadi_int {wrapped}_n_{what}(void) "
                     f"{{ return {n}; }}")
    lines.append(f"""
CASADI_SYMBOL_EXPORT int {wrapped}_work(casadi_int *sz_arg, casadi_int* sz_res,
                                      casadi_int *sz_iw, casadi_int *sz_w) {{
  casadi_int a, r, iw, w;
  {name}_work(&a, &r, &iw, &w);
  if (sz_arg) *sz_arg = {n_in} + a;
  if (sz_res) *sz_res = {n_out} + r;
  if (sz_iw) *sz_iw = iw;
  if (sz_w) *sz_w = LANE_W * (w + {sum(nin)} + {sum(nout)} + 1);
  return 0;
}}

CASADI_SYMBOL_EXPORT int {wrapped}(const double** arg, double** res, casadi_int* iw,
                                 double* w, int mem) {{
  casadi_int a, r, niw, nw, i, j, l;
  lane_t *lw, *p;
  const lane_t** larg = (const lane_t**) (arg + {n_in});
  lane_t** lres = (lane_t**) (res + {n_out});
  int ret;
  {name}_work(&a, &r, &niw, &nw);
  /* lane_t is aligned to its size: the work vector's first such address */
  lw = (lane_t*) (((uintptr_t) w + sizeof(lane_t) - 1) & ~(uintptr_t) (sizeof(lane_t) - 1));
  p = lw + nw;
  for (i = 0; i < {n_in}; ++i) {{
    larg[i] = p;
    for (j = 0; j < sc_lane_nin[i]; ++j)
      for (l = 0; l < LANE_W; ++l) p[j][l] = arg[i] ? arg[i][l * sc_lane_nin[i] + j] : 0.;
    p += sc_lane_nin[i];
  }}
  for (i = 0; i < {n_out}; ++i) {{ lres[i] = p; p += sc_lane_nout[i]; }}
  ret = {name}(larg, lres, iw, lw, 0);
  for (i = 0; i < {n_out}; ++i) {{
    if (res[i])
      for (j = 0; j < sc_lane_nout[i]; ++j)
        for (l = 0; l < LANE_W; ++l) res[i][l * sc_lane_nout[i] + j] = lres[i][j][l];
  }}
  return ret;
}}
""")
    return "\n".join(lines)


def lane_library(f: ca.Function) -> ca.Function | None:
    """``f.map(LANES)`` compiled with SIMD lanes (the module docstring), or None where it
    cannot be (fail closed: the caller keeps the scalar library)."""
    if not cpu_supported():
        return None
    name = f.name()
    cg = ca.CodeGenerator(name + ".c", {"with_header": False, "casadi_real": "lane_t"})
    cg.add(f)
    code = lane_code(cg.dump(), name)
    if code is None:
        return None
    wrapped = f"{f.name()}_lanes{LANES}"
    code += _wrapper(f, name, wrapped)
    return compile_code(wrapped, code, FLAGS, salt=REWRITE_VERSION)


def same_outputs(a, b) -> bool:
    """Whether two calls' outputs (sequences of float arrays) are the same, entry by entry
    (a NaN where the other has a NaN)."""
    return len(a) == len(b) and all(
        np.shape(x) == np.shape(y) and np.array_equal(x, y, equal_nan=True)
        for x, y in zip(a, b))
