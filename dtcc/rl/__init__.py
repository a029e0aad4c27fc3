"""dtcc.rl."""
