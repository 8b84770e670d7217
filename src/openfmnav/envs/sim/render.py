"""Offscreen egocentric rendering: RGB + depth from one pass, instance ids from a second.

The camera is MuJoCo's free camera placed at the agent's eye: position ``(x, y, height)``,
azimuth = yaw, elevation = tilt (degrees; positive looks up). One ``mjr_render`` fills the colour
and depth buffers, which ``mjr_readPixels`` reads together; a second render with MuJoCo's
segmentation flags gives the geom index at each pixel, mapped to instance ids through
:attr:`BuiltHouse.geom_instance`. The scene is static, so ``mjv_updateScene`` runs once and each
frame only moves the camera.

Depth comes back as the reversed-Z buffer MuJoCo uses and is converted to metres along the
optical axis (z-depth), exactly as ``mujoco.Renderer`` does.
"""

from __future__ import annotations

import contextlib
import math
import os
from dataclasses import dataclass
from typing import Any

import numpy as np

from openfmnav.envs.sim.builder import BuiltHouse
from openfmnav.envs.sim.mj import import_mujoco


@dataclass
class Frame:
    """One rendered view.

    Attributes
    ----------
    rgb : np.ndarray
        (H, W, 3) uint8.
    depth_m : np.ndarray
        (H, W) float32, metres along the optical axis (unclipped).
    instance_ids : np.ndarray or None
        (H, W) int32, -1 for background; None if not requested.
    """

    rgb: np.ndarray
    depth_m: np.ndarray
    instance_ids: np.ndarray | None


