# SPDX-License-Identifier: GPL-3.0-or-later
"""The repaired wheel (scripts/build_wheel.sh, ctest fixture packaging.wheel) installed by pip
into a fresh virtual environment of Debian's Python (no system site-packages): it gives the
same bits as the CMake build's module and command, it loads no library from the system that
the manylinux policy does not promise, and bad installs fail clearly (a wheel for another
Python, a bundled library missing).

Environment (tests/packaging/CMakeLists.txt sets it): SSPC_WHEEL_DIR, SSPC_PYTHON_BUILD_DIR
(<build>/python), SSPC_CLI, SSPC_EXAMPLE_DATA, SSPC_PACKAGING_PYTHON (.venv-packaging's).
"""

import glob
import json
import os
import pathlib
import shutil
import subprocess
import zipfile

import numpy as np
import OpenImageIO as oiio
import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]
WHEELS = glob.glob(os.path.join(os.environ["SSPC_WHEEL_DIR"], "sspc-*.whl"))
EXAMPLE = pathlib.Path(os.environ["SSPC_EXAMPLE_DATA"])
SEEDS = [str(EXAMPLE / "example_A.exr"), str(EXAMPLE / "example_B.exr")]
TOOLS_PYTHON = os.environ["SSPC_PACKAGING_PYTHON"]
#: Those of the correction's options the file route and the command share.
OPTIONS = ["--preset", "fast", "--threads", "2"]


def exr_contents(path):
    """Every part's channel names, pixel bits and attributes."""
    parts = []
    for part in range(oiio.ImageInput.open(str(path)).spec().get_int_attribute("oiio:subimages",
                                                                               1)):
        image = oiio.ImageBuf(str(path), part, 0)
        assert not image.has_error, image.geterror()
        spec = image.spec()
        attributes = {a.name: str(a.value) for a in spec.extra_attribs}
        bits = np.asarray(image.get_pixels(oiio.FLOAT)).view(np.uint32)
        parts.append((list(spec.channelnames), attributes, bits))
    return parts


def assert_same_exr(a, b, what):
    pa, pb = exr_contents(a), exr_contents(b)
    assert len(pa) == len(pb), "%s: %d parts against %d" % (what, len(pa), len(pb))
    for (names_a, attrs_a, bits_a), (names_b, attrs_b, bits_b) in zip(pa, pb):
        assert names_a == names_b, what
        assert attrs_a == attrs_b, what
        assert np.array_equal(bits_a, bits_b), "%s: other pixel bits" % what


def numpy_pin():
    """The numpy the project pins for bpy (scripts/venv-requirements.txt)."""
    pins = (REPO / "scripts" / "venv-requirements.txt").read_text().split()
    return next(p for p in pins if p.startswith("numpy=="))


def clean_env(**extra):
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME")}
    env.update(extra)
    return env


def run(cmd, **kw):
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=600, **kw)
    return p.returncode, p.stdout + p.stderr


@pytest.fixture(scope="module")
def wheel():
    assert len(WHEELS) == 1, "want one wheel in SSPC_WHEEL_DIR, have %s" % WHEELS
    return WHEELS[0]


@pytest.fixture(scope="module")
def venv(tmp_path_factory, wheel):
    """A fresh venv of /usr/bin/python3 (the CMake build's Python) with the wheel installed."""
    root = tmp_path_factory.mktemp("wheel_venv") / "env"
    subprocess.run(["/usr/bin/python3", "-m", "venv", str(root)], check=True)
    code, out = run([str(root / "bin" / "pip"), "install", "--quiet", numpy_pin(), wheel],
                    env=clean_env())
    assert code == 0, out
    return root


def site_packages(venv):
    return pathlib.Path(glob.glob(str(venv / "lib" / "python3*" / "site-packages"))[0])


