#!/usr/bin/python3
"""Plots of a `samfov eval` output folder (OUT/sequences/*/frames.csv).

Usage: /usr/bin/python3 tools/plot_eval.py OUT

Writes into OUT:
  errors.png      the tracker's box and hole errors against the ground truth over time
  visibility.png  per sequence and camera: tags seen, hole found, hole hidden by the arm
  fov_scores.png  cam0's FoV score at the recorded yaw against the optimizer's best
  error_hist.png  histograms of the box and hole errors (all sequences, per camera)
Exit 1 if OUT has no sequences.
"""
import csv
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def number(cell):
    try:
        return float(cell) if cell != "" else math.nan
    except ValueError:
        return math.nan


def load(path):
    with open(path) as f:
        reader = csv.reader(f)
        header = next(reader)
        header[0] = header[0].lstrip("#")
        rows = [dict(zip(header, r)) for r in reader]
    return rows


def main():
    if len(sys.argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    out = sys.argv[1]
    root = os.path.join(out, "sequences")
    seqs = sorted(d for d in os.listdir(root)) if os.path.isdir(root) else []
    data = {}
    for s in seqs:
        p = os.path.join(root, s, "frames.csv")
        if os.path.exists(p):
            data[s] = load(p)
    if not data:
        print("plot_eval: no sequences in %s" % root, file=sys.stderr)
        return 1

    # Errors over time (seconds from each sequence's first frame).
    fig, axes = plt.subplots(2, 1, figsize=(10, 6), sharex=True)
    for s, rows in data.items():
        if not rows:
            continue
        t0 = int(rows[0]["timestamp [ns]"])
        for cam, style in (("cam0", "-"), ("cam1", "--")):
            sel = [r for r in rows if r["camera"] == cam]
            t = [(int(r["timestamp [ns]"]) - t0) * 1e-9 for r in sel]
            for ax, col in zip(axes, ("box_error [m]", "hole_error [m]")):
                ax.plot(t, [1e3 * number(r[col]) for r in sel], style, lw=1,
                        label="%s %s" % (s, cam))
    axes[0].set_ylabel("box error [mm]")
    axes[1].set_ylabel("hole error [mm]")
    axes[1].set_xlabel("time [s] (from the first frame)")
    axes[0].set_title("Tracker estimate against the ground truth (in W), after each frame")
    for ax in axes:
        ax.grid(True, alpha=0.3)
    axes[0].legend(fontsize=7, loc="upper right")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "errors.png"), dpi=110)
    plt.close(fig)

    # Visibility timeline.
    lanes = [(s, cam) for s in data for cam in ("cam0", "cam1")
             if any(r["camera"] == cam for r in data[s])]
    fig, ax = plt.subplots(figsize=(10, 0.6 + 0.9 * len(lanes)))
    for i, (s, cam) in enumerate(lanes):
        rows = [r for r in data[s] if r["camera"] == cam]
        t0 = int(data[s][0]["timestamp [ns]"])
        t = [(int(r["timestamp [ns]"]) - t0) * 1e-9 for r in rows]
        y = len(lanes) - 1 - i
        ax.scatter([a for a, r in zip(t, rows) if int(r["n_tags"]) > 0],
                   [y + 0.25] * sum(1 for r in rows if int(r["n_tags"]) > 0), s=3, c="tab:blue",
                   label="tags seen" if i == 0 else None)
        ax.scatter([a for a, r in zip(t, rows) if r["hole_status"] == "found"],
                   [y] * sum(1 for r in rows if r["hole_status"] == "found"), s=3, c="tab:green",
                   label="hole found" if i == 0 else None)
        ax.scatter([a for a, r in zip(t, rows) if r["hole_occluded"] == "1"],
                   [y - 0.25] * sum(1 for r in rows if r["hole_occluded"] == "1"), s=3,
                   c="tab:red", label="hole hidden by a shape" if i == 0 else None)
    ax.set_yticks(range(len(lanes)))
    ax.set_yticklabels(["%s %s" % l for l in reversed(lanes)], fontsize=8)
    ax.set_xlabel("time [s] (from the first frame)")
    ax.set_title("Visibility per camera")
    ax.legend(fontsize=7, loc="upper right", markerscale=3)
    ax.grid(True, axis="x", alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "visibility.png"), dpi=110)
    plt.close(fig)

    # FoV scores.
    fig, ax = plt.subplots(figsize=(10, 4))
    for s, rows in data.items():
        sel = [r for r in rows if r["camera"] == "cam0" and r["fov_score"] != ""]
        if not sel:
            continue
        t0 = int(rows[0]["timestamp [ns]"])
        t = [(int(r["timestamp [ns]"]) - t0) * 1e-9 for r in sel]
        line, = ax.plot(t, [number(r["fov_score"]) for r in sel], lw=1,
                        label="%s: recorded yaw" % s)
        ax.plot(t, [number(r["fov_best_score"]) for r in sel], ":", lw=1.2,
                color=line.get_color(), label="%s: optimizer's best yaw" % s)
    ax.set_xlabel("time [s] (from the first frame)")
    ax.set_ylabel("FoV score (higher is better)")
    ax.set_title("cam0's view: the recorded yaw against the FoV optimizer's")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "fov_scores.png"), dpi=110)
    plt.close(fig)

    # Error histograms.
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.8))
    for ax, col, title in zip(axes, ("box_error [m]", "hole_error [m]"), ("box", "hole")):
        for cam in ("cam0", "cam1"):
            v = [1e3 * number(r[col]) for rows in data.values() for r in rows
                 if r["camera"] == cam and not math.isnan(number(r[col]))]
            if v:
                ax.hist(v, bins=40, alpha=0.6, label="%s (%d frames)" % (cam, len(v)))
        ax.set_xlabel("%s error [mm]" % title)
        ax.set_ylabel("frames")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle("Tracker error against the ground truth, all sequences")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "error_hist.png"), dpi=110)
    plt.close(fig)
    return 0


if __name__ == "__main__":
    sys.exit(main())
