"""``python -m ftl``: the ``ftl`` command."""

import sys

from ftl import main

sys.exit(main())
