"""The ``openfmnav`` command renders offscreen, even on a machine with a display.

On a headless Linux machine the library itself chooses MuJoCo's offscreen backend when the
simulator is first made (:func:`openfmnav.envs.sim.mj.choose_gl_backend`). With a display it
leaves MuJoCo's default (GLFW, which opens a hidden window); the command prefers EGL or OSMesa
there too, so a run behaves the same on a desktop as on a server.
"""

from __future__ import annotations

import os
import sys


def use_offscreen_gl() -> None:
    """Choose an offscreen ``MUJOCO_GL`` when there is a display and the user set none.

    Does nothing if ``MUJOCO_GL`` is set, MuJoCo is already imported, the platform is not Linux
    or there is no display (then the library chooses, only if the simulator is used, so commands
    that render nothing do not import the simulator package here).
    """
    if "mujoco" in sys.modules or os.environ.get("MUJOCO_GL"):
        return
    if not sys.platform.startswith("linux"):
        return
    if not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
        return
    from openfmnav.envs.sim.mj import choose_gl_backend

    choose_gl_backend(offscreen_with_display=True)
