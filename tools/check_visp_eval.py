#!/usr/bin/python3
"""Check: `samfov eval` on ViSP's AprilTag benchmark image scores its box pose against the truth.

Usage:
  /usr/bin/python3 tools/check_visp_eval.py [--samfov build/bin/samfov] [--keep DIR]

Converts datasets/third_party/visp-apriltag-benchmark-640x480 with tools/convert_visp_apriltag.py
into a temporary folder (or DIR with --keep), runs
  samfov eval CONVERTED --out CONVERTED_eval --scene CONVERTED/scene.yaml --no-plot --quiet
and asserts:
  - the conversion equals the shipped samfov_layout/ folder (text files byte for byte, the
    image pixel for pixel), so what ships is what the tool makes;
  - eval exits 0, or 3 with nothing skipped but the absent cam1 folder;
  - one frame, all five tags (ids 0-4) detected, the box measured, the hole out of view;
  - eval's projection of the true tag corners (features.csv: the truth through T_W_C = FK(q = 0)
    T_BS) equals ViSP's cMo_i projected with ViSP's intrinsics within 1e-3 px: the camera
    placement and the ViSP -> libapriltag tag-frame conversion are right;
  - the box error against the truth is below the bounds (BOUND_M, BOUND_DEG: about 4x what was
    measured when this check was written, 2.37 mm and 0.129 deg).
Prints the errors, and the error at each tag's centre implied by the box estimate.
Exit 0 on success, 1 on a failed check, 2 on a usage or tool error.
"""
import argparse
import csv
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "tools"))
import convert_visp_apriltag as conv  # noqa: E402

SHIPPED = os.path.join(conv.DEFAULT_SRC, "samfov_layout")
BOUND_M = 0.010
BOUND_DEG = 0.5


def read_rows(path):
    with open(path, newline="") as f:
        lines = f.read().splitlines()
    header = lines[0].lstrip("#").split(",")
    return [dict(zip(header, row)) for row in csv.reader(lines[1:]) if row]


def rotation_wxyz(q):
    w, x, y, z = q / np.linalg.norm(q)
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


def pose_of(row, prefix):
    t = [float(row["%s_%s [m]" % (prefix, a)]) for a in "xyz"]
    q = np.array([float(row["%s_q%s" % (prefix, a)]) for a in "wxyz"])
    return conv.pose(rotation_wxyz(q), t)


