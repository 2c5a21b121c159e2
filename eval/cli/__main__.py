"""``python -m eval.cli``: the ``ftl`` command."""

import sys

from eval.cli import main

sys.exit(main())
