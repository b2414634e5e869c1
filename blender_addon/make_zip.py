# SPDX-License-Identifier: GPL-3.0-or-later
"""Packs this folder as an installable add-on zip (any Python 3, no Blender needed).

    python3 blender_addon/make_zip.py [-o sspc_blender.zip] [--name sspc_blender]

Then Blender: Edit > Preferences > Add-ons > Install... > the zip, and enable
"Render: Self-Supervised Post-Correction (sspc)". The folder inside the zip is --name (it must
not be `sspc`, the Python module's name).
"""

import argparse
import os
import sys
import zipfile

HERE = os.path.dirname(os.path.abspath(__file__))
SKIP_FILES = {"make_zip.py"}


def make_zip(output, name="sspc_blender"):
    if name == "sspc":
        raise ValueError("the add-on folder must not be named 'sspc' (the module's name)")
    with zipfile.ZipFile(output, "w", zipfile.ZIP_DEFLATED) as z:
        for root, dirs, files in os.walk(HERE):
            dirs[:] = sorted(d for d in dirs if d != "__pycache__" and not d.startswith("."))
            for f in sorted(files):
                if f in SKIP_FILES or f.endswith(".pyc") or f.startswith("."):
                    continue
                path = os.path.join(root, f)
                z.write(path, os.path.join(name, os.path.relpath(path, HERE)))
    return output


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("-o", "--output", default="sspc_blender.zip")
    p.add_argument("--name", default="sspc_blender", help="the add-on's folder in the zip")
    a = p.parse_args(argv)
    print(make_zip(a.output, a.name))
    return 0


if __name__ == "__main__":
    sys.exit(main())
