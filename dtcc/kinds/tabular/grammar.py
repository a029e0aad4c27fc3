"""The grammar of thesis Table 7.3, adapted to any table.

Table 7.3 (``grammars/tabular_classifier.bnf``) is written for the thesis' 12 inputs and 4
scores. Here the same rules are generated for the table at hand: ``<var_index>`` ranges over
its ``n_inputs`` features (``GE_RANGE:n_inputs``), ``<output>`` lists one ``action(k)`` per
class plus ``<if>`` exactly as the table does, and constants are the thesis' grid
``[0, 1]`` step 0.01 over the min-max scaled inputs. Regression trees end in ``value(v)``
on a 101-point grid over the training target's range. The text is written into the run
directory, so the policy's provenance names and hashes the exact grammar that ran.
"""

from __future__ import annotations

from collections.abc import Sequence

from dtcc.errors import ConfigError

__all__ = ["table_grammar"]

_OPS = ("<", "<=", ">", ">=", "==", "!=")


def table_grammar(n_classes: int, ops: Sequence[str] = ("<", ">", "=="),
                  var_var: bool = True,
                  value_range: tuple[float, float] | None = None) -> str:
    """BNF text of Table 7.3 for a table with ``n_classes`` classes (0: regression).

    Args:
        n_classes: Class count; with 0, leaves are ``value(v)`` over ``value_range``.
        ops: Comparison operators of ``<op>``.
        var_var: Whether conditions may compare two features (Table 7.3: yes).
        value_range: ``(low, high)`` of the regression target.

    Raises:
        ConfigError: An unknown operator, or a regression grammar without a value range.
    """
    for op in ops:
        if op not in _OPS:
            raise ConfigError("grammar.ops", f"unknown operator {op!r} (known: {' '.join(_OPS)})")
    if not ops:
        raise ConfigError("grammar.ops", "name at least one operator")
    condition = "<var> <op> <const>" + (" | <var> <op> <var>" if var_var else "")
    lines = [
        "# Thesis Table 7.3 adapted by dtcc to this table (start symbol \"dt\").",
        "# Inputs are min-max scaled to the training range, so constants lie in [0, 1].",
        "<dt> ::= <if>",
        "<if> ::= if <condition> then <output> else <output>",
        f"<condition> ::= {condition}",
        "<var> ::= x[<var_index>]",
        "<var_index> ::= GE_RANGE:n_inputs",
        "<op> ::= " + " | ".join(f"'{op}'" for op in ops),
    ]
    if n_classes > 0:
        outputs = " | ".join(f"action({k})" for k in range(n_classes))
        lines.append(f"<output> ::= {outputs} | <if>")
    else:
        if value_range is None:
            raise ConfigError("grammar", "a regression grammar needs the target's range")
        low, high = float(value_range[0]), float(value_range[1])
        step = float(f"{(high - low) / 100:.2g}") if high > low else 1.0
        lines.append("<output> ::= value(<value>) | <if>")
        lines.append(f"<value> ::= RANGE({low!r}, {high + step / 2!r}, {step!r})")
    lines.append("<const> ::= RANGE(0, 1.005, 0.01)")
    return "\n".join(lines) + "\n"
