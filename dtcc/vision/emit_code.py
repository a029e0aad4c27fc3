"""Python and C99 code for a whole pipeline: raw frame -> crop, resize, kernels -> tree.

Both take the frame exactly as ALE gives it (210 rows x 160 columns x 3 channels, row,
column, channel order, one byte each) and compute the stage of ``dtcc.vision.stage`` in
integers, so they agree with the numpy reference bit for bit: the same source pixels, the
same integer kernel sums, the same first maximum. The tree is printed by the shared
printers of ``dtcc.emit`` over the 2k coordinates (as doubles; the comparisons are exact).

The Python module is standard library only and splits each window's sum into a part that
depends on its rows only (each row's most common colour) and the few pixels unlike their
row's colour, exactly (integers), so a frame costs milliseconds, not a second; the C file
runs the plain 75-tap definition (no heap, no globals but constant tables).
"""

from __future__ import annotations

from dtcc.emit.common import C_SYNTAX, PYTHON_SYNTAX, nest
from dtcc.emit.exprs import Used, c_compare, python_compare
from dtcc.emit.names import C_RESERVED, PYTHON_RESERVED, check_identifier, one_line
from dtcc.ir.nodes import Action, Leaf, Tree
from dtcc.ir.program import Program
from dtcc.ir.text import to_text
from dtcc.ir.walk import tree_vars
from dtcc.policy import Policy
from dtcc.vision.pipeline import pipeline_parts
from dtcc.vision.stage import FRAME_COLS, FRAME_ROWS, KERNEL, SCALE, VisionStage, source_index

__all__ = ["emit_c", "emit_python"]


def _rows_cols(stage: VisionStage) -> tuple[list[int], list[int]]:
    rows = [r + stage.crop_top for r in source_index(stage.size, FRAME_ROWS - stage.crop_top)]
    return rows, source_index(stage.size, FRAME_COLS)


def _ints(values: list[int], per_line: int = 16, pad: str = "    ") -> str:
    chunks = [", ".join(str(v) for v in values[i:i + per_line])
              for i in range(0, len(values), per_line)]
    return (",\n" + pad).join(chunks)


def _leaf_python(names: tuple[str, ...]):  # type: ignore[no-untyped-def]
    def leaf(node: Leaf) -> list[str]:
        assert isinstance(node.output, Action)
        return [f"return {node.output.k}  # {one_line(names[node.output.k])}"]
    return leaf


_PY_STAGE = '''
def _changed(frame):
    """Per resized row its commonest colour b, and the pixels unlike b: (y, x, colour)."""
    data = frame if isinstance(frame, bytes) else bytes(frame)
    if len(data) != {n_bytes}:
        raise ValueError("frame must hold 210 * 160 * 3 = 100800 values")
    levels, changed = [], []
    for y, row in enumerate(_ROWS):
        base = row * {row_bytes}
        line = [data[base + p:base + p + 3] for p in _COL_BYTES]
        b = max(sorted(set(line)), key=line.count)  # the row's most common colour
        levels.append(b)
        if line.count(b) != len(line):
            changed += [(y, x, colour) for x, colour in enumerate(line) if colour != b]
    return levels, changed


def features(frame):
    """The 2k coordinates (x0, y0, x1, y1, ...) of each kernel's first best match.

    Exact integer sums, split as sum(q * v) = sum(q * (v - b_row)) + sum(q * b_row): the
    second part depends on the window's rows only, the first only on the few pixels unlike
    their row's most common colour.
    """
    levels, changed = _changed(frame)
    found = []
    for q in _KERNELS:
        column_sums = [[sum(q[(dy * {kernel} + dx) * 3 + c] for dx in range({kernel}))
                        for c in range(3)] for dy in range({kernel})]
        response = []
        for oy in range(_OUT):
            level = 0
            for dy in range({kernel}):
                b, w = levels[oy + dy], column_sums[dy]
                level += w[0] * b[0] + w[1] * b[1] + w[2] * b[2]
            response.append([level] * _OUT)
        tables = {{}}
        for y, x, colour in changed:
            b = levels[y]
            key = colour + b
            table = tables.get(key)
            if table is None:
                d0, d1, d2 = colour[0] - b[0], colour[1] - b[1], colour[2] - b[2]
                table = [q[t] * d0 + q[t + 1] * d1 + q[t + 2] * d2 for t in range(0, 75, 3)]
                tables[key] = table
            for dy in range({kernel}):
                oy = y - dy
                if 0 <= oy < _OUT:
                    out = response[oy]
                    for dx in range({kernel}):
                        ox = x - dx
                        if 0 <= ox < _OUT:
                            out[ox] += table[dy * {kernel} + dx]
        best, best_x, best_y = None, 0, 0
        for oy, out in enumerate(response):
            top = max(out)
            if best is None or top > best:  # strictly greater: the first maximum wins
                best, best_x, best_y = top, out.index(top), oy
        found += [best_x, best_y]
    return found
'''


