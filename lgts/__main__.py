"""``python -m lgts``: the same as the ``lgts`` command."""

import sys

from lgts.cli import run

sys.exit(run())
