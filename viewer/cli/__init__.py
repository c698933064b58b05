"""The ``gabor`` command (docs/spec.md §5): ``main`` runs it.

Modules: ``commands`` (the commands, their messages and exit codes), ``flags`` (the argparse tree).
"""

from .commands import main

__all__ = ["main"]
