"""Hand-built policies for the emitter tests: the thesis' task shapes, no training needed."""

from __future__ import annotations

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
    Slot,
    Split,
    Value,
    Var,
)
from dtcc.ir.program import Features, InputSpec, Outputs, Program
from dtcc.ir.walk import number_leaves
from dtcc.policy import LeafStats, Policy

CARTPOLE_INPUTS = (
    InputSpec("cart_position", "cart position x", "m", -4.8, 4.8),
    InputSpec("cart_velocity", "cart velocity v", "m/s", -10.0, 10.0),
    InputSpec("pole_angle", "pole angle θ", "rad", -0.418, 0.418),
    InputSpec("pole_velocity", "pole angular velocity ω", "rad/s", -10.0, 10.0),
)

PROVENANCE = {
    "dtcc_version": "0.1.0", "grammar": "grammars/cartpole_orthogonal.bnf",
    "grammar_sha256": "9f2c" + "0" * 60, "seed": 42, "generation": 17,
    "passes": ["algebra", "deadcode", "merge"],
    "command": "dtcc evolve examples/cartpole.toml",
}


def dot(weights: list[float]) -> Expr:
    """``dot([w…])`` lowered as the parser does: w0*x[0] + … + wn-1*x[n-1], left to right."""
    terms: list[Expr] = [BinOp("*", Const(w), Var(i)) for i, w in enumerate(weights)]
    total = terms[0]
    for term in terms[1:]:
        total = BinOp("+", total, term)
    return total


def cartpole() -> Policy:
    """The thesis' orthogonal CartPole tree: two tests, one learned leaf."""
    tree = Split(
        Compare("<", Var(2), Const(0.022)),
        Split(Compare(">=", Var(3), Const(-0.3)), Leaf(0, Learned()), Leaf(1, Action(0))),
        Leaf(2, Action(1)),
    )
    program = Program(inputs=CARTPOLE_INPUTS, tree=tree,
                      outputs=Outputs("discrete", ("push left", "push right")),
                      task_id="CartPole-v1")
    leaves = {
        0: LeafStats(action=1, q=(10.5, 12.25), visits=(130, 1104), coverage=0.4123),
        1: LeafStats(action=0, q=(8.0, 2.0), visits=(500, 20), coverage=0.25),
        2: LeafStats(action=1, q=(1.0, 9.0), visits=(40, 900)),
    }
    metrics = {"train_mean": 498.2, "test_mean": 500.0, "test_std": 0.0,
               "test_episodes": 100, "solved": True, "solved_share": 1.0}
    return Policy(program=program, leaves=leaves, metrics=metrics, provenance=PROVENANCE)


def three_actions() -> Policy:
    """A MountainCar-like 2-input task with 3 actions, ``lt``-style tests, a division."""
    inputs = (InputSpec("position", "car position p", "m", -1.2, 0.6),
              InputSpec("velocity", "car velocity v", "m/s", -0.07, 0.07))
    tree = Split(
        Compare("<", Var(1), Const(1e-05)),
        Split(Compare("<=", BinOp("/", Var(0), Var(1)), Const(-0.5)),
              Leaf(0, Action(2)), Leaf(1, Action(0))),
        Split(Compare("!=", Call("max", (Var(0), Const(-0.0))), Call("abs", (Var(1),))),
              Leaf(2, Action(2)), Leaf(3, Action(1))),
    )
    program = Program(inputs=inputs, tree=tree,
                      outputs=Outputs("discrete", ("push left", "no push", "push right")),
                      task_id="MountainCar-v0")
    return Policy(program=program, metrics={"test_mean": -110.3, "test_std": 8.25,
                                            "test_episodes": 1000})


def oblique() -> Policy:
    """A min-max oblique CartPole tree: ``dot`` tests over all four scaled inputs."""
    tree = Split(
        Compare("<", dot([0.1, -0.25, 0.8, 0.35]), Const(0.41)),
        Leaf(0, Action(0)),
        Split(Compare(">", dot([0.0, 0.5, -0.125, 1.0]), Const(0.75)),
              Leaf(1, Action(1)), Leaf(2, Action(0))),
    )
    program = Program(inputs=CARTPOLE_INPUTS, tree=tree, features=Features("minmax"),
                      outputs=Outputs("discrete", ("push left", "push right")),
                      task_id="CartPole-v1")
    return Policy(program=program, leaves={0: LeafStats(coverage=0.5, visits=(10, 2))},
                  metrics={"test_mean": 499.1, "test_std": 2.5, "test_episodes": 100,
                           "solved": True}, provenance={"seed": 7})


