"""Emitters: IR programs to Python, C and Markdown."""
