"""The discrete kind: GE + Q-learning leaves (thesis chapter 3, Algorithm 1)."""
