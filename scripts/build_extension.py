# SPDX-License-Identifier: GPL-3.0-or-later
"""Builds the Blender 4.2+ extension package of the add-on, with the sspc module bundled.

    /usr/bin/python3 scripts/build_extension.py [-o OUT_DIR] [--wheel-dir DIR]

Builds and repairs the wheel (scripts/build_wheel.sh; --wheel-dir takes the one already built
there) and zips blender_addon/ (less the manifest's [build] paths_exclude_pattern) with the
wheel under wheels/ as OUT_DIR/<id>-<version>-<platform>.zip (default OUT_DIR: dist), printing
its path. The packaged blender_manifest.toml lists that wheel (`wheels`): its name carries the
manylinux tag auditwheel gave it, which depends on the machine that built it, so the
repository's manifest leaves `wheels` to this script.

The files sit in one folder, <id>/, inside the zip, which Blender's extension install accepts
(as its own `extension build` output, files at the top, would be): a Blender before 4.2 that is
given the zip as a legacy add-on then installs that one folder, and the add-on says that it
needs Blender 4.2 (blender_addon/blender_version.py) instead of scattering files into addons/.
Then Blender 4.2+: Edit > Preferences > Get Extensions > Install from Disk, or
bpy.ops.extensions.package_install_files(filepath=ZIP, repo="user_default").
"""

import argparse
import fnmatch
import os
import subprocess
import sys
import tomllib
import zipfile

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
ADDON = os.path.join(REPO, "blender_addon")
MANIFEST = os.path.join(ADDON, "blender_manifest.toml")
WHEELS_DIR = "wheels"


def excluded(relpath, is_dir, patterns):
    """Whether the manifest's paths_exclude_pattern (gitignore-like) leaves `relpath` out."""
    name = os.path.basename(relpath)
    for pattern in patterns:
        if pattern.endswith("/"):
            if is_dir and fnmatch.fnmatch(name, pattern[:-1]):
                return True
        elif pattern.startswith("/"):
            if fnmatch.fnmatch(relpath, pattern[1:]):
                return True
        elif fnmatch.fnmatch(name, pattern):
            return True
    return False


def addon_files(patterns):
    for root, dirs, files in os.walk(ADDON):
        rel_root = os.path.relpath(root, ADDON)
        rel = (lambda n: n) if rel_root == "." else (lambda n: os.path.join(rel_root, n))
        dirs[:] = sorted(d for d in dirs if not excluded(rel(d), True, patterns))
        for f in sorted(files):
            if not excluded(rel(f), False, patterns):
                yield os.path.join(root, f), rel(f)


def build_wheel(out_dir):
    result = subprocess.run(["bash", os.path.join(REPO, "scripts", "build_wheel.sh"), out_dir],
                            check=True, stdout=subprocess.PIPE, text=True)
    sys.stdout.write(result.stdout)
    return result.stdout.strip().splitlines()[-1]


def packaged_manifest(text, wheel):
    """The manifest `text` with `wheels` listing `wheel`, set beside `platforms` (a top-level
    key must come before the first [table])."""
    line = 'wheels = ["./%s/%s"]' % (WHEELS_DIR, os.path.basename(wheel))
    lines = text.splitlines()
    at = next((i for i, l in enumerate(lines) if l.startswith("platforms")), None)
    if at is None:
        raise SystemExit("build_extension: %s has no platforms = [...] line" % MANIFEST)
    lines.insert(at + 1, line)
    packaged = "\n".join(lines) + "\n"
    assert tomllib.loads(packaged)["wheels"] == ["./%s/%s" % (WHEELS_DIR, os.path.basename(wheel))]
    return packaged


def find_wheel(wheel_dir):
    wheels = sorted(f for f in os.listdir(wheel_dir) if f.startswith("sspc-") and
                    f.endswith(".whl"))
    if len(wheels) != 1:
        raise SystemExit("build_extension: --wheel-dir %s must hold one sspc wheel (made by "
                         "scripts/build_wheel.sh); it holds %r" % (wheel_dir, wheels))
    return os.path.join(os.path.abspath(wheel_dir), wheels[0])


def build(out_dir, wheel_dir=None):
    with open(MANIFEST, "rb") as f:
        text = f.read().decode()
    manifest = tomllib.loads(text)
    if "wheels" in manifest:
        raise SystemExit("build_extension: %s lists wheels = %r; leave `wheels` out, this "
                         "script adds the wheel it bundles" % (MANIFEST, manifest["wheels"]))
    wheel = find_wheel(wheel_dir) if wheel_dir else os.path.abspath(build_wheel(out_dir))
    platforms = manifest.get("platforms", [])
    if len(platforms) != 1:
        raise SystemExit("build_extension: %s must name one platform (its wheel's); it names %r"
                         % (MANIFEST, platforms))
    patterns = manifest.get("build", {}).get("paths_exclude_pattern", [])
    top = manifest["id"]
    os.makedirs(out_dir, exist_ok=True)
    output = os.path.join(out_dir, "%s-%s-%s.zip" % (top, manifest["version"],
                                                     platforms[0].replace("-", "_")))
    with zipfile.ZipFile(output + ".tmp", "w", zipfile.ZIP_DEFLATED) as z:
        for path, rel in addon_files(patterns):
            if rel == os.path.basename(MANIFEST):
                z.writestr(top + "/" + rel, packaged_manifest(text, wheel))
            else:
                z.write(path, top + "/" + rel.replace(os.sep, "/"))
        # Stored, not deflated: a wheel is a zip already.
        z.write(wheel, "%s/%s/%s" % (top, WHEELS_DIR, os.path.basename(wheel)),
                compress_type=zipfile.ZIP_STORED)
    os.replace(output + ".tmp", output)
    return output


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("-o", "--output-dir", default=os.path.join(REPO, "dist"),
                   help="where the zip (and the wheel it builds) goes (default: dist)")
    p.add_argument("--wheel-dir", help="where scripts/build_wheel.sh wrote the wheel: bundle "
                   "that one, build none")
    a = p.parse_args(argv)
    print(build(os.path.abspath(a.output_dir), a.wheel_dir))
    return 0


if __name__ == "__main__":
    sys.exit(main())