def compare_with_shipped(out, failures):
    if not os.path.isdir(SHIPPED):
        failures.append("%s is missing: run tools/convert_visp_apriltag.py" % SHIPPED)
        return
    for dirpath, _, names in os.walk(out):
        for name in names:
            rel = os.path.relpath(os.path.join(dirpath, name), out)
            shipped = os.path.join(SHIPPED, rel)
            if not os.path.exists(shipped):
                failures.append("shipped samfov_layout lacks %s" % rel)
            elif rel.endswith(".png"):
                if not np.array_equal(conv.read_png_gray(os.path.join(out, rel)),
                                      conv.read_png_gray(shipped)):
                    failures.append("shipped %s: other pixels than the conversion's" % rel)
            else:
                with open(os.path.join(out, rel), "rb") as a, open(shipped, "rb") as b:
                    if a.read() != b.read():
                        failures.append("shipped %s differs from the conversion's: rerun "
                                        "tools/convert_visp_apriltag.py" % rel)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--samfov", default=os.path.join(ROOT, "build", "bin", "samfov"))
    parser.add_argument("--keep", default=None, help="work in this folder and keep it")
    args = parser.parse_args()
    if not os.access(args.samfov, os.X_OK):
        print("check_visp_eval: no samfov binary at %s" % args.samfov, file=sys.stderr)
        return 2
    work = args.keep or tempfile.mkdtemp(prefix="visp_eval_")
    if args.keep:
        shutil.rmtree(work, ignore_errors=True)
        os.makedirs(work)
    data, out = os.path.join(work, "samfov_layout"), os.path.join(work, "eval")
    failures = []
    try:
        conv.convert(conv.DEFAULT_SRC, data, os.path.join(ROOT, "models", "sam.urdf"))
        compare_with_shipped(data, failures)
        cmd = [args.samfov, "eval", data, "--out", out, "--scene",
               os.path.join(data, "scene.yaml"), "--no-plot", "--quiet"]
        proc = subprocess.run(cmd, capture_output=True, text=True)
        if proc.returncode not in (0, 3) or not os.path.exists(os.path.join(out, "summary.json")):
            print("check_visp_eval: %s exited %d:\n%s" % (" ".join(cmd), proc.returncode,
                                                          proc.stderr), file=sys.stderr)
            return 2
        with open(os.path.join(out, "summary.json")) as f:
            summary = json.load(f)
        reasons = [(s["reason"], os.path.basename(s["file"])) for s in summary["skipped"]]
        if proc.returncode == 3 and reasons != [("missing_folder", "cam1")]:
            failures.append("eval skipped %s (expected only the absent cam1 folder)" % reasons)
        seq = os.path.join(out, "sequences", "samfov_layout")
        frames = read_rows(os.path.join(seq, "frames.csv"))
        if len(frames) != 1:
            failures.append("%d frames evaluated, expected 1" % len(frames))
            raise RuntimeError
        row = frames[0]
        if row["tag_ids"] != "0;1;2;3;4":
            failures.append("tags detected: '%s', expected 0;1;2;3;4" % row["tag_ids"])
        if row["box_measured"] != "1":
            failures.append("no box measurement")
            raise RuntimeError
        if row["hole_status"] != "not_found":
            failures.append("hole_status %s, expected not_found (the hole is out of view)" %
                            row["hole_status"])

        # The truth through eval's camera chain against ViSP's truth through ViSP's camera.
        fu, fv, cu, cv = conv.INTRINSICS
        flip = np.diag([1.0, -1.0, -1.0])
        features = {r["feature"]: (float(r["u [px]"]), float(r["v [px]"]))
                    for r in read_rows(os.path.join(seq, "features.csv"))
                    if r["feature"].startswith("tag")}
        worst_px = 0.0
        for i in conv.TAG_IDS:
            T = conv.read_cmo(os.path.join(conv.DEFAULT_SRC, "cMo_%d.txt" % i))
            h = conv.TAG_SIZE_M[i] / 2
            for k, (x, y) in enumerate([(-h, h), (h, h), (h, -h), (-h, -h)]):
                p = T[:3, :3] @ flip @ np.array([x, y, 0.0]) + T[:3, 3]
                uv = np.array([fu * p[0] / p[2] + cu, fv * p[1] / p[2] + cv])
                name = "tag%d.c%d" % (i, k)
                if name not in features:
                    failures.append("features.csv has no %s" % name)
                    continue
                worst_px = max(worst_px, float(np.linalg.norm(uv - features[name])))
        if worst_px > 1e-3:
            failures.append("eval's true tag corners are %.4f px from ViSP's cMo projection "
                            "(camera placement or tag frame wrong)" % worst_px)

        err_m = float(row["box_error [m]"])
        err_deg = float(row["box_error [deg]"])
        meas_m = float(row["box_measured_error [m]"])
        gt = read_rows(os.path.join(data, "groundtruth", "data.csv"))[0]
        T_true, T_est = pose_of(gt, "box"), pose_of(row, "box")
        scene_tags = {}
        T_C_O = conv.read_cmo(os.path.join(conv.DEFAULT_SRC, "cMo_0.txt"))
        for i in conv.TAG_IDS:
            T_C_tag = conv.read_cmo(os.path.join(conv.DEFAULT_SRC, "cMo_%d.txt" % i))
            scene_tags[i] = conv.inverse(T_C_O) @ T_C_tag
        per_tag = ["%d %.2f" % (i, 1e3 * np.linalg.norm((T_est @ T)[:3, 3] - (T_true @ T)[:3, 3]))
                   for i, T in scene_tags.items()]
        print("visp eval: 5 tags, box error %.2f mm %.3f deg (measured %.2f mm); error at each "
              "tag centre from the box estimate [id mm]: %s; true corners via eval's camera "
              "within %.1e px" % (1e3 * err_m, err_deg, 1e3 * meas_m, ", ".join(per_tag),
                                  worst_px))
        for name, value, bound, unit in (("box_error", err_m, BOUND_M, "m"),
                                         ("box_error", err_deg, BOUND_DEG, "deg"),
                                         ("box_measured_error", meas_m, BOUND_M, "m")):
            if not (value < bound):
                failures.append("%s %.6g %s, bound %g %s" % (name, value, unit, bound, unit))
    except conv.InputError as e:
        print("check_visp_eval: %s" % e, file=sys.stderr)
        return 2
    except RuntimeError:
        pass
    finally:
        if not args.keep:
            shutil.rmtree(work, ignore_errors=True)
    for f in failures:
        print("FAILED: %s" % f)
    print("check_visp_eval: %s" % ("FAILED" if failures else "passed"))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
