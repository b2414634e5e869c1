# SPDX-License-Identifier: GPL-3.0-or-later
"""The Blender extension package (scripts/build_extension.py, ctest fixture
packaging.extension_build): in a clean Blender 4.5 it installs through Blender's own route,
enables, renders -> corrects -> writes the SSPC pass and uninstalls cleanly
(extension_session.py); Debian's Blender 3.4, older than its minimum, refuses it with a
message that says what to use instead (legacy_blender_session.py).

Environment (tests/packaging/CMakeLists.txt sets it): SSPC_EXTENSION_DIR (where the zip is),
SSPC_BPY_CLEAN_PYTHON (.venv-bpy-clean's Python), SSPC_BLENDER_EXECUTABLE (Debian's Blender).
"""

import glob
import json
import os
import pathlib
import subprocess

import numpy as np
import OpenImageIO as oiio
import pytest

HERE = pathlib.Path(__file__).resolve().parent
ZIPS = glob.glob(os.path.join(os.environ["SSPC_EXTENSION_DIR"], "*-linux_x64.zip"))


@pytest.fixture(scope="module")
def package():
    assert len(ZIPS) == 1, "want one extension zip, have %s" % ZIPS
    return ZIPS[0]


def clean_env(**extra):
    env = {k: v for k, v in os.environ.items()
           if k not in ("PYTHONPATH", "PYTHONHOME") and not k.startswith("BLENDER_USER")}
    env.update(extra)
    return env


def run(cmd, **kw):
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=300, **kw)
    return p.returncode, (p.stdout + p.stderr)[-8000:]


def test_clean_blender_installs_renders_and_uninstalls(package, tmp_path):
    code, out = run([os.environ["SSPC_BPY_CLEAN_PYTHON"], str(HERE / "extension_session.py"),
                     package, str(tmp_path)], cwd=tmp_path,
                    env=clean_env(BLENDER_USER_RESOURCES=str(tmp_path / "user")))
    assert code == 0, out
    session = json.loads((tmp_path / "session.json").read_text())
    assert not session["failed"], out
    assert session["sspc_file"].startswith(str(tmp_path / "user" / "extensions")), session
    image = oiio.ImageBuf(session["output"])
    assert not image.has_error, image.geterror()
    names = list(image.spec().channelnames)
    assert {"ViewLayer.SSPC." + c for c in "RGB"} <= set(names), names
    assert "ViewLayer.Combined.R" in names, names
    pixels = np.asarray(image.get_pixels(oiio.FLOAT))
    sspc = pixels[..., [names.index("ViewLayer.SSPC." + c) for c in "RGB"]]
    assert sspc.shape == (32, 32, 3) and np.isfinite(sspc).all() and sspc.max() > 0


def test_older_blender_refuses_it_clearly(package, tmp_path):
    blender = os.environ["SSPC_BLENDER_EXECUTABLE"]
    code, out = run([blender, "-b", "--factory-startup", "--python-exit-code", "1", "--python",
                     str(HERE / "legacy_blender_session.py"), "--", package], cwd=tmp_path,
                    env=clean_env(BLENDER_USER_SCRIPTS=str(tmp_path / "scripts"),
                                  BLENDER_USER_CONFIG=str(tmp_path / "config")))
    assert code == 0 and "refuses the extension package clearly" in out, out
