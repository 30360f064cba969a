#!/usr/bin/python3
"""A live run taught through the page: headless Chromium (Selenium) with a scripted person at the space bar.

The first run (3000 iterations at 3x): the person takes the seat with their first key press, then
watches window.dacpaint.state(): once the pen has been outside the shape for a reaction time they
hold the space bar (a few grasps with the mouse button on the table instead), and let go once it has
been back inside for a shorter one; midway the page is reloaded (a reconnection). Checked: the page's
layout at 1280x800, the run ends and writes its files, the US recorded in the trace is the grasps the
page's log names (value and first iteration) but for the dead-man's releases, the run learns.
The second run (1x, ended by SIGTERM: exit 143, no file): the seat's button; a phone-sized window
grasped by touch; a second tab of the same browser (told the run is open elsewhere, the first keeps
its stream); a cross-origin page (another port of 127.0.0.1) trying to take the seat, open the
stream and grasp; the network cut off (DevTools offline) while the person holds: the run's US is 0
within 250 ms, the page warns, and the stream resumes. Last, `--bind 0.0.0.0` without --allow-remote
is refused. Every process started here (paint_sim,
chromedriver, Chromium, the cross-origin page's server) is stopped by pid or shut down.
"""
import argparse
import csv
import http.server
import os
import select
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import math
import time

from selenium import webdriver
from selenium.webdriver.chrome.service import Service
from selenium.webdriver.common.action_chains import ActionChains
from selenium.webdriver.common.actions.action_builder import ActionBuilder
from selenium.webdriver.common.by import By
from selenium.webdriver.common.keys import Keys

REACT_ON = 15   # iterations (0.3 s at 50 Hz) outside before the person grasps
REACT_OFF = 5   # iterations (0.1 s) back inside before they let go
MOUSE_EVERY = 2  # every second grasp is made with the mouse button on the table

checks = []

# Counts requestAnimationFrame callbacks and received rows over one second (wall), in the page.
FPS_JS = """
const done = arguments[arguments.length - 1];
const k0 = window.dacpaint.state().k, t0 = performance.now();
let frames = 0;
function f() {
  frames++;
  const t = performance.now() - t0;
  if (t < 1000) requestAnimationFrame(f);
  else done({fps: 1000 * frames / t, rows_per_s: 1000 * (window.dacpaint.state().k - k0) / t});
}
requestAnimationFrame(f);
"""


def check(name, ok, detail=""):
    checks.append((name, bool(ok)))
    print("%s %s%s" % ("PASS" if ok else "FAIL", name, (": " + detail) if detail else ""), flush=True)


def descendants(pid):
    """Pids of every process below pid (from /proc), the deepest last."""
    children = {}
    for d in os.listdir("/proc"):
        if not d.isdigit():
            continue
        try:
            with open("/proc/%s/stat" % d) as f:
                ppid = int(f.read().rsplit(")", 1)[1].split()[1])
        except (OSError, IndexError, ValueError):
            continue
        children.setdefault(ppid, []).append(int(d))
    out, todo = [], [pid]
    while todo:
        p = todo.pop()
        for c in children.get(p, []):
            out.append(c)
            todo.append(c)
    return out


def stop(pids):
    for p in pids:
        try:
            os.kill(p, signal.SIGKILL)
        except ProcessLookupError:
            pass


def read_url(proc, timeout):
    end = time.time() + timeout
    line = b""
    while time.time() < end and not line.endswith(b"\n"):
        r, _, _ = select.select([proc.stdout], [], [], 0.2)
        if r:
            c = os.read(proc.stdout.fileno(), 1)  # unbuffered: select sees what is left
            if not c:
                break
            line += c
    text = line.decode()
    if not text.startswith("paint_sim: open http://127.0.0.1:"):
        raise RuntimeError("paint_sim printed %r" % text)
    return text.split("open ", 1)[1].strip()


