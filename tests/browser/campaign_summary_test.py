#!/usr/bin/env python3
"""A campaign's summary.html in a real browser (issue 13 §1): Debian's chromium, headless, through chromedriver
and python3-selenium. Runs the tests' small campaign (tests/data/campaign_circle.toml: a 2 x 3 grid x 2 seeds of 4 s sim runs), opens the page from the
file system with the network unused, and checks that every chart was drawn (one success-rate chart and one per
numeric metric for each parameter, one per numeric metric of the runs), that the dygraphs canvases have pixels,
that the tables show the campaign's numbers, and that the page logged no error.

usage: campaign_summary_test.py GEOROVER
"""
import os
import subprocess
import sys
import tempfile
import time

from selenium import webdriver
from selenium.webdriver.chrome.options import Options
from selenium.webdriver.chrome.service import Service
from selenium.webdriver.common.by import By

SPEC_FILE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "data", "campaign_circle.toml")

failures = []


def check(ok, what):
    print(("ok    " if ok else "FAIL  ") + what, flush=True)
    if not ok:
        failures.append(what)


def main():
    georover = sys.argv[1]
    tmp = tempfile.mkdtemp(prefix="georover_summary_")
    with open(SPEC_FILE) as src, open(os.path.join(tmp, "spec.toml"), "w") as f:
        f.write(src.read())
    out = os.path.join(tmp, "out")
    r = subprocess.run([georover, "campaign", os.path.join(tmp, "spec.toml"), "--out", out, "--json"],
                       capture_output=True, text=True, timeout=120)
    check(r.returncode == 0, "the campaign ran (exit %d: %s)" % (r.returncode, r.stderr.strip()))
    page = os.path.join(out, "summary.html")
    check(os.path.exists(page), "summary.html written")
    o = Options()
    for a in ["--headless=new", "--no-sandbox", "--window-size=1200,1600", "--proxy-server=127.0.0.1:9"]:
        o.add_argument(a)  # a dead proxy: anything fetched from the network would fail and be logged
    o.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    d = webdriver.Chrome(service=Service("/usr/bin/chromedriver"), options=o)
    try:
        t0 = time.time()
        d.get("file://" + page)
        drawn = None
        while time.time() - t0 < 20:
            drawn = d.find_element(By.TAG_NAME, "body").get_attribute("data-charts")
            if drawn:
                break
            time.sleep(0.1)
        # Two parameters x (rate + distance_m + yaw) + the runs' two metrics.
        check(drawn == "8", "8 charts drawn (got %s) in %.1f s" % (drawn, time.time() - t0))
        canvases = d.execute_script(
            "return Array.from(document.querySelectorAll('.chart canvas')).filter(function (c) {"
            "  const x = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;"
            "  for (let i = 3; i < x.length; i += 4) if (x[i] > 0) return true; return false; }).length")
        check(canvases >= 8, "chart canvases with pixels: %d" % canvases)
        rate = d.find_element(By.ID, "rate").text
        check("of 12 runs" in rate and "Wilson" in rate, "the success rate line: " + rate)
        groups = d.find_elements(By.CSS_SELECTOR, "table.groups")
        check(len(groups) == 2, "one group table per parameter (%d)" % len(groups))
        rows = groups[0].find_elements(By.TAG_NAME, "tr") if groups else []
        check(len(rows) == 3, "friction's table: a header and its 2 values (%d rows)" % len(rows))
        errors = [e for e in d.get_log("browser") if e.get("level") == "SEVERE"]
        check(not errors, "no error in the page's console: %s" % errors)
    finally:
        d.quit()
    print("%d failure(s)" % len(failures))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
