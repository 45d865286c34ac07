#!/usr/bin/env python3
"""End to end: `samfov teleop --http` driven from the operator page in headless Chromium.

Starts `samfov teleop datasets/missions/peg_in_hole.yaml --http 127.0.0.1:PORT --duration D
--out OUT/session --quiet --no-plot` in real time, loads its page through operator_page.py's WebDriver
client, and checks that
  - cam0 and cam1 show rendered 640 px wide frames that advance,
  - the state table shows live numbers (t advances, robot.yaw_deg and robot.ee_m are numbers),
  - the page's 20 Hz input is accepted (input: ok),
then holds Space+W for ~2 s with W3C Actions (a screenshot mid-hold), releases, keeps the page
open until samfov ends, and checks in OUT/session/log.csv that
  - during the hold deadman=1 and motion_enabled=1 and the tool moved (the reference ee_des and
    the true ee, by more than 5 mm; the distances and the direction in W are printed),
  - after the release the reference stops within 10 mm of where it was at the release and rests,
and reads summary.json: the worst control period and the late periods are printed (a failure
only above 20 ms: the machine may be shared), and the deadman stop is reported.

Exits 77 (ctest's SKIP_RETURN_CODE) without chromium or chromedriver, 1 on a failed check.
"""

import argparse
import csv
import json
import math
import os
import shutil
import subprocess
import sys
import time
import urllib.error
import urllib.request

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from operator_page import (CHROMEDRIVER, CHROMIUM, SKIP, Check, WebDriver,  # noqa: E402
                           WebDriverError, free_port, streams_advance, _is_number)

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
MISSION = os.path.join(REPO, "datasets", "missions", "peg_in_hole.yaml")
WORST_PERIOD_LIMIT_MS = 20.0
MOVE_MIN_M = 0.005
REST_MAX_M = 0.010

T, DEADMAN, ENABLED, STATUS = ("t [s]", "deadman [0/1]", "motion_enabled [0/1]",
                               "input_status [0 ok/1 stale/2 lost]")
EE = ("ee_x [m]", "ee_y [m]", "ee_z [m]")
EE_DES = ("ee_des_x [m]", "ee_des_y [m]", "ee_des_z [m]")


def read_log(path):
    with open(path, newline="") as f:
        return [{k: (float(v) if k != "state" else v) for k, v in row.items()}
                for row in csv.DictReader(f)]


def vec(row, keys):
    return [row[k] for k in keys]


def sub(a, b):
    return [x - y for x, y in zip(a, b)]


def norm(v):
    return math.sqrt(sum(x * x for x in v))


def fmt_mm(v):
    return "[" + ", ".join(f"{1e3 * x:+.1f}" for x in v) + "] mm"


def wait_for_page(url, proc, timeout):
    """GET / until 200 (with --quiet samfov prints no address): True, or False if it exited."""
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if proc.poll() is not None:
            return False
        try:
            with urllib.request.urlopen(url, timeout=1) as r:
                if r.status == 200:
                    return True
        except (OSError, urllib.error.URLError):
            pass
        time.sleep(0.1)
    return False


def state_t(wd):
    text = wd.execute("const e = document.querySelector('[data-path=\"t\"]');"
                      " return e && e.textContent;")
    return float(text) if _is_number(text) else None


