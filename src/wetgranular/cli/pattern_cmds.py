"""CLI commands (registered on the shared app)."""

from ._common import app  # noqa: F401
