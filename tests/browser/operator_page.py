#!/usr/bin/env python3
"""The operator page in a real browser: headless Chromium driven through chromedriver's W3C
WebDriver HTTP API, with the standard library only (urllib, json, subprocess).

As a module (for an end-to-end run against `samfov teleop`):

    from operator_page import WebDriver, page_snapshot_hashes
    with WebDriver() as wd:
        wd.get("http://127.0.0.1:8080/")
        wd.wait_for("return window.samfovOperator && window.samfovOperator.posts_ok > 0")
        wd.key_down(" ", "w"); ...; wd.key_up("w", " ")
        wd.screenshot("page.png")

As a script (the ctest browser.operator_page): starts operator_page_demo on a free port, loads
the page, checks that both camera streams deliver new frames and that the state table shows a
value, holds Space+W for ~1 s, and checks in the demo's input CSV that deadman=1 and left_y=1
during the hold and 0 after. Exits 77 (ctest's SKIP_RETURN_CODE) when chromium or chromedriver
is missing, 1 on a failed check.
"""

import argparse
import base64
import csv
import json
import os
import shutil
import socket
import subprocess
import sys
import tempfile
import time
import urllib.error
import urllib.request

CHROMIUM = "/usr/bin/chromium"
CHROMEDRIVER = "/usr/bin/chromedriver"
SKIP = 77


class WebDriverError(RuntimeError):
    pass


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class WebDriver:
    """One chromedriver process and one headless Chromium session in a fresh profile."""

    def __init__(self, chromium=CHROMIUM, chromedriver=CHROMEDRIVER, window="1400,1000",
                 extra_args=(), log_path=None):
        self.profile = tempfile.mkdtemp(prefix="samfov-chromium-")
        self.port = free_port()
        self.log = open(log_path, "w") if log_path else subprocess.DEVNULL
        self.proc = subprocess.Popen([chromedriver, f"--port={self.port}"],
                                     stdout=self.log, stderr=self.log)
        self.base = f"http://127.0.0.1:{self.port}"
        self.session = None
        try:
            self._wait_ready(15.0)
            args = ["--headless=new", "--no-sandbox", "--disable-gpu", "--disable-quic",
                    "--no-first-run", "--disable-background-networking",
                    "--disable-component-update", "--disable-sync",
                    f"--user-data-dir={self.profile}", f"--window-size={window}", *extra_args]
            caps = {"capabilities": {"alwaysMatch": {
                "browserName": "chrome",
                "goog:chromeOptions": {"binary": chromium, "args": args}}}}
            self.session = self._call("POST", "/session", caps)["sessionId"]
        except Exception:
            self.quit()
            raise

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.quit()

    def _wait_ready(self, timeout):
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            if self.proc.poll() is not None:
                raise WebDriverError(f"chromedriver exited with {self.proc.returncode}")
            try:
                if self._call("GET", "/status").get("ready"):
                    return
            except (OSError, WebDriverError):
                pass
            time.sleep(0.1)
        raise WebDriverError("chromedriver did not become ready")

    def _call(self, method, path, body=None, timeout=60):
        data = json.dumps(body).encode() if body is not None else None
        req = urllib.request.Request(self.base + path, data=data, method=method,
                                     headers={"Content-Type": "application/json"})
        try:
            with urllib.request.urlopen(req, timeout=timeout) as r:
                reply = json.loads(r.read() or b"{}")
        except urllib.error.HTTPError as e:
            detail = e.read().decode(errors="replace")
            try:
                v = json.loads(detail)["value"]
                detail = f"{v.get('error')}: {v.get('message', '').splitlines()[0]}"
            except (ValueError, KeyError, IndexError, AttributeError):
                pass
            raise WebDriverError(f"{method} {path}: HTTP {e.code}: {detail}") from None
        return reply.get("value", reply)

    def _s(self, path):
        return f"/session/{self.session}{path}"

    def get(self, url):
        self._call("POST", self._s("/url"), {"url": url})

    def execute(self, script, *args):
        """Runs a function body in the page; its return value comes back as JSON."""
        return self._call("POST", self._s("/execute/sync"), {"script": script, "args": list(args)})

    def execute_async(self, script, *args):
        """A function body whose last argument is the callback to call with the result."""
        return self._call("POST", self._s("/execute/async"),
                          {"script": script, "args": list(args)})

    def wait_for(self, script, timeout=10.0, interval=0.1):
        """Polls a script until it returns something truthy; returns that, or raises."""
        end = time.monotonic() + timeout
        value = None
        while time.monotonic() < end:
            value = self.execute(script)
            if value:
                return value
            time.sleep(interval)
        raise WebDriverError(f"timed out after {timeout} s waiting for: {script} (last {value!r})")

    def _keys(self, kind, keys):
        actions = [{"type": kind, "value": k} for k in keys]
        self._call("POST", self._s("/actions"),
                   {"actions": [{"type": "key", "id": "keyboard", "actions": actions}]})

    def key_down(self, *keys):
        """W3C Actions: the keys stay down (across calls) until key_up or release_keys."""
        self._keys("keyDown", keys)

    def key_up(self, *keys):
        self._keys("keyUp", keys)

    def release_keys(self):
        self._call("DELETE", self._s("/actions"))

    def screenshot(self, path):
        png = base64.b64decode(self._call("GET", self._s("/screenshot")))
        os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
        with open(path, "wb") as f:
            f.write(png)
        return path

    def quit(self):
        if self.session:
            try:
                self._call("DELETE", self._s(""), timeout=10)
            except (OSError, WebDriverError):
                pass
            self.session = None
        if self.proc and self.proc.poll() is None:
            self.proc.terminate()
            try:
                self.proc.wait(5)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        if self.log is not subprocess.DEVNULL:
            self.log.close()
            self.log = subprocess.DEVNULL
        shutil.rmtree(self.profile, ignore_errors=True)


