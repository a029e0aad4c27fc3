"""A recursive-descent reader for the common case of the policy DSL: valid phenotypes.

A search parses thousands of phenotypes per generation; with the native backend, Lark's
LALR parse of a 1024-codon phenotype (≈17 ms) costs more than training the tree. This
reader accepts the same language and builds the same IR, about thirty times faster, but it
never reports an error: on anything it does not accept as is (a syntax error, a name the
task lacks, a tree too deep for Python's stack, a condition opening with ``(``, which is
ambiguous before its end), it returns None and ``dtcc.ir.parse`` runs the Lark parser,
which gives the IR or its located message. So the only thing that can differ is speed;
``tests/ir/test_fastparse.py`` compares both on random phenotypes of every shipped grammar.

Tokens follow ``policy.lark``: a NUMBER may carry a ``-`` only where an operand may start
(the contextual lexer's rule), keywords end at a word boundary and are never names.
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterable
from typing import Final

from dtcc.errors import IRError
from dtcc.ir.nodes import (
    Action,
    BinOp,
    Call,
    Compare,
    CompareOp,
    Const,
    Expr,
    Leaf,
    Learned,
    Neg,
    Output,
    Slot,
    Split,
    Tree,
    Value,
    Var,
)
from dtcc.ir.program import Signature
from dtcc.ir.typecheck import output_problem, variable_problem

__all__ = ["fast_parse", "lower_dot"]

_TOKEN: Final = re.compile(
    r"[ \t\f\r\n]*(?:((?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?)|([A-Za-z_]\w*)"
    r"|(-(?=\d|\.\d))|(<=|>=|==|!=|[-+*/<>(),\[\]]))", re.ASCII)
_NUM, _NAME, _SIGN = "#", "$", "-#"  # number, name, '-' touching a number: no operator's spelling
_KEYWORDS: Final = frozenset({"if", "then", "else", "leaf", "action", "slot", "value", "lt",
                              "gt", "le", "ge", "eq", "ne", "abs", "min", "max", "dot"})
_COMPARISONS: Final = frozenset({"<", "<=", ">", ">=", "==", "!="})
_PREFIX: Final[dict[str, CompareOp]] = {
    "lt": "<", "gt": ">", "le": "<=", "ge": ">=", "eq": "==", "ne": "!=",
}


class _Reject(Exception):
    """Not accepted here: let the Lark parser decide (and explain)."""


def _tokens(text: str) -> tuple[list[str], list[str]] | None:
    """Kinds and texts of the tokens, or None if a character fits no token.

    Numbers are unsigned; a ``-`` touching the number after it is its own kind, read as
    that number's sign where an operand starts and as a minus elsewhere (the contextual
    lexer's rule).
    """
    if _TOKEN.sub("", text).strip(" \t\f\r\n"):
        return None  # something no token matches (findall below would skip it)
    kinds, values = [], []
    for number, word, sign, op in _TOKEN.findall(text):
        if number:
            kinds.append(_NUM)
            values.append(number)
        elif word:
            kinds.append(word if word in _KEYWORDS else _NAME)
            values.append(word)
        else:
            kinds.append(_SIGN if sign else op)
            values.append(sign or op)
    return kinds, values


class _Reader:
    def __init__(self, tokens: tuple[list[str], list[str]], task: Signature | None) -> None:
        self.kinds, self.values = tokens
        self.kinds += ["", ""]  # end of input (twice: a sign looks one token ahead)
        self.values += ["", ""]
        self.at, self.task = 0, task
        self.names = {n: i for i, n in enumerate(task.input_names)} if task else {}
        self.next_leaf = 0

    # --- tokens ----------------------------------------------------------------------------
    def _char(self, kind: str) -> bool:
        """Consume the next token if it is of ``kind`` (a touching sign is a minus here)."""
        found = self.kinds[self.at]
        if found == kind or (kind == "-" and found == _SIGN):
            self.at += 1
            return True
        return False

    def _expect(self, kind: str) -> None:
        if not self._char(kind):
            raise _Reject

    def _take(self) -> tuple[str, str]:
        """The next token's kind and text, consumed."""
        at = self.at
        self.at += 1
        return self.kinds[at], self.values[at]

    def _number(self, signed: bool) -> str:
        """A NUMBER token's text (with its touching ``-`` where ``signed``)."""
        at, kinds = self.at, self.kinds
        if kinds[at] == _NUM:
            self.at += 1
            return self.values[at]
        if signed and kinds[at] == _SIGN:
            self.at += 2
            return "-" + self.values[at + 1]
        raise _Reject

    # --- trees -----------------------------------------------------------------------------
    def tree(self) -> Tree:
        kind, _ = self._take()
        if kind == "(":
            inner = self.tree()
            self._expect(")")
            return inner
        if kind == "if":
            test = self.condition()
            self._expect("then")
            then = self.tree()
            self._expect("else")
            return Split(test, then, self.tree())
        if kind == "leaf":
            return self._leaf(Learned())
        if kind in ("action", "slot", "value"):
            self._expect("(")
            token = self._number(signed=True)
            self._expect(")")
            if kind == "value":
                return self._leaf(Value(_finite(token)))
            index = _index(token)
            return self._leaf(Action(index) if kind == "action" else Slot(index))
        raise _Reject

    def _leaf(self, output: Output) -> Leaf:
        if self.task is not None and output_problem(output, self.task) is not None:
            raise _Reject
        self.next_leaf += 1
        return Leaf(self.next_leaf - 1, output)

    # --- conditions and expressions --------------------------------------------------------
    def condition(self) -> Compare:
        kind = self.kinds[self.at]
        if kind in _PREFIX:
            self.at += 1
            self._expect("(")
            left = self.sum()
            self._expect(",")
            right = self.sum()
            self._expect(")")
            return Compare(_PREFIX[kind], left, right)
        if kind == "(":
            raise _Reject  # "(" cond ")" or "(" sum ")" COMP …: Lark's LALR tells them apart
        left = self.sum()
        op = self.kinds[self.at]
        if op not in _COMPARISONS:
            raise _Reject
        self.at += 1
        return Compare(op, left, self.sum())  # type: ignore[arg-type]

    def sum(self) -> Expr:
        total = self.product()
        while True:
            op = self.kinds[self.at]
            if op == _SIGN:
                op = "-"
            elif op != "+" and op != "-":
                return total
            self.at += 1
            total = BinOp(op, total, self.product())  # type: ignore[arg-type]

    def product(self) -> Expr:
        total = self.unary()
        while True:
            op = self.kinds[self.at]
            if op != "*" and op != "/":
                return total
            self.at += 1
            total = BinOp(op, total, self.unary())  # type: ignore[arg-type]

    def unary(self) -> Expr:
        kind = self.kinds[self.at]
        if kind == _NUM or kind == _SIGN:
            return Const(_finite(self._number(signed=True)))  # "-0.5" is one constant here
        if kind == "-":
            self.at += 1
            return Neg(self.unary())
        return self.atom()

    def atom(self) -> Expr:
        kind, word = self._take()
        if kind == "(":
            inner = self.sum()
            self._expect(")")
            return inner
        if kind in ("abs", "min", "max"):
            return self._call(kind)
        if kind == "dot":
            return self._dot()
        if kind != _NAME:
            raise _Reject
        if self._char("["):
            index = _index(self._number(signed=True))
            self._expect("]")
            if word != "x" or (self.task is not None and
                               variable_problem(index, self.task) is not None):
                raise _Reject
            return Var(index)
        if word not in self.names:
            raise _Reject
        return Var(self.names[word])

    def _call(self, fn: str) -> Expr:
        self._expect("(")
        args = [self.sum()]
        if fn != "abs":
            self._expect(",")
            args.append(self.sum())
        self._expect(")")
        return Call(fn, tuple(args))  # type: ignore[arg-type]

    def _dot(self) -> Expr:
        self._expect("(")
        self._expect("[")
        weights = [self.sum()]
        while self._char(","):
            weights.append(self.sum())
        self._expect("]")
        self._expect(")")
        if self.task is not None and len(weights) != self.task.n_inputs:
            raise _Reject
        return lower_dot(weights)