# The cross-origin page: on another port of 127.0.0.1 (the same site for SameSite, so the teacher's cookie goes
# along), it tries to take the seat, to open the stream and to grasp, and records what it could see.
EVIL_PAGE = """<!DOCTYPE html><meta charset="utf-8"><title>evil</title><script>
const t = %r;
window.result = {seats: 0, seat_answers: [], opens: 0, tries: 0, grasps: 0};
function seat() {  // as the attack of issue 21: every 300 ms, once readable (cors), once not (no-cors)
  window.result.seats++;
  fetch(t + 'seat?tab=evil', {method: 'POST', body: '', credentials: 'include'})
    .then(r => window.result.seat_answers.push(r.status)).catch(() => window.result.seat_answers.push('blocked'));
  fetch(t + 'seat?tab=evil', {method: 'POST', body: '', mode: 'no-cors', credentials: 'include'});
}
function events() {  // the teacher's cookie goes along (same site): a stream would replace theirs
  window.result.tries++;
  const es = new EventSource(t + 'events?tab=evil', {withCredentials: true});
  es.onopen = () => { window.result.opens++; };
  es.onerror = () => { es.close(); setTimeout(events, 300); };
}
seat(); setInterval(seat, 300); events();
setInterval(() => { window.result.grasps++;
  fetch(t + 'grasp?tab=evil', {method: 'POST', body: '1', mode: 'no-cors', credentials: 'include'}); }, 50);
</script>"""


def evil_server(target):
    page = (EVIL_PAGE % target).encode()

    class H(http.server.BaseHTTPRequestHandler):
        def do_GET(self):
            self.send_response(200)
            self.send_header("Content-Type", "text/html; charset=utf-8")
            self.send_header("Content-Length", str(len(page)))
            self.end_headers()
            self.wfile.write(page)

        def log_message(self, *args):
            pass

    srv = http.server.ThreadingHTTPServer(("127.0.0.1", 0), H)
    th = threading.Thread(target=srv.serve_forever, daemon=True)
    th.start()
    return srv, th


def network(driver, offline):
    driver.execute_cdp_cmd("Network.emulateNetworkConditions",
                           {"offline": offline, "latency": 0, "downloadThroughput": -1, "uploadThroughput": -1})


def touch(driver, element, kind):
    """A finger on the element's centre (kind: touchStart) or lifted (touchEnd), through DevTools."""
    r = driver.execute_script("const b = arguments[0].getBoundingClientRect(); return [b.x + b.width / 2, b.y + b.height / 2];",
                              element)
    pts = [{"x": r[0], "y": r[1], "id": 1}] if kind == "touchStart" else []
    driver.execute_cdp_cmd("Input.dispatchTouchEvent", {"type": kind, "touchPoints": pts})


def layout(driver):
    """What a person would see wrong with the layout: a sideways scrollbar, the help or the grasp button cut off."""
    return driver.execute_script("""
      const d = document.documentElement, vw = window.innerWidth, vh = window.innerHeight;
      const box = (id) => { const e = document.querySelector(id); const b = e.getBoundingClientRect();
                            return {l: b.left, r: b.right, t: b.top, b: b.bottom, w: b.width}; };
      const aside = document.querySelector('aside');
      return {sideways: d.scrollWidth > d.clientWidth + 1, vw: vw, vh: vh, help: box('.help'), hold: box('#hold'),
              status: box('#conn'), aside_sideways: aside.offsetHeight - aside.clientHeight > 0,
              help_clipped: (() => { const h = document.querySelector('.help').getBoundingClientRect();
                                      const a = aside.getBoundingClientRect();
                                      return h.bottom > vh + 1 || h.right > vw + 1 || h.height < 20; })()};""")


def wait_for(pred, timeout):
    end = time.time() + timeout
    while time.time() < end:
        try:
            if pred():
                return True
        except Exception:  # the page is between two loads
            pass
        time.sleep(0.03)
    return False


def evil_start(target, evils):
    srv, th = evil_server(target)
    evils.append((srv, th))
    return "http://127.0.0.1:%d/" % srv.server_address[1]


