"""The ``bridgecheck`` command line: ``app`` builds the parser, one module per command."""

from bridgecheck.cli.app import main

__all__ = ["main"]
