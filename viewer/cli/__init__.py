"""The ``gabor`` command (docs/spec.md §5): ``main`` runs it.

Modules: ``main`` (the commands, their messages and exit codes), ``flags`` (the argparse tree).
"""

from .main import main

__all__ = ["main"]
