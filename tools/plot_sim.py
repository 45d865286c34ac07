#!/usr/bin/python3
"""Plots a `samfov sim` run folder like the paper's Fig. 3 and 4.

Usage: /usr/bin/python3 tools/plot_sim.py RUN_DIR [--title TEXT]

Reads RUN_DIR/log.csv (header `name [unit]`) and RUN_DIR/summary.json, writes
  RUN_DIR/fig.png         three stacked panels: base orientation, EE position deviation,
                          EE orientation deviation (the paper's layout)
  RUN_DIR/base_yaw.png, RUN_DIR/ee_pos_dev.png, RUN_DIR/ee_rot_dev.png   the same panels alone
  RUN_DIR/platform_tilt.png  roll and pitch of the suspended platform (log columns
                          platform_roll, platform_pitch; when the platform tilts)
Deviations are from the true EE pose at yaw_step_at_s (the first logged row at or after it).
Uses matplotlib's non-interactive Agg backend; exits non-zero with a one-line message on error.
"""
import argparse
import csv
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def fail(message):
    sys.stderr.write("plot_sim.py: error: " + message + "\n")
    sys.exit(1)


def read_log(path):
    try:
        with open(path, newline="") as f:
            reader = csv.reader(f)
            header = next(reader)
            rows = [[float(x) for x in row] for row in reader if row]
    except OSError as e:
        fail(f"{path}: cannot read ({e.strerror})")
    except (StopIteration, ValueError) as e:
        fail(f"{path}: malformed log ({e})")
    names = [h.split(" [")[0].strip() for h in header]
    if not rows:
        fail(f"{path}: no data rows")
    data = np.array(rows)
    return {name: data[:, i] for i, name in enumerate(names)}


def quat_to_matrix(w, x, y, z):
    n = math.sqrt(w * w + x * x + y * y + z * z)
    w, x, y, z = w / n, x / n, y / n, z / n
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
    ])


