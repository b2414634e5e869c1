# SPDX-License-Identifier: GPL-3.0-or-later
"""Every fenced code block of README.md runs as written (ctest: python.test_readme).

- ```python blocks run in this interpreter (the one the module was built for) with
  PYTHONPATH=build/python, from the repository root, as the README says.
- ```sh blocks run in one `bash -euxo pipefail` each, every command (lines joined over a trailing
  backslash) except those NOT_RUN names, each with the reason a test cannot run it. Commands
  are tested by default: a new one runs unless it is added there, and an entry of NOT_RUN that
  matches no README command fails (the list cannot go stale). Nothing sets PYTHONPATH for them:
  a command that needs the module says so itself.
- ```text blocks are usage synopses, not commands. Any other fence fails.

The blocks run in README order in one scratch folder laid out like the repository root: links
to the repository's top-level entries (examples/, scripts/, blender_addon/, ...), and a build/
holding only bin/sspc and python/, links to the build under test (SSPC_CLI and the module this
interpreter imports), so that what the commands write stays in the scratch folder. The files
the README names for a user's own render are, there (USER_FILES): seed_A.exr and seed_B.exr the
example frame's two halves, and scene.blend the Blender add-on tests' scene
(tests/blender/common.py make_scene(), 32 x 32, 4 samples, a Bilateral Blur as its denoiser,
output //render_). Commands that start Blender need `blender` on PATH (scripts/install_deps.sh
installs it; without it they fail), with BLENDER_USER_SCRIPTS and BLENDER_USER_CONFIG in the
scratch folder and the add-on copied to its addons/sspc_blender (as the README's "copy
blender_addon/ to .../addons/sspc_blender").
"""

import os
import pathlib
import re
import shutil
import subprocess
import sys

import pytest

import sspc

REPO = pathlib.Path(__file__).resolve().parents[2]
README = REPO / "README.md"
MODULE_DIR = pathlib.Path(sspc.__file__).resolve().parent.parent

#: Shell commands a test cannot run, by how they start, and why.
NOT_RUN = {
    "bash scripts/demo.sh": "installs Debian packages as root and rebuilds; its correction is the "
                            "README's `build/bin/sspc examples/... --preview` command, run here",
    "bash scripts/test.sh": "CI's own entry point: installs, rebuilds and runs every test, this "
                            "one included",
    "sudo scripts/install_deps.sh": "installs Debian packages as root",
    "sudo cmake --install build": "writes into /usr/local",
    "scripts/build.sh": "rebuilds the tree under test (scripts/test.sh runs it first)",
    "cd build && ctest": "runs the test suite this test is part of",
    "cmake -S . -B build-asan": "the sanitizer build, minutes long; scripts/test.sh makes it",
    "cmake --build build-asan": "the sanitizer build and its tests; scripts/test.sh runs them",
    "scripts/fuzz.sh": "needs clang and runs for minutes; not part of CI",
    "python3 -m venv ~/.venvs/sspc": "builds the engine for minutes: tests/packaging/"
                                    "test_wheel.py runs it as written (HOME a scratch folder)",
    "/usr/bin/python3 scripts/build_extension.py": "builds and repairs the wheel for minutes: "
                                                   "ctest's packaging.build_extension runs it "
                                                   "as written, for the packaging tests",
    "bash farm/submit.sh": "needs a Slurm cluster: tests/farm/test_slurm_graph.py submits such "
                           "a graph to one on loopback",
}

#: The README's names for a user's files -> what they are in the scratch folder.
USER_FILES = {
    "seed_A.exr": "examples/data/example_A.exr",
    "seed_B.exr": "examples/data/example_B.exr",
    "scene.blend": "(made by tests/blender/common.py make_scene(size=32, samples=4))",
}

SHELLS = {"sh", "bash"}
FENCE = re.compile(r"^([ \t]*)```([\w+-]*)[ \t]*\n(.*?)^[ \t]*```[ \t]*$", re.M | re.S)


def readme_blocks():
    """(language, code, line) of every fenced block of the README, dedented."""
    text = README.read_text(encoding="utf-8")
    blocks = []
    for m in FENCE.finditer(text):
        indent, lang, body = m.group(1), m.group(2), m.group(3)
        lines = [line[len(indent):] if line.startswith(indent) else line
                 for line in body.splitlines()]
        blocks.append((lang, "\n".join(lines) + "\n", text.count("\n", 0, m.start()) + 1))
    return blocks


def shell_commands(code):
    """The commands of a shell block: (the command's lines, the command on one line)."""
    commands, lines = [], []
    for line in code.splitlines():
        if not lines and (not line.strip() or line.lstrip().startswith("#")):
            continue
        lines.append(line)
        if not line.endswith("\\"):
            joined = " ".join(x.rstrip("\\").strip() for x in lines)
            commands.append(("\n".join(lines), joined))
            lines = []
    assert not lines, "a command ends in a line continuation: %r" % lines
    return commands


