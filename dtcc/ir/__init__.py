"""The typed IR: nodes, the policy DSL parser, type checker, JSON, and the interpreter.

The IR is where every stage of dtcc meets: phenotypes are parsed into it, the fitness loop
and the emitters read it, passes rewrite it, and ``interpret`` defines what it means.
"""

from dtcc.ir.interpret import evaluate, interpret
from dtcc.ir.jsonio import expr_from_json, expr_to_json, from_json, to_json
from dtcc.ir.nodes import (
    Action,
    BinOp,
    Call,
    Compare,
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
from dtcc.ir.parse import parse, parse_expr
from dtcc.ir.program import Signature
from dtcc.ir.text import to_text
from dtcc.ir.typecheck import typecheck

__all__ = [
    "Action",
    "BinOp",
    "Call",
    "Compare",
    "Const",
    "Expr",
    "Leaf",
    "Learned",
    "Neg",
    "Output",
    "Signature",
    "Slot",
    "Split",
    "Tree",
    "Value",
    "Var",
    "evaluate",
    "expr_from_json",
    "expr_to_json",
    "from_json",
    "interpret",
    "parse",
    "parse_expr",
    "to_json",
    "to_text",
    "typecheck",
]