def _checked(policy: Policy, name: str, reserved: frozenset[str],
             language: str) -> tuple[VisionStage, Tree, Program, list[str]]:
    """The pipeline's stage, tree, program and input names, every name a valid identifier.

    Raises:
        DtccError: The module name or an input name is not an identifier of ``language``.
    """
    check_identifier(name, "--name", reserved, language)
    stage, tree = pipeline_parts(policy)
    inputs = [spec.name for spec in policy.program.inputs]
    for i, spec_name in enumerate(inputs):
        check_identifier(spec_name, f"task.inputs[{i}].name", reserved, language)
    return stage, tree, policy.program, inputs


def emit_python(policy: Policy, name: str) -> dict[str, str]:
    """``{name}.py``: ``act(frame)`` on a flat sequence of 100 800 ints or bytes."""
    stage, tree, program, inputs = _checked(policy, name, PYTHON_RESERVED, "Python")
    rows, cols = _rows_cols(stage)
    kernels = ",\n    ".join(f"({_ints([int(v) for v in k.reshape(-1)], 15, '     ')})"
                             for k in stage.kernels)
    used = Used()
    body = nest(tree, PYTHON_SYNTAX, lambda t: python_compare(t, inputs.__getitem__, used),
                _leaf_python(program.outputs.names))
    rules = to_text(tree, indent=True, names=inputs)
    lines = [
        f'"""{one_line(program.task_id)} vision pipeline, compiled by dtcc: raw frame -> '
        "action.", "", f"Crop the top {stage.crop_top} rows, resize to {stage.size} x "
        f"{stage.size} (nearest pixel centre), correlate each 5 x 5 x 3",
        f"kernel (integer weights q, weight q / {SCALE}), take the first maximum's column and "
        "row,", "then decide with the tree:", "",
        *("    " + line for line in rules.splitlines()), "",
        "Standard library only; do not edit, recompile from the policy file.", '"""', "",
        f"ACTIONS = {tuple(program.outputs.names)!r}",
        f"INPUTS = {tuple(inputs)!r}",
        f"_SIZE = {stage.size}", f"_OUT = {stage.out}",
        f"_ROWS = (\n    {_ints(rows)},\n)",
        f"_COL_BYTES = (\n    {_ints([3 * c for c in cols])},\n)",
        f"_KERNELS = (\n    {kernels},\n)",
        _PY_STAGE.format(n_bytes=FRAME_ROWS * FRAME_COLS * 3, row_bytes=FRAME_COLS * 3,
                         kernel=KERNEL), "",
        "def decide(coordinates):",
        '    """The tree: coordinates -> action index."""',
        *(f"    {n} = float(coordinates[{i}])" for i, n in enumerate(inputs)),
        *body, "", "",
        "def act(frame):",
        '    """Action index for one raw frame (flat: row, column, channel)."""',
        "    return decide(features(frame))", "",
    ]
    return {f"{name}.py": "\n".join(lines)}


def _leaf_c(names: tuple[str, ...]):  # type: ignore[no-untyped-def]
    def leaf(node: Leaf) -> list[str]:
        assert isinstance(node.output, Action)
        return [f"return {node.output.k}; /* {one_line(names[node.output.k])} */"]
    return leaf


