"""Identifiers and literal text that reach generated code, checked and escaped per language.

A policy file names its inputs and the user names the artefact; both end up as identifiers
in Python and C. A name that is a keyword, a builtin the module relies on, or a name the
generated code already uses would make the artefact fail to compile or, worse, silently
mean something else, so it is refused here with one clear line before anything is rendered.
"""

from __future__ import annotations

import re
import unicodedata
from collections.abc import Iterable
from typing import Final

from dtcc.errors import DtccError
from dtcc.ir.identifiers import C_RESERVED, IDENTIFIER, PYTHON_RESERVED

__all__ = [
    "C_RESERVED",
    "PYTHON_RESERVED",
    "Namer",
    "c_comment",
    "c_string",
    "check_identifier",
    "one_line",
    "visible",
]

_QUESTIONS: Final = re.compile(r"\?(?=\?)")


def check_identifier(name: str, what: str, reserved: frozenset[str], language: str) -> str:
    """Return ``name`` if it can be an identifier in ``language``; raise ``DtccError`` if not.

    C reserves every file-scope name that starts with an underscore, so C refuses those too.
    """
    if not IDENTIFIER.match(name):
        raise DtccError(what, f"{name!r} is not an identifier ([A-Za-z_][A-Za-z0-9_]*)")
    if name in reserved:
        raise DtccError(what, f"{name!r} is a keyword or reserved name in generated {language}")
    if language == "C" and name.startswith("_"):
        raise DtccError(what, f"{name!r}: names starting with '_' are reserved in C")
    if language == "Python" and name.startswith("__"):
        raise DtccError(what, f"{name!r}: dunder names are reserved in generated Python")
    return name


class Namer:
    """Hands out distinct local identifiers that avoid reserved and already-taken names."""

    def __init__(self, taken: Iterable[str]) -> None:
        self._taken = set(taken)

    def fresh(self, base: str) -> str:
        """``base`` if free, else ``base_2``, ``base_3``, …; the result is taken from now on."""
        candidate, n = base, 1
        while candidate in self._taken:
            n += 1
            candidate = f"{base}_{n}"
        self._taken.add(candidate)
        return candidate


def visible(text: str) -> str:
    r"""``text`` with control characters and lone surrogates spelled out (``\x00``, ``\ud800``).

    A NUL would end a C string early, an ESC would reach a reviewer's terminal from a rule
    sheet, and a lone surrogate (valid in JSON, not in UTF-8) cannot be written at all; the
    rule sheet and the C strings show them as escapes instead. Other text is kept as it is.
    """
    return "".join(_spelled(c) if unicodedata.category(c) in ("Cc", "Cs") else c for c in text)


def _spelled(char: str) -> str:
    code = ord(char)
    return f"\\x{code:02x}" if code < 0x100 else f"\\u{code:04x}"


def one_line(text: str) -> str:
    """Collapse whitespace and control characters so user text fits on one comment line."""
    return " ".join("".join(c if c.isprintable() else " " for c in text).split())


def c_comment(text: str) -> str:
    """Text safe inside a C block comment (no ``*/``, no line breaks, no trigraph ``??``)."""
    # Every "?" followed by another gets a space: "???/" must not leave a "??/" behind.
    return _QUESTIONS.sub("? ", one_line(text).replace("*/", "* /").replace("/*", "/ *"))


def c_string(text: str) -> str:
    r"""A C99 string literal with the same UTF-8 bytes; non-ASCII as 3-digit octal escapes.

    Octal escapes stop after three digits, unlike ``\x`` escapes, which would swallow a
    following hex digit.
    """
    parts: list[str] = []
    for byte in visible(text).encode("utf-8"):
        char = chr(byte)
        if char in '"\\':
            parts.append("\\" + char)
        elif char == "?":
            parts.append("\\?")
        elif 0x20 <= byte < 0x7F:
            parts.append(char)
        else:
            parts.append(f"\\{byte:03o}")
    return '"' + "".join(parts) + '"'
