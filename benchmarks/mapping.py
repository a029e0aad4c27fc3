"""Mappings per second: dtcc's compiled mapper against the thesis' string-rewriting mapper.

The baseline re-implements Algorithm 2 the way the thesis code does it: the phenotype is a
string, and for every codon a regex finds the first ``<rule>`` and ``str.replace(.., 1)``
rewrites it, over a dict of lists of strings (RANGE grids expanded to strings).  Both get
the same seeded genotypes; their phenotypes must be identical.

    python benchmarks/mapping.py [--n 200] [--repeats 7] [--seconds 20]

Prints a table, the ratio, and last ``speedup=<x>``; writes ``mapping.json`` under
``runs/benchmarks/results/`` (the tracked ``benchmarks/results/`` with ``--write``, or ``--out``).
"""

from __future__ import annotations

import argparse
import platform
import re
import statistics
import sys
import time
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np
from results_io import add_write_flag, save

from dtcc.grammar import Grammar, NonTerminal, load

ROOT = Path(__file__).resolve().parent.parent
GRAMMAR = ROOT / "grammars" / "cartpole_orthogonal.bnf"
_FIRST_RULE = re.compile(r"<[^> ]+>")  # the thesis code's pattern


def baseline_grammar(grammar: Grammar) -> dict[str, list[str]]:
    """The grammar as the thesis code holds it: rule name -> list of production strings."""
    out: dict[str, list[str]] = {}
    for name, rule in grammar.rules.items():
        out[name] = [
            "".join(s.text if not isinstance(s, NonTerminal) else f"<{s.name}>"
                    for s in alternative.symbols)
            for alternative in rule.choices
        ]
    return out


def baseline_map(
    rules: dict[str, list[str]], start: str, genotype: Sequence[int]
) -> tuple[str, int] | None:
    """Algorithm 2 by string rewriting (no wrapping); ``None`` if the genotype runs out."""
    phenotype = f"<{start}>"
    used = 0
    for codon in genotype:
        found = _FIRST_RULE.search(phenotype)
        if found is None:
            break
        productions = rules[found.group()[1:-1]]
        phenotype = phenotype.replace(found.group(), productions[codon % len(productions)], 1)
        used += 1
    if _FIRST_RULE.search(phenotype) is not None:
        return None
    return phenotype, used


def check_identical(
    grammar: Grammar, rules: dict[str, list[str]], genotypes: list[list[int]]
) -> int:
    """Assert both mappers agree on every genotype; return how many are valid."""
    valid = 0
    for genotype in genotypes:
        mine, ref = grammar.map(genotype), baseline_map(rules, grammar.start, genotype)
        assert (mine is None) == (ref is None), "validity differs"
        if mine is not None and ref is not None:
            assert (mine.phenotype, mine.used) == ref, "phenotypes differ"
            valid += 1
    return valid


def measure(
    grammar: Grammar,
    rules: dict[str, list[str]],
    genotypes: list[list[int]],
    repeats: int,
    seconds: float,
) -> tuple[list[float], list[float]]:
    """Alternate the two mappers, at least 5 repeats, more while within ``seconds``."""
    ours: list[float] = []
    theirs: list[float] = []
    began = time.perf_counter()
    while len(ours) < max(5, repeats):
        ours.append(_time(lambda: [grammar.map(g) for g in genotypes]))
        theirs.append(_time(lambda: [baseline_map(rules, grammar.start, g) for g in genotypes]))
        if len(ours) >= 5 and time.perf_counter() - began > seconds:
            break
    return ours, theirs


def _time(fn: Callable[[], object]) -> float:
    begin = time.perf_counter()
    fn()
    return time.perf_counter() - begin


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=200, help="genotypes per repeat")
    parser.add_argument("--length", type=int, default=1024, help="codons per genotype")
    parser.add_argument("--repeats", type=int, default=7, help="repeats (at least 5)")
    parser.add_argument("--seconds", type=float, default=20.0,
                        help="stop adding repeats beyond 5 once this much time has passed")
    parser.add_argument("--seed", type=int, default=2024)
    parser.add_argument("--out", type=Path, default=None,
                        help="results file (default: see --write)")
    add_write_flag(parser)
    args = parser.parse_args(argv)

    grammar = load(GRAMMAR)
    rules = baseline_grammar(grammar)
    rng = np.random.default_rng(np.random.SeedSequence(args.seed))
    genotypes = [g.tolist() for g in rng.integers(0, 40000, size=(args.n, args.length))]
    valid = check_identical(grammar, rules, genotypes)
    dtcc_times, base_times = measure(grammar, rules, genotypes, args.repeats, args.seconds)

    dtcc_rate = args.n / statistics.median(dtcc_times)
    base_rate = args.n / statistics.median(base_times)
    speedup = dtcc_rate / base_rate
    print(f"grammar      {GRAMMAR.relative_to(ROOT)}  genotypes {args.n} x {args.length} codons"
          f"  valid {valid}/{args.n}  repeats {len(dtcc_times)}")
    print(f"{'mapper':<28}{'mappings/s (median)':>22}")
    print(f"{'dtcc compiled stack':<28}{dtcc_rate:>22.1f}")
    print(f"{'thesis string rewriting':<28}{base_rate:>22.1f}")
    print(f"ratio dtcc/thesis = {speedup:.2f}")
    save("mapping.json", {
        "grammar": str(GRAMMAR.relative_to(ROOT)), "genotypes": args.n,
        "genotype_length": args.length, "codon_range": [0, 40000], "seed": args.seed,
        "valid": valid, "repeats": len(dtcc_times),
        "dtcc_mappings_per_s": dtcc_rate, "baseline_mappings_per_s": base_rate,
        "speedup": speedup, "python": sys.version.split()[0], "machine": platform.machine(),
    }, args.write, args.out)
    print(f"speedup={speedup:.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
