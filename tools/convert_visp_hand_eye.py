#!/usr/bin/python3
"""Converts ViSP's Franka hand-eye data (datasets/third_party/visp-hand-eye) into the files
`samfov calib hand-eye|eye-to-hand` reads: a poses CSV and an intrinsics camera file.

Usage:
  /usr/bin/python3 tools/convert_visp_hand_eye.py [--src DIR] [--check]

  --src    the visp-hand-eye folder (default datasets/third_party/visp-hand-eye)
  --check  write nothing; exit 1 if a shipped file differs from what this script would write

It writes, into each of SRC/data-eye-in-hand and SRC/data-eye-to-hand:
  samfov_poses.csv   `image,tx,ty,tz,qx,qy,qz,qw`, one row per franka_image-i.png: ViSP's
                     franka_pose_rPe_i.yaml, the end effector e in the robot base r as
                     [tx ty tz tux tuy tuz] (m, theta-u in rad), as a unit quaternion with
                     qw >= 0. samfov reads these rows as T_B_H (H the body carrying the camera
                     or the target, B the frame the poses are in): here B = ViSP's r, H = e.
  samfov_camera.yaml OpenCV FileStorage intrinsics (src/samfov/perception/camera_io.hpp), no
                     extrinsics:
                     - eye-in-hand: franka_camera.xml (px py u0 v0, kud = 0).
                     - eye-to-hand: the intrinsics ViSP's published rMc was computed with
                       (px=601.0670 py=602.4187 u0=321.3921 v0=236.8026 kud=0.056637, from
                       ViSP's tutorial; the folder's franka_camera.xml is the eye-in-hand one).
                     ViSP's kud model u = u0 + px x (1 + kud r^2) (x, y the undistorted
                     normalised coordinates) is OpenCV's radtan with k1 = kud, k2 = p1 = p2 =
                     k3 = 0. Pixel convention: both use the centre of the top-left pixel as
                     (0, 0), so u0, v0 carry over unchanged.

Then, from the repository root (calib/README.md):
  build/bin/samfov calib hand-eye --images datasets/third_party/visp-hand-eye/data-eye-in-hand \\
      --poses datasets/third_party/visp-hand-eye/data-eye-in-hand/samfov_poses.csv \\
      --target calib/targets/visp_chessboard_9x6.yaml \\
      --camera datasets/third_party/visp-hand-eye/data-eye-in-hand/samfov_camera.yaml \\
      --out visp_eye_in_hand.yaml
"""

import argparse
import math
import os
import re
import sys
import xml.etree.ElementTree as ET

import yaml

# ViSP's tutorial intrinsics with distortion for the eye-to-hand images (see the module doc).
PUBLISHED_EYE_TO_HAND = {"px": 601.0670, "py": 602.4187, "u0": 321.3921, "v0": 236.8026,
                         "kud": 0.056637}


def read_visp_pose(path):
    """franka_pose_rPe_i.yaml: {rows: 6, cols: 1, data: [[tx], [ty], [tz], [tux], [tuy], [tuz]]}."""
    with open(path) as f:
        doc = yaml.safe_load(f)
    if doc.get("rows") != 6 or doc.get("cols") != 1 or len(doc.get("data", [])) != 6:
        sys.exit(f"{path}: expected rows: 6, cols: 1 and 6 data rows")
    return [float(row[0]) for row in doc["data"]]


def theta_u_to_quaternion(tu):
    """Unit quaternion (qx, qy, qz, qw), qw >= 0, of the rotation by |tu| about tu / |tu|."""
    angle = math.sqrt(sum(v * v for v in tu))
    if angle < 1e-12:
        return (0.0, 0.0, 0.0, 1.0)
    s = math.sin(angle / 2) / angle
    q = [tu[0] * s, tu[1] * s, tu[2] * s, math.cos(angle / 2)]
    if q[3] < 0:
        q = [-v for v in q]
    return tuple(q)


