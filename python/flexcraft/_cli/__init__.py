"""Subcommands of the ``flexcraft`` command line, one module each (see cli.py)."""