def features(driver, binary, tmp, procs, evils):
    """A run at 1x stopped by SIGTERM: the seat's button, a phone and a finger, two tabs, a cross-origin page, offline."""
    out = os.path.join(tmp, "out2")
    srv = subprocess.Popen([binary, "--serve", "0", "--speed", "1", "--iterations", "100000", "--seed", "2", "--quiet",
                            "--no-render", "--out", out],
                           stdout=subprocess.PIPE, stderr=open(os.path.join(tmp, "server2.err"), "w"))
    procs.append(srv)
    url = read_url(srv, 20)
    driver.get(url)
    first = driver.current_window_handle
    state = lambda: driver.execute_script("return window.dacpaint && window.dacpaint.state()")
    check("a new page waits for the person (no seat)", wait_for(lambda: state()["seat"] == "none", 15), "%r" % (state(),))
    # A page of another origin on this machine (the same site for SameSite) attacks from a tab of its own while
    # the seat is free and after: the seat every 300 ms, the stream, grasps of 1 every 50 ms.
    evil_url = evil_start(url, evils)
    driver.switch_to.new_window("tab")
    driver.get(evil_url)
    evil_tab = driver.current_window_handle
    wait_for(lambda: driver.execute_script("return window.result.seats >= 3 && window.result.tries >= 2"), 10)
    driver.switch_to.window(first)
    driver.find_element(By.ID, "take").click()
    check("the button takes the seat (a cross-origin page asked for it first)",
          wait_for(lambda: state()["live"] and state()["k"] >= 0, 15), "%r" % (state(),))
    k_evil = state()["k"]

    # A phone: the table above, the rest below, nothing sideways; a finger on "hold to grasp".
    driver.set_window_size(390, 844)
    driver.execute_cdp_cmd("Emulation.setTouchEmulationEnabled", {"enabled": True, "maxTouchPoints": 1})
    time.sleep(0.5)
    L = layout(driver)
    check("phone size: no sideways scrollbar, the help and the grasp button on screen", not L["sideways"]
          and not L["help_clipped"] and L["hold"]["w"] > 0 and L["hold"]["r"] <= L["vw"] + 1, "%r" % L)
    hold = driver.find_element(By.ID, "hold")
    driver.execute_script("arguments[0].scrollIntoView({block: 'center'})", hold)
    touch(driver, hold, "touchStart")
    felt = wait_for(lambda: state()["want"] > 0 and state()["us"] > 0, 5)
    touch(driver, hold, "touchEnd")
    released = wait_for(lambda: state()["want"] == 0 and state()["us"] == 0, 5)
    check("a finger on the grasp button grasps (the robot feels it), lifting it lets go", felt and released,
          "%r" % (state(),))
    driver.execute_cdp_cmd("Emulation.setTouchEmulationEnabled", {"enabled": False})
    driver.set_window_size(1280, 800)
    driver.execute_script("window.scrollTo(0, 0)")

    # A second tab of the same browser: told at once that the run is open elsewhere; it does not fight.
    rows_before = state()["rows"]
    driver.switch_to.new_window("tab")
    driver.get(url)
    told = wait_for(lambda: state()["seat"] == "tab", 10)
    text = driver.find_element(By.ID, "seat-text").text
    ActionChains(driver).key_down(Keys.SPACE).key_up(Keys.SPACE).perform()  # the person insists
    time.sleep(1.0)
    st2 = state()
    driver.close()
    driver.switch_to.window(first)
    time.sleep(0.5)
    st1 = state()
    check("a second tab is told the run is open in another tab, and stays out", told and "another tab" in text
          and st2["seat"] == "tab" and not st2["live"], "second tab %r: %r" % (st2, text))
    check("the first tab keeps its stream", st1["live"] and st1["seat"] == "yours" and st1["rows"] > rows_before
          and driver.execute_script("return window.dacpaint.rowsContiguous()"), "first tab %r" % (st1,))

    # The cross-origin page, after all this: nothing of it reached the run.
    driver.switch_to.window(evil_tab)
    r = driver.execute_script("return window.result")
    driver.close()
    driver.switch_to.window(first)
    time.sleep(0.3)
    st1 = state()
    us_since = driver.execute_script("return window.dacpaint.us(arguments[0])", k_evil)
    check("a cross-origin page can take no seat, open no stream, make no grasp",
          r["opens"] == 0 and r["tries"] >= 2 and r["grasps"] > 10 and r["seats"] >= 3
          and all(x in (403, "blocked") for x in r["seat_answers"]) and not any(u > 0.95 for u in us_since),
          "%d seat requests (answers seen %s), %d stream attempts, %d opened, %d grasps; the run's US over the %d "
          "iterations since: max %s" % (r["seats"], sorted(set(map(str, r["seat_answers"]))), r["tries"], r["opens"],
                                        r["grasps"], len(us_since), max(us_since) if us_since else "-"))
    check("the teacher keeps the seat and the stream through it", st1["live"] and st1["seat"] == "yours"
          and driver.execute_script("return window.dacpaint.rowsContiguous()"), "%r" % (st1,))

    # The network goes (DevTools offline) while the person holds: the run must let go within 250 ms.
    # Tried up to three times: the episode counts only if the robot felt the grasp when the network went.
    driver.execute_cdp_cmd("Network.enable", {})
    for attempt in range(1, 4):
        ActionChains(driver).key_down(Keys.SPACE).perform()
        held = wait_for(lambda: state()["us"] > 0, 5)
        time.sleep(0.3)
        driver.execute_script("window.dacpaint.clearOffline()")
        network(driver, True)
        t_cut = time.time()
        wait_for(lambda: state()["offline_k"] is not None, 3)
        k_cut = state()["offline_k"]  # the last row the page had when the browser went offline
        warned = ""
        while time.time() < t_cut + 3 and not warned:
            warned = state()["warning"]
            time.sleep(0.02)
        warn_s = time.time() - t_cut
        time.sleep(max(0.0, t_cut + 1.0 - time.time()))
        network(driver, False)
        back = wait_for(lambda: state()["live"] and state()["k"] > k_cut + 80, 15)
        ActionChains(driver).key_up(Keys.SPACE).perform()
        us = driver.execute_script("return window.dacpaint.us(arguments[0])", k_cut) if k_cut is not None else []
        if us and us[0] > 0:
            break
        time.sleep(0.5)
    i0 = next((i for i, u in enumerate(us) if u == 0), None)
    release_ms = i0 * 20.0 if i0 is not None else -1
    check("offline while grasping: the run's US is 0 within 250 ms", held and back and i0 is not None and us[0] > 0
          and 0 < release_ms <= 250,
          "attempt %d: held (US %.2f) at k=%s, the last row the page had when it went offline; 0 from k=%s: %.0f ms "
          "at 1x (the page's rows lag the server's by a few ms)" % (attempt, us[0] if us else -1, k_cut,
                                                                       (k_cut + i0) if i0 is not None else None,
                                                                       release_ms))
    check("offline while grasping: the page warns that the robot does not feel the grasp",
          "does not feel your grasp" in warned, "%r after %.2f s" % (warned, warn_s))
    check("back online, the stream resumed from the last row: every row once",
          driver.execute_script("return window.dacpaint.rowsContiguous()"), "%d rows" % state()["rows"])

    # SIGTERM: the run stops, 128 + 15, and writes nothing.
    srv.send_signal(signal.SIGTERM)
    rc = srv.wait(timeout=20)
    procs.remove(srv)
    written = [n for n in ("summary.csv", "trace_adaptive_0.csv", "config.yaml") if os.path.exists(os.path.join(out, n))]
    check("SIGTERM: exit 143, no file written", rc == 143 and not written, "exit %s, files %s" % (rc, written))


