"""Optional dependencies name the extra that installs them; the library sets no GL variables."""

import os
import subprocess
import sys

import pytest

from openfmnav.extras import require


def test_require_names_the_extra_for_a_missing_module():
    with pytest.raises(ImportError, match=r"pip install 'openfmnav\[sim\]'"):
        require("no_such_module_for_openfmnav", "sim")
    assert require("json", "viz").dumps([1]) == "[1]"


def test_importing_mujoco_through_the_library_leaves_mujoco_gl_alone():
    code = (
        "import os\n"
        "from openfmnav.envs.sim.mj import import_mujoco\n"
        "import_mujoco()\n"
        "print(os.environ.get('MUJOCO_GL'), os.environ.get('PYOPENGL_PLATFORM'))\n"
    )
    env = {k: v for k, v in os.environ.items() if k not in ("MUJOCO_GL", "PYOPENGL_PLATFORM")}
    out = subprocess.run(
        [sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True
    )
    assert out.stdout.split() == ["None", "None"]
