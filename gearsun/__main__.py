"""``python -m gearsun``: the same as the ``gearsun`` command."""

import sys

from gearsun.cli import main

sys.exit(main())
