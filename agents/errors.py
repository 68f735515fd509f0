"""The agents' error: bad input to their tools (unknown id, policy spec, model file, a
command-line argument), raised before any long work; the commands print it on one line
and exit with status 2."""

from __future__ import annotations

__all__ = ["AgentError"]


class AgentError(ValueError):
    """Bad input to the agents' tools (unknown id, policy spec, model file)."""