def rotation_vector(R):
    """theta * u of a rotation matrix (log map)."""
    c = max(-1.0, min(1.0, (np.trace(R) - 1.0) / 2.0))
    theta = math.acos(c)
    v = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    if theta < 1e-9:
        return 0.5 * v
    return theta / (2.0 * math.sin(theta)) * v


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run_dir")
    parser.add_argument("--title", default=None)
    args = parser.parse_args()

    log = read_log(os.path.join(args.run_dir, "log.csv"))
    summary_path = os.path.join(args.run_dir, "summary.json")
    try:
        with open(summary_path) as f:
            summary = json.load(f)
    except (OSError, ValueError) as e:
        fail(f"{summary_path}: cannot read ({e})")

    for key in ("t", "q0", "yaw_des", "ee_x", "ee_qw"):
        if key not in log:
            fail(f"log.csv: missing column '{key}'")
    t = log["t"]
    step_at = float(summary.get("yaw_step_at_s", 1.0))
    i0 = int(np.searchsorted(t, step_at - 1e-9))
    i0 = min(i0, len(t) - 1)

    # A held tool: deviation from its pose at the step, dp in W and theta*u = log(R_WE(step)^T
    # R_WE) in E at the step. A moving tool (ee_target): tracking error against the reference,
    # dp = p - p_des in W and theta*u = log(R_WEd^T R_WE) in the reference frame Ed.
    moving = summary.get("ee_reference") == "moving" and "ee_des_x" in log
    p = np.stack([log["ee_x"], log["ee_y"], log["ee_z"]], axis=1)
    R = [quat_to_matrix(log["ee_qw"][k], log["ee_qx"][k], log["ee_qy"][k], log["ee_qz"][k])
         for k in range(len(t))]
    if moving:
        p_ref = np.stack([log["ee_des_x"], log["ee_des_y"], log["ee_des_z"]], axis=1)
        R_ref = [quat_to_matrix(log["ee_des_qw"][k], log["ee_des_qx"][k], log["ee_des_qy"][k],
                                log["ee_des_qz"][k]) for k in range(len(t))]
    else:
        p_ref = np.repeat(p[i0:i0 + 1], len(t), axis=0)
        R_ref = [R[i0]] * len(t)
    dp_mm = (p - p_ref) * 1000.0
    drot_deg = np.array([np.degrees(rotation_vector(R_ref[k].T @ R[k])) for k in range(len(t))])
    if not moving:
        before = t < step_at - 1e-9
        dp_mm[before] = np.nan
        drot_deg[before] = np.nan
    pos_max_mm = 1000.0 * float(summary.get("ee_pos_err_max_m" if moving else "ee_pos_dev_max_m")
                                or 0.0)
    rot_max_deg = float(summary.get("ee_rot_err_max_deg" if moving else "ee_rot_dev_max_deg")
                        or 0.0)
    pos_label = "EE tracking error, in W [mm]" if moving else "EE position dev., in W [mm]"
    rot_label = ("EE orientation error, in $E_d$ [deg]" if moving
                 else "EE orientation dev., in E at step [deg]")

    title = args.title or "{} / {}: {}".format(
        summary.get("mode", "?"), summary.get("controller", "?"),
        os.path.basename(summary.get("scenario", args.run_dir)))
    settle = summary.get("yaw_settle_time_s")
    settle_text = f"2 % settle {settle:.2f} s" if isinstance(settle, (int, float)) else "not settled"
    if abs(float(summary.get("yaw_step_deg") or 0.0)) < 1e-9:
        settle_text = "yaw held, no step"

    def panel_yaw(ax):
        ax.plot(t, np.degrees(log["q0"]), label="yaw $q_0$")
        ax.plot(t, np.degrees(log["yaw_des"]), "--", label="shaped reference")
        if "yaw_target" in log:
            ax.plot(t, np.degrees(log["yaw_target"]), ":", color="grey", label="set-point")
        ax.set_ylabel("base yaw, about W's z [deg]")
        ax.set_title(f"{title}  ({settle_text})", fontsize=9)
        ax.legend(loc="lower right", fontsize=8)
        ax.grid(True, alpha=0.3)

    def panel_pos(ax):
        for k, axis in enumerate("xyz"):
            ax.plot(t, dp_mm[:, k], label=f"$\\Delta {axis}$")
        ax.plot(t, np.linalg.norm(dp_mm, axis=1), "k", lw=0.8, label="norm")
        ax.set_ylabel(pos_label, fontsize=8)
        what = "p - p_des" if moving else "p - p(step)"
        ax.set_title("{}: max {:.3g} mm".format(what, pos_max_mm), fontsize=8)
        ax.legend(loc="upper right", fontsize=8, ncol=4)
        ax.grid(True, alpha=0.3)

    def panel_rot(ax):
        for k, axis in enumerate("xyz"):
            ax.plot(t, drot_deg[:, k], label=f"$\\theta u_{axis}$")
        ax.plot(t, np.linalg.norm(drot_deg, axis=1), "k", lw=0.8, label="angle")
        ax.set_ylabel(rot_label, fontsize=8)
        what = "log(R_des^T R)" if moving else "log(R(step)^T R)"
        ax.set_title("$\\theta u$ = {}: max {:.3g} deg".format(what, rot_max_deg), fontsize=8)
        ax.legend(loc="upper right", fontsize=8, ncol=4)
        ax.grid(True, alpha=0.3)

    def panel_tilt(ax):
        ax.plot(t, np.degrees(log["platform_roll"]), label="roll")
        ax.plot(t, np.degrees(log["platform_pitch"]), label="pitch")
        ax.set_ylabel("platform tilt [deg]")
        ax.set_title("max |roll| {:.2f} deg, |pitch| {:.2f} deg".format(
            float(summary.get("platform_roll_max_deg") or 0.0),
            float(summary.get("platform_pitch_max_deg") or 0.0)), fontsize=8)
        ax.legend(loc="upper right", fontsize=8, ncol=2)
        ax.grid(True, alpha=0.3)

    panels = [("base_yaw.png", panel_yaw), ("ee_pos_dev.png", panel_pos),
              ("ee_rot_dev.png", panel_rot)]
    tilted = ("platform_roll" in log and "platform_pitch" in log and
              (np.any(log["platform_roll"] != 0.0) or np.any(log["platform_pitch"] != 0.0)))
    fig, axes = plt.subplots(3, 1, figsize=(7.5, 8.0), sharex=True)
    for ax, (_, draw) in zip(axes, panels):
        draw(ax)
    axes[-1].set_xlabel("time [s]")
    fig.tight_layout()
    fig.savefig(os.path.join(args.run_dir, "fig.png"), dpi=120)
    plt.close(fig)
    if tilted:
        panels.append(("platform_tilt.png", panel_tilt))
    for name, draw in panels:
        fig, ax = plt.subplots(figsize=(7.5, 3.0))
        draw(ax)
        ax.set_xlabel("time [s]")
        fig.tight_layout()
        fig.savefig(os.path.join(args.run_dir, name), dpi=120)
        plt.close(fig)
    print("plot_sim.py: wrote fig.png, " + ", ".join(name for name, _ in panels) + " in "
          + args.run_dir)


if __name__ == "__main__":
    main()
