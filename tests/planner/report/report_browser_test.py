#!/usr/bin/env python3
"""report.html as a technician opens it, in real headless Chromium (Selenium + chromedriver).

Plans a ball of radius 30 mm (an icosphere, written here; the plan tests use the same one),
then checks that the page loads with no console
error and no request leaving the job folder, that the 3D view draws (the canvas is not blank),
that the plots carry their axis titles and the heat maps their colour bars, that the casting
sheet's PDF is one A4 page, and that without Chromium the plan still succeeds and says why the
PDF is missing. Usage: report_browser_test.py FLEXMOLD
Exit 0 pass, 1 fail (each failure named on stderr).
"""
import json
import math
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from urllib.parse import unquote, urlparse

from selenium import webdriver
from selenium.webdriver.chrome.service import Service

failures = []


def check(condition, what):
    if not condition:
        failures.append(what)
        print("FAIL: " + what, file=sys.stderr)


# Closed sphere: an icosahedron subdivided `levels` times, projected to `radius` (mm).
def icosphere(radius, levels):
    t = (1 + 5 ** 0.5) / 2
    v = [(-1, t, 0), (1, t, 0), (-1, -t, 0), (1, -t, 0), (0, -1, t), (0, 1, t), (0, -1, -t), (0, 1, -t),
         (t, 0, -1), (t, 0, 1), (-t, 0, -1), (-t, 0, 1)]
    f = [(0, 11, 5), (0, 5, 1), (0, 1, 7), (0, 7, 10), (0, 10, 11), (1, 5, 9), (5, 11, 4), (11, 10, 2), (10, 7, 6),
         (7, 1, 8), (3, 9, 4), (3, 4, 2), (3, 2, 6), (3, 6, 8), (3, 8, 9), (4, 9, 5), (2, 4, 11), (6, 2, 10),
         (8, 6, 7), (9, 8, 1)]
    v = [tuple(c / math.sqrt(sum(x * x for x in p)) for c in p) for p in v]
    for _ in range(levels):
        mid = {}
        def m(a, b):
            key = (min(a, b), max(a, b))
            if key not in mid:
                p = [(v[a][k] + v[b][k]) / 2 for k in range(3)]
                n = math.sqrt(sum(x * x for x in p))
                v.append(tuple(x / n for x in p))
                mid[key] = len(v) - 1
            return mid[key]
        nf = []
        for a, b, c in f:
            ab, bc, ca = m(a, b), m(b, c), m(c, a)
            nf += [(a, ab, ca), (b, bc, ab), (c, ca, bc), (ab, bc, ca)]
        f = nf
    return [tuple(radius * x for x in p) for p in v], f


def write_ball(path):
    vertices, faces = icosphere(30.0, 2)
    with open(path, "w") as out:
        for p in vertices:
            out.write("v %.6f %.6f %.6f\n" % p)
        for a, b, c in faces:
            out.write("f %d %d %d\n" % (a + 1, b + 1, c + 1))


def plan(flexmold, mesh, job, env=None):
    args = [flexmold, "plan", mesh, "--units", "mm", "--voxel-mm", "1.0", "-o", job]
    run = subprocess.run(args, capture_output=True, text=True, timeout=900, env=env)
    if run.returncode != 0:
        sys.exit("flexmold plan failed (exit %d):\n%s\n%s" % (run.returncode, run.stdout, run.stderr))
    return run


def browser():
    options = webdriver.ChromeOptions()
    for a in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
              "--use-angle=swiftshader", "--enable-unsafe-swiftshader", "--window-size=1300,1000"):
        options.add_argument(a)
    options.set_capability("goog:loggingPrefs", {"browser": "ALL", "performance": "ALL"})
    return webdriver.Chrome(service=Service(shutil.which("chromedriver") or "/usr/bin/chromedriver"),
                            options=options)


def wait_for(driver, script, bound_s=60):
    deadline = time.monotonic() + bound_s
    while time.monotonic() < deadline:
        value = driver.execute_script(script)
        if value:
            return value
        time.sleep(0.2)
    return None


def requested_urls(driver):
    urls = []
    for entry in driver.get_log("performance"):
        message = json.loads(entry["message"])["message"]
        if message.get("method") == "Network.requestWillBeSent":
            urls.append(message["params"]["request"]["url"])
    return urls


# Non-background pixels of the 3D view's canvas, read back through a 2D canvas.
COUNT_DRAWN = """
const c = document.querySelector('#viewer canvas');
if (!c) return -1;
const copy = document.createElement('canvas');
copy.width = c.width; copy.height = c.height;
const g = copy.getContext('2d');
g.drawImage(c, 0, 0);
const d = g.getImageData(0, 0, c.width, c.height).data;
let drawn = 0;
for (let i = 0; i < d.length; i += 4)
  if (Math.abs(d[i] - 244) + Math.abs(d[i + 1] - 244) + Math.abs(d[i + 2] - 244) > 24) drawn++;
return drawn / (c.width * c.height);
"""


