#!/usr/bin/python3
"""Runs a peg-in-hole mission over many seeds and base modes and tabulates every seed's result.

Usage:
  /usr/bin/python3 tools/mission_campaign.py [--samfov build/bin/samfov] [--seeds 10]
      [--modes torque admittance] [--jobs 2] [--out runs/mission_campaign] [--check 9]

For each mode it runs datasets/missions/peg_in_hole_errors_<mode>.yaml (model error, noise and
calibration error) with --seed 1..N, no video, and writes OUT/campaign.md and OUT/campaign.json:
one row per seed (success, failure reason, depth reached, peak contact force, retries, tracker
errors at insert, the insertion frame's lateral error, wall time). --resume keeps finished seeds. With --check K it exits 1 unless at least K seeds of every mode
succeeded. Exit 2 on a usage or tool error.
"""
import argparse
import concurrent.futures
import json
import os
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def run_one(samfov, mode, seed, out, resume):
    mission = os.path.join(ROOT, "datasets", "missions", f"peg_in_hole_errors_{mode}.yaml")
    run_dir = os.path.join(out, mode, f"seed{seed:02d}")
    summary_path = os.path.join(run_dir, "summary.json")
    if resume and os.path.exists(summary_path):
        return summarise(mode, seed, summary_path)
    cmd = [samfov, "run", mission, "--out", run_dir, "--seed", str(seed), "--no-video",
           "--no-plot", "--quiet"]
    proc = subprocess.run(cmd, capture_output=True, text=True)
    if proc.returncode not in (0, 3) or not os.path.exists(summary_path):
        return {"mode": mode, "seed": seed, "success": False,
                "failure_reason": "samfov run exited %d: %s" % (proc.returncode,
                                                                proc.stderr.strip()[-200:])}
    return summarise(mode, seed, summary_path)


def summarise(mode, seed, summary_path):
    with open(summary_path) as f:
        s = json.load(f)
    return {"mode": mode, "seed": seed, "success": s["success"],
            "failure_reason": s["failure_reason"], "depth_fraction": s["depth_fraction"],
            "peak_contact_force_N": s["peak_contact_force_N"], "retries": s["retries"],
            "box_error_mm": (s["tracker_error_at_insert_m"]["box"] or float("nan")) * 1e3,
            "hole_error_mm": (s["tracker_error_at_insert_m"]["hole"] or float("nan")) * 1e3,
            "insertion_lateral_error_mm": (s.get("insertion_lateral_error_m") or float("nan")) * 1e3,
            "sim_time_s": s["sim_time_s"], "wall_time_s": s["wall_time_s"],
            "false_hole_frames": s["false_hole_frames"]}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--samfov", default=os.path.join(ROOT, "build", "bin", "samfov"))
    ap.add_argument("--seeds", type=int, default=10)
    ap.add_argument("--modes", nargs="+", default=["torque", "admittance"])
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--out", default=os.path.join(ROOT, "runs", "mission_campaign"))
    ap.add_argument("--check", type=int, default=None)
    ap.add_argument("--resume", action="store_true",
                    help="keep the seeds whose summary.json exists in OUT")
    args = ap.parse_args()
    if not os.access(args.samfov, os.X_OK):
        sys.stderr.write(f"mission_campaign.py: error: {args.samfov} is not executable\n")
        return 2
    # Seeds interleaved across the modes, so a campaign cut short still covers every mode.
    jobs = [(m, s) for s in range(1, args.seeds + 1) for m in args.modes]
    with concurrent.futures.ThreadPoolExecutor(max_workers=args.jobs) as pool:
        rows = list(pool.map(lambda j: run_one(args.samfov, j[0], j[1], args.out, args.resume), jobs))
    os.makedirs(args.out, exist_ok=True)
    with open(os.path.join(args.out, "campaign.json"), "w") as f:
        json.dump(rows, f, indent=2)
    lines = ["| mode | seed | success | depth | peak force [N] | retries | box err [mm] | "
             "hole err [mm] | insertion err [mm] | false holes | sim [s] | wall [s] | failure |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append("| {mode} | {seed} | {ok} | {d} | {f} | {rt} | {be} | {he} | {ie} | {fh} | {st} | "
                     "{wt} | {why} |".format(
                         mode=r["mode"], seed=r["seed"], ok="yes" if r["success"] else "no",
                         d="%.0f %%" % (100 * r.get("depth_fraction", 0.0)),
                         f="%.1f" % r.get("peak_contact_force_N", float("nan")),
                         rt=r.get("retries", "-"), be="%.1f" % r.get("box_error_mm", float("nan")),
                         he="%.1f" % r.get("hole_error_mm", float("nan")),
                         ie="%.1f" % r.get("insertion_lateral_error_mm", float("nan")),
                         fh=r.get("false_hole_frames", "-"),
                         st="%.1f" % r.get("sim_time_s", float("nan")),
                         wt="%.0f" % r.get("wall_time_s", float("nan")),
                         why=r["failure_reason"] or ""))
    ok = {m: sum(1 for r in rows if r["mode"] == m and r["success"]) for m in args.modes}
    lines.append("")
    for m in args.modes:
        lines.append(f"{m}: {ok[m]} of {args.seeds} succeeded")
    text = "\n".join(lines) + "\n"
    with open(os.path.join(args.out, "campaign.md"), "w") as f:
        f.write(text)
    print(text)
    if args.check is not None and any(ok[m] < args.check for m in args.modes):
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
