"""dtcc.grammar."""
