#!/usr/bin/env python3
"""The live dashboard in a real browser (issue 12 §2): Debian's chromium, headless, driven by chromedriver
through python3-selenium, against `georover mission rubble_room --serve 127.0.0.1:0 --real-time`.

Checks: the page loads with no request leaving the machine; state updates arrive at >= 5 per second; the map
draws (the #map element's pixels in a screenshot: occupied and free cells, not one colour); clicking E-STOP
puts the robot in HOLD within 200 ms of simulated time (the run's own record: the key's time and the first
Telemetry saying HOLD); the mission logs the operator's hold; AUTONOMY resumes. Then, on a non-loopback bind,
a command without the token is refused (403) and one with it is accepted.

usage: dashboard_test.py GEOROVER [SCREENSHOT.png]
"""
import json
import os
import re
import struct
import subprocess
import sys
import tempfile
import time
import urllib.error
import urllib.request
import zlib

from selenium import webdriver
from selenium.webdriver.chrome.options import Options
from selenium.webdriver.chrome.service import Service
from selenium.webdriver.common.action_chains import ActionChains
from selenium.webdriver.common.by import By

failures = []


def check(ok, what):
    print(("ok    " if ok else "FAIL  ") + what, flush=True)
    if not ok:
        failures.append(what)


def start(georover, args, tmp):
    err = open(os.path.join(tmp, "run.err"), "w+")
    p = subprocess.Popen([georover] + args, stdout=subprocess.PIPE, stderr=err, text=True)
    url = None
    for _ in range(200):
        err.seek(0)
        m = re.search(r"dashboard at (http://\S+)", err.read())
        if m:
            url = m.group(1)
            break
        if p.poll() is not None:
            break
        time.sleep(0.05)
    return p, url


def wait_until(fn, timeout_s):
    """True as soon as fn() is; False after timeout_s of wall clock."""
    t_end = time.time() + timeout_s
    while time.time() < t_end:
        if fn():
            return True
        time.sleep(0.05)
    return bool(fn())


def text_of(driver, element_id):
    return driver.find_element(By.ID, element_id).text


def chrome(opts):
    return webdriver.Chrome(service=Service("/usr/bin/chromedriver"), options=opts)


def get_json(url):
    with urllib.request.urlopen(url, timeout=5) as r:
        return json.loads(r.read())


def post(url, body, token=None):
    req = urllib.request.Request(url, data=json.dumps(body).encode(), method="POST",
                                 headers={"Content-Type": "application/json", **({"X-Georover-Token": token} if token else {})})
    try:
        with urllib.request.urlopen(req, timeout=5) as r:
            return r.status
    except urllib.error.HTTPError as e:
        return e.code


