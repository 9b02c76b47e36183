#!/usr/bin/env python3
"""Writes the seed corpus under tests/fuzz/corpus/ (committed; run again only to change it).
Small inputs that reach each reader's paths: the bundled drawings, hand-written motions, tiny
PNGs of every colour type and bit depth (Python's zlib), JPEGs from cjpeg (libjpeg-turbo-progs:
baseline, progressive, grayscale, restart markers, subsampling) and .flo files."""
import os, shutil, struct, subprocess, tempfile, zlib

here = os.path.dirname(os.path.abspath(__file__))
root = os.path.normpath(os.path.join(here, "..", ".."))
corpus = os.path.join(here, "corpus")


def out(target, name, data):
    d = os.path.join(corpus, target)
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, name), "wb") as f:
        f.write(data if isinstance(data, bytes) else data.encode())


# Drawings: the bundled ones, and one with a tear, corners, an open one-point curve and a
# point past the edge.
os.makedirs(os.path.join(corpus, "drawing"), exist_ok=True)
for name in ["astronaut.drawing.json", "astronaut_rough.drawing.json", "cat.drawing.json"]:
    shutil.copy(os.path.join(root, "assets", name), os.path.join(corpus, "drawing", name))
out("drawing", "tear_corners.drawing.json",
    '{"format": "rotowarp.drawing/1", "width": 64, "height": 48, "curves": [\n'
    ' {"name": "lips", "closed": false, "tear": true, "corners": [0, 2], "points": [[1, 2], [30.5, -3e1], [127, 95]]},\n'
    ' {"name": "dot \\u00e9\\"", "points": [[0, 0]]},\n'
    ' {"name": "ring", "closed": true, "points": [[10, 10], [20, 10], [15, 1.5e1]]}]}\n')
out("drawing", "empty.drawing.json", '{"format": "rotowarp.drawing/1", "width": 1, "height": 1, "curves": []}')

# Motions.
out("motion", "two_frames.motion.json",
    '{"format": "rotowarp.motion/1", "width": 64, "height": 48, "fps": 29.97, "frames": [\n'
    ' {"index": 0, "curves": [{"name": "jaw", "points": [[1, 2], [3, 4], [5, 6]]}, {"name": "eye", "points": [[9, 9]]}]},\n'
    ' {"index": 3, "curves": [{"name": "jaw", "points": [[1.5, 2], [3, 4.25], [5, -6]]}, {"name": "eye", "points": [[9, 10]]}]}]}\n')
out("motion", "one_frame.motion.json",
    '{"format": "rotowarp.motion/1", "width": 512, "height": 512, "fps": 25, "frames": [\n'
    ' {"index": 7, "curves": [{"name": "mouth", "closed": true, "corners": [1], "points": [[202, 140], [224, 138.5], [245, 140.5]]}]}]}\n')
out("motion", "no_curves.motion.json",
    '{"format": "rotowarp.motion/1", "width": 2, "height": 3, "fps": 1000, "frames": [{"index": 0, "curves": []}]}')


# PNGs, 5x3 so that rows and filters are not a round size.
def chunk(kind, body):
    return struct.pack(">I", len(body)) + kind + body + struct.pack(">I", zlib.crc32(kind + body) & 0xFFFFFFFF)


def png(w, h, depth, colour, row_bytes, extra=b"", interlace=0, filt=lambda y: y % 5):
    raw = b"".join(bytes([filt(y)]) + bytes((x * 37 + y * 11) & 0xFF for x in range(row_bytes)) for y in range(h))
    ihdr = struct.pack(">IIBBBBB", w, h, depth, colour, 0, 0, interlace)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + extra + chunk(b"IDAT", zlib.compress(raw, 9)) +
            chunk(b"IEND", b""))


w, h = 5, 3
out("image", "rgba8.png", png(w, h, 8, 6, w * 4))
out("image", "rgb8.png", png(w, h, 8, 2, w * 3))
out("image", "gray8.png", png(w, h, 8, 0, w))
out("image", "gray_alpha16.png", png(w, h, 16, 4, w * 4))
out("image", "rgb16.png", png(w, h, 16, 2, w * 6))
out("image", "gray1.png", png(w, h, 1, 0, 1))
out("image", "palette4_trns.png",
    png(w, h, 4, 3, 3, chunk(b"PLTE", bytes(range(48))) + chunk(b"tRNS", b"\x00\x80\xff")))
# Rows as if not interlaced: stb reaches its Adam7 path and the fuzzer finds the rest.
out("image", "interlaced_rgb8.png", png(w, h, 8, 2, w * 3, interlace=1, filt=lambda y: 0))

# JPEGs from a 9x7 PPM (odd sizes, partial MCUs).
ppm = b"P6 9 7 255\n" + bytes((i * 53) & 0xFF for i in range(9 * 7 * 3))
with tempfile.TemporaryDirectory() as tmp:
    src = os.path.join(tmp, "in.ppm")
    with open(src, "wb") as f:
        f.write(ppm)
    for name, args in [("baseline.jpg", []), ("progressive.jpg", ["-progressive"]),
                       ("gray.jpg", ["-grayscale"]), ("restart.jpg", ["-restart", "1B"]),
                       ("subsampled_420.jpg", ["-sample", "2x2"]), ("optimized_q30.jpg", ["-optimize", "-quality", "30"])]:
        out("image", name, subprocess.run(["cjpeg", *args, src], check=True, capture_output=True).stdout)

# .flo: a 3x2 flow, a 1x1 flow of special values, and round-trip seeds (two size bytes, floats).
def flo(w, h, values):
    return b"PIEH" + struct.pack("<ii", w, h) + struct.pack("<%df" % len(values), *values)


out("flo", "3x2.flo", flo(3, 2, [0.5, -1.25, 2, 3, 1e-3, -0.0, 7, 8, 9, 10, 11.5, 12]))
out("flo", "1x1_special.flo", flo(1, 1, [float("inf"), float("nan")]))
out("flo", "roundtrip_4x3", bytes([4, 3]) + struct.pack("<6f", 1, -2, 3.5, 0, 1e30, -1e-30))