PUSH_TOL_DEG = 3.0  # decoded against sent: the skin decodes within 0.75 deg at the default noise (docs/skin.md)


def angle_diff_deg(a, b):
    return (a - b + 180.0) % 360.0 - 180.0


def push_phase(driver, binary, tmp, procs):
    """Issue #23 on the page: a pushing teacher's run (teacher.push, reactive.response: correct). The person
    pushes with the arrow keys while holding space, then by dragging from the pen with the mouse; the direction
    the robot decoded through its forearm skin comes back on the stream (the page draws it as an arrow)."""
    cfg = os.path.join(tmp, "push.yaml")
    with open(cfg, "w") as f:
        f.write("teacher:\n  push: true\nreactive:\n  response: correct\n")
    out = os.path.join(tmp, "out3")
    srv = subprocess.Popen([binary, "--serve", "0", "--config", cfg, "--speed", "1", "--iterations", "100000",
                            "--seed", "3", "--quiet", "--no-render", "--out", out],
                           stdout=subprocess.PIPE, stderr=open(os.path.join(tmp, "server3.err"), "w"))
    procs.append(srv)
    driver.get(read_url(srv, 20))
    state = lambda: driver.execute_script("return window.dacpaint && window.dacpaint.state()")
    driver.find_element(By.ID, "take").click()
    check("push run: the button takes the seat", wait_for(lambda: state()["live"] and state()["k"] >= 0, 15),
          "%r" % (state(),))

    def decoded(want_deg, seconds=0.6):
        """The decoded directions of the rows of `seconds` once the robot feels the push: (rows, worst error)."""
        wait_for(lambda: state()["us"] > 0 and state()["dir"] is not None, 5)
        k0 = state()["k"]
        time.sleep(seconds)
        rows = driver.execute_script(
            "return window.dacpaint.rows(arguments[0]).map((r) => [r.us, r.dir])", k0)
        errs = [abs(angle_diff_deg(d * 180.0 / math.pi, want_deg)) if d is not None else 180.0
                for (us, d) in rows if us > 0]
        return len(errs), (max(errs) if errs else 180.0)

    # Space held, then the up arrow (+x, away from the robot), then up and left together (+x +y: 45 degrees).
    ActionChains(driver).key_down(Keys.SPACE).perform()
    ActionChains(driver).key_down(Keys.ARROW_UP).perform()
    n_up, err_up = decoded(0.0)
    page_up = state()["push"]
    ActionChains(driver).key_down(Keys.ARROW_LEFT).perform()
    time.sleep(0.15)  # the next beat carries the new direction
    n_ul, err_ul = decoded(45.0)
    page_ul = state()["push"]
    ActionChains(driver).key_up(Keys.ARROW_LEFT).key_up(Keys.ARROW_UP).key_up(Keys.SPACE).perform()
    let_go = wait_for(lambda: state()["us"] == 0 and state()["dir"] is None, 5)
    check("arrows while holding space push: the robot decodes the direction sent", page_up == 0 and page_ul == 45
          and n_up >= 10 and n_ul >= 10 and err_up <= PUSH_TOL_DEG and err_ul <= PUSH_TOL_DEG and let_go,
          "up: page %s deg, %d rows felt, worst %.2f deg off; up+left: page %s deg, %d rows, worst %.2f deg off "
          "(tolerance %.1f); let go, no direction after: %s" % (page_up, n_up, err_up, page_ul, n_ul, err_ul,
                                                               PUSH_TOL_DEG, let_go))

    # A drag on the table: pressed at the pen, moved 6 cm sideways towards the middle of the table (-y: -90
    # degrees, or +y); the pen moves on while the page sends the press, so the page's angle is checked loosely
    # (a centimetre of motion is 10 degrees at 6 cm) and the decoded one against the page's, tightly.
    time.sleep(0.5)
    st = state()
    side = -1.0 if st["y"] > 0 else 1.0
    want_drag = -90.0 if side < 0 else 90.0
    at = driver.execute_script("return window.dacpaint.clientAt(arguments[0], arguments[1])", st["x"], st["y"])
    to = driver.execute_script("return window.dacpaint.clientAt(arguments[0], arguments[1])", st["x"],
                               st["y"] + side * 0.06)
    ab = ActionBuilder(driver)
    ab.pointer_action.move_to_location(int(at[0]), int(at[1]))
    ab.pointer_action.pointer_down()
    ab.pointer_action.move_to_location(int(to[0]), int(to[1]))
    ab.perform()
    page_drag = drag = None
    if wait_for(lambda: state()["push"] is not None, 3):
        page_drag, drag = state()["push"], state()["drag"]
    # The pointer's table point as the page read it: where the test put it (the page's mapping, within 2 mm).
    off_mm = 1e3 * math.hypot(drag["at"][0] - st["x"], drag["at"][1] - (st["y"] + side * 0.06)) if drag else -1.0
    pen_deg = math.degrees(math.atan2(drag["at"][1] - drag["pen"][1], drag["at"][0] - drag["pen"][0])) if drag else 0
    n_dr, err_dr = decoded(page_drag if page_drag is not None else want_drag)
    ab = ActionBuilder(driver)
    ab.pointer_action.pointer_up()
    ab.perform()
    let_go = wait_for(lambda: state()["us"] == 0 and state()["dir"] is None, 5)
    check("a drag from the pen pushes that way: the robot decodes it", page_drag is not None and 0 <= off_mm <= 2.0
          and abs(angle_diff_deg(page_drag, pen_deg)) <= 0.1 and abs(angle_diff_deg(page_drag, want_drag)) <= 45.0
          and n_dr >= 10 and err_dr <= PUSH_TOL_DEG and let_go,
          "page push %.1f deg, from the pen as the page had it to the pointer (%.1f deg; the pointer put 6 cm at "
          "%.0f deg from the pen as the test read it, read by the page %.2f mm from there), %d rows felt, worst "
          "%.2f deg off the page's; let go: %s" % (page_drag if page_drag is not None else float("nan"), pen_deg,
                                                  want_drag, off_mm, n_dr, err_dr, let_go))
    srv.send_signal(signal.SIGTERM)
    srv.wait(timeout=20)
    procs.remove(srv)


