"""Review tools for the people who sign a policy off: verify, explain, robustness, rounding.

They stand on the proven passes' reasoning (``dtcc.passes``: exact rationals tied to the
float evaluation by rounding margins) and on the reference interpreter; every concrete
claim (a counterexample, a counterfactual) is checked by running the policy.
"""

from dtcc.review.subject import Subject, subject
from dtcc.review.verify import Verdict, verify

__all__ = ["Subject", "Verdict", "subject", "verify"]
