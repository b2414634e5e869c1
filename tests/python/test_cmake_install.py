# SPDX-License-Identifier: GPL-3.0-or-later
"""`cmake --install build --prefix DIR` installs what the README says: the `sspc` command into
DIR/bin and the module into DIR's site-packages, both working from there (no build tree)."""

import os
import pathlib
import shutil
import subprocess
import sys

import pytest

BUILD = os.environ.get("SSPC_BUILD_DIR")
EXAMPLE = pathlib.Path(os.environ.get("SSPC_EXAMPLE_DATA", ""))


@pytest.fixture(scope="module")
def prefix(tmp_path_factory):
    if not BUILD:
        pytest.fail("SSPC_BUILD_DIR is not set (ctest sets it to the build tree)")
    root = tmp_path_factory.mktemp("prefix")
    subprocess.run([shutil.which("cmake") or "cmake", "--install", BUILD, "--prefix", str(root)],
                   check=True, capture_output=True, text=True)
    return root


def test_the_command_is_installed_and_runs(prefix, tmp_path):
    command = prefix / "bin" / "sspc"
    assert command.is_file() and os.access(command, os.X_OK), sorted(prefix.rglob("*"))
    out = tmp_path / "corrected.exr"
    p = subprocess.run([str(command), str(EXAMPLE / "example_A.exr"),
                        str(EXAMPLE / "example_B.exr"), "-o", str(out), "--preset", "fast",
                        "--epochs", "1", "-q"], capture_output=True, text=True, cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    assert out.stat().st_size > 0


def test_the_module_is_installed_and_imports_from_there(prefix, tmp_path):
    packages = [p.parent for p in prefix.rglob("sspc/__init__.py")]
    assert len(packages) == 1, packages
    env = dict(os.environ, PYTHONPATH=str(packages[0].parent))
    p = subprocess.run([sys.executable, "-c", "import sspc; print(sspc.__file__)"],
                       capture_output=True, text=True, env=env, cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    assert pathlib.Path(p.stdout.strip()).is_relative_to(prefix), p.stdout
