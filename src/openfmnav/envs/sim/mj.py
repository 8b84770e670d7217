"""Import MuJoCo with an offscreen OpenGL backend chosen by the simulator.

MuJoCo picks its OpenGL backend from ``MUJOCO_GL`` when it is first imported, so the simulator
sets it (only when the user has not) right before that import, never at package import time:
``egl`` when an EGL library can be loaded, else ``osmesa`` when OSMesa can; an unusable backend
gives an ``ImportError`` that says which libraries to install.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import logging
import os
import sys
from types import ModuleType

log = logging.getLogger(__name__)


def _loadable(*names: str | None) -> bool:
    for name in names:
        if not name:
            continue
        try:
            ctypes.CDLL(name)
            return True
        except OSError:
            continue
    return False


def _egl_loadable() -> bool:
    return _loadable("libEGL.so.1", ctypes.util.find_library("EGL"))


def _osmesa_loadable() -> bool:
    return _loadable("libOSMesa.so.8", "libOSMesa.so", ctypes.util.find_library("OSMesa"))


def import_mujoco() -> ModuleType:
    """Return the ``mujoco`` module, setting ``MUJOCO_GL`` first if it is unset.

    Raises
    ------
    ImportError
        If ``mujoco`` is not installed (``pip install mujoco``).
    """
    if "mujoco" not in sys.modules and not os.environ.get("MUJOCO_GL"):
        if not sys.platform.startswith("linux"):
            backend = "glfw"
        elif _egl_loadable() or not _osmesa_loadable():
            backend = "egl"
        else:
            backend = "osmesa"
        os.environ["MUJOCO_GL"] = backend
        if backend in ("egl", "osmesa"):
            os.environ.setdefault("PYOPENGL_PLATFORM", backend)
        log.debug("MUJOCO_GL set to %s", backend)
    try:
        import mujoco
    except ImportError:
        raise
    except Exception as exc:  # a broken OpenGL backend fails inside PyOpenGL at import
        backend = os.environ.get("MUJOCO_GL", "")
        raise ImportError(
            f"MuJoCo could not load its OpenGL backend (MUJOCO_GL={backend!r}): {exc!r}. "
            "Use MUJOCO_GL=egl (needs libEGL, e.g. apt install libegl1) or MUJOCO_GL=osmesa "
            "(needs libOSMesa, apt install libosmesa6)."
        ) from exc
    return mujoco