def check_page(job):
    driver = browser()
    try:
        driver.get("file://" + os.path.join(job, "report.html"))
        state = wait_for(driver, "const v = document.getElementById('viewer');"
                                 "return v && v.dataset.state ? v.dataset.state : null;")
        check(state == "drawn", "the 3D view drew (state %r)" % state)
        drawn = driver.execute_script(COUNT_DRAWN)
        check(drawn is not None and drawn > 0.02, "the 3D canvas is not blank (%.3f of it drawn)" % (drawn or 0))
        boxes = driver.execute_script("return document.querySelectorAll('#viewer-controls input').length")
        check(boxes >= 5, "layer toggles for artefact, mold, support, cuts, openings (%d)" % boxes)
        # Hiding every layer leaves the canvas blank: the toggles really switch layers.
        driver.execute_script("document.querySelectorAll('#viewer-controls input').forEach(b => b.click())")
        blank = driver.execute_script(COUNT_DRAWN)
        check(blank is not None and blank < 0.001, "all layers off leaves the canvas empty (%.4f)" % (blank or 1))
        errors = [e for e in driver.get_log("browser") if e["level"] == "SEVERE"]
        check(not errors, "no console errors: %s" % errors)
        root = os.path.realpath(job)
        for url in requested_urls(driver):
            parsed = urlparse(url)
            inside = parsed.scheme == "file" and os.path.realpath(unquote(parsed.path)).startswith(root + os.sep)
            check(inside or parsed.scheme in ("data", "blob", "about"), "request stays in the job folder: " + url)
        texts = driver.execute_script("return Array.from(document.querySelectorAll('svg text')).map(t => t.textContent)")
        for wanted in ("total cut length (mm), falling as cuts are removed", "maximum principal stretch (1 = none)",
                       "limit 1.50 (--max-stretch)", "maximum principal stretch (1 = unstretched)", "over the limit"):
            check(wanted in texts, "the plots carry %r" % wanted)
        check(any(t.startswith("this layout: ") for t in texts), "the history marks this layout")
        heat_maps = driver.execute_script("return document.querySelectorAll('svg.heat-map').length")
        bars = driver.execute_script("return document.querySelectorAll('svg.heat-map g.colour-bar').length")
        check(heat_maps >= 2 and bars == heat_maps, "every heat map has its colour bar (%d maps, %d bars)" %
              (heat_maps, bars))
        frames = driver.execute_script("return document.querySelectorAll('svg.extraction image').length")
        check(frames >= 6, "the extraction sequence has six or more frames (%d)" % frames)
        views = driver.execute_script("return document.querySelectorAll('svg.cut-view').length")
        numbered = driver.execute_script("return document.querySelectorAll('svg.cut-view .cut-number').length")
        check(views == 5 and numbered > 0, "five cut views with numbered cuts (%d views, %d numbers)" % (views, numbered))
        rows = driver.execute_script("return document.querySelectorAll('table.cuts tr').length")
        cuts = driver.execute_script("return window.FLEXCAST_SCENE.cuts.length")
        check(rows == cuts + 2, "the table of cuts has one row per cut (%d rows, %d cuts)" % (rows, cuts))
        mold = json.load(open(os.path.join(job, "flexmold.json")))
        per_cut = [c.get("pegs") for c in mold.get("cuts", [])]
        check(None not in per_cut and sum(per_cut) == mold["pegs"],
              "flexmold.json gives the pegs of every cut, adding up to its total (%s, %s)" % (per_cut, mold["pegs"]))
        broken = driver.execute_script("return Array.from(document.images).filter(i => !i.complete || "
                                       "i.naturalWidth === 0).map(i => i.src)")
        check(not broken, "every picture loads: %s" % broken)
    finally:
        driver.quit()


def pdf_pages(path):
    data = open(path, "rb").read()
    pages = len(re.findall(rb"/Type\s*/Page(?![a-zA-Z])", data))
    boxes = re.findall(rb"/MediaBox\s*\[\s*0\s+0\s+([0-9.]+)\s+([0-9.]+)\s*\]", data)
    return pages, [(float(w), float(h)) for w, h in boxes]


def main():
    flexmold = sys.argv[1]
    for tool in ("chromium", "chromedriver"):
        if not shutil.which(tool) and not os.path.exists("/usr/bin/" + tool):
            sys.exit("%s is missing: install the Debian packages chromium chromium-driver python3-selenium "
                     "(tools/debian-packages.txt)" % tool)
    scratch = tempfile.mkdtemp(prefix="flexcast-report-browser-")
    try:
        job = os.path.join(scratch, "job")
        mesh = os.path.join(scratch, "ball.obj")
        write_ball(mesh)
        plan(flexmold, mesh, job)
        for name in ("viewer/three.min.js", "viewer/OrbitControls.js", "viewer/three-LICENSE.txt",
                     "viewer/scene.js", "viewer/viewer.js", "casting_sheet.html", "cut_layout_history.svg"):
            check(os.path.exists(os.path.join(job, name)), "the job folder holds " + name)
        check_page(job)
        pdf = os.path.join(job, "casting_sheet.pdf")
        check(os.path.exists(pdf), "casting_sheet.pdf was printed")
        if os.path.exists(pdf):
            pages, boxes = pdf_pages(pdf)
            check(pages == 1, "the casting sheet is one page (%d)" % pages)
            check(all(abs(w - 595.3) < 2 and abs(h - 841.9) < 2 for w, h in boxes) and boxes,
                  "the page is A4 (%s)" % boxes)
        # Without Chromium: the plan still succeeds, the page says why there is no PDF, no stale one is left.
        env = dict(os.environ, FLEXCAST_CHROMIUM="none")
        run = plan(flexmold, mesh, job, env)
        check("no Chromium found" in run.stderr, "plan says the PDF was not made: " + run.stderr[-300:])
        check(not os.path.exists(pdf), "no stale casting_sheet.pdf is left")
        check("no Chromium found" in open(os.path.join(job, "report.html")).read(), "the report says why")
    finally:
        shutil.rmtree(scratch, ignore_errors=True)
    if failures:
        sys.exit("%d check(s) failed" % len(failures))
    print("report in Chromium: all checks passed")


if __name__ == "__main__":
    main()
