"""Import MuJoCo, choosing its offscreen OpenGL backend on a headless machine.

MuJoCo reads ``MUJOCO_GL`` once, when it is first imported, and defaults to GLFW, which needs a
display: on a headless Linux machine that default dies later, inside ``mjr_makeContext``, with
``FatalError: an OpenGL platform library has not been loaded``. So when the simulator is first
made (:func:`import_mujoco`) on Linux with no ``DISPLAY`` / ``WAYLAND_DISPLAY``, ``MUJOCO_GL``
unset and MuJoCo not yet imported, the library sets ``MUJOCO_GL`` to the first offscreen backend
that can really create an OpenGL context here (EGL, then OSMesa; probed with ``ctypes``, since
the backend cannot be switched once MuJoCo is imported) and logs it at INFO. This is the one
environment variable the library sets (``docs/architecture.md``); a ``MUJOCO_GL`` the user set
is never changed. If neither backend works it raises one line that says what to install or set.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import importlib.util
import logging
import os
import sys
from collections.abc import Callable, Mapping, Sequence
from types import ModuleType

from openfmnav.extras import require

log = logging.getLogger(__name__)

# EGL constants (Khronos eglext.h / egl.h).
_EGL_PLATFORM_DEVICE_EXT = 0x313F
_EGL_NONE = 0x3038
_EGL_OPENGL_API = 0x30A2
# The attributes MuJoCo's own EGL context asks for (``mujoco/egl/__init__.py``): RGBA8, depth 24,
# stencil 8, an RGB pbuffer for desktop OpenGL.
_EGL_CONFIG = (
    *(0x3024, 8, 0x3023, 8, 0x3022, 8, 0x3021, 8),  # red, green, blue, alpha sizes
    *(0x3025, 24, 0x3026, 8),  # depth, stencil sizes
    *(0x303F, 0x308E),  # EGL_COLOR_BUFFER_TYPE = EGL_RGB_BUFFER
    *(0x3033, 0x0001),  # EGL_SURFACE_TYPE = EGL_PBUFFER_BIT
    *(0x3040, 0x0008),  # EGL_RENDERABLE_TYPE = EGL_OPENGL_BIT
    _EGL_NONE,
)
_OSMESA_RGBA = 0x1908  # GL_RGBA

_FIX = (
    "install EGL (apt install libegl1; a GPU driver or Mesa) or OSMesa (apt install libosmesa6), "
    "or set MUJOCO_GL=egl|osmesa|glfw yourself"
)

_checked = False  # the choice is made (or found unnecessary) once per process


def _load(*names: str | None) -> ctypes.CDLL | None:
    for name in names:
        if not name:
            continue
        try:
            return ctypes.CDLL(name)
        except OSError:
            continue
    return None


def egl_problem() -> str | None:
    """Why EGL cannot make an offscreen OpenGL context here, or ``None`` if it can.

    Follows what MuJoCo's EGL backend does (an EGL device display, a pbuffer config, a desktop
    OpenGL context), then destroys the context and terminates the display.
    """
    egl = _load("libEGL.so.1", ctypes.util.find_library("EGL"))
    if egl is None:
        return "libEGL not found"
    get_proc = egl.eglGetProcAddress
    get_proc.restype, get_proc.argtypes = ctypes.c_void_p, [ctypes.c_char_p]
    query_ptr = get_proc(b"eglQueryDevicesEXT")
    display_ptr = get_proc(b"eglGetPlatformDisplayEXT")
    if not query_ptr or not display_ptr:
        return "libEGL has no device platform (EGL_EXT_device_enumeration)"
    query_devices = ctypes.CFUNCTYPE(
        ctypes.c_uint, ctypes.c_int, ctypes.POINTER(ctypes.c_void_p), ctypes.POINTER(ctypes.c_int)
    )(query_ptr)
    platform_display = ctypes.CFUNCTYPE(
        ctypes.c_void_p, ctypes.c_uint, ctypes.c_void_p, ctypes.POINTER(ctypes.c_int)
    )(display_ptr)
    for fn, restype, argtypes in (
        ("eglInitialize", ctypes.c_uint, [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_void_p]),
        ("eglTerminate", ctypes.c_uint, [ctypes.c_void_p]),
        ("eglBindAPI", ctypes.c_uint, [ctypes.c_uint]),
        (
            "eglChooseConfig",
            ctypes.c_uint,
            [
                ctypes.c_void_p,
                ctypes.POINTER(ctypes.c_int),
                ctypes.POINTER(ctypes.c_void_p),
                ctypes.c_int,
                ctypes.POINTER(ctypes.c_int),
            ],
        ),
        (
            "eglCreateContext",
            ctypes.c_void_p,
            [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_void_p, ctypes.c_void_p],
        ),
        ("eglDestroyContext", ctypes.c_uint, [ctypes.c_void_p, ctypes.c_void_p]),
    ):
        getattr(egl, fn).restype, getattr(egl, fn).argtypes = restype, argtypes
    devices = (ctypes.c_void_p * 16)()
    n_devices = ctypes.c_int(0)
    if not query_devices(len(devices), devices, ctypes.byref(n_devices)) or n_devices.value < 1:
        return "no EGL device"
    attributes = (ctypes.c_int * len(_EGL_CONFIG))(*_EGL_CONFIG)
    for device in devices[: n_devices.value]:
        display = platform_display(_EGL_PLATFORM_DEVICE_EXT, device, None)
        if not display or not egl.eglInitialize(display, None, None):
            continue
        try:
            config = ctypes.c_void_p()
            n_configs = ctypes.c_int(0)
            if not egl.eglChooseConfig(
                display, attributes, ctypes.byref(config), 1, ctypes.byref(n_configs)
            ):
                continue
            if n_configs.value < 1 or not egl.eglBindAPI(_EGL_OPENGL_API):
                continue
            context = egl.eglCreateContext(display, config, None, None)
            if context:
                egl.eglDestroyContext(display, context)
                return None
        finally:
            egl.eglTerminate(display)
    return f"none of {n_devices.value} EGL device(s) gives an OpenGL pbuffer context"


def osmesa_problem() -> str | None:
    """Why OSMesa cannot make an OpenGL context here, or ``None`` if it can."""
    osmesa = _load("libOSMesa.so.8", "libOSMesa.so", ctypes.util.find_library("OSMesa"))
    if osmesa is None:
        return "libOSMesa not found"
    create = osmesa.OSMesaCreateContextExt
    create.restype = ctypes.c_void_p
    create.argtypes = [ctypes.c_uint, ctypes.c_int, ctypes.c_int, ctypes.c_int, ctypes.c_void_p]
    osmesa.OSMesaDestroyContext.argtypes = [ctypes.c_void_p]
    context = create(_OSMESA_RGBA, 24, 8, 0, None)
    if not context:
        return "OSMesaCreateContextExt failed"
    osmesa.OSMesaDestroyContext(context)
    return None


Probe = Callable[[], str | None]
PROBES: tuple[tuple[str, Probe], ...] = (("egl", egl_problem), ("osmesa", osmesa_problem))


def _mujoco_installed() -> bool:
    return importlib.util.find_spec("mujoco") is not None


def has_display(environ: Mapping[str, str] | None = None) -> bool:
    """Whether an X11 or Wayland display is named in ``environ`` (default ``os.environ``)."""
    env = os.environ if environ is None else environ
    return bool(env.get("DISPLAY") or env.get("WAYLAND_DISPLAY"))


def pick_offscreen_gl(probes: Sequence[tuple[str, Probe]] | None = None) -> str:
    """The first backend of ``probes`` (default :data:`PROBES`) that can make a context here.

    Raises
    ------
    ImportError
        None can; the one-line message gives each backend's reason and what to install or set.
    """
    platform = os.environ.get("PYOPENGL_PLATFORM", "").lower()
    # MuJoCo's EGL and OSMesa modules refuse a different PYOPENGL_PLATFORM: keep to the user's.
    probes = PROBES if probes is None else probes
    candidates = [(n, p) for n, p in probes if platform in ("", n)] or list(probes)
    problems = []
    for name, probe in candidates:
        problem = probe()
        if problem is None:
            return name
        problems.append(f"{name}: {problem}")
    raise ImportError(
        "no offscreen OpenGL backend for MuJoCo works on this machine with no display "
        f"({'; '.join(problems)}): {_FIX}"
    )


def choose_gl_backend(*, offscreen_with_display: bool = False) -> str | None:
    """Set ``MUJOCO_GL`` before MuJoCo's first import when it has to be chosen.

    Does nothing if ``MUJOCO_GL`` is set, MuJoCo is already imported or the platform is not
    Linux (MuJoCo's defaults work on macOS and Windows). On Linux with no display it sets the
    first working offscreen backend (:func:`pick_offscreen_gl`) and logs it at INFO.

    Parameters
    ----------
    offscreen_with_display : bool
        Also choose an offscreen backend when there is a display (the ``openfmnav`` command
        renders offscreen only); then, if none works, MuJoCo's default (GLFW) is left.

    Returns
    -------
    str or None
        The backend set, or ``None`` when nothing was set.

    Raises
    ------
    ImportError
        No display and no offscreen backend works (one line: what to install or set).
    """
    if os.environ.get("MUJOCO_GL") or not sys.platform.startswith("linux"):
        return None
    if "mujoco" not in sys.modules and not _mujoco_installed():
        return None  # import_mujoco names the extra instead
    headless = not has_display()
    if "mujoco" in sys.modules:
        if headless:
            log.warning(
                "mujoco was imported before openfmnav could choose its OpenGL backend and there "
                "is no display: rendering will fail; set MUJOCO_GL=egl or osmesa before importing "
                "mujoco"
            )
        return None
    if not headless and not offscreen_with_display:
        return None
    try:
        backend = pick_offscreen_gl()
    except ImportError:
        if headless:
            raise
        return None  # with a display, MuJoCo's own default (GLFW) still renders
    os.environ["MUJOCO_GL"] = backend
    log.info(
        "MUJOCO_GL was unset%s: using MuJoCo's %s offscreen backend (set MUJOCO_GL to choose)",
        " and there is no display" if headless else "",
        backend,
    )
    return backend


def import_mujoco() -> ModuleType:
    """Return the ``mujoco`` module, choosing its OpenGL backend first if it has to be chosen.

    The first call in a process may set ``MUJOCO_GL`` (:func:`choose_gl_backend`).

    Raises
    ------
    ImportError
        If ``mujoco`` is not installed (``pip install 'openfmnav[sim]'``), there is no display
        and no offscreen OpenGL backend works, or the backend cannot be loaded (the message says
        which libraries to install).
    """
    global _checked
    if not _checked:
        choose_gl_backend()
        _checked = True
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
