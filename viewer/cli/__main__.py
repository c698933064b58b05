"""``python -m viewer.cli``: the ``gabor`` command."""

import sys

from .main import main

sys.exit(main())
