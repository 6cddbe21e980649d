"""The ``nldyn`` command line (``nldyn --help``)."""

from .main import build_parser, main

__all__ = ["build_parser", "main"]