def lower_dot(weights: Iterable[Expr]) -> Expr:
    """``dot([w0, …, wn-1])`` as the left-folded sum ``((w0*x[0] + w1*x[1]) + …)``.

    Later stages then see one uniform expression language; the fold order is the order every
    target evaluates it in, so the sums agree bit for bit.
    """
    total: Expr | None = None
    for i, weight in enumerate(weights):
        term = BinOp("*", weight, Var(i))
        total = term if total is None else BinOp("+", total, term)
    if total is None:
        raise IRError("dot needs at least one weight")
    return total


def _finite(token: str) -> float:
    value = float(token)
    if not math.isfinite(value):
        raise _Reject
    return value


def _index(token: str) -> int:
    if not token.isdigit():
        raise _Reject
    return int(token)


def fast_parse(text: str, task: Signature | None = None) -> Tree | None:
    """The IR of a valid phenotype as ``dtcc.ir.parse.parse`` builds it, or None.

    None means "not decided here" (the caller parses with Lark); checks that run after
    parsing (depth limits, type checking) are the caller's, on either result.
    """
    tokens = _tokens(text)
    if tokens is None:
        return None
    reader = _Reader(tokens, task)
    try:
        tree = reader.tree()
    except (_Reject, RecursionError, IndexError):
        return None
    return tree if reader.kinds[reader.at] == "" else None
