"""Names that generated code reserves, so every layer can keep clear of them.

Input names end up as identifiers in emitted Python and C; the emitters refuse a reserved
one with a clear line, and tasks that invent names (a table's column names) pick names
outside these sets in the first place. The sets live below both, in the IR layer, because
both need them and neither may import the other.
"""

from __future__ import annotations

import keyword
import re
from typing import Final

__all__ = ["C99_KEYWORDS", "C_RESERVED", "IDENTIFIER", "PYTHON_RESERVED"]

IDENTIFIER: Final = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")

# Builtins and module-level names the generated Python uses; a local of the same name
# would shadow them inside ``act``.
PYTHON_RESERVED: Final = frozenset(keyword.kwlist) | frozenset(keyword.softkwlist) | {
    "ACTIONS", "INPUTS", "act", "predict", "main", "observation", "math", "sys", "argparse",
    "collections", "abc", "typing",
    "abs", "float", "int", "len", "str", "tuple", "print", "ValueError", "SystemExit",
    "Sequence", "_div", "_min", "_max", "__name__", "__file__", "__doc__",
}

C99_KEYWORDS: Final = frozenset({
    "auto", "break", "case", "char", "const", "continue", "default", "do", "double", "else",
    "enum", "extern", "float", "for", "goto", "if", "inline", "int", "long", "register",
    "restrict", "return", "short", "signed", "sizeof", "static", "struct", "switch",
    "typedef", "union", "unsigned", "void", "volatile", "while", "_Bool", "_Complex",
    "_Imaginary",
})

# <math.h>'s constants under GNU/XSI (gcc's default gnu17 defines them): M_PI, M_PIl,
# M_PIf32, ... An input of that name would be macro-expanded into a number.
_MATH_CONSTANTS: Final = frozenset(
    f"M_{base}{suffix}"
    for base in ("E", "LOG2E", "LOG10E", "LN2", "LN10", "PI", "PI_2", "PI_4", "1_PI", "2_PI",
                 "2_SQRTPI", "SQRT2", "SQRT1_2")
    for suffix in ("", "l", "f", "f16", "f32", "f64", "f128", "f32x", "f64x", "f128x")
)

# Names the generated C uses or that <math.h> may define as macros, plus C++ keywords a
# header included from C++ must not use.
C_RESERVED: Final = C99_KEYWORDS | {
    "obs", "out", "main", "fabs", "dtcc_min", "dtcc_max", "NULL", "EOF", "errno",
    "INFINITY", "NAN", "HUGE_VAL", "HUGE_VALF", "HUGE_VALL", "FP_NAN", "FP_INFINITE",
    "FP_ZERO", "FP_SUBNORMAL", "FP_NORMAL", "FP_FAST_FMA", "FP_ILOGB0", "FP_ILOGBNAN",
    "MATH_ERRNO", "MATH_ERREXCEPT", "math_errhandling", "fpclassify", "isfinite", "isinf",
    "isnan", "isnormal", "signbit", "isgreater", "isgreaterequal", "isless", "islessequal",
    "islessgreater", "isunordered", "bool", "true", "false", "class", "namespace",
    "template", "typename", "new", "delete", "this", "operator", "private", "public",
    "protected", "virtual", "friend", "using", "try", "catch", "throw", "explicit",
    "mutable", "export", "asm", "wchar_t",
    "MAXFLOAT", "HUGE", "FP_FAST_FMAF", "FP_FAST_FMAL", "FP_LLOGB0", "FP_LLOGBNAN",
    "FP_INT_UPWARD", "FP_INT_DOWNWARD", "FP_INT_TOWARDZERO", "FP_INT_TONEARESTFROMZERO",
    "FP_INT_TONEAREST", "issignaling", "iscanonical", "issubnormal", "iszero",
} | _MATH_CONSTANTS