class HouseRenderer:
    """Renders egocentric views of a built house.

    Parameters
    ----------
    built : BuiltHouse
    width_px, height_px : int
        Image size; at most the model's offscreen buffer size.

    Notes
    -----
    Owns an OpenGL context; call :meth:`close` when done (or use it as a context manager).
    """

    def __init__(self, built: BuiltHouse, width_px: int, height_px: int) -> None:
        self._mj = import_mujoco()
        mj = self._mj
        model = built.model
        if width_px > model.vis.global_.offwidth or height_px > model.vis.global_.offheight:
            raise ValueError(
                f"image {width_px}x{height_px} exceeds the offscreen buffer "
                f"{model.vis.global_.offwidth}x{model.vis.global_.offheight}"
            )
        self.built = built
        self.width = int(width_px)
        self.height = int(height_px)
        self._model = model
        self._data = mj.MjData(model)
        mj.mj_forward(model, self._data)
        try:
            self._gl = mj.GLContext(self.width, self.height)
            self._gl.make_current()
        except Exception as exc:  # the backend's own error types vary (EGL, OSMesa, GLFW)
            backend = os.environ.get("MUJOCO_GL", "")
            raise RuntimeError(
                f"could not create an offscreen OpenGL context (MUJOCO_GL={backend!r}): {exc}. "
                "Try MUJOCO_GL=osmesa (needs libosmesa6) or MUJOCO_GL=egl (needs libEGL)."
            ) from exc
        self._con = mj.MjrContext(model, mj.mjtFontScale.mjFONTSCALE_100.value)
        mj.mjr_setBuffer(mj.mjtFramebuffer.mjFB_OFFSCREEN.value, self._con)
        self._con.readDepthMap = mj.mjtDepthMap.mjDEPTH_ZEROFAR
        self._scn = mj.MjvScene(model, maxgeom=model.ngeom + 10)
        self._opt = mj.MjvOption()
        self._cam = mj.MjvCamera()
        self._cam.type = mj.mjtCamera.mjCAMERA_FREE
        self._cam.distance = 0.1
        self._pert = mj.MjvPerturb()
        self._rect = mj.MjrRect(0, 0, self.width, self.height)
        flags = self._scn.flags
        for f in ("mjRND_SHADOW", "mjRND_REFLECTION", "mjRND_SKYBOX", "mjRND_FOG", "mjRND_HAZE"):
            if hasattr(mj.mjtRndFlag, f):
                flags[getattr(mj.mjtRndFlag, f)] = False
        mj.mjv_updateScene(
            model,
            self._data,
            self._opt,
            self._pert,
            self._cam,
            mj.mjtCatBit.mjCAT_ALL.value,
            self._scn,
        )
        self._headlights = [i for i in range(self._scn.nlight) if self._scn.lights[i].headlight]
        # segid (+1) -> instance id; 0 is "no geom".
        seg = np.full(self._scn.ngeom + 2, -1, dtype=np.int32)
        for i in range(self._scn.ngeom):
            g = self._scn.geoms[i]
            if g.objtype == mj.mjtObj.mjOBJ_GEOM and g.segid >= 0:
                seg[g.segid + 1] = built.geom_instance[g.objid]
        self._seg_lut = seg
        near = float(model.vis.map.znear * model.stat.extent)
        far = float(model.vis.map.zfar * model.stat.extent)
        zfar, znear = np.float32(far), np.float32(near)
        c_coef = -(zfar + znear) / (zfar - znear)
        d_coef = -(np.float32(2) * zfar * znear) / (zfar - znear)
        self._c = float(np.float32(-0.5) * c_coef - np.float32(0.5))
        self._d = float(np.float32(-0.5) * d_coef)
        self._rgb = np.empty((self.height, self.width, 3), dtype=np.uint8)
        self._depth = np.empty((self.height, self.width), dtype=np.float32)
        self._segrgb = np.empty((self.height, self.width, 3), dtype=np.uint8)
        self._closed = False

    def _place(self, x_m: float, y_m: float, z_m: float, yaw_rad: float, tilt_rad: float) -> None:
        mj = self._mj
        fx = math.cos(tilt_rad) * math.cos(yaw_rad)
        fy = math.cos(tilt_rad) * math.sin(yaw_rad)
        fz = math.sin(tilt_rad)
        d = self._cam.distance
        self._cam.lookat[:] = (x_m + d * fx, y_m + d * fy, z_m + d * fz)
        self._cam.azimuth = math.degrees(yaw_rad)
        self._cam.elevation = math.degrees(tilt_rad)
        mj.mjv_updateCamera(self._model, self._data, self._cam, self._scn)
        # The scene is built once, so move the headlight with the camera here.
        for i in self._headlights:
            light = self._scn.lights[i]
            light.pos[:] = (x_m, y_m, z_m)
            light.dir[:] = (fx, fy, fz)

    def render(
        self,
        x_m: float,
        y_m: float,
        z_m: float,
        yaw_rad: float,
        tilt_rad: float,
        *,
        instances: bool = True,
    ) -> Frame:
        """Render the view from eye position ``(x, y, z)`` looking along ``yaw``, pitched by
        ``tilt`` (radians, positive up)."""
        if self._closed:
            raise RuntimeError("renderer is closed")
        mj = self._mj
        self._gl.make_current()
        self._place(x_m, y_m, z_m, yaw_rad, tilt_rad)
        flags = self._scn.flags
        flags[mj.mjtRndFlag.mjRND_SEGMENT] = False
        flags[mj.mjtRndFlag.mjRND_IDCOLOR] = False
        mj.mjr_render(self._rect, self._scn, self._con)
        mj.mjr_readPixels(self._rgb, self._depth, self._rect, self._con)
        rgb = np.flipud(self._rgb).copy()
        z = np.flipud(self._depth).astype(np.float64)
        depth = (self._d / (z + self._c)).astype(np.float32)
        inst = None
        if instances:
            flags[mj.mjtRndFlag.mjRND_SEGMENT] = True
            flags[mj.mjtRndFlag.mjRND_IDCOLOR] = True
            mj.mjr_render(self._rect, self._scn, self._con)
            mj.mjr_readPixels(self._segrgb, None, self._rect, self._con)
            flags[mj.mjtRndFlag.mjRND_SEGMENT] = False
            flags[mj.mjtRndFlag.mjRND_IDCOLOR] = False
            s = np.flipud(self._segrgb)
            segid = (
                s[..., 0].astype(np.int32)
                | (s[..., 1].astype(np.int32) << 8)
                | (s[..., 2].astype(np.int32) << 16)
            )
            segid = np.minimum(segid, len(self._seg_lut) - 1)
            inst = self._seg_lut[segid]
        return Frame(rgb=rgb, depth_m=depth, instance_ids=inst)

    def close(self) -> None:
        """Free the OpenGL context (idempotent)."""
        if self._closed:
            return
        self._closed = True
        # Freeing on a lost context must not raise.
        with contextlib.suppress(Exception):
            self._con.free()
        with contextlib.suppress(Exception):
            self._gl.free()

    def __enter__(self) -> HouseRenderer:
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()