def bind_refused(binary, tmp):
    """paint_sim --serve --bind 0.0.0.0 without --allow-remote: refused before it listens (exit 1, the reason)."""
    p = subprocess.run([binary, "--serve", "0", "--bind", "0.0.0.0", "--quiet", "--out", os.path.join(tmp, "remote")],
                       stdout=subprocess.PIPE, stderr=subprocess.PIPE, timeout=20)
    return p.returncode, p.stdout.decode(), p.stderr.decode()


def read_trace(path):
    with open(path) as f:
        return [{"k": int(r["k"]), "us": float(r["us"]), "inside": int(r["inside"])} for r in csv.DictReader(f)]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", required=True)
    ap.add_argument("--shot", help="where the screenshot for docs/live.md goes")
    ap.add_argument("--speed", default="3")
    ap.add_argument("--iterations", default="3600")
    ap.add_argument("--seed", default="1")
    a = ap.parse_args()

    tmp = tempfile.mkdtemp(prefix="dp_live_")
    keep = os.environ.get("DP_LIVE_KEEP")
    out = os.path.join(tmp, "out")
    server = driver = None
    evils, procs = [], []  # the cross-origin pages' servers, the second run's paint_sim
    browser_pids = []
    t_start = time.time()
    it_ms = 20.0 / float(a.speed)  # wall ms per iteration
    try:
        o = webdriver.ChromeOptions()
        for arg in ("--headless=new", "--no-sandbox", "--disable-gpu", "--window-size=1280,800",
                    "--user-data-dir=" + os.path.join(tmp, "chrome")):
            o.add_argument(arg)
        o.binary_location = "/usr/bin/chromium"
        service = Service("/usr/bin/chromedriver", log_path=os.path.join(tmp, "chromedriver.log"))
        driver = webdriver.Chrome(service=service, options=o)
        browser_pids = [service.process.pid] + descendants(service.process.pid)
        driver.set_script_timeout(10)
        driver.set_page_load_timeout(20)
        driver.set_window_size(1280, 800)
        driver.get("about:blank")
        print("browser up in %.1f s" % (time.time() - t_start), flush=True)
        # The browser first: the run starts as soon as the server listens.
        server = subprocess.Popen([a.bin, "--serve", "0", "--speed", a.speed, "--iterations", a.iterations,
                                   "--seed", a.seed, "--quiet", "--out", out],
                                  stdout=subprocess.PIPE, stderr=open(os.path.join(tmp, "server.err"), "w"))
        url = read_url(server, 20)
        print("server at", url, flush=True)

        driver.get(url)
        n_iter = int(a.iterations)
        state = lambda: driver.execute_script("return window.dacpaint && window.dacpaint.state()")

        # The seat is the person's act: the page waits for it; the first key press takes it (no grasp).
        # Before the scene has loaded the seat reads "none" too; the page then asks to resume (a reload of the
        # teacher's own tab), which a free seat answers without taking it: wait for that answer, once loaded.
        end = time.time() + 10
        st0 = state()
        while time.time() < end and not (st0 and st0.get("iterations") is not None and st0.get("seat") == "none"):
            time.sleep(0.05)
            st0 = state()
        check("the page waits for the person's act (no seat on loading it)", st0 and st0["seat"] == "none",
              "state %r" % (st0,))
        L = layout(driver)
        check("1280x800: no sideways scrollbar, the help not cut off", not L["sideways"] and not L["aside_sideways"]
              and not L["help_clipped"], "%r" % L)
        ActionChains(driver).key_down(Keys.SPACE).key_up(Keys.SPACE).perform()
        end = time.time() + 10
        while time.time() < end and not (state() or {}).get("live"):
            time.sleep(0.05)
        check("the first key press takes the seat", (state() or {}).get("live"), "state %r" % (state(),))
        # The phases below are placed in what is left of the run once the person sits (a loaded machine is slow
        # to start the browser: the run has begun without them).
        k_start = max(0, (state() or {}).get("k", 0))
        at = lambda frac: k_start + int(frac * (n_iter - k_start))

        log = []                # the page's grasp log, over both page loads
        presses = []            # (k seen outside first, k the person pressed at, 'key' | 'mouse')
        out_since = in_since = None
        held = None             # 'key' | 'mouse' while grasping
        reloaded = shot = False
        k_after_reload = None
        fps = None
        deadline = time.time() + 60 + 3 * n_iter * 0.02 / float(a.speed)
        st = None
        while time.time() < deadline:
            st = state()
            if not st or st["k"] < 0:
                time.sleep(0.01)
                continue
            if st["done"]:
                break
            k = st["k"]
            if reloaded and k_after_reload is None:
                k_after_reload = k
            if st["inside"]:
                out_since, in_since = None, (in_since if in_since is not None else k)
            else:
                in_since, out_since = None, (out_since if out_since is not None else k)
            # No new grasp in the run's last 100 iterations: its acknowledgement could come after the end (then
            # the pairing of presses with acknowledgements below would miss one; seen once in 40 runs).
            if held is None and out_since is not None and k - out_since >= REACT_ON and k < n_iter - 100:
                held = "mouse" if len(presses) % MOUSE_EVERY == MOUSE_EVERY - 1 else "key"
                if held == "key":
                    ActionChains(driver).key_down(Keys.SPACE).perform()
                else:
                    ActionChains(driver).move_to_element(driver.find_element(By.ID, "table")).click_and_hold().perform()
                presses.append((out_since, k, held))
            elif held is not None and in_since is not None and k - in_since >= REACT_OFF:
                if held == "key":
                    ActionChains(driver).key_up(Keys.SPACE).perform()
                else:
                    ActionChains(driver).release().perform()
                held = None
            if held is not None:
                continue
            if not reloaded and k >= at(0.35):
                # A reconnection: the same teacher reloads; the run went on meanwhile. The last release must be
                # acknowledged first: its answer would be lost with the page, and its log entry with it (then the
                # whole stretch to the next press would read as held). Up to 2 s; the check below tells if not.
                until = time.time() + 2.0
                page_log = driver.execute_script("return window.dacpaint.log()")
                while page_log and page_log[-1]["g"] > 0 and time.time() < until:
                    time.sleep(0.02)
                    page_log = driver.execute_script("return window.dacpaint.log()")
                log += page_log
                driver.refresh()
                reloaded = True
                out_since = in_since = None
                # The new page first receives the run so far in batches: its state's k climbs through that backlog.
                # The person looks again once it has come back to where the run was (up to 10 s).
                k_reload = k
                wait_for(lambda: (state() or {}).get("k", -1) >= k_reload, 10)
                continue
            if not shot and k >= at(0.7) and a.shot:
                driver.save_screenshot(a.shot)
                shot = True
            if fps is None and k >= at(0.55):
                # How smoothly the page runs: its animation frames and the rows it received over 1 s.
                fps = driver.execute_async_script(FPS_JS)
        if fps:
            print("page: %.0f animation frames/s, %.0f rows/s received (%s x 50 Hz paced)"
                  % (fps["fps"], fps["rows_per_s"], a.speed), flush=True)
        check("the page saw the run end", st is not None and st.get("done"), "last state %r" % (st,))
        log += driver.execute_script("return window.dacpaint.log()")
        check("screenshot taken at 1280x800", not a.shot or (shot and os.path.getsize(a.shot) > 10000), a.shot or "")
        rc = server.wait(timeout=60)
        check("paint_sim exited 0", rc == 0, "exit %s" % rc)
        server = None

        names = ["summary.csv", "trace_adaptive_0.csv", "paint_adaptive_0.png", "fig_trace.png", "config.yaml"]
        missing = [n for n in names if not os.path.exists(os.path.join(out, n))]
        check("the run's files are written", not missing, "missing %s" % missing if missing else ", ".join(names))
        leftovers = [n for n in os.listdir(out) if ".tmp." in n]
        check("no temporary left", not leftovers, str(leftovers))
        if missing:
            raise RuntimeError("no files to check")
        trace = read_trace(os.path.join(out, "trace_adaptive_0.csv"))
        check("the trace has every iteration", len(trace) == n_iter, "%d rows" % len(trace))
        # The recorded US is the page's grasp: value g from the iteration the server acknowledged, but where the
        # server let go of a grasp no longer confirmed (the dead-man: US 0, then the next confirmation regrasps).
        refused = [e for e in log if e["k"] < 0]
        check("no grasp refused", not refused, str(refused[:3]))
        expected = [0.0] * len(trace)
        for e in sorted(log, key=lambda e: e["k"]):
            for i in range(e["k"], len(trace)):
                expected[i] = e["g"]
        wrong = [r["k"] for r in trace if r["us"] != expected[r["k"]] and r["us"] != 0.0]
        gaps = [r["k"] for r in trace if r["us"] == 0.0 and expected[r["k"]] > 0]
        held_its = sum(1 for x in expected if x > 0)
        n_press = sum(1 for e in log if e["g"] > 0 and e["why"] == "press")
        check("recorded US matches the presses (dead-man gaps aside)", not wrong and len(gaps) <= 0.2 * held_its,
              "%d presses (%d with the mouse), %d iterations differ, %d iterations let go by the dead-man "
              "(of %d held)%s" % (n_press, sum(1 for p in presses if p[2] == "mouse"), len(wrong), len(gaps), held_its,
                               (" (first at k=%d)" % wrong[0]) if wrong else ""))
        kinds = [p[2] for p in presses]
        check("the person grasped with the space bar and with the mouse", "key" in kinds and "mouse" in kinds,
              "%d with the space bar, %d with the mouse" % (kinds.count("key"), kinds.count("mouse")))
        check("the reloaded page went on with the run", reloaded and k_after_reload is not None
              and k_after_reload >= at(0.35), "first state after the reload: k=%s" % k_after_reload)
        # Timing: the person decides a reaction time after seeing the pen leave; the grasp then reaches the
        # run after the browser's latency, never before the decision.
        acks = [e["k"] for e in log if e["g"] > 0 and e["why"] == "press"]
        pairs = list(zip(presses, acks))
        delay = sorted(ack - seen for (_, seen, _), ack in pairs)
        early = [(p, ack) for p, ack in pairs if ack < p[1] or ack - p[0] < REACT_ON]
        med = delay[len(delay) // 2] if delay else -1
        check("no grasp reaches the run before the person pressed", pairs and not early and len(pairs) == len(presses),
              "%d presses, %d acknowledged; from the iteration seen to the one the grasp applied from: median %d "
              "iterations (%.0f ms wall at %sx), range %s..%s" % (len(presses), len(pairs), med, med * it_ms, a.speed,
                                                                 delay[0] if delay else "-", delay[-1] if delay else "-"))
        with open(os.path.join(out, "summary.csv")) as f:
            s = next(csv.DictReader(f))
        ant, first_t, last_t = int(s["anticipations"]), float(s["us_frac_first"]), float(s["us_frac_last"])
        check("the run learns: anticipations", ant > 0, "%d, the first at k=%s" % (ant, s["first_anticipation"]))
        # Early: before the cerebellum first sent the arm home on its own (it learns from the first grasps);
        # late: from then on. Thirds of a run this short do not show it (docs/live.md).
        n, fa = len(trace), int(s["first_anticipation"])
        early = sum(r["us"] > 0 for r in trace[:fa]) / fa if fa > 0 else 0.0
        late = sum(r["us"] > 0 for r in trace[fa:]) / (n - fa) if 0 < fa < n else 1.0
        onset_ks = [r["k"] for i, r in enumerate(trace) if r["us"] > 0 and (i == 0 or trace[i - 1]["us"] == 0)]
        check("the run learns: less feedback late than early", fa > 0 and late < early,
              "US share %.4f before the first anticipation (k=%d), %.4f after (summary: first third %.4f, "
              "last %.4f); grasps at k = %s" % (early, fa, late, first_t, last_t, onset_ks))
        # ---- the second run: the page's defences and its other forms, without the clock of a learning run ------
        features(driver, a.bin, tmp, procs, evils)
        push_phase(driver, a.bin, tmp, procs)
        driver.quit()
        driver = None
        rc, so, se = bind_refused(a.bin, tmp)
        check("--bind 0.0.0.0 without --allow-remote is refused", rc == 1 and "refused without --allow-remote" in se
              and not so, "exit %d: %s" % (rc, se.strip()))
    except Exception as e:
        check("the test ran to its end", False, repr(e) + " " + str(e)[:2000])
    finally:
        if driver is not None:
            try:
                driver.quit()
            except Exception as e:  # the pids below are killed in any case
                print("driver.quit:", e)
        stop(browser_pids + descendants(os.getpid()))
        for p in ([server] if server is not None else []) + procs:
            p.kill()
            p.wait()
        for srv, th in evils:
            srv.shutdown()
            srv.server_close()
            th.join(5)
        left = [p for p in browser_pids if os.path.exists("/proc/%d" % p)]
        time.sleep(0.2)
        left = [p for p in left if os.path.exists("/proc/%d/stat" % p) and "Z" not in open("/proc/%d/stat" % p).read().rsplit(")", 1)[1].split()[0]]
        check("chromium and chromedriver are gone", not left, str(left))
        if keep:
            print("kept", tmp)
        else:
            shutil.rmtree(tmp, ignore_errors=True)
        print("took %.1f s" % (time.time() - t_start))
    failed = [n for n, ok in checks if not ok]
    print("test_live_browser: %d checks, %d failed" % (len(checks), len(failed)))
    # A CUnit-style row (tests total ran passed failed inactive): make test's closing line counts the checks.
    print("              tests  %6d %6d %6d %6d %6d" % (len(checks), len(checks), len(checks) - len(failed), len(failed), 0))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
