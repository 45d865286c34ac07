#!/usr/bin/python3
"""Campaigns of `samfov sim` runs behind the README's tables (issue 10).

Usage: /usr/bin/python3 tools/sim_campaign.py CAMPAIGN [--samfov BIN] [--out DIR] [--quick]
  margin       largest command latency (periods) at which the Fig. 3 step stays stable, on the
               realistic truth and on the idealised loop with only the delay added
  gains        the K_D (and K_P/K_O) scale range that is stable with 1 period of delay
  model-error  hierarchical vs naive over model error (mass and inertia, COM offsets, friction),
               with and without the disturbance observer: coupling and total deviation
  timestep     control period 1 / 0.5 ms x physics substeps 4 / 16 (the Fig. 3/4 figures)
  all          every campaign above
--quick runs a short sample (CI); --check (margin) exits non-zero unless the Fig. 3 step is
stable with 1 and 2 periods of command latency on both loops. Each run is the Fig. 3 scenario (datasets/scenarios) with the
campaign's overrides; results print as Markdown tables and land in DIR/<campaign>.json.

"Stable" means: no non-finite step, no safe-fallback or saturation status, the tool within
10 mm and 2 deg of its pose at the step, and no torque at 90 % of a limit.
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SCENARIOS = os.path.join(ROOT, "datasets", "scenarios")
EFFORT = [200, 176, 176, 100, 100, 100, 38, 38]  # models/sam.urdf, Nm


def base_scenario(name):
    lines = []
    with open(os.path.join(SCENARIOS, name + ".yaml")) as f:
        for line in f:
            if line.startswith(("gains:", "description:", "#")):
                continue
            lines.append(line.rstrip("\n"))
    return "\n".join(lines) + "\n"


def run(args, name, scenario_text, tag):
    folder = os.path.join(args.out, tag)
    os.makedirs(folder, exist_ok=True)
    path = os.path.join(folder, "scenario_in.yaml")
    with open(path, "w") as f:
        f.write(scenario_text)
    cmd = [args.samfov, "sim", path, "--out", folder, "--no-plot", "--quiet"]
    proc = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if proc.returncode != 0:
        sys.exit(f"sim_campaign.py: {' '.join(cmd)} failed: {proc.stderr.strip()}")
    with open(os.path.join(folder, "summary.json")) as f:
        return json.load(f)


def stable(s):
    counts = s.get("status_counts", {})
    bad = sum(v for k, v in counts.items() if k != "ok" and k != "damped_near_singular")
    tau_ok = all(t < 0.9 * e for t, e in zip(s["tau_abs_max"][1:], EFFORT[1:]))
    return (s["nonfinite_count"] == 0 and bad == 0 and s["ee_pos_dev_max_m"] < 0.01 and
            s["ee_rot_dev_max_deg"] < 2.0 and tau_ok)


def yaml_gains(extra):
    return "gains: {yaw: {feedforward: false}%s}\n" % ((", " + extra) if extra else "")


def margin(args):
    base = base_scenario("fig3_torque")
    latencies = [0, 1, 2, 3] if args.quick else list(range(0, 13))
    rows = []
    for truth, sim in [("realistic", "sim: {command_latency_periods: %d}"),
                       ("ideal + delay", "sim: {ideal: true, command_latency_periods: %d}")]:
        for n in latencies:
            s = run(args, "fig3", base + yaml_gains("") + (sim % n) + "\n", f"margin_{truth[:5]}_{n}")
            rows.append({"truth": truth, "latency": n, "stable": stable(s),
                         "ee_pos_dev_max_mm": s["ee_pos_dev_max_m"] * 1e3,
                         "ee_rot_dev_max_deg": s["ee_rot_dev_max_deg"],
                         "settle_s": s["yaw_settle_time_s"]})
    print("| truth | command latency (periods) | stable | EE dev max | EE rot max | yaw settle |")
    print("|---|---|---|---|---|---|")
    for r in rows:
        settle = "never" if r["settle_s"] is None else "%.2f s" % r["settle_s"]
        print(f"| {r['truth']} | {r['latency']} | {'yes' if r['stable'] else 'no'} | "
              f"{r['ee_pos_dev_max_mm']:.3g} mm | {r['ee_rot_dev_max_deg']:.3g} deg | {settle} |")
    for truth in ("realistic", "ideal + delay"):
        largest = -1
        for r in rows:
            if r["truth"] != truth:
                continue
            if not r["stable"]:
                break
            largest = r["latency"]
        print(f"largest stable latency ({truth}): {largest} periods")
        if args.check and largest < 2:
            sys.exit(f"sim_campaign.py: the Fig. 3 step is not stable with 1 and 2 periods of "
                     f"latency ({truth}: largest stable {largest})")
    return rows


def gains(args):
    base = base_scenario("fig3_torque")
    kd = [80, 60, 66, 1.5, 2, 0.12]
    k = [1000, 1000, 1000, 60, 60, 25]
    scales = [0.25, 0.5, 1, 2, 3] if args.quick else [0.1, 0.2, 0.3, 0.35, 0.5, 0.7, 1, 1.4, 2,
                                                        2.8, 4]
    rows = []
    for what in ("K_D", "K_P and K_O"):
        for x in scales:
            if what == "K_D":
                ee = "ee: {K_D: [%s]}" % ", ".join("%g" % (v * x) for v in kd)
            else:
                ee = "ee: {K_P: [%s], K_O: [%s]}" % (", ".join("%g" % (v * x) for v in k[:3]),
                                                   ", ".join("%g" % (v * x) for v in k[3:]))
            for truth, sim in [("realistic", ""), ("ideal + 1 period",
                                                   "sim: {ideal: true, command_latency_periods: 1}\n")]:
                s = run(args, "fig3", base + yaml_gains(ee) + sim, f"gains_{what[:3]}_{x}_{truth[:5]}")
                rows.append({"gain": what, "scale": x, "truth": truth, "stable": stable(s),
                             "ee_pos_dev_max_mm": s["ee_pos_dev_max_m"] * 1e3,
                             "ee_rot_dev_max_deg": s["ee_rot_dev_max_deg"]})
    print("| scaled gain | scale | truth | stable | EE dev max | EE rot max |")
    print("|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['gain']} | {r['scale']:g} | {r['truth']} | {'yes' if r['stable'] else 'no'} | "
              f"{r['ee_pos_dev_max_mm']:.3g} mm | {r['ee_rot_dev_max_deg']:.3g} deg |")
    return rows


def model_error(args):
    base = base_scenario("fig3_torque")
    points = [("nominal", "")]
    masses = [0.5, 2, 10] if args.quick else [0.5, 1, 2, 5, 10]
    for e in masses:
        points.append((f"mass+inertia {e:g} %", "mass_scale: %g, inertia_scale: %g" %
                       (1 + e / 100, 1 + e / 100)))
    if not args.quick:
        for c in [0.25, 0.5, 1.0]:
            points.append((f"COM {c:g} cm", "com_offset_random_m: %g, seed: 1" % (c / 100)))
        for fr in [0.25, 0.5, 1.0]:
            points.append((f"friction +{fr:g} Nm", "friction: %g" % fr))
    points.append(("10 % mass + 1 cm COM", "mass_scale: 1.1, com_offset_random_m: 0.01, seed: 1"))
    truths = [("realistic", "")] if args.quick else [("realistic", ""),
                                                    ("ideal", "sim: {ideal: true}\n")]
    rows = []
    for truth, sim in truths:
        for label, err in points:
            for observer in (True, False):
                result = {"truth": truth, "point": label, "observer": observer}
                for controller in ("hierarchical", "naive"):
                    text = base.replace("controller: hierarchical", "controller: " + controller)
                    text += yaml_gains("" if observer else "observer: {enabled: false}")
                    if err:
                        text += "model_error: {%s}\n" % err
                    text += sim
                    tag = f"me_{truth}_{label}_{observer}_{controller}".replace(" ", "_")
                    tag = tag.replace("%", "pc").replace("+", "p")
                    s = run(args, "fig3", text, tag)
                    result[controller] = {"coupling_mm": s["ee_pos_coupling_max_m"] * 1e3,
                                          "total_mm": s["ee_pos_dev_max_m"] * 1e3,
                                          "static_mm": s["ee_pos_dev_static_m"] * 1e3}
                h, n = result["hierarchical"], result["naive"]
                result["ratio_coupling"] = n["coupling_mm"] / max(h["coupling_mm"], 1e-12)
                result["ratio_total"] = n["total_mm"] / max(h["total_mm"], 1e-12)
                rows.append(result)
    print("| truth | model error | observer | coupling hier / naive (ratio) | "
          "total hier / naive (ratio) |")
    print("|---|---|---|---|---|")
    for r in rows:
        h, n = r["hierarchical"], r["naive"]
        print(f"| {r['truth']} | {r['point']} | {'on' if r['observer'] else 'off'} | "
              f"{h['coupling_mm']:.3g} / {n['coupling_mm']:.3g} mm ({r['ratio_coupling']:.1f}x) | "
              f"{h['total_mm']:.3g} / {n['total_mm']:.3g} mm ({r['ratio_total']:.1f}x) |")
    return rows


def timestep(args):
    rows = []
    cases = [(1e-3, 4, 1), (1e-3, 16, 1), (5e-4, 4, 2), (5e-4, 16, 2)]
    if args.quick:
        cases = cases[:2]
    for name in ("fig3_torque", "fig4_admittance"):
        base = base_scenario(name)
        for dt, sub, lat in cases:
            # the latency stays 1 ms (FRI's cycle) at either period; log every 5 ms
            text = base.replace("log_decimation: 5", "log_decimation: %d" % round(5e-3 / dt))
            text += yaml_gains("")
            text += ("sim: {control_period_s: %g, substeps: %d, command_latency_periods: %d}\n" %
                     (dt, sub, lat))
            s = run(args, name, text, f"ts_{name}_{dt}_{sub}")
            rows.append({"scenario": name, "dt_ms": dt * 1e3, "substeps": sub,
                         "ee_pos_dev_max_mm": s["ee_pos_dev_max_m"] * 1e3,
                         "ee_rot_dev_max_deg": s["ee_rot_dev_max_deg"],
                         "settle_s": s["yaw_settle_time_s"],
                         "roll_max_deg": s["platform_roll_max_deg"],
                         "pitch_max_deg": s["platform_pitch_max_deg"]})
    print("| scenario | control period | substeps | EE dev max | EE rot max | yaw settle | "
          "roll / pitch max |")
    print("|---|---|---|---|---|---|---|")
    for r in rows:
        settle = "never" if r["settle_s"] is None else "%.2f s" % r["settle_s"]
        print(f"| {r['scenario']} | {r['dt_ms']:g} ms | {r['substeps']} | "
              f"{r['ee_pos_dev_max_mm']:.3g} mm | {r['ee_rot_dev_max_deg']:.3g} deg | {settle} | "
              f"{r['roll_max_deg']:.2f} / {r['pitch_max_deg']:.2f} deg |")
    return rows


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("campaign", choices=["margin", "gains", "model-error", "timestep", "all"])
    parser.add_argument("--samfov", default=os.path.join(ROOT, "build", "bin", "samfov"))
    parser.add_argument("--out", default=None)
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--check", action="store_true")
    args = parser.parse_args()
    if args.out is None:
        args.out = tempfile.mkdtemp(prefix="samfov_campaign_")
    os.makedirs(args.out, exist_ok=True)
    campaigns = {"margin": margin, "gains": gains, "model-error": model_error,
                 "timestep": timestep}
    names = list(campaigns) if args.campaign == "all" else [args.campaign]
    for name in names:
        print(f"## {name}")
        rows = campaigns[name](args)
        with open(os.path.join(args.out, name + ".json"), "w") as f:
            json.dump(rows, f, indent=1)
    print(f"(runs in {args.out})")


if __name__ == "__main__":
    main()
