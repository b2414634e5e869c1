#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Writes the fuzzer's seed corpus (tests/fuzz/corpus/): small crops of the example frame
with its Blender multilayer layout, in the storage variants OpenEXR readers branch on.

    /usr/bin/python3 tests/fuzz/make_corpus.py        # (python3-openimageio)

The corpus is committed; rerun this only to change it. Each file is a few KB.
"""
import os
import sys

import OpenImageIO as oiio

HERE = os.path.dirname(os.path.abspath(__file__))
EXAMPLE = os.path.join(HERE, "..", "..", "examples", "data", "example_A.exr")
CORPUS = os.path.join(HERE, "corpus")


def crop(buf, x, y, size):
    """A size x size crop at (x, y) of buf, with its data window moved to the origin."""
    return oiio.ImageBufAlgo.cut(buf, oiio.ROI(x, x + size, y, y + size))


def renamed(buf, renames):
    """buf with each full pass name in `renames` (old -> new) renamed."""
    names = []
    for name in buf.spec().channelnames:
        pass_name, channel = name.rsplit(".", 1)
        names.append(renames.get(pass_name, pass_name) + "." + channel)
    return oiio.ImageBufAlgo.channels(buf, tuple(range(buf.nchannels)),
                                      newchannelnames=tuple(names))


def only_passes(buf, passes):
    """buf with only the channels of the full pass names `passes`."""
    keep = [i for i, n in enumerate(buf.spec().channelnames) if n.rsplit(".", 1)[0] in passes]
    return oiio.ImageBufAlgo.channels(buf, tuple(keep))


def write(buf, name, compression, fmt="float", tiles=None):
    path = os.path.join(CORPUS, name)
    buf.specmod().attribute("compression", compression)
    if tiles:
        buf.set_write_tiles(tiles, tiles)
    if not buf.write(path, fmt):
        sys.exit(f"{path}: {buf.geterror()}")
    print(f"{path}: {os.path.getsize(path)} bytes")


def main():
    os.makedirs(CORPUS, exist_ok=True)
    frame = oiio.ImageBuf(EXAMPLE)
    if not frame.read(0, 0, True, oiio.FLOAT):
        sys.exit(f"{EXAMPLE}: {frame.geterror()}")

    # Blender's own layout: every pass, float, ZIP scanlines.
    write(crop(frame, 60, 60, 8), "scanline_zip_float.exr", "zip")
    # Tiled, PIZ, half: another reader path and another pixel type.
    write(crop(frame, 30, 90, 8), "tiled_piz_half.exr", "piz", "half", tiles=4)
    # Cycles' denoiser layout: "Noisy Image" beside a denoised "Combined"; RLE.
    cycles = renamed(crop(frame, 10, 10, 8), {"ViewLayer.Combined": "ViewLayer.Noisy Image",
                                              "Composite.Combined": "ViewLayer.Combined"})
    write(cycles, "noisy_image_rle.exr", "rle")
    # Only the required passes, uncompressed, the data window away from the origin inside a
    # larger display window.
    small = only_passes(crop(frame, 100, 20, 6),
                        {"ViewLayer.Combined", "Composite.Combined", "ViewLayer.Denoising Albedo",
                         "ViewLayer.Denoising Normal"})
    small.specmod().x, small.specmod().y = 3, 5
    small.specmod().full_width, small.specmod().full_height = 16, 16
    write(small, "offset_window_none.exr", "none")
    # Two view layers: the second one a renamed copy of the first.
    first = crop(frame, 64, 0, 4)
    second = renamed(only_passes(first, {"ViewLayer.Combined", "ViewLayer.Denoising Albedo",
                                         "ViewLayer.Denoising Normal"}),
                     {"ViewLayer.Combined": "Second.Combined",
                      "ViewLayer.Denoising Albedo": "Second.Denoising Albedo",
                      "ViewLayer.Denoising Normal": "Second.Denoising Normal"})
    both = oiio.ImageBufAlgo.channel_append(first, second)
    write(both, "two_view_layers_zips.exr", "zips")


if __name__ == "__main__":
    main()