def png_pixels(data):
    """(width, height, rows of RGB(A) tuples) of an 8-bit non-interlaced PNG (what chromium writes)."""
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    pos, idat, w = 8, b"", 0
    while pos < len(data):
        n, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + n]
        if kind == b"IHDR":
            w, h, depth, colour, _, _, interlace = struct.unpack(">IIBBBBB", body)
            assert depth == 8 and interlace == 0 and colour in (2, 6), (depth, colour, interlace)
            bpp = 3 if colour == 2 else 4
        elif kind == b"IDAT":
            idat += body
        pos += 12 + n
    raw, stride, prev, rows, i = zlib.decompress(idat), w * bpp, bytearray(w * bpp), [], 0
    for _ in range(h):
        f, line = raw[i], bytearray(raw[i + 1:i + 1 + stride])
        i += 1 + stride
        for x in range(stride):
            a = line[x - bpp] if x >= bpp else 0
            b, c = prev[x], prev[x - bpp] if x >= bpp else 0
            if f == 1: line[x] = (line[x] + a) & 255
            elif f == 2: line[x] = (line[x] + b) & 255
            elif f == 3: line[x] = (line[x] + (a + b) // 2) & 255
            elif f == 4:
                pa, pb, pc = abs(b - c), abs(a - c), abs(a + b - 2 * c)
                line[x] = (line[x] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        rows.append([tuple(line[x:x + 3]) for x in range(0, stride, bpp)])
        prev = line
    return w, h, rows


def main():
    georover = sys.argv[1]
    shot_path = sys.argv[2] if len(sys.argv) > 2 else None
    tmp = tempfile.mkdtemp(prefix="georover_dashboard_")
    # The rubble room with the gas heaters' warm-up at 0 s: the rover drives after its 10 s first scan.
    shown = subprocess.run([georover, "scenario", "show", "rubble_room"], capture_output=True, text=True, check=True).stdout
    room = os.path.join(tmp, "room.toml")
    with open(room, "w") as f:
        f.write(shown + "\n[sensors.methane]\nwarmup_s = 0.0\n[sensors.co]\nwarmup_s = 0.0\n[sensors.h2s]\nwarmup_s = 0.0\n")
    run, url = start(georover, ["mission", room, "--serve", "127.0.0.1:0", "--real-time", "--duration", "45",
                                "--json", "--out", os.path.join(tmp, "out")], tmp)
    check(url is not None, "the run printed its dashboard URL: %s" % url)
    if url is None:
        run.kill()
        return
    base = url.split("#")[0].rstrip("/")
    opts = Options()
    for a in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage", "--window-size=1400,900",
              # Nothing may leave the machine: every host name but the dashboard's fails to resolve.
              "--host-resolver-rules=MAP * ~NOTFOUND, EXCLUDE 127.0.0.1"):
        opts.add_argument(a)
    opts.binary_location = "/usr/bin/chromium"
    driver = chrome(opts)
    try:
        driver.set_page_load_timeout(30)
        driver.get(url)
        wait_until(lambda: driver.execute_script("return window.georover && window.georover.maps > 0 && window.georover.updates > 0"), 20)
        n0, w0 = driver.execute_script("return window.georover.updates"), time.time()
        time.sleep(3.0)
        n1, w1 = driver.execute_script("return window.georover.updates"), time.time()
        rate = (n1 - n0) / (w1 - w0)
        check(rate >= 5.0, "state updates arrive at %.1f per second (>= 5)" % rate)
        check(driver.execute_script("return window.georover.errors") == 0, "no update failed to parse")
        # The mission under way: the robot in AUTO (the rover drives).
        wait_until(lambda: text_of(driver, "robot-mode") == "AUTO", 30)
        check(text_of(driver, "robot-mode") == "AUTO", "the mission drives the robot (AUTO) at %.0f s" %
              driver.execute_script("return window.georover.last.t_s"))
        time.sleep(3.0)
        shot = driver.find_element(By.ID, "map").screenshot_as_png
        if shot_path:
            driver.save_screenshot(shot_path)
        w, h, rows = png_pixels(shot)
        dark = sum(1 for r in rows for p in r if max(p) < 60)          # occupied cells (20, 20, 20)
        light = sum(1 for r in rows for p in r if min(p) > 240)        # free cells (250, 250, 250)
        layers = driver.execute_script("return document.querySelectorAll('.leaflet-control-layers-selector').length")
        check(layers >= 5, "the hazard layers are on the map's layer control (%d)" % layers)
        check(dark > 200 and light > 2000, "the map is drawn: %d dark (occupied) and %d light (free) pixels of %d" % (dark, light, w * h))
        driver.find_element(By.ID, "estop").click()
        t_click = time.time()
        held = wait_until(lambda: text_of(driver, "robot-mode") == "HOLD" and text_of(driver, "operator-mode") == "estop", 5)
        check(held, "after E-STOP the page shows the robot in HOLD and the operator's e-stop (%.2f s wall)" % (time.time() - t_click))
        s = get_json(base + "/api/state")
        k, seen = s["operator"]["estop_s"], s["operator"]["estop_hold_seen_s"]
        check(k is not None and seen is not None and 0 <= seen - k <= 0.2,
              "HOLD in a Telemetry %s ms of simulated time after the e-stop (<= 200)" % (None if k is None or seen is None else round(1e3 * (seen - k))))
        check(any("operator: emergency stop" in d["reason"] for d in s.get("decisions", [])), "the mission logged the operator's e-stop")
        driver.find_element(By.ID, "resume").click()
        wait_until(lambda: text_of(driver, "operator-mode") == "autonomy", 5)
        check(text_of(driver, "operator-mode") == "autonomy", "AUTONOMY gives the mission the robot back")
    finally:
        driver.quit()
        run.terminate()
        out, _ = run.communicate(timeout=60)
    try:
        j = json.loads(out)
        check(j["dashboard"]["commands"] >= 2 and j["dashboard"]["rejected"] == 0,
              "the run counted the page's commands (%d) and rejected none" % j["dashboard"]["commands"])
    except (ValueError, KeyError) as e:
        check(False, "the run's JSON has a dashboard block (%s)" % e)

    # replay --serve: the run just logged, with its time slider; pause, seek, and the page follows.
    log = os.path.join(tmp, "out", "log.sqlite")
    run, url = start(georover, ["replay", log, "--serve", "0", "--speed", "5", "--duration", "60", "--json"], tmp)
    check(url is not None, "replay printed its dashboard URL: %s" % url)
    if url:
        driver = chrome(opts)
        try:
            driver.get(url)
            wait_until(lambda: driver.execute_script("return window.georover && window.georover.last && window.georover.last.replay"), 20)
            slider = driver.find_element(By.ID, "replay-slider")
            check(slider.is_displayed() and not driver.find_element(By.ID, "estop").is_displayed(),
                  "a replay shows its time slider and no E-STOP")
            driver.find_element(By.ID, "play").click()  # pause
            wait_until(lambda: not (driver.execute_script("return window.georover.last.replay.playing")), 5)
            t1 = float(driver.execute_script("return window.georover.last.replay.t1_s"))
            target = round(t1 - 0.5, 1)  # the rover drove from ~16 s to the e-stop
            driver.execute_script("var s = document.getElementById('replay-slider'); s.value = arguments[0];"
                                  "s.dispatchEvent(new Event('change'));", target)
            wait_until(lambda: abs(driver.execute_script("return window.georover.last.t_s") - target) <= 0.2, 5)
            got = driver.execute_script("return window.georover.last.t_s")
            check(abs(got - target) <= 0.2, "the slider moved the replay to %.1f s of %.1f (shows %.1f)" % (target, t1, got))
            time.sleep(1.5)
            check(driver.execute_script("return window.georover.map && window.georover.map.track.length > 1"),
                  "the replay's map has the track up to that time")
        finally:
            driver.quit()
            run.terminate()
            out, _ = run.communicate(timeout=60)
        try:
            j = json.loads(out)
            check(j["seeks"] >= 1 and j["rejected"] == 0, "the replay took the seek (%d) and rejected nothing" % j["seeks"])
        except (ValueError, KeyError) as e:
            check(False, "replay's JSON (%s)" % e)

    # navigate: MANUAL and the virtual joystick drive the robot; released, it stops; AUTONOMY resumes the goal.
    run, url = start(georover, ["navigate", "flat_circle", "--goal", "3,1", "--goal-timeout", "120", "--serve", "0",
                                "--real-time", "--json", "--no-log"], tmp)
    check(url is not None, "navigate printed its dashboard URL: %s" % url)
    if url:
        driver = chrome(opts)
        try:
            driver.get(url)
            wait_until(lambda: driver.execute_script(
                    "return window.georover && window.georover.last && window.georover.last.robot && window.georover.last.robot.mode === 'AUTO'"), 30)
            check(driver.execute_script("return window.georover.last.state").startswith("GOAL 1/1"), "navigate shows its goal")
            driver.find_element(By.ID, "manual").click()
            wait_until(lambda: text_of(driver, "operator-mode") == "manual", 5)
            check(text_of(driver, "operator-mode") == "manual", "MANUAL: the operator has the robot")
            stick = driver.find_element(By.ID, "joystick")
            ActionChains(driver).move_to_element(stick).click_and_hold().move_by_offset(0, -45).perform()
            speeds = []
            t0 = time.time()
            while time.time() - t0 < 3.0:
                speeds.append(driver.execute_script("return window.georover.last.robot.speed_mps"))
                time.sleep(0.1)
            ActionChains(driver).release().perform()
            top = max(speeds)
            check(top > 0.1, "the joystick pushed forward drives the robot forward (%.2f m/s at most)" % top)
            time.sleep(1.5)
            still = abs(driver.execute_script("return window.georover.last.robot.speed_mps"))
            check(still < 0.03, "released, the joystick stops it (%.3f m/s 1.5 s later)" % still)
            driver.find_element(By.ID, "resume").click()
            wait_until(lambda: text_of(driver, "operator-mode") == "autonomy", 5)
            check(text_of(driver, "operator-mode") == "autonomy", "AUTONOMY: the navigation has it again")
        finally:
            driver.quit()
            run.terminate()
            out, _ = run.communicate(timeout=60)
        try:
            j = json.loads(out)
            check(j["dashboard"]["commands"] >= 4 and j["dashboard"]["rejected"] == 0,
                  "navigate counted the page's commands (%d, including the joystick's) and rejected none" % j["dashboard"]["commands"])
        except (ValueError, KeyError) as e:
            check(False, "navigate's JSON has a dashboard block (%s)" % e)

    # A non-loopback bind: commands need the token.
    run, url = start(georover, ["mission", room, "--serve", "0.0.0.0:0", "--duration", "30", "--no-log", "--real-time"], tmp)
    check(url is not None and "#token=" in url, "a non-loopback bind prints a token: %s" % url)
    if url:
        base, token = url.split("#")[0].rstrip("/"), url.split("#token=")[1]
        check(post(base + "/api/command", {"command": "estop"}) == 403, "a command without the token is refused (403)")
        check(post(base + "/api/command", {"command": "estop"}, "f" * 32) == 403, "a command with a wrong token is refused (403)")
        check(post(base + "/api/command", {"command": "estop"}, token) == 202, "a command with the token is accepted (202)")
        check(get_json(base + "/api/state").get("t_s") is not None, "reading the state needs no token")
    run.terminate()
    run.communicate(timeout=60)


if __name__ == "__main__":
    main()
    if failures:
        print("%d check(s) failed" % len(failures))
        sys.exit(1)
    print("all checks passed")
