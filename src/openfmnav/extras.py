"""Optional dependencies: import one, or say which extra installs it.

``openfmnav[sim]`` (MuJoCo, imageio-ffmpeg) is the embedded simulator and its videos;
``openfmnav[viz]`` (matplotlib) draws maps, scene plans and report plots. The agent, the map,
the planner and the foundation roles need neither.
"""

from __future__ import annotations

import importlib
from types import ModuleType


def require(module: str, extra: str) -> ModuleType:
    """Import ``module``; if it is not installed, raise an error naming the extra.

    Parameters
    ----------
    module : str
        Dotted module name, e.g. ``"mujoco"``.
    extra : str
        The ``openfmnav`` extra that installs it, e.g. ``"sim"``.

    Raises
    ------
    ImportError
        ``module`` (or the package it belongs to) is not installed; the message says
        ``pip install 'openfmnav[<extra>]'``. Other import errors propagate unchanged.
    """
    try:
        return importlib.import_module(module)
    except ModuleNotFoundError as exc:
        top = module.split(".")[0]
        if exc.name not in (module, top):
            raise
        raise ImportError(
            f"{module} is not installed; it comes with the {extra!r} extra: "
            f"pip install 'openfmnav[{extra}]'"
        ) from exc
