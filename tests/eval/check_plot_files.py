#!/usr/bin/env python3
"""Independent check of slict_eval's outputs with other programs' readers: Python's struct/zlib for the
PNG, xml.etree and rsvg-convert (librsvg) for the SVG, pdftotext and pdfinfo (poppler) for the PDF, json
for the report. Two estimates against one reference, as `slict_eval --ref GT --est A --est B`.
Usage: check_plot_files.py SLICT_EVAL TMP_DIR"""
import json
import math
import os
import re
import shutil
import struct
import subprocess
import sys
import xml.etree.ElementTree as ET
import zlib


def write_tum(path, poses):
    with open(path, "w") as f:
        for t_ns, (x, y, z) in poses:
            f.write("%d.%09d %.9f %.9f %.9f 0 0 0 1\n" % (t_ns // 10**9, t_ns % 10**9, x, y, z))


def paeth(a, b, c):
    p = a + b - c
    pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
    return a if pa <= pb and pa <= pc else (b if pb <= pc else c)


def read_png(path):
    """Width, height and rows of (r, g, b) tuples of an 8-bit RGB or RGBA PNG (every filter type)."""
    data = open(path, "rb").read()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", "signature"
    at, idat, width, height, channels, types = 8, b"", 0, 0, 0, []
    while at < len(data):
        (length,) = struct.unpack(">I", data[at:at + 4])
        ctype = data[at + 4:at + 8]
        body = data[at + 8:at + 8 + length]
        (crc,) = struct.unpack(">I", data[at + 8 + length:at + 12 + length])
        assert crc == zlib.crc32(ctype + body) & 0xFFFFFFFF, "CRC of %r" % ctype
        if ctype == b"IHDR":
            width, height, depth, colour, _, _, interlace = struct.unpack(">IIBBBBB", body)
            assert depth == 8 and colour in (2, 6) and interlace == 0, (depth, colour, interlace)
            channels = 3 if colour == 2 else 4
        elif ctype == b"IDAT":
            idat += body
        types.append(ctype)
        at += 12 + length
    assert types[0] == b"IHDR" and types[-1] == b"IEND", types
    raw = zlib.decompress(idat)
    stride = channels * width
    assert len(raw) == height * (1 + stride), "inflated size %d for %dx%d" % (len(raw), width, height)
    rows, prev = [], bytearray(stride)
    for y in range(height):
        kind = raw[y * (1 + stride)]
        line = bytearray(raw[y * (1 + stride) + 1:(y + 1) * (1 + stride)])
        for i in range(stride):
            left = line[i - channels] if i >= channels else 0
            up, up_left = prev[i], (prev[i - channels] if i >= channels else 0)
            pred = (0, left, up, (left + up) // 2, paeth(left, up, up_left))[kind]
            line[i] = (line[i] + pred) & 0xFF
        rows.append([tuple(line[x * channels:x * channels + 3]) for x in range(width)])
        prev = line
    return width, height, rows


def count_near(rows, colour, tolerance):
    return sum(1 for row in rows for p in row if sum((a - b) ** 2 for a, b in zip(p, colour)) <= tolerance ** 2)


def tool(name):
    path = shutil.which(name)
    assert path, "%s not found (Debian: run scripts/setup.sh)" % name
    return path


BLUE, ORANGE = (31, 119, 180), (255, 127, 14)  # the first two estimates' colours


def main():
    exe, tmp = sys.argv[1], sys.argv[2]
    os.makedirs(tmp, exist_ok=True)
    ref, est_a, est_b = [], [], []
    for i in range(300):
        t = 1700000000 * 10**9 + i * 100_000_000
        s = 0.1 * i
        p = (10 * math.sin(0.3 * s), 6 * math.cos(0.2 * s) + s, 0.5 * math.sin(0.7 * s))
        ref.append((t, p))
        est_a.append((t + 3_000_000, (p[0] + 0.25, p[1], p[2])))  # 3 ms later, 0.25 m off in x
        est_b.append((t, (p[0], p[1] - 0.5, p[2])))  # 0.5 m off in y
    ref_path = os.path.join(tmp, "py_ref.tum")
    a_path, b_path = os.path.join(tmp, "py_est_a.tum"), os.path.join(tmp, "py_est_b.tum")
    write_tum(ref_path, ref)
    write_tum(a_path, est_a)
    write_tum(b_path, est_b)
    png, svg, pdf, js = (os.path.join(tmp, "py_plot." + e) for e in ("png", "svg", "pdf", "json"))
    subprocess.run([exe, "--ref", ref_path, "--est", a_path, "--est", b_path, "--align", "none", "--json", js,
                    "--plot", png, "--plot", svg, "--plot", pdf, "--quiet"], check=True)

    width, height, rows = read_png(png)
    assert count_near(rows, BLUE, 40) > 300 and count_near(rows, ORANGE, 40) > 300, "both estimates' lines"

    root = ET.parse(svg).getroot()
    assert root.tag.endswith("svg"), root.tag
    assert root.get("width") == "%dpt" % width and root.get("height") == "%dpt" % height, root.attrib
    rendered = os.path.join(tmp, "py_plot_svg.png")
    subprocess.run([tool("rsvg-convert"), "--dpi-x", "72", "--dpi-y", "72", "--format", "png", "--output", rendered, svg],
                   check=True)
    r_width, r_height, r_rows = read_png(rendered)
    assert (r_width, r_height) == (width, height), (r_width, r_height)  # pt at 72 dpi: one pixel each
    assert count_near(r_rows, BLUE, 40) > 300 and count_near(r_rows, ORANGE, 40) > 300, "SVG: both estimates"

    info = subprocess.run([tool("pdfinfo"), pdf], check=True, capture_output=True, text=True).stdout
    assert re.search(r"^Pages:\s+1$", info, re.M) and "%d x %d pts" % (width, height) in info, info
    text = subprocess.run([tool("pdftotext"), pdf, "-"], check=True, capture_output=True, text=True).stdout
    for s in ("py_est_a.tum", "py_est_b.tum", "reference", "RPE per segment length", "ATE translation error",
              "Error in z", "scaled to the"):
        assert s in text, "%r not in the PDF's text:\n%s" % (s, text)

    reports = json.load(open(js))
    assert isinstance(reports, list) and len(reports) == 2, "one report per estimate"
    a, b = reports
    assert a["schema"] == b["schema"] == "slict_eval/1"
    assert a["estimate"]["path"] == a_path and b["estimate"]["path"] == b_path
    assert a["association"]["pairs"] == 300
    assert abs(a["association"]["max_abs_dt_s"] - 0.003) < 1e-12
    assert abs(a["ate"]["translation_m"]["rmse"] - 0.25) < 1e-6, a["ate"]
    assert abs(a["ate"]["per_axis_m"]["x"]["mean"] + 0.25) < 1e-6
    assert abs(b["ate"]["translation_m"]["rmse"] - 0.5) < 1e-6, b["ate"]
    assert abs(b["ate"]["per_axis_m"]["y"]["mean"] - 0.5) < 1e-6
    assert a["rpe_frames"]["translation_m"]["max"] < 1e-6
    assert a["rpe_segments"]["lengths"] == "scaled", a["rpe_segments"]

    one = os.path.join(tmp, "py_one.json")
    subprocess.run([exe, "--ref", ref_path, "--est", a_path, "--json", one, "--quiet"], check=True)
    assert json.load(open(one))["schema"] == "slict_eval/1", "one estimate: one object, as before"
    print("ok: png %dx%d, svg (rendered %dx%d), pdf, json" % (width, height, r_width, r_height))


if __name__ == "__main__":
    main()
