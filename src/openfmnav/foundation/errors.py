"""Errors of the foundation-model roles."""

from __future__ import annotations


class FoundationError(RuntimeError):
    """A model backend could not answer: the server was unreachable or kept failing after the
    bounded retries, refused the request, or is misconfigured (no model, no API key)."""
