"""MuJoCo's OpenGL backend: chosen by the library on a headless machine, never over the user's."""

from __future__ import annotations

import json
import logging
import os
import subprocess
import sys

import pytest

from openfmnav.envs.sim import mj

GL_VARS = ("MUJOCO_GL", "PYOPENGL_PLATFORM", "DISPLAY", "WAYLAND_DISPLAY")
linux_only = pytest.mark.skipif(not sys.platform.startswith("linux"), reason="Linux GL backends")


def ok() -> str | None:
    return None


def no_egl() -> str | None:
    return "libEGL not found"


def no_osmesa() -> str | None:
    return "libOSMesa not found"


@pytest.fixture
def headless(monkeypatch: pytest.MonkeyPatch) -> pytest.MonkeyPatch:
    """No display, no GL variable, MuJoCo not imported (in this test), Linux."""
    for var in GL_VARS:
        monkeypatch.delenv(var, raising=False)
    monkeypatch.delitem(sys.modules, "mujoco", raising=False)
    monkeypatch.setattr(sys, "platform", "linux")
    monkeypatch.setattr(mj, "_mujoco_installed", lambda: True)
    return monkeypatch


def test_pick_takes_the_first_backend_that_makes_a_context(headless: pytest.MonkeyPatch) -> None:
    assert mj.pick_offscreen_gl([("egl", ok), ("osmesa", ok)]) == "egl"
    assert mj.pick_offscreen_gl([("egl", no_egl), ("osmesa", ok)]) == "osmesa"


def test_pick_keeps_to_the_users_pyopengl_platform(headless: pytest.MonkeyPatch) -> None:
    # MuJoCo's EGL module refuses PYOPENGL_PLATFORM=osmesa, so EGL must not be picked then.
    headless.setenv("PYOPENGL_PLATFORM", "osmesa")
    assert mj.pick_offscreen_gl([("egl", ok), ("osmesa", ok)]) == "osmesa"


def test_no_working_backend_is_one_line_saying_what_to_do(headless: pytest.MonkeyPatch) -> None:
    with pytest.raises(ImportError) as caught:
        mj.pick_offscreen_gl([("egl", no_egl), ("osmesa", no_osmesa)])
    message = str(caught.value)
    assert "\n" not in message
    for part in ("egl: libEGL not found", "osmesa: libOSMesa not found", "MUJOCO_GL"):
        assert part in message
    assert "libegl1" in message and "libosmesa6" in message


def test_headless_sets_the_working_backend_and_logs_it(
    headless: pytest.MonkeyPatch, caplog: pytest.LogCaptureFixture
) -> None:
    headless.setattr(mj, "PROBES", (("egl", no_egl), ("osmesa", ok)))
    with caplog.at_level(logging.INFO, logger="openfmnav.envs.sim.mj"):
        assert mj.choose_gl_backend() == "osmesa"
    assert os.environ["MUJOCO_GL"] == "osmesa"
    assert any("osmesa" in r.getMessage() and r.levelno == logging.INFO for r in caplog.records)


def test_headless_with_no_backend_raises(headless: pytest.MonkeyPatch) -> None:
    headless.setattr(mj, "PROBES", (("egl", no_egl), ("osmesa", no_osmesa)))
    with pytest.raises(ImportError, match="no offscreen OpenGL backend"):
        mj.choose_gl_backend()
    assert "MUJOCO_GL" not in os.environ


@pytest.mark.parametrize(
    ("setting", "value"),
    [("MUJOCO_GL", "glfw"), ("DISPLAY", ":0"), ("WAYLAND_DISPLAY", "wayland-0")],
)
def test_a_user_setting_or_a_display_is_left_alone(
    headless: pytest.MonkeyPatch, setting: str, value: str
) -> None:
    headless.setattr(mj, "PROBES", (("egl", ok),))
    headless.setenv(setting, value)
    assert mj.choose_gl_backend() is None
    assert os.environ.get("MUJOCO_GL") == (value if setting == "MUJOCO_GL" else None)


def test_the_cli_prefers_offscreen_even_with_a_display(headless: pytest.MonkeyPatch) -> None:
    headless.setattr(mj, "PROBES", (("egl", no_egl), ("osmesa", ok)))
    headless.setenv("DISPLAY", ":0")
    assert mj.choose_gl_backend(offscreen_with_display=True) == "osmesa"
    headless.delenv("MUJOCO_GL")
    headless.setattr(mj, "PROBES", (("egl", no_egl),))
    # With a display MuJoCo's default still renders, so no backend is no error there.
    assert mj.choose_gl_backend(offscreen_with_display=True) is None
    assert "MUJOCO_GL" not in os.environ