def browser_part(wd, url, out_dir, check, hold_s, hold_at_t):
    """Everything in the page; returns the screenshot's path."""
    wd.get(url)
    first, second = streams_advance(wd, timeout=15.0)
    for cam in ("cam0", "cam1"):
        check(first[cam]["w"] == 640,
              f"{cam} shows a rendered frame 640 px wide ({first[cam]['w']}x{first[cam]['h']})")
        check(first[cam]["hash"] != second[cam]["hash"],
              f"{cam} stream advanced (pixel hash {first[cam]['hash']} -> {second[cam]['hash']})")

    t0 = wd.wait_for("const e = document.querySelector('[data-path=\"t\"]');"
                     " return e && e.textContent;")
    time.sleep(1.0)
    t1 = state_t(wd)
    check(_is_number(t0) and t1 is not None and t1 - float(t0) > 0.5,
          f"state table: t advances ({t0} -> {t1} over 1 s of wall time)")
    yaw = wd.execute("const e = document.querySelector('[data-path=\"robot.yaw_deg\"]');"
                     " return e && e.textContent;")
    ee = wd.execute("const e = document.querySelector('[data-path=\"robot.ee_m\"]');"
                    " return e && e.textContent;")
    check(_is_number(yaw), f"state table shows robot.yaw_deg = {yaw}")
    check(bool(ee) and all(_is_number(x) for x in ee.strip("[]").split(",")),
          f"state table shows robot.ee_m = {ee}")
    badge = wd.wait_for("const b = document.getElementById('inputstatus').textContent;"
                        " return b.includes('ok') ? b : null;", timeout=5.0)
    check("ok" in badge, f"the loop takes the page's input ({badge!r})")
    alarm = wd.execute("return document.getElementById('alarm').textContent;")
    check("DEADMAN RELEASED" in alarm, f"deadman released is highlighted ({alarm!r})")

    # Hold once the FoV optimizer's first yaw move has settled, so the camera frame is steady.
    now = state_t(wd) or 0.0
    if now < hold_at_t:
        time.sleep(hold_at_t - now)
    wd.execute("document.body.focus();")
    t_down = state_t(wd)
    hold_start = time.monotonic()
    wd.key_down(" ", "w")
    time.sleep(min(1.0, hold_s / 2))
    wd.wait_for("return document.getElementById('deadman').textContent.includes('held');",
                timeout=2.0)
    shot = wd.screenshot(os.path.join(out_dir, "teleop_page.png"))
    shot_at = time.monotonic() - hold_start
    speed = wd.execute("const e = document.querySelector('[data-path=\"robot.ee_speed_m_s\"]');"
                       " return e && e.textContent;")
    rest = hold_s - (time.monotonic() - hold_start)
    if rest > 0:
        time.sleep(rest)
    wd.key_up("w", " ")
    t_up = state_t(wd)
    print(f"held Space+W for {time.monotonic() - hold_start:.2f} s wall (page t {t_down} -> "
          f"{t_up}); screenshot {shot_at:.2f} s into the hold, page ee_speed {speed} m/s",
          flush=True)
    time.sleep(2.5)  # the smooth stop, with the page's heartbeat still going
    status = wd.execute("return window.samfovOperator;")
    check(status["posts_failed"] == 0,
          f"every input POST was accepted ({status['posts_ok']} ok, "
          f"{status['posts_failed']} failed {status['last_post_error']!r})")
    check(status["stream_errors"]["cam0"] == 0 and status["stream_errors"]["cam1"] == 0,
          f"no stream errors ({status['stream_errors']})")
    return shot, t_down, t_up


