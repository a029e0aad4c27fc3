"""dtcc vs scikit-learn's CART on the same folds: test accuracy and complexity M.

    python benchmarks/tabular.py                     # the three examples, seeds 0 1 2
    python benchmarks/tabular.py --seeds 0 --datasets breast_cancer

For each example config and seed, dtcc evolves a tree (search on the 4 training folds,
held-out test fold 0) and scikit-learn's ``DecisionTreeClassifier`` is fitted on the same
training rows twice, with comparable size: ``max_leaf_nodes`` = the dtcc tree's leaves,
and ``max_depth`` = its depth. CART trees are converted into dtcc's IR (``x <= t`` splits,
majority-class leaves), checked to predict as scikit-learn does, and scored with the same
``dtcc.metrics.complexity`` (M of the tree as fitted, and after ``merge``, which removes the
splits whose two sides predict one class). dtcc's tree is compiled to C and the C is run on
every row of the table against the interpreter. Needs scikit-learn and gcc.
Results: ``runs/benchmarks/results/tabular.json`` (``benchmarks/results/`` with ``--write``).
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))  # tests.emit.harness runs the compiled C

from results_io import add_write_flag, save  # noqa: E402

from dtcc.emit import resolve  # noqa: E402
from dtcc.ir.execute import act  # noqa: E402
from dtcc.ir.nodes import Action, Compare, Const, Leaf, Split, Tree, Var  # noqa: E402
from dtcc.ir.walk import depth, leaves, number_leaves  # noqa: E402
from dtcc.kinds.tabular import evolve_tabular  # noqa: E402
from dtcc.kinds.tabular.problem import prepare  # noqa: E402
from dtcc.kinds.tabular.run import resolve_config  # noqa: E402
from dtcc.kinds.tabular.vector import leaf_ids, predict  # noqa: E402
from dtcc.metrics import complexity  # noqa: E402
from dtcc.passes import merge  # noqa: E402
from dtcc.policy import load  # noqa: E402

DATASETS = ("breast_cancer", "wine", "iris")


def cart_to_ir(model: Any) -> Tree:
    """A fitted DecisionTreeClassifier as a dtcc tree: ``x[f] <= t`` goes left (then)."""
    t = model.tree_

    def build(node: int) -> Tree:
        left, right = int(t.children_left[node]), int(t.children_right[node])
        if left == -1:
            k = int(np.argmax(t.value[node][0]))
            return Leaf(0, Action(int(model.classes_[k])))
        test = Compare("<=", Var(int(t.feature[node])), Const(float(t.threshold[node])))
        return Split(test, build(left), build(right))

    return number_leaves(build(0))


def cart(x_train: Any, y_train: Any, x_test: Any, y_test: Any, seed: int,
         **size: int) -> dict[str, Any]:
    from sklearn.tree import DecisionTreeClassifier

    model = DecisionTreeClassifier(random_state=seed, **size).fit(x_train, y_train)
    tree = cart_to_ir(model)
    ours = predict(tree, leaf_ids(tree, x_test))
    agree = float(np.mean(ours == model.predict(x_test)))
    return {"test_accuracy": float(np.mean(ours == y_test)), "M": complexity(tree),
            "M_merged": complexity(merge(tree)), "leaves": len(leaves(tree)),
            "depth": depth(tree), "ir_agrees_with_sklearn": agree, **size}


def c_agrees(policy_path: Path, x: Any) -> bool:
    from tests.emit.harness import canonical, first_difference, run_c

    policy = load(policy_path)
    rows = [tuple(r) for r in x.tolist()]
    program = resolve(policy)
    want = [canonical(act(program, row)) for row in rows]
    return first_difference(run_c(policy, rows), want, rows) is None


def run(dataset: str, seed: int) -> dict[str, Any]:
    config = resolve_config(ROOT / "examples" / f"tabular_{dataset}.toml", seed=seed)
    prepared = prepare(config)
    with tempfile.TemporaryDirectory() as tmp:
        start = time.perf_counter()
        outcome = evolve_tabular(config, Path(tmp) / "run")
        seconds = time.perf_counter() - start
        simplified = Path(tmp) / "run" / "simplified.policy.json"
        tree = load(simplified).program.tree
        c_ok = c_agrees(simplified, prepared.table.x)
    best = outcome.metrics["best"]
    table = prepared.table
    x_train, x_test = table.x[prepared.train.rows], table.x[prepared.test.rows]
    y_train, y_test = prepared.train.data.classes, prepared.test.data.classes
    dtcc = {"test_accuracy": best["test_table"]["accuracy"],
            "test_balanced_accuracy": best["test_table"]["balanced_accuracy"],
            "train": best["train"], "M": complexity(tree), "leaves": len(leaves(tree)),
            "depth": depth(tree), "seconds": round(seconds, 1), "c_agrees_on_every_row": c_ok}
    return {"dataset": dataset, "seed": seed, "dtcc": dtcc,
            "cart_leaves": cart(x_train, y_train, x_test, y_test, seed,
                                max_leaf_nodes=max(2, dtcc["leaves"])),
            "cart_depth": cart(x_train, y_train, x_test, y_test, seed,
                               max_depth=max(1, dtcc["depth"]))}


def _row(r: dict[str, Any]) -> str:
    d, cl, cd = r["dtcc"], r["cart_leaves"], r["cart_depth"]
    return (f"{r['dataset']:<14}{r['seed']:>5}  {d['test_accuracy']:>7.3f} {d['M']:>7.1f} "
            f"{d['leaves']:>4}  {cl['test_accuracy']:>7.3f} {cl['M']:>7.1f} {cl['M_merged']:>7.1f}"
            f"  {cd['test_accuracy']:>7.3f} {cd['M']:>7.1f} {cd['M_merged']:>7.1f}"
            f"  {'yes' if d['c_agrees_on_every_row'] else 'NO':>4} {d['seconds']:>6.1f}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    parser.add_argument("--datasets", nargs="+", default=list(DATASETS), choices=DATASETS)
    add_write_flag(parser)
    args = parser.parse_args()
    print(f"{'dataset':<14}{'seed':>5}  {'dtcc':>7} {'M':>7} {'lvs':>4}  "
          f"{'CART=lv':>7} {'M':>7} {'M mrg':>7}  {'CART=d':>7} {'M':>7} {'M mrg':>7}"
          f"  {'C ok':>4} {'sec':>6}")
    results = []
    for dataset in args.datasets:
        for seed in args.seeds:
            results.append(run(dataset, seed))
            print(_row(results[-1]), flush=True)
    summary = {}
    for dataset in args.datasets:
        mine = [r for r in results if r["dataset"] == dataset]
        summary[dataset] = {
            key: {"test_accuracy": statistics.fmean(r[key]["test_accuracy"] for r in mine),
                  "M": statistics.fmean(r[key]["M"] for r in mine)}
            for key in ("dtcc", "cart_leaves", "cart_depth")}
        s = summary[dataset]
        print(f"{dataset:<14} mean  dtcc {s['dtcc']['test_accuracy']:.3f} (M {s['dtcc']['M']:.1f})"
              f"  CART same leaves {s['cart_leaves']['test_accuracy']:.3f} "
              f"(M {s['cart_leaves']['M']:.1f})  CART same depth "
              f"{s['cart_depth']['test_accuracy']:.3f} (M {s['cart_depth']['M']:.1f})")
    save("tabular.json", {"runs": results, "mean": summary}, args.write)


if __name__ == "__main__":
    main()
