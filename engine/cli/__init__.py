"""The ``signworld`` command line: :mod:`engine.cli.main` parses and dispatches, one module per
sub-command (``engine.cli.plan``, ``engine.cli.path``, ...). Kept empty so that importing one command
imports nothing of the others."""
