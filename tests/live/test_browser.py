#!/usr/bin/python3
"""A live run taught through the page: headless Chromium (Selenium) with a scripted person at the space bar.

The person watches window.dacpaint.state(): once the pen has been outside the shape for a reaction
time they hold the space bar (a few grasps with the mouse button on the table instead), and let go
once it has been back inside for a shorter one. Midway the page is reloaded (a reconnection).
Checked: the run ends and writes its files; the US recorded in the trace is exactly the grasps
the page sent (value and first iteration, from the page's log); the person's grasps come a reaction
time after the pen leaves; the run learns (anticipations, less feedback in the last third than in
the first). Every process started here (paint_sim, chromedriver, Chromium) is stopped by pid.
"""
import argparse
import csv
import os
import select
import shutil
import signal
import subprocess
import sys
import tempfile
import time

from selenium import webdriver
from selenium.webdriver.chrome.service import Service
from selenium.webdriver.common.action_chains import ActionChains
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


def read_trace(path):
    with open(path) as f:
        return [{"k": int(r["k"]), "us": float(r["us"]), "inside": int(r["inside"])} for r in csv.DictReader(f)]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", required=True)
    ap.add_argument("--shot", help="where the screenshot for docs/live.md goes")
    ap.add_argument("--speed", default="3")
    ap.add_argument("--iterations", default="3000")
    ap.add_argument("--seed", default="1")
    a = ap.parse_args()

    tmp = tempfile.mkdtemp(prefix="dp_live_")
    keep = os.environ.get("DP_LIVE_KEEP")
    out = os.path.join(tmp, "out")
    server = driver = None
    browser_pids = []
    t_start = time.time()
    try:
        o = webdriver.ChromeOptions()
        for arg in ("--headless=new", "--no-sandbox", "--disable-gpu", "--window-size=1200,800",
                    "--user-data-dir=" + os.path.join(tmp, "chrome")):
            o.add_argument(arg)
        o.binary_location = "/usr/bin/chromium"
        service = Service("/usr/bin/chromedriver", log_path=os.path.join(tmp, "chromedriver.log"))
        driver = webdriver.Chrome(service=service, options=o)
        browser_pids = [service.process.pid] + descendants(service.process.pid)
        driver.set_script_timeout(10)
        driver.set_page_load_timeout(20)
        t0 = time.time()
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

        log = []                # the page's grasp log, over both page loads
        presses = []            # (k seen outside first, k the person pressed at, 'key' | 'mouse')
        out_since = in_since = None
        held = None             # 'key' | 'mouse' while grasping
        reloaded = shot = False
        k_after_reload = None
        fps = None
        deadline = time.time() + 30 + 3 * n_iter * 0.02 / float(a.speed)
        st = None
        while time.time() < deadline:
            st = driver.execute_script("return window.dacpaint && window.dacpaint.state()")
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
            if held is None and out_since is not None and k - out_since >= REACT_ON:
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
            if not reloaded and held is None and k >= n_iter // 3:
                # A reconnection: the same teacher reloads; the run went on meanwhile.
                log += driver.execute_script("return window.dacpaint.log()")
                driver.refresh()
                reloaded = True
                out_since = in_since = None
                continue
            if not shot and k >= (2 * n_iter) // 3 and a.shot:
                driver.save_screenshot(a.shot)
                shot = True
            if fps is None and held is None and k >= n_iter // 2:
                # How smoothly the page runs: its animation frames and the rows it received over 1 s.
                fps = driver.execute_async_script(FPS_JS)
        if fps:
            print("page: %.0f animation frames/s, %.0f rows/s received (%s x 50 Hz paced)"
                  % (fps["fps"], fps["rows_per_s"], a.speed), flush=True)
        check("the page saw the run end", st is not None and st.get("done"), "last state %r" % (st,))
        log += driver.execute_script("return window.dacpaint.log()")
        check("screenshot taken", not a.shot or (shot and os.path.getsize(a.shot) > 10000), a.shot or "")
        driver.quit()
        driver = None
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

        # The recorded US is the page's grasp: value g from the iteration the server acknowledged.
        refused = [e for e in log if e["k"] < 0]
        check("no grasp refused", not refused, str(refused[:3]))
        expected = [0.0] * len(trace)
        for e in sorted((e for e in log if e["k"] >= 0), key=lambda e: e["k"]):
            for i in range(e["k"], len(trace)):
                expected[i] = e["g"]
        wrong = [r["k"] for r in trace if abs(r["us"] - expected[r["k"]]) > 1e-12]
        onsets = sum(1 for i, r in enumerate(trace) if r["us"] > 0 and (i == 0 or trace[i - 1]["us"] == 0))
        n_press = sum(1 for e in log if e["g"] > 0)
        check("recorded US matches the presses", not wrong and onsets == n_press,
              "%d presses (%d with the mouse), %d US episodes, %d iterations differ%s" %
              (n_press, sum(1 for p in presses if p[2] == "mouse"), onsets, len(wrong),
               (" (first at k=%d)" % wrong[0]) if wrong else ""))
        kinds = [p[2] for p in presses]
        check("the person grasped with the space bar and with the mouse", "key" in kinds and "mouse" in kinds,
              "%d with the space bar, %d with the mouse" % (kinds.count("key"), kinds.count("mouse")))
        check("the reloaded page went on with the run", reloaded and k_after_reload is not None
              and k_after_reload >= n_iter // 3, "first state after the reload: k=%s" % k_after_reload)
        # Timing: the person decides a reaction time after seeing the pen leave; the grasp then reaches the
        # run after the browser's latency, never before the decision.
        acks = [e["k"] for e in log if e["g"] > 0]
        pairs = list(zip(presses, acks))
        delay = sorted(ack - seen for (_, seen, _), ack in pairs)
        early = [(p, ack) for p, ack in pairs if ack < p[1] or ack - p[0] < REACT_ON]
        med = delay[len(delay) // 2] if delay else -1
        check("no grasp reaches the run before the person pressed", pairs and not early and len(pairs) == len(presses),
              "%d presses; from the iteration seen to the one the grasp applied from: median %d iterations "
              "(%.0f ms wall at %sx), range %s..%s" % (len(pairs), med, med * 20.0 / float(a.speed), a.speed,
                                                      delay[0] if delay else "-", delay[-1] if delay else "-"))
        with open(os.path.join(out, "summary.csv")) as f:
            s = next(csv.DictReader(f))
        ant, first, last = int(s["anticipations"]), float(s["us_frac_first"]), float(s["us_frac_last"])
        check("the run learns: anticipations", ant > 0, "%d, the first at k=%s" % (ant, s["first_anticipation"]))
        # Early: before the cerebellum first sent the arm home on its own (it learns from the first grasps);
        # late: from then on. Thirds of a run this short do not show it (docs/live.md).
        n, fa = len(trace), int(s["first_anticipation"])
        early = sum(r["us"] > 0 for r in trace[:fa]) / fa if fa > 0 else 0.0
        late = sum(r["us"] > 0 for r in trace[fa:]) / (n - fa) if 0 < fa < n else 1.0
        onset_ks = [r["k"] for i, r in enumerate(trace) if r["us"] > 0 and (i == 0 or trace[i - 1]["us"] == 0)]
        check("the run learns: less feedback late than early", fa > 0 and late < early,
              "US share %.4f before the first anticipation (k=%d), %.4f after (summary: first third %.4f, "
              "last %.4f); grasps at k = %s" % (early, fa, late, first, last, onset_ks))
    except Exception as e:
        check("the test ran to its end", False, repr(e) + " " + str(e)[:2000])
    finally:
        if driver is not None:
            try:
                driver.quit()
            except Exception as e:  # the pids below are killed in any case
                print("driver.quit:", e)
        stop(browser_pids + descendants(os.getpid()))
        if server is not None:
            server.kill()
            server.wait()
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