# Draws each camera <img> on a canvas and returns a hash of its pixels (null before a frame).
SNAPSHOT_JS = """
const out = {};
for (const id of ["cam0", "cam1"]) {
  const img = document.getElementById(id);
  if (!img || !img.complete || img.naturalWidth === 0) { out[id] = null; continue; }
  const c = document.createElement("canvas");
  c.width = 160; c.height = 120;
  const g = c.getContext("2d");
  g.drawImage(img, 0, 0, c.width, c.height);
  const d = g.getImageData(0, 0, c.width, c.height).data;
  let h = 2166136261;
  for (let i = 0; i < d.length; i += 4) { h = Math.imul(h ^ d[i] ^ (d[i + 1] << 8), 16777619) >>> 0; }
  out[id] = {hash: h, w: img.naturalWidth, h: img.naturalHeight};
}
return out;
"""


def page_snapshot_hashes(wd):
    """{"cam0": {"hash", "w", "h"} or None, "cam1": ...}: what each stream shows right now."""
    return wd.execute(SNAPSHOT_JS)


def streams_advance(wd, timeout=10.0):
    """True once both streams showed two different frames; returns the snapshots seen."""
    first = wd.wait_for("const s = (function(){" + SNAPSHOT_JS + "})();"
                        " return s.cam0 && s.cam1 ? s : null;", timeout)
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        time.sleep(0.3)
        now = page_snapshot_hashes(wd)
        if all(now[c] and now[c]["hash"] != first[c]["hash"] for c in ("cam0", "cam1")):
            return first, now
    raise WebDriverError(f"a stream did not advance: first {first}, last {now}")


def read_csv(path):
    with open(path, newline="") as f:
        return [{k: float(v) for k, v in row.items()} for row in csv.DictReader(f)]


class Check:
    def __init__(self):
        self.failures = []

    def __call__(self, ok, what):
        print(("ok   " if ok else "FAIL ") + what, flush=True)
        if not ok:
            self.failures.append(what)


