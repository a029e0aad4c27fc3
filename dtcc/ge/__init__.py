"""dtcc.ge."""