_C_STAGE = '''
void {name}_features(const unsigned char frame[210 * 160 * 3], int out[{n_inputs}])
{{
    unsigned char img[{size}][{size}][3];
    int i, j, c, k;
    for (i = 0; i < {size}; ++i) {{
        for (j = 0; j < {size}; ++j) {{
            for (c = 0; c < 3; ++c) {{
                img[i][j][c] = frame[({name}_rows[i] * 160 + {name}_cols[j]) * 3 + c];
            }}
        }}
    }}
    for (k = 0; k < {k}; ++k) {{
        long best = 0;
        int best_x = 0, best_y = 0, first = 1;
        for (i = 0; i < {out}; ++i) {{
            for (j = 0; j < {out}; ++j) {{
                long acc = 0;
                int dy, dx;
                for (dy = 0; dy < 5; ++dy) {{
                    for (dx = 0; dx < 5; ++dx) {{
                        const long *q = &{name}_kernels[k][(dy * 5 + dx) * 3];
                        const unsigned char *v = img[i + dy][j + dx];
                        acc += q[0] * v[0] + q[1] * v[1] + q[2] * v[2];
                    }}
                }}
                if (first || acc > best) {{ /* strictly greater: the first maximum wins */
                    best = acc;
                    best_x = j;
                    best_y = i;
                    first = 0;
                }}
            }}
        }}
        out[2 * k] = best_x;
        out[2 * k + 1] = best_y;
    }}
}}
'''


def emit_c(policy: Policy, name: str) -> dict[str, str]:
    """``{name}.h`` and ``{name}.c``: ``int {name}_act(const unsigned char frame[...])``."""
    stage, tree, program, inputs = _checked(policy, name, C_RESERVED, "C")
    rows, cols = _rows_cols(stage)
    kernels = ",\n    ".join("{" + _ints([int(v) for v in k.reshape(-1)], 12, "     ") + "}"
                             for k in stage.kernels)
    n = len(inputs)
    used = Used()
    body = nest(tree, C_SYNTAX, lambda t: c_compare(t, inputs.__getitem__, used),
                _leaf_c(program.outputs.names))
    guard = f"{name.upper()}_H"
    header = "\n".join([
        f"/* {one_line(program.task_id)} vision pipeline, compiled by dtcc. */",
        f"#ifndef {guard}", f"#define {guard}", "",
        f"#define {name.upper()}_N_ACTIONS {program.outputs.count}",
        f"#define {name.upper()}_N_INPUTS {n}", "",
        "/* The 2k coordinates (x0, y0, x1, y1, ...) of each kernel's first best match. */",
        f"void {name}_features(const unsigned char frame[210 * 160 * 3], int out[{n}]);",
        "/* Action index for one raw ALE frame (rows, columns, channels; 100800 bytes). */",
        f"int {name}_act(const unsigned char frame[210 * 160 * 3]);", "",
        f"#endif /* {guard} */", ""])
    source = "\n".join([
        f"/* {one_line(program.task_id)} vision pipeline, compiled by dtcc; do not edit. */",
        f'#include "{name}.h"', "",
        f"static const int {name}_rows[{stage.size}] = {{\n    {_ints(rows)}\n}};",
        f"static const int {name}_cols[{stage.size}] = {{\n    {_ints(cols)}\n}};",
        f"/* kernel integers q (weight q / {SCALE}), index (dy * 5 + dx) * 3 + channel */",
        f"static const long {name}_kernels[{stage.k}][75] = {{\n    {kernels}\n}};",
        _C_STAGE.format(name=name, n_inputs=n, size=stage.size, out=stage.out, k=stage.k),
        f"int {name}_act(const unsigned char frame[210 * 160 * 3])", "{",
        f"    int c[{n}];",
        f"    {name}_features(frame, c);", "    {",
        *(f"    const double {v} = (double)c[{i}];" for i, v in enumerate(inputs)
          if i in tree_vars(tree)),
        *("    " + line for line in body), "    }", "}", ""])
    return {f"{name}.h": header, f"{name}.c": source}
