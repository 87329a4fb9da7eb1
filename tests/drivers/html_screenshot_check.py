"""Renders the index.html of `hexflow compare MESH` in headless Chromium (Debian's `chromium`)
and checks what a user would see:

- the page needs nothing from the network (no http(s) URL is loaded: only the SVG namespace);
- it has a picture of the boundary of each of the 4 modes (inline <svg> with faces);
- Chromium writes a screenshot of the requested size (1280 x 2000) that is not blank: at least
  MIN_COLOURS distinct colours and more than 5 % of the pixels not white;
- Chromium reports no error from the page (no console error, no "Uncaught" exception, no
  ERROR: line naming the page); its GPU / sandbox / D-Bus noise is ignored.

Run with /usr/bin/python3:  html_screenshot_check.py HEXFLOW MESH WORKDIR [PNG]
Exit 0: all good; 1: a check failed; 77: chromium is not installed (ctest: skipped).
The PNG is decoded here (zlib and struct only), so no imaging package is needed.
"""
import os
import re
import shutil
import struct
import subprocess
import sys
import tempfile
import zlib

WIDTH, HEIGHT = 1280, 2000
MIN_COLOURS = 200


def read_png(path):
    """(width, height, rows of RGB(A) byte strings) of an 8-bit RGB or RGBA, non-interlaced PNG."""
    with open(path, "rb") as f:
        data = f.read()
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        raise ValueError("not a PNG")
    pos, idat, ihdr = 8, [], None
    while pos < len(data):
        (n,) = struct.unpack(">I", data[pos:pos + 4])
        kind = data[pos + 4:pos + 8]
        body = data[pos + 8:pos + 8 + n]
        if kind == b"IHDR":
            ihdr = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT":
            idat.append(body)
        pos += 12 + n
    width, height, depth, colour, _, _, interlace = ihdr
    if depth != 8 or colour not in (2, 6) or interlace:
        raise ValueError(f"unsupported PNG: depth {depth}, colour type {colour}, interlace {interlace}")
    bpp = 3 if colour == 2 else 4
    raw = zlib.decompress(b"".join(idat))
    stride = width * bpp
    rows, prev = [], bytearray(stride)
    for y in range(height):
        start = y * (stride + 1)
        ftype = raw[start]
        line = bytearray(raw[start + 1:start + 1 + stride])
        if ftype == 1:
            for i in range(bpp, stride):
                line[i] = (line[i] + line[i - bpp]) & 255
        elif ftype == 2:
            for i in range(stride):
                line[i] = (line[i] + prev[i]) & 255
        elif ftype == 3:
            for i in range(stride):
                left = line[i - bpp] if i >= bpp else 0
                line[i] = (line[i] + ((left + prev[i]) >> 1)) & 255
        elif ftype == 4:
            for i in range(stride):
                a = line[i - bpp] if i >= bpp else 0
                b = prev[i]
                c = prev[i - bpp] if i >= bpp else 0
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                pred = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
                line[i] = (line[i] + pred) & 255
        elif ftype != 0:
            raise ValueError(f"bad PNG filter {ftype} in row {y}")
        rows.append(bytes(line))
        prev = line
    return width, height, bpp, rows


def page_errors(log):
    """The lines of Chromium's log that report an error of the page itself."""
    bad = []
    for line in log.splitlines():
        if "CONSOLE" in line and re.search(r"error|uncaught", line, re.I):
            bad.append(line)
        elif "Uncaught" in line:
            bad.append(line)
        elif "ERROR:" in line and ("index.html" in line or "file://" in line):
            bad.append(line)
    return bad


def main():
    exe, mesh, work = sys.argv[1], sys.argv[2], sys.argv[3]
    png = sys.argv[4] if len(sys.argv) > 4 else os.path.join(work, "index.png")
    chromium = shutil.which("chromium") or shutil.which("chromium-browser")
    if not chromium:
        print("chromium is not installed (Debian package chromium): skipped")
        sys.exit(77)
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    out = os.path.join(work, "compare")
    subprocess.run([exe, "compare", mesh, "--out", out, "--quiet"], check=True)
    page = os.path.join(out, "index.html")
    html = open(page, encoding="utf-8").read()
    failed = []
    urls = set(re.findall(r"https?://[^\s\"'<>)]+", html)) - {"http://www.w3.org/2000/svg"}
    if urls:
        failed.append(f"the page names network URLs: {sorted(urls)}")
    pictures = html.count("<h3>The boundary</h3>")
    modes = [m for m in ("original", "optimize", "flow", "combined") if f": {m}</text>" in html]
    if pictures < 1 or len(modes) != 4:
        failed.append(f"expected a picture per mode (4), found titles of {modes}")
    if html.count("<path d=\"M") < 4:
        failed.append("the pictures have no faces")
    if "<h2>Options</h2>" not in html or "\"mode\"" in html:
        failed.append("the options are not a table")

    profile = tempfile.mkdtemp(prefix="hexflow-chromium-")
    try:
        cmd = [chromium, "--headless", "--disable-gpu", "--no-sandbox", "--hide-scrollbars",
               f"--user-data-dir={profile}", "--enable-logging=stderr", "--v=0",
               f"--screenshot={png}", f"--window-size={WIDTH},{HEIGHT}", "file://" + os.path.abspath(page)]
        if os.path.exists(png):
            os.remove(png)
        p = subprocess.run(cmd, capture_output=True, text=True, timeout=180)
    finally:
        shutil.rmtree(profile, ignore_errors=True)
    log = p.stdout + p.stderr
    errors = page_errors(log)
    if errors:
        failed.append("chromium reports errors of the page:\n  " + "\n  ".join(errors))
    if not os.path.exists(png):
        failed.append(f"no screenshot written (chromium exit {p.returncode}):\n{log[-2000:]}")
    else:
        width, height, bpp, rows = read_png(png)
        colours, non_white = set(), 0
        for row in rows:
            for i in range(0, len(row), bpp):
                c = row[i:i + 3]
                colours.add(c)
                if c != b"\xff\xff\xff":
                    non_white += 1
        share = non_white / float(width * height)
        print(f"screenshot {png}: {width} x {height}, {len(colours)} colours, "
              f"{100 * share:.1f} % not white")
        if (width, height) != (WIDTH, HEIGHT):
            failed.append(f"screenshot is {width} x {height}, not {WIDTH} x {HEIGHT}")
        if len(colours) < MIN_COLOURS:
            failed.append(f"screenshot has {len(colours)} colours (< {MIN_COLOURS}): blank?")
        if share < 0.05:
            failed.append(f"screenshot is {100 * (1 - share):.1f} % white: blank?")
    for f in failed:
        print("FAILED:", f)
    sys.exit(1 if failed else 0)


main()
