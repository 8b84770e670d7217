"""Import MuJoCo with an offscreen OpenGL backend chosen by the simulator.

MuJoCo picks its OpenGL backend from ``MUJOCO_GL`` when it is first imported, so the simulator
sets it (only when the user has not) right before that import, never at package import time:
``egl`` when an EGL library can be loaded, ``osmesa`` otherwise.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import logging
import os
import sys
from types import ModuleType

log = logging.getLogger(__name__)


def _egl_loadable() -> bool:
    for name in ("libEGL.so.1", ctypes.util.find_library("EGL")):
        if not name:
            continue
        try:
            ctypes.CDLL(name)
            return True
        except OSError:
            continue
    return False


def import_mujoco() -> ModuleType:
    """Return the ``mujoco`` module, setting ``MUJOCO_GL`` first if it is unset.

    Raises
    ------
    ImportError
        If ``mujoco`` is not installed (``pip install mujoco``).
    """
    if "mujoco" not in sys.modules and not os.environ.get("MUJOCO_GL"):
        backend = "egl" if (sys.platform.startswith("linux") and _egl_loadable()) else "osmesa"
        if not sys.platform.startswith("linux"):
            backend = "glfw"
        os.environ["MUJOCO_GL"] = backend
        if backend in ("egl", "osmesa"):
            os.environ.setdefault("PYOPENGL_PLATFORM", backend)
        log.debug("MUJOCO_GL set to %s", backend)
    import mujoco

    return mujoco
