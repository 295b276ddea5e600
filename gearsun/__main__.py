"""``python -m gearsun``: the same as the ``gearsun`` command."""

from gearsun.cli import entry

entry()