def test_wheel_is_manylinux_cp311_and_bundles_libraries(wheel):
    name = os.path.basename(wheel)
    assert "-cp311-cp311-manylinux_" in name and name.endswith("_x86_64.whl"), name
    libs = [n for n in zipfile.ZipFile(wheel).namelist() if n.startswith("sspc.libs/")]
    # Its size and what it bundles, for the log.
    print("%s: %.1f MB, %d bundled libraries: %s"
          % (name, os.path.getsize(wheel) / 1e6, len(libs),
             " ".join(sorted(os.path.basename(n) for n in libs))))
    assert libs, "auditwheel bundled nothing: was the wheel repaired?"


def test_imports_the_installed_package(venv, tmp_path):
    code, out = run([str(venv / "bin" / "python"), "-c",
                     "import sspc; print(sspc.__file__); print(sspc.__version__)"],
                    cwd=tmp_path, env=clean_env())
    assert code == 0, out
    path, version = out.split()
    assert pathlib.Path(path).parent == site_packages(venv) / "sspc", path
    assert version in os.path.basename(WHEELS[0]), version


def test_same_bits_as_the_cmake_build(venv, tmp_path):
    script = ("import sys, sspc\n"
              "sspc.correct_files(sys.argv[1], sys.argv[2], sys.argv[3], preset='fast', "
              "threads=2)\n")
    wheel_out, build_out = tmp_path / "wheel.exr", tmp_path / "build.exr"
    code, out = run([str(venv / "bin" / "python"), "-c", script, *SEEDS, str(wheel_out)],
                    cwd=tmp_path, env=clean_env())
    assert code == 0, out
    code, out = run(["/usr/bin/python3", "-c", script, *SEEDS, str(build_out)], cwd=tmp_path,
                    env=clean_env(PYTHONPATH=os.environ["SSPC_PYTHON_BUILD_DIR"]))
    assert code == 0, out
    assert_same_exr(wheel_out, build_out, "the wheel's correct_files() against build/python's")


def test_console_script_is_the_command(venv, tmp_path):
    """`sspc` on the venv's PATH runs the command: the same bytes as <build>/bin/sspc."""
    command = venv / "bin" / "sspc"
    code, out = run([str(command), "--help"], env=clean_env())
    assert code == 0 and "usage" in out.lower(), out
    code, out = run([str(command), "--no-such-flag"], env=clean_env())
    assert code == 2, (code, out)
    outputs = []
    for name, cli in (("wheel", str(command)), ("build", os.environ["SSPC_CLI"])):
        outputs.append(tmp_path / (name + ".exr"))
        code, out = run([cli, *SEEDS, "-o", str(outputs[-1]), *OPTIONS, "-q"], env=clean_env())
        assert code == 0, out
    assert_same_exr(*outputs, "the wheel's command against the build's")


def policy_libraries(wheel):
    """The libraries (sonames) the wheel's manylinux tag lets it take from the system
    (auditwheel's policy)."""
    tag = os.path.basename(wheel)[:-len(".whl")].split("-")[-1]
    policy = tag[:-len("_x86_64")]
    code, out = run([TOOLS_PYTHON, "-c",
                     "import auditwheel, json, os, sys\n"
                     "path = os.path.join(os.path.dirname(auditwheel.__file__), 'policy', "
                     "'manylinux-policy.json')\n"
                     "print(json.dumps([p['lib_whitelist'] for p in json.load(open(path)) "
                     "if p['name'] == sys.argv[1]]))", policy])
    assert code == 0, out
    found = json.loads(out)
    assert len(found) == 1, "auditwheel has no policy %s" % policy
    return set(found[0])


def elf_names(path):
    """(soname, needed sonames) of a shared library (.venv-packaging's patchelf)."""
    patchelf = os.path.join(os.path.dirname(TOOLS_PYTHON), "patchelf")
    code, soname = run([patchelf, "--print-soname", path])
    assert code == 0, soname
    code, needed = run([patchelf, "--print-needed", path])
    assert code == 0, needed
    return soname.strip() or os.path.basename(path), set(needed.split())


