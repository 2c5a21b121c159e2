"""``python -m paper_figs``."""

import sys

from paper_figs.build import main

sys.exit(main())
