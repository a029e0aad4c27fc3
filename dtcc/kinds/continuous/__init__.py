"""Continuous actions by co-evolution (thesis chapter 4): trees × action sets.

GE evolves the trees (their leaves Q-learn which *slot* to use), UMDA_c^G evolves the sets
of continuous actions the slots index, and Algorithm 4 pairs the two populations at random
each generation. The loop itself lives in ``dtcc.kinds.continuous.loop`` (imported on
demand: it needs the run machinery).
"""

from dtcc.kinds.continuous.pairing import make_pairs, pair_fitness
from dtcc.kinds.continuous.umda import STATE_FORMAT, UMDA
from dtcc.rl.coevo_params import CoevoParams

__all__ = ["STATE_FORMAT", "UMDA", "CoevoParams", "make_pairs", "pair_fitness"]