def check_log(session, check, t_down, t_up):
    rows = read_log(os.path.join(session, "log.csv"))
    held = [i for i, r in enumerate(rows) if r[DEADMAN] == 1]
    if not held:
        check(False, "deadman=1 in some row of log.csv")
        return
    i0, i1 = held[0], held[-1]
    check(held == list(range(i0, i1 + 1)), "deadman=1 in one contiguous window of log.csv")
    a, b = rows[i0], rows[i1]
    dur = b[T] - a[T]
    check(dur >= 1.5, f"the hold in the log: t = {a[T]:.2f} .. {b[T]:.2f} s ({dur:.2f} s)")
    if t_down is not None and t_up is not None:
        check(abs(a[T] - t_down) < 1.0 and abs(b[T] - t_up) < 1.0,
              f"... matches the keys as the page saw them (t {t_down} .. {t_up})")
    inner = rows[i0 + 10:i1 + 1]  # the loop sees the deadman, then enables within a period
    check(bool(inner) and all(r[ENABLED] == 1 and r[STATUS] == 0 for r in inner),
          f"motion_enabled=1 and input ok in all {len(inner)} rows of the hold")
    check(all(r[ENABLED] == 0 for r in rows[:i0]) and all(r[ENABLED] == 0 for r in rows[i1 + 1:]),
          "motion_enabled=0 in every row outside the hold")

    d_des = sub(vec(b, EE_DES), vec(a, EE_DES))
    d_ee = sub(vec(b, EE), vec(a, EE))
    u = [x / norm(d_des) for x in d_des] if norm(d_des) > 0 else [0, 0, 0]
    check(norm(d_des) > MOVE_MIN_M,
          f"the reference moved {1e3 * norm(d_des):.1f} mm during the hold: {fmt_mm(d_des)} "
          f"in W, direction [{u[0]:+.2f}, {u[1]:+.2f}, {u[2]:+.2f}]")
    check(norm(d_ee) > MOVE_MIN_M,
          f"the true tool tip moved {1e3 * norm(d_ee):.1f} mm during the hold: {fmt_mm(d_ee)}")

    release = rows[i1 + 1] if i1 + 1 < len(rows) else b
    after = [r for r in rows[i1 + 1:] if r[T] <= release[T] + 3.0]
    if not after:
        check(False, "log.csv has rows after the release")
        return
    p_rel = vec(release, EE_DES)
    farthest = max(norm(sub(vec(r, EE_DES), p_rel)) for r in after)
    end = after[-1]
    last_s = [r for r in after if r[T] >= end[T] - 1.0]
    drift = max(norm(sub(vec(r, EE_DES), vec(end, EE_DES))) for r in last_s)
    check(farthest < REST_MAX_M,
          f"after the release the reference went {1e3 * farthest:.1f} mm further "
          f"(< {1e3 * REST_MAX_M:.0f} mm) and rests ({1e3 * drift:.2f} mm in its last "
          f"{end[T] - last_s[0][T]:.1f} s)")
    check(drift < 0.5e-3, "the reference is at rest 3 s after the release (< 0.5 mm per s)")
    tip_gap = norm(sub(vec(end, EE), vec(end, EE_DES)))
    tip_after = max(norm(sub(vec(r, EE), vec(release, EE))) for r in after)
    print(f"     true tip after the release: {1e3 * tip_after:.1f} mm further at most, "
          f"{1e3 * tip_gap:.1f} mm from the reference at t = {end[T]:.1f} s")


def check_summary(session, check):
    with open(os.path.join(session, "summary.json")) as f:
        s = json.load(f)
    timing = s.get("timing", {})
    worst = timing.get("worst_control_period_ms", float("nan"))
    print(f"     control loop: worst period {worst:.2f} ms, {timing.get('late_periods')} late "
          f"(> 1.5 ms), mean {timing.get('mean_control_period_ms', float('nan')):.4f} ms, "
          f"worst compute {timing.get('worst_control_compute_ms', float('nan')):.2f} ms; "
          f"camera frames {s.get('camera_frames')}, exposures {s.get('exposures')} "
          f"({s.get('exposures_dropped')} dropped); {s.get('sim_time_s')} s simulated in "
          f"{s.get('wall_time_s', float('nan')):.1f} s wall")
    check(worst <= WORST_PERIOD_LIMIT_MS,
          f"worst control period {worst:.2f} ms <= {WORST_PERIOD_LIMIT_MS:.0f} ms")
    stops = [x for x in s.get("stops", []) if x.get("cause") == "deadman released"]
    check(len(stops) == 1, f"one 'deadman released' stop in summary.json ({s.get('stops')})")
    for x in stops:
        print(f"     stop at {x['t']:.2f} s from {1e3 * x['speed_m_s']:.1f} mm/s: reference "
              f"{1e3 * x['reference_travel_m']:.1f} mm, tip {1e3 * x['tip_travel_m']:.1f} mm, "
              f"rest after {x['rest_after_s']:.2f} s")
    for note in s.get("notes", []):
        print(f"     note: {note}")


