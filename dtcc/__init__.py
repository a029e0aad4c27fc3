"""dtcc: a compiler for interpretable control policies.

Evolve decision trees from a BNF grammar (Grammatical Evolution + Q-learning leaves),
simplify them, and emit dependency-free Python, C, and a Markdown rule sheet.
"""

__version__ = "0.1.0"
__all__ = ["__version__"]
