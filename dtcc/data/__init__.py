"""Data shipped with dtcc: the thesis grammars and the Jinja templates (mapped from the top level)."""
