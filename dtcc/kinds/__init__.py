"""Run kinds: one package per kind, found through :mod:`dtcc.kinds.registry`."""
