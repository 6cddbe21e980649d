"""``python -m nldyn`` is the ``nldyn`` command."""

import sys

from .cli import main

sys.exit(main())