def test_loads_only_policy_libraries_from_the_system(venv, wheel, tmp_path):
    """What import sspc maps beyond what the interpreter and numpy had: libraries of the venv
    (the wheel's sspc.libs), those the manylinux policy lets a wheel take from the system, and
    what these need in turn; nothing else of the system's."""
    script = ("import numpy\n"
              "def libs():\n"
              "    return {l.split()[-1] for l in open('/proc/self/maps') if '.so' in l}\n"
              "before = libs()\n"
              "import sspc\n"
              "print('\\n'.join(sorted(libs() - before)))\n")
    code, out = run([str(venv / "bin" / "python"), "-c", script], cwd=tmp_path,
                    env=clean_env())
    assert code == 0, out
    loaded = out.split()
    assert any(p.startswith(str(venv)) and "/sspc.libs/" in p for p in loaded), loaded
    system = dict(elf_names(p) for p in loaded if not p.startswith(str(venv)))
    allowed = policy_libraries(wheel) | {"ld-linux-x86-64.so.2"}
    # The policy's libraries come with the system's copies of what they need.
    closure, todo = set(), [n for n in system if n in allowed]
    while todo:
        name = todo.pop()
        if name not in closure:
            closure.add(name)
            todo += system.get(name, set())
    assert set(system) <= allowed | closure, \
        "loaded from the system: %s" % sorted(set(system) - allowed - closure)


def test_wrong_python_is_refused_by_pip(wheel, tmp_path):
    code, out = run([TOOLS_PYTHON, "-m", "pip", "install", "--dry-run", "--no-deps",
                     "--only-binary=:all:", "--python-version", "3.12",
                     "--target", str(tmp_path / "target"), wheel])
    assert code != 0, out
    assert "%s is not a supported wheel on this platform" % os.path.basename(wheel) in out, out


def test_missing_bundled_library_says_reinstall(venv, tmp_path):
    """A copy of the installed package with one bundled library that the module needs removed:
    import names the library and says to reinstall the wheel."""
    packages = tmp_path / "site"
    for name in ("sspc", "sspc.libs"):
        shutil.copytree(site_packages(venv) / name, packages / name)
    module = next((packages / "sspc").glob("_sspc*.so"))
    code, needed = run([os.path.join(os.path.dirname(TOOLS_PYTHON), "patchelf"),
                        "--print-needed", str(module)])
    assert code == 0, needed
    bundled = [n for n in needed.split() if (packages / "sspc.libs" / n).exists()]
    assert bundled, "the module needs none of %s" % os.listdir(packages / "sspc.libs")
    victim = bundled[0]
    (packages / "sspc.libs" / victim).unlink()
    code, out = run([str(venv / "bin" / "python"), "-c", "import sspc"], cwd=tmp_path,
                    env=clean_env(PYTHONPATH=str(packages)))
    assert code != 0, out
    last = out.strip().splitlines()[-1]
    assert last.startswith("ImportError: sspc:"), out
    assert victim in last and "reinstall the sspc wheel" in last, last


def readme_command(start):
    """The README.md command that starts with `start`, as written."""
    text = (REPO / "README.md").read_text(encoding="utf-8")
    found = [line.split("  #")[0].strip() for line in text.splitlines()
             if line.startswith(start)]
    assert len(found) == 1, "README.md has %d commands starting %r" % (len(found), start)
    return found[0]


def test_readme_pip_route(tmp_path):
    """README.md's `pip install .` command as written, in the repository root, with HOME a
    scratch folder: the package and the `sspc` command land in the venv it names."""
    command = readme_command("python3 -m venv ")
    code, out = run(["bash", "-euo", "pipefail", "-c", command], cwd=REPO,
                    env=clean_env(HOME=str(tmp_path)))
    assert code == 0, out[-6000:]
    venv = tmp_path / ".venvs" / "sspc"
    code, out = run([str(venv / "bin" / "sspc"), "--help"], env=clean_env())
    assert code == 0 and "usage" in out.lower(), out
    code, out = run([str(venv / "bin" / "python"), "-c", "import sspc; print(sspc.__file__)"],
                    cwd=tmp_path, env=clean_env())
    assert code == 0 and out.startswith(str(venv)), out
