"""Import MuJoCo, or say how to install it or choose its OpenGL backend.

MuJoCo picks its OpenGL backend from ``MUJOCO_GL`` when it is first imported. The library never
sets it: the ``openfmnav`` command does (:mod:`openfmnav.commands.gl`), and a program that uses
the simulator directly on a headless machine sets ``MUJOCO_GL=egl`` or ``osmesa`` itself.
"""

from __future__ import annotations

import os
from types import ModuleType

from openfmnav.extras import require


def import_mujoco() -> ModuleType:
    """Return the ``mujoco`` module.

    Raises
    ------
    ImportError
        If ``mujoco`` is not installed (``pip install 'openfmnav[sim]'``), or its OpenGL
        backend cannot be loaded (the message says which libraries to install).
    """
    try:
        return require("mujoco", "sim")
    except ImportError:
        raise
    except Exception as exc:  # a broken OpenGL backend fails inside PyOpenGL at import
        backend = os.environ.get("MUJOCO_GL", "")
        raise ImportError(
            f"MuJoCo could not load its OpenGL backend (MUJOCO_GL={backend!r}): {exc!r}. "
            "Use MUJOCO_GL=egl (needs libEGL, e.g. apt install libegl1) or MUJOCO_GL=osmesa "
            "(needs libOSMesa, apt install libosmesa6)."
        ) from exc
