#!/usr/bin/python3
"""Plots a `samfov teleop` session folder.

Usage: /usr/bin/python3 tools/plot_teleop.py SESSION_DIR

Reads SESSION_DIR/log.csv (header `name [unit]`, last column the control state) and
SESSION_DIR/summary.json, writes
  SESSION_DIR/teleop.png   five stacked panels over time: who commands (deadman, motion enabled,
                           input status, autonomy, the operator's yaw), the tool tip in W (true
                           and reference, x y z), the base yaw (measured, reference, target),
                           the hole in view (cam0's hole, the tracked hole, the fixture), and the
                           insertion depth with the contact force; the stops from summary.json
                           are marked
Uses matplotlib's Agg backend; exits non-zero with a one-line message on error.
"""
import csv
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def fail(message):
    sys.stderr.write("plot_teleop.py: error: " + message + "\n")
    sys.exit(1)


def load(session_dir):
    path = os.path.join(session_dir, "log.csv")
    try:
        with open(path, newline="") as f:
            rows = list(csv.reader(f))
    except OSError as e:
        fail(f"{path}: {e.strerror}")
    if len(rows) < 2:
        fail(f"{path}: no data rows")
    names = [h.split(" [")[0] for h in rows[0]]
    cols = {}
    try:
        for i, name in enumerate(names[:-1]):
            cols[name] = np.array([float(r[i]) if r[i] not in ("", "nan") else np.nan
                                   for r in rows[1:]])
    except (ValueError, IndexError) as e:
        fail(f"{path}: {e}")
    for need in ("t", "ee_x", "ee_des_x", "yaw", "deadman", "depth_true"):
        if need not in cols:
            fail(f"{path}: no column '{need}'")
    return cols


def main():
    if len(sys.argv) != 2:
        fail("usage: plot_teleop.py SESSION_DIR")
    session_dir = sys.argv[1]
    c = load(session_dir)
    summary = {}
    try:
        with open(os.path.join(session_dir, "summary.json")) as f:
            summary = json.load(f)
    except (OSError, ValueError):
        pass
    t = c["t"]
    fig, ax = plt.subplots(5, 1, figsize=(11, 13), sharex=True)
    a = ax[0]
    a.step(t, c["deadman"] + 4.0, where="post", label="deadman held")
    a.step(t, c["motion_enabled"] + 3.0, where="post", label="motion enabled")
    a.step(t, 2.0 + (c["input_status"] > 0), where="post", label="input stale or lost")
    a.step(t, 1.0 + c["control"], where="post", label="autonomy")
    a.step(t, c["yaw_source"], where="post", label="operator has the yaw")
    a.set_yticks([0.5, 1.5, 2.5, 3.5, 4.5])
    a.set_yticklabels(["op. yaw", "autonomy", "stale/lost", "enabled", "deadman"])
    a.set_title(f"samfov teleop: {summary.get('input', '')}  (FoV "
                f"{'on' if summary.get('fov_enabled', True) else 'off'})")
    a.legend(loc="upper right", fontsize=7, ncol=5)
    a = ax[1]
    for axis, color in zip("xyz", ("C0", "C1", "C2")):
        a.plot(t, c[f"ee_{axis}"], color=color, label=f"tip {axis} (true)")
        a.plot(t, c[f"ee_des_{axis}"], color=color, ls="--", lw=0.8, label=f"{axis} reference")
    a.set_ylabel("tool tip in W [m]")
    a.legend(loc="upper right", fontsize=7, ncol=3)
    a = ax[2]
    a.plot(t, np.degrees(c["yaw"]), label="base yaw (true)")
    a.plot(t, np.degrees(c["yaw_des"]), ls="--", label="yaw reference")
    a.plot(t, np.degrees(c["yaw_target"]), ls=":", label="yaw target")
    a.set_ylabel("base yaw [deg]")
    a.legend(loc="upper right", fontsize=7)
    a = ax[3]
    a.step(t, c["cam0_hole"] + 2.0, where="post", label="cam0 sees the hole")
    a.step(t, c["hole_tracked"] + 1.0, where="post", label="hole tracked")
    a.step(t, c["fixture_active"], where="post", label="fixture active")
    a.set_yticks([0.5, 1.5, 2.5])
    a.set_yticklabels(["fixture", "tracked", "cam0 hole"])
    a.legend(loc="upper right", fontsize=7, ncol=3)
    a = ax[4]
    a.plot(t, c["depth_true"] * 1e3, label="true depth below the mouth [mm]")
    a.axhline(summary.get("hole_depth_m", 0.06) * 1e3, color="k", lw=0.5, ls=":")
    a.set_ylabel("depth [mm]")
    b = a.twinx()
    b.plot(t, c["contact_force"], color="C3", lw=0.8, label="contact force [N]")
    b.set_ylabel("contact force [N]", color="C3")
    a.set_xlabel("t [s]")
    a.legend(loc="upper left", fontsize=7)
    for stop in summary.get("stops", []):
        for x in ax:
            x.axvline(stop["t"], color="k", lw=0.6, ls="--")
        ax[1].annotate(f"stop: {stop['cause']}\n{stop['reference_travel_m'] * 1e3:.1f} mm",
                       (stop["t"], ax[1].get_ylim()[0]), fontsize=7, va="bottom")
    fig.tight_layout()
    out = os.path.join(session_dir, "teleop.png")
    fig.savefig(out, dpi=90)
    print(out)


if __name__ == "__main__":
    main()