def test_mujoco_imported_first_cannot_be_switched(
    headless: pytest.MonkeyPatch, caplog: pytest.LogCaptureFixture
) -> None:
    headless.setitem(sys.modules, "mujoco", object())
    headless.setattr(mj, "PROBES", (("egl", ok),))
    with caplog.at_level(logging.WARNING, logger="openfmnav.envs.sim.mj"):
        assert mj.choose_gl_backend() is None
    assert "MUJOCO_GL" not in os.environ
    assert any("set MUJOCO_GL=egl or osmesa" in r.getMessage() for r in caplog.records)


def test_off_linux_nothing_is_chosen(headless: pytest.MonkeyPatch) -> None:
    headless.setattr(sys, "platform", "darwin")
    headless.setattr(mj, "PROBES", (("egl", ok),))
    assert mj.choose_gl_backend() is None


def run_clean(code: str, **extra_env: str) -> subprocess.CompletedProcess[str]:
    env = {k: v for k, v in os.environ.items() if k not in GL_VARS}
    env.update(extra_env)
    return subprocess.run(
        [sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=300
    )


RENDER_ONE_FRAME = """
import json, logging, os
logging.basicConfig(level=logging.INFO)
from openfmnav.envs.sim.mj import import_mujoco
mujoco = import_mujoco()
model = mujoco.MjModel.from_xml_string(
    '<mujoco><worldbody><geom type="sphere" size="0.1"/></worldbody></mujoco>')
gl = mujoco.GLContext(32, 32)
gl.make_current()
mujoco.MjrContext(model, mujoco.mjtFontScale.mjFONTSCALE_100.value)
print(json.dumps([os.environ.get("MUJOCO_GL"), os.environ.get("PYOPENGL_PLATFORM")]))
"""


@linux_only
@pytest.mark.slow
def test_headless_first_import_renders_with_no_setting() -> None:
    # The README's situation: a fresh process, no display, MUJOCO_GL unset. MuJoCo's default
    # (GLFW) would die in MjrContext with "an OpenGL platform library has not been loaded".
    pytest.importorskip("mujoco", reason="needs the sim extra: pip install -e '.[sim]'")
    out = run_clean(RENDER_ONE_FRAME)
    assert out.returncode == 0, out.stderr[-3000:]
    backend, platform = json.loads(out.stdout.strip().splitlines()[-1])
    assert backend in ("egl", "osmesa") and platform == backend
    assert f"using MuJoCo's {backend} offscreen backend" in out.stderr


@linux_only
@pytest.mark.slow
def test_with_a_display_the_library_leaves_mujoco_gl_unset() -> None:
    pytest.importorskip("mujoco", reason="needs the sim extra: pip install -e '.[sim]'")
    code = (
        "import os\nfrom openfmnav.envs.sim.mj import import_mujoco\nimport_mujoco()\n"
        "print(os.environ.get('MUJOCO_GL'))\n"
    )
    out = run_clean(code, DISPLAY=":0")
    assert out.returncode == 0, out.stderr[-3000:]
    assert out.stdout.split() == ["None"]


def test_the_cli_hook_does_not_import_the_simulator_when_headless() -> None:
    # Headless, the library decides when a house is built; commands that render nothing
    # (propose, report, compare) must not pay for importing the simulator package.
    code = (
        "import os, sys\nfrom openfmnav.commands.gl import use_offscreen_gl\nuse_offscreen_gl()\n"
        "print(os.environ.get('MUJOCO_GL'), 'openfmnav.envs.sim' in sys.modules)\n"
    )
    out = run_clean(code)
    assert out.returncode == 0, out.stderr[-3000:]
    assert out.stdout.split() == ["None", "False"]


def test_without_mujoco_nothing_is_chosen(headless: pytest.MonkeyPatch) -> None:
    # import_mujoco then raises the error that names the sim extra, not a GL error.
    headless.setattr(mj, "_mujoco_installed", lambda: False)
    headless.setattr(mj, "PROBES", (("egl", no_egl),))
    assert mj.choose_gl_backend() is None