def not_run_reason(command):
    for start, reason in NOT_RUN.items():
        if command.startswith(start):
            return reason
    return None


BLOCKS = readme_blocks()


def test_every_fence_is_parsed():
    fences = sum(1 for line in README.read_text(encoding="utf-8").splitlines()
                 if line.lstrip().startswith("```"))
    assert fences == 2 * len(BLOCKS), "a fence of README.md was not parsed as a block"
    unknown = {lang for lang, _, _ in BLOCKS} - SHELLS - {"python", "text"}
    assert not unknown, "README.md blocks of unknown kinds (not run): %s" % unknown


def test_not_run_entries_match_readme_commands():
    commands = [joined for lang, code, _ in BLOCKS if lang in SHELLS
                for _, joined in shell_commands(code)]
    unused = [start for start in NOT_RUN if not any(c.startswith(start) for c in commands)]
    assert not unused, "NOT_RUN entries that match no README command: %s" % unused


def test_the_first_commands_are_demo_and_test():
    lang, code, _ = BLOCKS[0]
    assert lang in SHELLS
    assert [joined.split("#")[0].strip() for _, joined in shell_commands(code)] == [
        "bash scripts/demo.sh", "bash scripts/test.sh"]


def make_scene(blend):
    script = ("import sys, bpy\n"
              "sys.path.insert(0, %r)\n"
              "import common\n"
              "scene = common.make_scene(size=32, samples=4)\n"
              "scene.render.filepath = '//render_'\n"
              "bpy.ops.wm.save_as_mainfile(filepath=%r)\n"
              % (str(REPO / "tests" / "blender"), str(blend)))
    subprocess.run(["blender", "-b", "--factory-startup", "--python-exit-code", "1",
                    "--python-expr", script], check=True, capture_output=True, timeout=120)


@pytest.fixture(scope="module")
def sandbox(tmp_path_factory, sspc_cli):
    """The scratch folder laid out like the repository root (see the module's docstring)."""
    root = tmp_path_factory.mktemp("readme")
    for entry in REPO.iterdir():
        if entry.name != ".git" and not entry.name.startswith("build"):
            (root / entry.name).symlink_to(entry)
    (root / "build" / "bin").mkdir(parents=True)
    (root / "build" / "bin" / "sspc").symlink_to(sspc_cli)
    (root / "build" / "python").symlink_to(MODULE_DIR)
    for name, target in USER_FILES.items():
        if not name.endswith(".blend"):
            (root / name).symlink_to(REPO / target)
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    if shutil.which("blender"):
        user = root / ".blender_user"
        env["BLENDER_USER_SCRIPTS"] = str(user / "scripts")
        env["BLENDER_USER_CONFIG"] = str(user / "config")
        shutil.copytree(REPO / "blender_addon", user / "scripts" / "addons" / "sspc_blender",
                        ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))
        make_scene(root / "scene.blend")
    return root, env


def run(cmd, cwd, env, what):
    p = subprocess.run(cmd, cwd=cwd, env=env, capture_output=True, text=True, timeout=600)
    output = (p.stdout + p.stderr)[-6000:]
    assert p.returncode == 0, "%s failed (exit %d):\n%s" % (what, p.returncode, output)


def runnable_commands(code):
    return [lines for lines, joined in shell_commands(code) if not_run_reason(joined) is None]


# The blocks with something to run; a block of NOT_RUN commands only is no test case (it
# would be a skip): test_not_run_entries_match_readme_commands covers those.
RUN_BLOCKS = [b for b in BLOCKS
              if b[0] == "python" or (b[0] in SHELLS and runnable_commands(b[1]))]


@pytest.mark.parametrize("lang, code, line", RUN_BLOCKS,
                         ids=["%s-line%d" % (b[0], b[2]) for b in RUN_BLOCKS])
def test_readme_block(sandbox, lang, code, line):
    root, env = sandbox
    what = "README.md line %d (```%s)" % (line, lang)
    if lang == "python":
        script = root / ("readme_line%d.py" % line)
        script.write_text(code, encoding="utf-8")
        run([sys.executable, str(script)], root, dict(env, PYTHONPATH="build/python"), what)
        return
    runnable = runnable_commands(code)
    if any(lines.split()[0] == "blender" for lines in runnable):
        # scripts/install_deps.sh installs it: its absence is a broken set-up, not a skip.
        assert shutil.which("blender"), "%s starts Blender, and no blender is on PATH" % what
    script = "set -euxo pipefail\n" + "\n".join(runnable) + "\n"
    run(["bash", "-c", script], root, env, what)
