"""Tests of the ``dtcc.policy/1`` file: schema, consistency, and the commands that read it."""