def run(a):
    missing = [p for p in (a.chromium, a.chromedriver) if not shutil.which(p)]
    if missing:
        print(f"SKIP: {', '.join(missing)} not installed "
              "(apt-get install -y chromium chromium-driver)")
        return SKIP
    os.makedirs(a.out, exist_ok=True)
    session = os.path.join(a.out, "session")
    shutil.rmtree(session, ignore_errors=True)
    port = free_port()
    url = f"http://127.0.0.1:{port}/"
    cmd = [a.samfov, "teleop", a.mission, "--http", f"127.0.0.1:{port}",
           "--duration", str(a.duration), "--out", session, "--quiet", "--no-plot"]
    print(" ".join(cmd), flush=True)
    check = Check()
    t_start = time.monotonic()
    out_path = os.path.join(a.out, "samfov.out")
    with open(out_path, "w") as out:
        proc = subprocess.Popen(cmd, cwd=REPO, stdout=out, stderr=subprocess.STDOUT)
    shot = None
    t_down = t_up = None
    try:
        if not wait_for_page(url, proc, 15.0):
            print(f"FAIL samfov teleop did not serve {url} (exit {proc.poll()})")
            return 1
        print(f"page at {url} after {time.monotonic() - t_start:.1f} s", flush=True)
        with WebDriver(a.chromium, a.chromedriver, window=a.window,
                       log_path=os.path.join(a.out, "chromedriver.log")) as wd:
            try:
                shot, t_down, t_up = browser_part(wd, url, a.out, check, a.hold, a.hold_at)
            except WebDriverError as e:
                check(False, str(e))
                try:
                    wd.screenshot(os.path.join(a.out, "teleop_page_failed.png"))
                except (OSError, WebDriverError):
                    pass
            # The page stays open (streaming, posting its heartbeat) until the run ends.
            try:
                proc.wait(timeout=a.duration + 20)
            except subprocess.TimeoutExpired:
                check(False, "samfov teleop did not end after its --duration")
        print(f"browser part took {time.monotonic() - t_start:.1f} s", flush=True)
    finally:
        if proc.poll() is None:
            proc.terminate()  # SIGTERM: the run stops and still writes its folder
            try:
                proc.wait(15)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait()
        with open(out_path) as f:
            for line in f.read().strip().splitlines():
                print(f"samfov: {line}")
    check(proc.returncode == 0, f"samfov teleop exited with {proc.returncode}")
    if os.path.exists(os.path.join(session, "log.csv")):
        check_log(session, check, t_down, t_up)
        check_summary(session, check)
    else:
        check(False, f"{session}/log.csv written")
    if shot:
        print(f"screenshot {shot}")
        if a.screenshot:
            os.makedirs(os.path.dirname(os.path.abspath(a.screenshot)), exist_ok=True)
            shutil.copyfile(shot, a.screenshot)
            print(f"screenshot copied to {a.screenshot}")
    print(f"took {time.monotonic() - t_start:.1f} s")
    if check.failures:
        print(f"{len(check.failures)} check(s) failed")
        return 1
    print("all checks passed")
    return 0


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--samfov", required=True, help="the samfov program")
    ap.add_argument("--out", required=True, help="folder for the session, logs and screenshot")
    ap.add_argument("--mission", default=MISSION)
    ap.add_argument("--duration", type=float, default=25.0, help="simulated seconds")
    ap.add_argument("--hold", type=float, default=2.0, help="seconds to hold Space+W")
    ap.add_argument("--hold-at", type=float, default=8.0,
                    help="hold no earlier than this simulated time (the first yaw move settled)")
    ap.add_argument("--screenshot", help="also copy the mid-hold screenshot here")
    ap.add_argument("--window", default="1400,1000",
                    help="the browser window, WIDTH,HEIGHT (1400,1350 shows the whole state)")
    ap.add_argument("--chromium", default=CHROMIUM)
    ap.add_argument("--chromedriver", default=CHROMEDRIVER)
    a = ap.parse_args()
    if a.hold_at + a.hold + 4.0 > a.duration:
        ap.error("--duration must leave 4 s after --hold-at + --hold")
    a.mission = os.path.abspath(a.mission)
    return run(a)


if __name__ == "__main__":
    sys.exit(main())
