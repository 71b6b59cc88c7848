#!/usr/bin/env python3
"""Independent check of slict_eval's outputs with Python's own parsers (struct/zlib for PNG,
xml.etree for SVG, json). Usage: check_plot_files.py SLICT_EVAL TMP_DIR"""
import json
import math
import os
import struct
import subprocess
import sys
import xml.etree.ElementTree as ET
import zlib


def write_tum(path, poses):
    with open(path, "w") as f:
        for t_ns, (x, y, z) in poses:
            f.write("%d.%09d %.9f %.9f %.9f 0 0 0 1\n" % (t_ns // 10**9, t_ns % 10**9, x, y, z))


def check_png(path):
    data = open(path, "rb").read()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", "signature"
    at, idat, width, height, types = 8, b"", 0, 0, []
    while at < len(data):
        (length,) = struct.unpack(">I", data[at:at + 4])
        ctype = data[at + 4:at + 8]
        body = data[at + 8:at + 8 + length]
        (crc,) = struct.unpack(">I", data[at + 8 + length:at + 12 + length])
        assert crc == zlib.crc32(ctype + body) & 0xFFFFFFFF, "CRC of %r" % ctype
        if ctype == b"IHDR":
            width, height, depth, colour = struct.unpack(">IIBB", body[:10])
            assert (depth, colour) == (8, 2), "8-bit RGB"
        elif ctype == b"IDAT":
            idat += body
        types.append(ctype)
        at += 12 + length
    assert types[0] == b"IHDR" and types[-1] == b"IEND", types
    raw = zlib.decompress(idat)
    assert len(raw) == height * (1 + 3 * width), "inflated size %d for %dx%d" % (len(raw), width, height)
    assert all(raw[y * (1 + 3 * width)] == 0 for y in range(height)), "filter bytes"
    return width, height


def main():
    exe, tmp = sys.argv[1], sys.argv[2]
    os.makedirs(tmp, exist_ok=True)
    ref, est = [], []
    for i in range(300):
        t = 1700000000 * 10**9 + i * 100_000_000
        s = 0.1 * i
        p = (10 * math.sin(0.3 * s), 6 * math.cos(0.2 * s) + s, 0.5 * math.sin(0.7 * s))
        ref.append((t, p))
        est.append((t + 3_000_000, (p[0] + 0.25, p[1], p[2])))  # 3 ms later, 0.25 m off in x
    ref_path, est_path = os.path.join(tmp, "py_ref.tum"), os.path.join(tmp, "py_est.tum")
    write_tum(ref_path, ref)
    write_tum(est_path, est)
    png, svg, js = (os.path.join(tmp, "py_plot." + e) for e in ("png", "svg", "json"))
    subprocess.run([exe, "--est", est_path, "--ref", ref_path, "--align", "none", "--json", js,
                    "--plot", png, "--plot", svg, "--quiet"], check=True)
    width, height = check_png(png)
    root = ET.parse(svg).getroot()
    assert root.tag.endswith("svg"), root.tag
    assert int(root.get("width")) == width and int(root.get("height")) == height
    assert len(root.findall(".//{http://www.w3.org/2000/svg}polyline")) == 3
    report = json.load(open(js))
    assert report["schema"] == "slict_eval/1"
    assert report["association"]["pairs"] == 300
    assert abs(report["association"]["max_abs_dt_s"] - 0.003) < 1e-12
    assert abs(report["ate"]["translation_m"]["rmse"] - 0.25) < 1e-6, report["ate"]
    assert abs(report["ate"]["per_axis_m"]["x"]["mean"] + 0.25) < 1e-6
    assert report["rpe_frames"]["translation_m"]["max"] < 1e-6
    print("ok: png %dx%d, svg, json" % (width, height))


if __name__ == "__main__":
    main()
