#!/usr/bin/python3
"""Plots a `samfov run` mission folder.

Usage: /usr/bin/python3 tools/plot_run.py RUN_DIR

Reads RUN_DIR/log.csv (header `name [unit]`, last column the mission state) and
RUN_DIR/summary.json, writes
  RUN_DIR/mission.png       five stacked panels over time: mission state, base yaw (reference and
                            target), contact force on the peg (true) with the axial force the
                            impedance implies, insertion depth (true and believed), and
                            visibility (cam0's tags, the hole seen by cam0/cam1, the FoV score)
  RUN_DIR/tool_path.png     the true tool-tip path in W (top view and side view) with the
                            true hole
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

STATES = ["search", "observe", "fov_adjust", "approach", "align", "insert", "verify",
          "retract", "done", "failed"]


def fail(message):
    sys.stderr.write("plot_run.py: error: " + message + "\n")
    sys.exit(1)


def load(run_dir):
    path = os.path.join(run_dir, "log.csv")
    try:
        with open(path, newline="") as f:
            rows = list(csv.reader(f))
    except OSError as e:
        fail(f"{path}: {e.strerror}")
    if len(rows) < 2:
        fail(f"{path}: no data rows")
    names = [h.split(" [")[0] for h in rows[0]]
    cols = {}
    for i, name in enumerate(names[:-1]):
        cols[name] = np.array([float(r[i]) if r[i] not in ("", "nan") else np.nan
                               for r in rows[1:]])
    cols["state"] = [r[-1] for r in rows[1:]]
    return cols


def main():
    if len(sys.argv) != 2:
        fail("usage: plot_run.py RUN_DIR")
    run_dir = sys.argv[1]
    c = load(run_dir)
    try:
        with open(os.path.join(run_dir, "summary.json")) as f:
            summary = json.load(f)
    except (OSError, ValueError) as e:
        fail(f"summary.json: {e}")
    t = c["t"]
    title = ("mission %s: %s" % (os.path.basename(summary.get("mission", "")),
                                 "success" if summary.get("success")
                                 else "FAILED (%s)" % summary.get("failure_reason", "")))

    fig, ax = plt.subplots(5, 1, figsize=(10, 12), sharex=True)
    idx = [STATES.index(s) if s in STATES else -1 for s in c["state"]]
    ax[0].step(t, idx, where="post", color="k")
    ax[0].set_yticks(range(len(STATES)))
    ax[0].set_yticklabels(STATES, fontsize=8)
    ax[0].set_ylabel("state")
    ax[0].set_title(title)
    ax[1].plot(t, np.degrees(c["q0"]), label="base yaw (true)")
    ax[1].plot(t, np.degrees(c["yaw_des"]), "--", label="shaped reference")
    ax[1].plot(t, np.degrees(c["yaw_target"]), ":", label="target (FoV psi*)")
    ax[1].set_ylabel("yaw [deg]")
    ax[1].legend(fontsize=8, loc="best")
    ax[2].plot(t, c["contact_force"], label="|contact force| on the peg (true)")
    ax[2].plot(t, c["axial_force_est"], "--", label="axial force (impedance estimate)")
    ax[2].set_ylabel("force [N]")
    ax[2].legend(fontsize=8, loc="best")
    ax[3].plot(t, 1e3 * c["depth_true"], label="true")
    ax[3].plot(t, 1e3 * c["depth_believed"], "--", label="believed (hole estimate)")
    depth = summary.get("hole_depth_m", 0.0) * 1e3
    ax[3].axhline(depth, color="gray", lw=0.8, label="hole depth")
    ax[3].axhline(0.0, color="gray", lw=0.5, ls=":")
    ax[3].set_ylabel("tip depth [mm]")
    ax[3].set_ylim(min(-20.0, depth * -0.3), depth * 1.2)
    ax[3].legend(fontsize=8, loc="best")
    ax[4].plot(t, c["cam0_tags"], label="cam0 tags detected")
    ax[4].plot(t, c["cam0_hole"] + 0.05, label="cam0 hole found")
    ax[4].plot(t, c["cam1_hole"] - 0.05, label="cam1 hole found")
    ax4b = ax[4].twinx()
    ax4b.plot(t, c["fov_score"], "k:", label="FoV score (current yaw)")
    ax4b.set_ylabel("FoV score")
    ax[4].set_ylabel("visibility")
    ax[4].set_xlabel("t [s]")
    ax[4].legend(fontsize=8, loc="upper left")
    ax4b.legend(fontsize=8, loc="lower right")
    fig.tight_layout()
    fig.savefig(os.path.join(run_dir, "mission.png"), dpi=90)
    plt.close(fig)

    fig, ax = plt.subplots(1, 2, figsize=(11, 5))
    ax[0].plot(c["ee_x"], c["ee_y"])
    ax[0].set_xlabel("x_W [m]")
    ax[0].set_ylabel("y_W [m]")
    ax[0].set_title("tool tip, top view")
    ax[0].axis("equal")
    ax[1].plot(c["ee_x"], c["ee_z"])
    ax[1].set_xlabel("x_W [m]")
    ax[1].set_ylabel("z_W [m]")
    ax[1].set_title("tool tip, side view")
    ax[1].axis("equal")
    for a in ax:
        a.grid(True, lw=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(run_dir, "tool_path.png"), dpi=90)
    plt.close(fig)
    print("plot_run.py: wrote mission.png, tool_path.png in " + run_dir)


if __name__ == "__main__":
    main()
