#!/usr/bin/env python3
"""Plots `samfov fov --sweep STEP --render DIR --json`'s objective over the yaw range.

Usage: plot_fov_sweep.py DIR/fov.json OUT.png
Top: the score (higher is better) with the current yaw and psi*; bottom: each cost term.
"""
import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main():
    if len(sys.argv) != 3:
        print(__doc__, file=sys.stderr)
        return 2
    with open(sys.argv[1]) as f:
        fov = json.load(f)
    sweep = [s for s in fov["sweep"] if s["feasible"]]
    psi = [s["psi_deg"] for s in sweep]
    fig, (ax0, ax1) = plt.subplots(2, 1, figsize=(9, 7), sharex=True)
    ax0.plot(psi, [s["score"] for s in sweep], "k-", lw=1.5, label="score")
    ax0.axvline(fov["psi_current_deg"], color="tab:red", ls="--", label="current yaw")
    ax0.axvline(fov["psi_star_deg"], color="tab:green", ls="-", label="psi* (%.1f deg)" % fov["psi_star_deg"])
    ax0.set_ylabel("score (higher is better)")
    ax0.legend(loc="lower left")
    ax0.grid(alpha=0.3)
    for name in sweep[0]["terms"]:
        values = [s["terms"][name] for s in sweep]
        if max(values) > 1e-9:
            ax1.plot(psi, values, lw=1.2, label=name)
    ax1.set_xlabel("base yaw psi [deg] (arm predicted, tool tip held)")
    ax1.set_ylabel("cost term")
    ax1.legend(fontsize=8, ncol=2)
    ax1.grid(alpha=0.3)
    fig.suptitle("samfov fov: view objective over the feasible yaw range (joystick frame %s)" % fov["joystick"]["frame"])
    fig.tight_layout()
    fig.savefig(sys.argv[2], dpi=110)
    return 0


if __name__ == "__main__":
    sys.exit(main())
