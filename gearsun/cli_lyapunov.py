"""Subcommands ``gearsun lle`` and ``gearsun map``."""

from __future__ import annotations

from typing import Any


def register(sub: Any) -> dict[str, Any]:
    """Add the Lyapunov subcommands to ``sub``; returns their functions."""
    return {}
