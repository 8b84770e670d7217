"""Test-wide settings: nothing is written to the user's cache folder."""

from __future__ import annotations

from collections.abc import Iterator

import pytest

from openfmnav.commands.gl import use_offscreen_gl

# Like the CLI, the tests choose MuJoCo's offscreen OpenGL backend before any test module
# imports MuJoCo (the library would pick one itself when headless; this also covers a display).
use_offscreen_gl()


@pytest.fixture(scope="session", autouse=True)
def _private_cache_home(tmp_path_factory: pytest.TempPathFactory) -> Iterator[None]:
    """Point ``$XDG_CACHE_HOME`` at a temporary folder for the whole session.

    ``foundation.embedding_cache_dir`` defaults to ``auto`` (``$XDG_CACHE_HOME/openfmnav``), so
    tests that build roles from the default config keep their phrase embeddings there (shared by
    the session's tests, subprocesses included) instead of in ``~/.cache``.
    """
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("XDG_CACHE_HOME", str(tmp_path_factory.mktemp("xdg-cache")))
        yield
