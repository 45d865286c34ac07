#!/usr/bin/python3
"""The README's issue-10 figures from `samfov sim` run folders and a sim_campaign.py result.

Usage: /usr/bin/python3 tools/plot_issue10.py --runs DIR --campaign DIR --out docs/images
  DIR (runs) holds fig3_torque, fig3_torque_ideal, fig4_admittance, fig4_admittance_ideal,
  fig3_torque_no_imu (each a `samfov sim --out` folder); DIR (campaign) holds model-error.json
  (tools/sim_campaign.py model-error --out DIR). Writes
  realistic_vs_ideal.png   EE position deviation of Fig. 3 / 4, realistic beside ideal
  platform_tilt.png        roll and pitch during the Fig. 3 and 4 steps (with and without IMU)
  model_error_curve.png    coupling and total deviation, hierarchical vs naive, over model error
"""
import argparse
import csv
import json
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def read(folder):
    with open(os.path.join(folder, "log.csv"), newline="") as f:
        reader = csv.reader(f)
        header = [h.split(" [")[0] for h in next(reader)]
        data = np.array([[float(x) for x in row] for row in reader if row])
    with open(os.path.join(folder, "summary.json")) as f:
        summary = json.load(f)
    return {n: data[:, i] for i, n in enumerate(header)}, summary


def deviation_mm(log, summary):
    t = log["t"]
    i0 = int(np.searchsorted(t, summary["yaw_step_at_s"] - 1e-9))
    p = np.stack([log["ee_x"], log["ee_y"], log["ee_z"]], axis=1)
    d = np.linalg.norm(p - p[i0], axis=1) * 1e3
    d[: i0] = np.nan
    return t, d


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--runs", required=True)
    parser.add_argument("--campaign", required=True)
    parser.add_argument("--out", required=True)
    args = parser.parse_args()
    os.makedirs(args.out, exist_ok=True)

    fig, axes = plt.subplots(2, 2, figsize=(10, 6), sharex="col")
    for col, name in enumerate(["fig3_torque", "fig4_admittance"]):
        for row, variant in enumerate(["_ideal", ""]):
            log, summary = read(os.path.join(args.runs, name + variant))
            t, d = deviation_mm(log, summary)
            ax = axes[row][col]
            ax.plot(t, d * (1e3 if variant else 1.0), "k", lw=0.8)
            unit = "um" if variant else "mm"
            ax.set_ylabel(f"EE position dev. [{unit}]")
            label = "ideal loop" if variant else "realistic truth"
            ax.set_title(f"{name} ({label}): max {summary['ee_pos_dev_max_m'] * 1e3:.3g} mm",
                         fontsize=9)
            ax.grid(True, alpha=0.3)
            ax2 = ax.twinx()
            ax2.plot(t, np.degrees(log["q0"]), color="tab:blue", lw=0.6, alpha=0.6)
            ax2.set_ylabel("yaw [deg]", color="tab:blue", fontsize=8)
        axes[1][col].set_xlabel("time [s]")
    fig.tight_layout()
    fig.savefig(os.path.join(args.out, "realistic_vs_ideal.png"), dpi=110)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(8, 3.5))
    for name, style in [("fig3_torque", "-"), ("fig4_admittance", "--"),
                        ("fig3_torque_no_imu", ":")]:
        log, _ = read(os.path.join(args.runs, name))
        ax.plot(log["t"], np.degrees(log["platform_roll"]), style, color="tab:red",
                label=f"{name} roll")
        ax.plot(log["t"], np.degrees(log["platform_pitch"]), style, color="tab:green",
                label=f"{name} pitch")
    ax.axhline(1.0, color="grey", lw=0.6)
    ax.axhline(-1.0, color="grey", lw=0.6)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("platform tilt [deg]")
    ax.set_title("suspended platform during the 50 deg step (limit: 1 deg)", fontsize=9)
    ax.legend(fontsize=7, ncol=3)
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(args.out, "platform_tilt.png"), dpi=110)
    plt.close(fig)

    with open(os.path.join(args.campaign, "model-error.json")) as f:
        rows = json.load(f)
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    for ax, metric in zip(axes, ["coupling_mm", "total_mm"]):
        for truth, observer, style in [("realistic", True, "-"), ("realistic", False, "--"),
                                       ("ideal", True, "-."), ("ideal", False, ":")]:
            sel = [r for r in rows if r["truth"] == truth and r["observer"] == observer]
            if not sel:
                continue
            x = np.arange(len(sel))
            tag = f"{truth}, observer {'on' if observer else 'off'}"
            ax.semilogy(x, [r["hierarchical"][metric] for r in sel], style, marker="o",
                        color="tab:blue", label="hierarchical, " + tag)
            ax.semilogy(x, [r["naive"][metric] for r in sel], style, marker="s",
                        color="tab:orange", label="naive, " + tag)
            ax.set_xticks(x)
            ax.set_xticklabels([r["point"] for r in sel], rotation=60, ha="right", fontsize=7)
        ax.set_ylabel(metric.replace("_mm", "") + " deviation [mm]")
        ax.grid(True, which="both", alpha=0.3)
    axes[0].legend(fontsize=6)
    axes[0].set_title("coupling (quasi-static shift removed)", fontsize=9)
    axes[1].set_title("total (max from the pose at the step)", fontsize=9)
    fig.tight_layout()
    fig.savefig(os.path.join(args.out, "model_error_curve.png"), dpi=110)
    plt.close(fig)
    print("plot_issue10.py: wrote realistic_vs_ideal.png, platform_tilt.png, "
          "model_error_curve.png in " + args.out)


if __name__ == "__main__":
    main()
