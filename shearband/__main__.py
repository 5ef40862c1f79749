"""``python -m shearband`` is the ``shearband`` command."""

import sys

from .cli import main

sys.exit(main())
