"""The offscreen OpenGL backend for MuJoCo, chosen by the CLI (never by the library).

MuJoCo reads ``MUJOCO_GL`` when it is first imported. The ``openfmnav`` command sets it (and
``PYOPENGL_PLATFORM``) when the user has not: ``egl`` when an EGL library can be loaded, else
``osmesa`` when OSMesa can, ``glfw`` off Linux. A program that uses the library directly sets
``MUJOCO_GL`` itself (the test suite does, with :func:`use_offscreen_gl`).
"""

from __future__ import annotations

import ctypes
import ctypes.util
import logging
import os
import sys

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


def offscreen_gl_backend() -> str:
    """``"egl"``, ``"osmesa"`` or (off Linux) ``"glfw"``: what this machine can render with."""
    if not sys.platform.startswith("linux"):
        return "glfw"
    if _egl_loadable() or not _osmesa_loadable():
        return "egl"
    return "osmesa"


def use_offscreen_gl() -> None:
    """Set ``MUJOCO_GL`` (and ``PYOPENGL_PLATFORM``) unless set or MuJoCo is already imported."""
    if "mujoco" in sys.modules or os.environ.get("MUJOCO_GL"):
        return
    backend = offscreen_gl_backend()
    os.environ["MUJOCO_GL"] = backend
    if backend in ("egl", "osmesa"):
        os.environ.setdefault("PYOPENGL_PLATFORM", backend)
    log.debug("MUJOCO_GL set to %s", backend)