def read_visp_camera(path):
    """px, py, u0, v0, kud of franka_camera.xml's first model."""
    model = ET.parse(path).getroot().find("camera/model")
    if model is None:
        sys.exit(f"{path}: no camera/model element")
    out = {}
    for key in ("px", "py", "u0", "v0", "kud"):
        node = model.find(key)
        out[key] = float(node.text) if node is not None else 0.0
    cam = ET.parse(path).getroot().find("camera")
    out["width"] = int(cam.find("image_width").text)
    out["height"] = int(cam.find("image_height").text)
    return out


def fmt(v):
    return repr(float(v))


def camera_yaml(name, cam, source):
    k = [cam["px"], 0, cam["u0"], 0, cam["py"], cam["v0"], 0, 0, 1]
    d = [cam["kud"] + 0.0, 0, 0, 0, 0]  # + 0.0: ViSP's "-0" becomes 0
    return (
        "%YAML:1.0\n---\n"
        f"# Written by tools/convert_visp_hand_eye.py from {source}.\n"
        "# ViSP's kud (undistorted to distorted) is OpenCV's k1. Intrinsics only: samfov calib\n"
        "# hand-eye / eye-to-hand add the extrinsics. Data: GPL-2.0-or-later (ViSP), see ../README.md.\n"
        f"camera_name: {name}\n"
        f"image_width: {cam['width']}\nimage_height: {cam['height']}\n"
        "camera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n"
        f"   data: [ {', '.join(fmt(v) for v in k)} ]\n"
        "distortion_coefficients: !!opencv-matrix\n   rows: 1\n   cols: 5\n   dt: d\n"
        f"   data: [ {', '.join(fmt(v) for v in d)} ]\n")


def poses_csv(folder):
    images = sorted((f for f in os.listdir(folder) if re.fullmatch(r"franka_image-\d+\.png", f)),
                    key=lambda f: int(re.search(r"\d+", f).group()))
    if not images:
        sys.exit(f"{folder}: no franka_image-i.png")
    # No comment line: samfov's CSV reader takes the first line as the header.
    lines = ["image,tx,ty,tz,qx,qy,qz,qw"]
    for image in images:
        i = re.search(r"\d+", image).group()
        pose_file = os.path.join(folder, f"franka_pose_rPe_{i}.yaml")
        if not os.path.exists(pose_file):
            sys.exit(f"{pose_file}: missing (image {image} has no pose)")
        v = read_visp_pose(pose_file)
        q = theta_u_to_quaternion(v[3:])
        lines.append(",".join([image] + [f"{x:.9g}" for x in v[:3]] + [f"{x:.12f}" for x in q]))
    return "\n".join(lines) + "\n"


def main():
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--src", default=os.path.join(root, "datasets/third_party/visp-hand-eye"))
    parser.add_argument("--check", action="store_true")
    args = parser.parse_args()

    outputs = {}
    for sub, name in (("data-eye-in-hand", "visp_franka_eye_in_hand"),
                      ("data-eye-to-hand", "visp_franka_eye_to_hand")):
        folder = os.path.join(args.src, sub)
        outputs[os.path.join(folder, "samfov_poses.csv")] = poses_csv(folder)
        if sub == "data-eye-in-hand":
            cam = read_visp_camera(os.path.join(folder, "franka_camera.xml"))
            source = "franka_camera.xml"
        else:
            cam = dict(read_visp_camera(os.path.join(folder, "franka_camera.xml")))
            cam.update(PUBLISHED_EYE_TO_HAND)
            source = "the intrinsics of ViSP's published rMc (size: franka_camera.xml)"
        outputs[os.path.join(folder, "samfov_camera.yaml")] = camera_yaml(name, cam, source)

    stale = 0
    for path, text in outputs.items():
        if args.check:
            old = open(path).read() if os.path.exists(path) else None
            if old != text:
                print(f"{path}: differs from the converter's output")
                stale += 1
        else:
            with open(path, "w") as f:
                f.write(text)
            print(f"wrote {path}")
    return 1 if stale else 0


if __name__ == "__main__":
    sys.exit(main())