def continuous() -> Policy:
    """A MountainCarContinuous-like tree over an evolved action table (chapter 4)."""
    inputs = (InputSpec("position", "car position p", "m", -1.2, 0.6),
              InputSpec("velocity", "car velocity v", "m/s", -0.07, 0.07))
    tree = Split(Compare(">", Var(1), Const(0.0)), Leaf(0, Slot(1)),
                 Split(Compare("<", Var(0), Const(-0.85)), Leaf(1, Learned()), Leaf(2, Slot(0))))
    program = Program(inputs=inputs, tree=tree,
                      outputs=Outputs("continuous", table=((-1.0, 0.0), (1.0, 0.5), (0.25, -0.0)),
                                      units=("N", "")),
                      task_id="MountainCarContinuous-v0")
    return Policy(program=program, leaves={1: LeafStats(action=2)},
                  metrics={"test_mean": 93.7}, provenance={"seed": 3})


def regression() -> Policy:
    """A regression tree: leaves return numbers."""
    tree = Split(Compare("<", BinOp("-", Var(0), Neg(Var(1))), Const(2.5)),
                 Leaf(0, Value(1.5)),
                 Split(Compare(">=", Call("min", (Var(0), Var(1))), Const(0.0)),
                       Leaf(1, Value(-3.0)), Leaf(2, Value(0.1 + 0.2))))
    program = Program(inputs=(InputSpec("a"), InputSpec("b")), tree=tree,
                      outputs=Outputs("regression"), task_id="toy-regression",
                      task_kind="tabular")
    return Policy(program=program)


def literals() -> Policy:
    """Floats that must survive printing: 0.1 + 0.2, -0.0, subnormals, the largest double."""
    inputs = tuple(InputSpec(f"u{i}", f"signal {i} s{i}", "V", -1.0, 1.0) for i in range(3))
    tests = [Compare("<", Var(0), Const(0.1 + 0.2)), Compare(">=", Var(1), Const(-0.0)),
             Compare("<", BinOp("*", Var(2), Const(1.7976931348623157e308)), Const(5e-324)),
             Compare("<=", BinOp("-", Var(0), Var(1)), Const(2.2250738585072014e-308)),
             Compare("==", BinOp("/", Var(2), Const(3.0)), Const(1e-05))]
    tree: Split | Leaf = Leaf(0, Action(1))
    for k, test in enumerate(reversed(tests)):
        tree = Split(test, Leaf(0, Action(k % 3)), tree)
    program = Program(inputs=inputs, tree=number_leaves(tree),
                      outputs=Outputs("classes", ("low", "mid", "high")), task_id="literals")
    return Policy(program=program)


def hostile() -> Policy:
    """User text that must not break out of comments, strings, docstrings or Markdown."""
    inputs = (InputSpec("speed", 'speed """ */ \\ \n|*_<b>', "m/s */ ??=", -1.0, 1.0),
              InputSpec("load", "load\u2028 # `x`", "kg", 0.0, 2.0))
    tree = Split(Compare(">", Var(0), Var(1)), Leaf(0, Action(0)), Leaf(1, Action(1)))
    program = Program(inputs=inputs, tree=tree,
                      outputs=Outputs("discrete", ('say "hi"\\ */', "θ <b>&amp; | x")),
                      task_id='evil */ """ \\ task')
    return Policy(program=program, provenance={"command": "dtcc `evolve` | x"})


def tabular() -> Policy:
    """A breast-cancer-like classifier: min-max features over training ranges, class counts."""
    inputs = (InputSpec("worst_radius", "worst radius", "", 7.93, 36.04),
              InputSpec("mean_texture", "mean texture", "", 9.71, 39.28),
              InputSpec("worst_concave_points", "worst concave points", "", 0.0, 0.291))
    tree = Split(Compare("<", Var(0), Const(0.32)),
                 Split(Compare(">", Var(2), Var(1)), Leaf(0, Action(1)), Leaf(1, Action(0))),
                 Leaf(2, Action(1)))
    program = Program(inputs=inputs, tree=tree, features=Features("minmax"),
                      outputs=Outputs("classes", ("benign", "malignant")),
                      task_id="breast_cancer:target", task_kind="tabular")
    leaves = {0: LeafStats(action=1, q=(0.25, 0.75), visits=(3, 9), coverage=12 / 455),
              1: LeafStats(action=0, q=(0.95, 0.05), visits=(280, 15), coverage=295 / 455),
              2: LeafStats(action=1, q=(0.02, 0.98), visits=(3, 145), coverage=148 / 455)}
    metrics = {"train_mean": 0.9035, "test_mean": 0.9211, "test_episodes": 114}
    return Policy(program=program, leaves=leaves, metrics=metrics,
                  provenance={"seed": 0, "generation": 60})


ALL = {"cartpole": cartpole, "three_actions": three_actions, "oblique": oblique,
       "continuous": continuous, "regression": regression, "literals": literals,
       "hostile": hostile, "tabular": tabular}
