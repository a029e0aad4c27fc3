"""dtcc.tasks."""
