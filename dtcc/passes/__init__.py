"""dtcc.passes."""