def run_demo_check(demo, out_dir, chromium, chromedriver, screenshot_copy=None):
    missing = [p for p in (chromium, chromedriver) if not shutil.which(p)]
    if missing:
        print(f"SKIP: {', '.join(missing)} not installed "
              "(apt-get install -y chromium chromium-driver)")
        return SKIP
    os.makedirs(out_dir, exist_ok=True)
    csv_path = os.path.join(out_dir, "input.csv")
    check = Check()
    demo_proc = subprocess.Popen([demo, "--port", "0", "--duration", "90", "--csv", csv_path],
                                 stdout=subprocess.PIPE, text=True)
    try:
        line = demo_proc.stdout.readline().strip()
        if not line.startswith("listening on "):
            print(f"FAIL demo did not start: {line!r}")
            return 1
        url = line[len("listening on "):]
        print(f"demo at {url}", flush=True)
        t_start = time.monotonic()
        with WebDriver(chromium, chromedriver,
                       log_path=os.path.join(out_dir, "chromedriver.log")) as wd:
            wd.get(url)
            first, second = streams_advance(wd)
            for cam in ("cam0", "cam1"):
                check(first[cam]["w"] == 640 and first[cam]["h"] == 480,
                      f"{cam} shows a 640x480 frame ({first[cam]['w']}x{first[cam]['h']})")
                check(first[cam]["hash"] != second[cam]["hash"],
                      f"{cam} stream advanced (pixel hash {first[cam]['hash']} -> "
                      f"{second[cam]['hash']})")
            yaw = wd.wait_for("const e = document.querySelector('[data-path=\"robot.yaw_deg\"]');"
                              " return e && e.textContent;")
            check(_is_number(yaw), f"state table shows robot.yaw_deg = {yaw}")
            mission = wd.execute("return document.getElementById('mission').textContent;")
            check("teleop" in mission, f"header shows the mission state ({mission!r})")
            wd.wait_for("return window.samfovOperator.posts_ok > 5;")
            idle = wd.execute("return document.getElementById('alarm').textContent;")
            check("DEADMAN RELEASED" in idle, f"deadman released is highlighted ({idle!r})")

            wd.execute("document.body.focus();")
            hold_start = time.time()
            wd.key_down(" ", "w")
            time.sleep(0.6)
            shot = wd.screenshot(os.path.join(out_dir, "operator_page.png"))
            held_badge = wd.execute("return document.getElementById('deadman').textContent;")
            time.sleep(0.5)
            wd.key_up("w", " ")
            hold_end = time.time()
            time.sleep(1.2)
            status = wd.execute("return window.samfovOperator;")
            check(status["posts_failed"] == 0,
                  f"every input POST was accepted ({status['posts_ok']} ok, "
                  f"{status['posts_failed']} failed {status['last_post_error']!r})")
            check("held" in held_badge, f"page showed the deadman held ({held_badge!r})")
            print(f"screenshot {shot}")
            if screenshot_copy:
                shutil.copyfile(shot, screenshot_copy)
                print(f"screenshot copied to {screenshot_copy}")
        rows = read_csv(csv_path)
        hold = [r for r in rows if hold_start + 0.3 <= r["wall_s"] <= hold_end - 0.3]
        after = [r for r in rows if r["wall_s"] >= hold_end + 0.5]
        check(len(hold) >= 40, f"{len(hold)} input rows inside the hold window (100 Hz)")
        check(bool(hold) and all(r["deadman"] == 1 and r["left_y"] == 1 for r in hold),
              "deadman=1 and left_y=1 in every row of the hold")
        check(all(r["left_x"] == 0 and r["trigger_right"] == 0 for r in hold),
              "no other axis moved during the hold")
        check(len(after) >= 40 and all(r["deadman"] == 0 and r["left_y"] == 0 for r in after),
              f"deadman=0 and left_y=0 in all {len(after)} rows after the release")
        check(bool(after) and all(r["connected"] == 1 and r["age_s"] < 0.5 for r in after),
              "the page kept its 20 Hz heartbeat (input age < 0.5 s) after the release")
        print(f"browser part took {time.monotonic() - t_start:.1f} s")
    finally:
        demo_proc.terminate()
        try:
            tail = demo_proc.communicate(timeout=10)[0].strip()
            if tail:
                print(f"demo: {tail}")
        except subprocess.TimeoutExpired:
            demo_proc.kill()
    if check.failures:
        print(f"{len(check.failures)} check(s) failed")
        return 1
    print("all checks passed")
    return 0


def _is_number(text):
    try:
        float(text)
        return True
    except (TypeError, ValueError):
        return False


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--demo", required=True, help="the operator_page_demo program")
    ap.add_argument("--out", required=True, help="folder for the CSV, log and screenshot")
    ap.add_argument("--chromium", default=CHROMIUM)
    ap.add_argument("--chromedriver", default=CHROMEDRIVER)
    ap.add_argument("--screenshot-copy", help="also copy the screenshot here")
    a = ap.parse_args()
    try:
        return run_demo_check(a.demo, a.out, a.chromium, a.chromedriver, a.screenshot_copy)
    except WebDriverError as e:
        print(f"FAIL {e}")
        return 1


if __name__ == "__main__":
    sys.exit(main())
