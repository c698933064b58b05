"""``python -m viewer.cli``: the ``gabor`` command."""

import sys

from .commands import main

sys.exit(main())
