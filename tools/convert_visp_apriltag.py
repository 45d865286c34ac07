#!/usr/bin/python3
"""Converts ViSP's AprilTag benchmark image (datasets/third_party/visp-apriltag-benchmark-640x480)
into samfov's recorded-dataset layout (datasets/README.md), with a scene file, so that
`samfov eval` scores its multi-tag box pose against ViSP's true tag poses.

Usage:
  /usr/bin/python3 tools/convert_visp_apriltag.py [--src DIR] [--out DIR] [--urdf FILE]
      [--principal-point CX CY]

  --src   the ViSP folder (default datasets/third_party/visp-apriltag-benchmark-640x480)
  --out   the dataset folder to write (default SRC/samfov_layout); refused if it holds other files
  --urdf  the robot model whose platform frame carries the camera (default models/sam.urdf)
  --principal-point CX CY   replaces ViSP's (320, 240) in sensor.yaml: a sensitivity check of
          the pixel convention (samfov's is OpenCV's, the centre of the top-left pixel at (0, 0);
          ViSP's renderer does not say), e.g. 319.5 239.5; not for the shipped folder

Then:
  build/bin/samfov eval OUT --out /tmp/visp_eval --scene OUT/scene.yaml --no-plot

What it writes (every choice that is not ViSP's is samfov's, made here and documented):
  OUT/cam0/data.csv, OUT/cam0/data/<ns>.png   the one image, as 8-bit grey (ViSP's PNG is RGBA
                                              with R = G = B and alpha 255: the grey is exact)
  OUT/cam0/sensor.yaml   ViSP's camera: fx = fy = 700, cx = 320, cy = 240, no distortion;
                         mount_frame platform; T_BS puts the camera at W (0.40, 0, 1.55) m
                         (cam0's mount point in models/sam.urdf) looking horizontally along W's x
                         (x_C = -y_W, y_C = -z_W, z_C = x_W) at q = 0
  OUT/joints/data.csv    q = 0, qd = 0, 10 ms before and after the image
  OUT/groundtruth/data.csv  the true box pose T_W_O = T_W_C cMo_0: the box frame O is tag 0's
                         frame as ViSP gives it (origin at the tag centre, z out of the tag face,
                         towards the camera), which is samfov's box convention for a tag lying
                         face up on the box's top face (models/scene.yaml: such a tag has
                         T_O_tag rpy_deg [180, 0, 0]); the hole row is T_W_O T_O_H (see scene)
  OUT/scene.yaml         the five tags as one rigid layout in O, from the true poses:
                         T_O_tag_i = cMo_0^-1 cMo_i Rx(180 deg) (libapriltag's tag frame is
                         ViSP's rotated 180 deg about x, src/samfov/perception/tag_pose.hpp);
                         sizes 0.20 m (ids 0-2) and 0.10 m (ids 3, 4). The scene format needs a
                         box and a hole: the box is tag 0's 0.20 m square as a 1 cm plate, the
                         hole a 30 mm one 10 m along O's x, far outside the image (no hole exists
                         in this image; the hole detector reports it out of view).

ViSP's rotation matrices are stored in single precision; each is made exactly orthonormal (SVD)
before use. Numbers are written with 17 significant digits. Only numpy is needed (no PIL): the
PNG is decoded and encoded here with zlib. Exit 2 on a usage or input error.
"""
import argparse
import math
import os
import struct
import sys
import xml.etree.ElementTree as ET
import zlib

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DEFAULT_SRC = os.path.join(ROOT, "datasets", "third_party", "visp-apriltag-benchmark-640x480")

IMAGE = "tag36_11_640x480.png"
TAG_IDS = [0, 1, 2, 3, 4]
TAG_SIZE_M = {0: 0.20, 1: 0.20, 2: 0.20, 3: 0.10, 4: 0.10}
INTRINSICS = [700.0, 700.0, 320.0, 240.0]  # fu, fv, cu, cv (ViSP's README)
RESOLUTION = [640, 480]

T_IMAGE_NS = 1000000000010000000  # samfov's recording epoch 10^18 ns + 10 ms: 19 digits
JOINT_TIMES_NS = [T_IMAGE_NS - 10000000, T_IMAGE_NS + 10000000]

# The camera in the platform frame at q = 0: cam0's mount point of models/sam.urdf, looking
# horizontally along the platform's x.
P_PLATFORM_C = np.array([0.40, 0.0, -0.05])
R_PLATFORM_C = np.array([[0.0, 0.0, 1.0],
                         [-1.0, 0.0, 0.0],
                         [0.0, -1.0, 0.0]])
HOLE_CENTER_O = [10.0, 0.0, 0.0]
BOX_SIZE_M = [0.20, 0.20, 0.01]


class InputError(Exception):
    pass


# ---------------------------------------------------------------------------------------------
# Poses

def pose(R, t):
    T = np.eye(4)
    T[:3, :3] = R
    T[:3, 3] = t
    return T


def inverse(T):
    R, t = T[:3, :3], T[:3, 3]
    return pose(R.T, -R.T @ t)


def orthonormal(R):
    u, _, vt = np.linalg.svd(R)
    out = u @ vt
    if np.linalg.det(out) < 0:
        raise InputError("a rotation with determinant -1")
    return out


def rpy_from_rotation(R):
    """samfov's rpy (R = Rz(yaw) Ry(pitch) Rx(roll), src/samfov/core/rotation.cpp)."""
    pitch = math.atan2(-R[2, 0], math.hypot(R[0, 0], R[1, 0]))
    roll = math.atan2(R[2, 1], R[2, 2])
    yaw = math.atan2(R[1, 0], R[0, 0])
    return roll, pitch, yaw


def rotation_from_rpy(roll, pitch, yaw):
    cr, sr, cp, sp, cy, sy = (math.cos(roll), math.sin(roll), math.cos(pitch), math.sin(pitch),
                              math.cos(yaw), math.sin(yaw))
    Rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    Ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    Rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    return Rz @ Ry @ Rx


def quaternion_wxyz(R):
    """Unit quaternion (w, x, y, z) with w >= 0, as samfov writes them."""
    m = R
    tr = np.trace(m)
    if tr > 0:
        s = 2.0 * math.sqrt(tr + 1.0)
        q = [0.25 * s, (m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s]
    elif m[0, 0] > m[1, 1] and m[0, 0] > m[2, 2]:
        s = 2.0 * math.sqrt(1.0 + m[0, 0] - m[1, 1] - m[2, 2])
        q = [(m[2, 1] - m[1, 2]) / s, 0.25 * s, (m[0, 1] + m[1, 0]) / s, (m[0, 2] + m[2, 0]) / s]
    elif m[1, 1] > m[2, 2]:
        s = 2.0 * math.sqrt(1.0 + m[1, 1] - m[0, 0] - m[2, 2])
        q = [(m[0, 2] - m[2, 0]) / s, (m[0, 1] + m[1, 0]) / s, 0.25 * s, (m[1, 2] + m[2, 1]) / s]
    else:
        s = 2.0 * math.sqrt(1.0 + m[2, 2] - m[0, 0] - m[1, 1])
        q = [(m[1, 0] - m[0, 1]) / s, (m[0, 2] + m[2, 0]) / s, (m[1, 2] + m[2, 1]) / s, 0.25 * s]
    q = np.array(q)
    q /= np.linalg.norm(q)
    if q[0] < 0:
        q = -q
    return q


def num(v):
    """17 significant digits, trimmed ('0.2' stays '0.2' when that reads back exactly)."""
    v = float(v)
    if abs(v) < 1e-12:  # rounding residue of exact zeros (tag 0's own rotation)
        return "0"
    for digits in range(15, 18):
        text = "%.*g" % (digits, v)
        if float(text) == v:
            return text
    return repr(v)


def read_cmo(path):
    try:
        with open(path) as f:
            values = [float(x) for x in f.read().split()]
    except (OSError, ValueError) as e:
        raise InputError("%s: %s" % (path, e))
    if len(values) != 16:
        raise InputError("%s: expected 16 numbers (a 4x4 matrix), got %d" % (path, len(values)))
    M = np.array(values).reshape(4, 4)
    if not np.allclose(M[3], [0, 0, 0, 1]):
        raise InputError("%s: last row is not 0 0 0 1" % path)
    return pose(orthonormal(M[:3, :3]), M[:3, 3])


def platform_pose_at_zero(urdf):
    """T_W_platform at q = 0: the origin of the joint whose child is 'platform' (base_yaw)."""
    try:
        root = ET.parse(urdf).getroot()
    except (OSError, ET.ParseError) as e:
        raise InputError("%s: %s" % (urdf, e))
    for joint in root.iter("joint"):
        child = joint.find("child")
        parent = joint.find("parent")
        if child is None or child.get("link") != "platform":
            continue
        if parent is None or parent.get("link") != "world":
            raise InputError("%s: the platform's parent is not 'world'" % urdf)
        origin = joint.find("origin")
        xyz = [float(v) for v in (origin.get("xyz", "0 0 0") if origin is not None
                                  else "0 0 0").split()]
        rpy = [float(v) for v in (origin.get("rpy", "0 0 0") if origin is not None
                                  else "0 0 0").split()]
        return pose(rotation_from_rpy(*rpy), xyz)  # the joint at q = 0 adds nothing
    raise InputError("%s: no joint with child link 'platform'" % urdf)


# ---------------------------------------------------------------------------------------------
# PNG (8-bit, non-interlaced), decoded and encoded with zlib only

def read_png_gray(path):
    with open(path, "rb") as f:
        data = f.read()
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        raise InputError("%s: not a PNG" % path)
    pos, idat, header = 8, [], None
    while pos + 8 <= len(data):
        length, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + length]
        if kind == b"IHDR":
            header = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT":
            idat.append(body)
        elif kind == b"IEND":
            break
        pos += 12 + length
    if header is None:
        raise InputError("%s: no IHDR chunk" % path)
    width, height, depth, color, _, _, interlace = header
    channels = {0: 1, 2: 3, 4: 2, 6: 4}.get(color)
    if depth != 8 or interlace != 0 or channels is None:
        raise InputError("%s: expected an 8-bit non-interlaced grey/RGB(A) PNG" % path)
    raw = np.frombuffer(zlib.decompress(b"".join(idat)), dtype=np.uint8)
    stride = width * channels
    if raw.size != height * (stride + 1):
        raise InputError("%s: image data of the wrong size" % path)
    raw = raw.reshape(height, stride + 1)
    out = np.zeros((height, stride), dtype=np.uint8)
    prev = np.zeros(stride, dtype=np.int32)
    bpp = channels
    for y in range(height):
        kind, line = raw[y, 0], raw[y, 1:].astype(np.int32)
        if kind == 0:
            row = line
        elif kind == 1:  # Sub: a running sum per channel
            row = np.cumsum(line.reshape(width, bpp), axis=0).reshape(-1) & 0xFF
        elif kind == 2:  # Up
            row = (line + prev) & 0xFF
        elif kind in (3, 4):
            row = line.copy()
            for x in range(stride):
                a = int(row[x - bpp]) if x >= bpp else 0
                b = int(prev[x])
                if kind == 3:
                    row[x] = (row[x] + ((a + b) >> 1)) & 0xFF
                else:
                    c = int(prev[x - bpp]) if x >= bpp else 0
                    p = a + b - c
                    pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                    pred = a if (pa <= pb and pa <= pc) else (b if pb <= pc else c)
                    row[x] = (row[x] + pred) & 0xFF
        else:
            raise InputError("%s: unknown PNG filter %d" % (path, kind))
        out[y] = row
        prev = row.astype(np.int32)
    pixels = out.reshape(height, width, channels)
    if channels in (1, 2):
        gray = pixels[..., 0]
    else:
        rgb = pixels[..., :3]
        if not ((rgb[..., 0] == rgb[..., 1]).all() and (rgb[..., 1] == rgb[..., 2]).all()):
            raise InputError("%s: a colour image (R, G, B differ); expected grey" % path)
        gray = rgb[..., 0]
    if channels in (2, 4) and not (pixels[..., -1] == 255).all():
        raise InputError("%s: transparent pixels; expected alpha 255" % path)
    return np.ascontiguousarray(gray)


def write_png_gray(path, gray):
    height, width = gray.shape
    rows = []
    prev = np.zeros(width, dtype=np.int16)
    for y in range(height):
        line = gray[y].astype(np.int16)
        # Per row the filter (None, Sub, Up) with the smallest sum of |signed bytes|.
        candidates = [(0, line),
                      (1, line - np.concatenate(([0], line[:-1]))),
                      (2, line - prev)]
        best = min(candidates,
                   key=lambda c: int(np.abs(((c[1] + 128) & 0xFF) - 128).sum()))
        rows.append(bytes([best[0]]) + (best[1] & 0xFF).astype(np.uint8).tobytes())
        prev = line

    def chunk(kind, body):
        return (struct.pack(">I", len(body)) + kind + body +
                struct.pack(">I", zlib.crc32(kind + body) & 0xFFFFFFFF))

    png = (b"\x89PNG\r\n\x1a\n" +
           chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 0, 0, 0, 0)) +
           chunk(b"IDAT", zlib.compress(b"".join(rows), 9)) + chunk(b"IEND", b""))
    with open(path, "wb") as f:
        f.write(png)


# ---------------------------------------------------------------------------------------------

def matrix_rows(T, indent):
    rows = [", ".join(num(v) for v in T[r]) for r in range(4)]
    return ("data: [" + (",\n" + " " * (indent + 7)).join(rows) + "]")


def sensor_yaml(T_BS, intrinsics):
    fu, fv, cu, cv = intrinsics
    return (
        "# General sensor definitions.\n"
        "sensor_type: camera\n"
        "comment: ViSP AprilTag benchmark render tag36_11_640x480.png, converted by "
        "tools/convert_visp_apriltag.py\n"
        "\n"
        "# Sensor extrinsics wrt. the body-frame (samfov's choice: the camera at W (0.40, 0, 1.55) m\n"
        "# at q = 0, looking horizontally along W's x).\n"
        "T_BS:\n"
        "  cols: 4\n"
        "  rows: 4\n"
        "  " + matrix_rows(T_BS, 2) + "\n"
        "\n"
        "# Camera specific definitions (ViSP's: fx = fy = 700, cx = 320, cy = 240, no distortion).\n" +
        ("" if list(intrinsics) == INTRINSICS else
         "# NOT ViSP's principal point: --principal-point %s %s (a sensitivity check).\n" %
         (num(cu), num(cv))) +
        "rate_hz: 1  # one image; nominal\n"
        "resolution: [%d, %d]\n" % tuple(RESOLUTION) +
        "camera_model: pinhole\n"
        "intrinsics: [%s, %s, %s, %s] #fu, fv, cu, cv\n" % (num(fu), num(fv), num(cu), num(cv)) +
        "distortion_model: radial-tangential\n"
        "distortion_coefficients: [0.0, 0.0, 0.0, 0.0]\n"
        "\n"
        "# samfov (ignored by ASL readers): the camera's name, the body of T_BS.\n"
        "camera_name: cam0\n"
        "mount_frame: platform\n")


def xyz_rpy(T):
    return "{xyz: [%s, %s, %s], rpy_deg: [%s, %s, %s]}" % (
        tuple(num(v) for v in T[:3, 3]) +
        tuple(num(math.degrees(a)) for a in rpy_from_rotation(T[:3, :3])))


def scene_yaml(T_W_O, T_O_tags):
    lines = [
        "# samfov scene for ViSP's AprilTag benchmark image (datasets/third_party/",
        "# visp-apriltag-benchmark-640x480), written by tools/convert_visp_apriltag.py. Frames as in",
        "# models/scene.yaml. The box frame O is tag 0's TRUE frame as ViSP gives it (cMo_0: origin",
        "# at the tag centre, z out of the tag face); the tags are libapriltag frames,",
        "# T_O_tag_i = cMo_0^-1 cMo_i Rx(180 deg), so tag 0 lies face up at O like the tags of",
        "# models/scene.yaml. The five tags are not coplanar (a synthetic arrangement): the layout",
        "# is rigid, which is all estimateBoxPose needs.",
        "# The format requires a box and a hole. Neither exists here: the box is tag 0's 0.20 m",
        "# square as a 1 cm plate (used only by the FoV oracle and the renderer), and the hole is",
        "# put 10 m along O's x, far outside the image, so that the hole detector reports it out of",
        "# view instead of searching the image for a hole that is not there.",
        "family: tag36h11",
        "floor:",
        "  z_m: 0.0",
        "  size_m: [6.0, 6.0]",
        "box:",
        "  size_m: [%s, %s, %s]" % tuple(num(v) for v in BOX_SIZE_M),
        "  T_W_O: " + xyz_rpy(T_W_O) + "  # the truth (eval reads groundtruth/)",
        "hole:",
        "  center_O: [%s, %s, %s]" % tuple(num(v) for v in HOLE_CENTER_O),
        "  diameter_m: 0.030",
        "  depth_m: 0.060",
        "  rim_width_m: 0.006",
        "tags:",
    ]
    for tag_id in TAG_IDS:
        lines.append("  - {id: %d, size_m: %s, T_O_tag: %s}" %
                     (tag_id, num(TAG_SIZE_M[tag_id]), xyz_rpy(T_O_tags[tag_id])))
    return "\n".join(lines) + "\n"


def pose_cells(T):
    q = quaternion_wxyz(T[:3, :3])
    return [num(v) for v in T[:3, 3]] + [num(v) for v in q]


def convert(src, out, urdf, principal_point=None):
    cmo = {i: read_cmo(os.path.join(src, "cMo_%d.txt" % i)) for i in TAG_IDS}
    gray = read_png_gray(os.path.join(src, IMAGE))
    if list(gray.shape[::-1]) != RESOLUTION:
        raise InputError("%s: expected %dx%d, got %dx%d" %
                         (IMAGE, RESOLUTION[0], RESOLUTION[1], gray.shape[1], gray.shape[0]))

    flip = pose(np.diag([1.0, -1.0, -1.0]), [0, 0, 0])  # exactly Rx(180 deg)
    T_C_O = cmo[0]
    T_O_tags = {i: inverse(T_C_O) @ cmo[i] @ flip for i in TAG_IDS}

    # The pose written to the scene is rpy in degrees: check that it reads back.
    for i, T in T_O_tags.items():
        R = rotation_from_rpy(*[math.radians(float(num(math.degrees(a))))
                                for a in rpy_from_rotation(T[:3, :3])])
        if np.abs(R - T[:3, :3]).max() > 1e-12:
            raise InputError("tag %d: rpy does not read back (gimbal lock?)" % i)

    T_W_B = platform_pose_at_zero(urdf)
    T_B_C = pose(R_PLATFORM_C, P_PLATFORM_C)
    T_W_C = T_W_B @ T_B_C
    T_W_O = T_W_C @ T_C_O
    T_W_H = T_W_O @ pose(np.eye(3), HOLE_CENTER_O)

    files = {
        "cam0/data.csv": "#timestamp [ns],filename\n%d,%d.png\n" % (T_IMAGE_NS, T_IMAGE_NS),
        "cam0/sensor.yaml": sensor_yaml(
            T_B_C, INTRINSICS[:2] + list(principal_point) if principal_point else INTRINSICS),
        "joints/data.csv": "#timestamp [ns]," +
        ",".join("q%d [rad]" % i for i in range(8)) + "," +
        ",".join("qd%d [rad/s]" % i for i in range(8)) + "\n" +
        "".join("%d,%s\n" % (t, ",".join(["0"] * 16)) for t in JOINT_TIMES_NS),
        "groundtruth/data.csv": "#timestamp [ns]," + ",".join(
            "%s_x [m],%s_y [m],%s_z [m],%s_qw,%s_qx,%s_qy,%s_qz" % ((p,) * 7)
            for p in ("box", "hole", "cam0")) + "\n" +
        "%d,%s\n" % (T_IMAGE_NS, ",".join(pose_cells(T_W_O) + pose_cells(T_W_H) +
                                          pose_cells(T_W_C))),
        "scene.yaml": scene_yaml(T_W_O, T_O_tags),
    }
    image_rel = "cam0/data/%d.png" % T_IMAGE_NS
    expected = set(files) | {image_rel}
    if os.path.isdir(out):
        for dirpath, _, names in os.walk(out):
            for name in names:
                rel = os.path.relpath(os.path.join(dirpath, name), out).replace(os.sep, "/")
                if rel not in expected:
                    raise InputError("%s: holds %s, which this tool does not write; use an empty "
                                     "or new folder" % (out, rel))
    for rel, text in files.items():
        path = os.path.join(out, rel)
        os.makedirs(os.path.dirname(path), exist_ok=True)
        with open(path, "w", newline="\n") as f:
            f.write(text)
    os.makedirs(os.path.join(out, "cam0", "data"), exist_ok=True)
    write_png_gray(os.path.join(out, image_rel), gray)
    return T_W_C, T_W_O


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--src", default=DEFAULT_SRC)
    parser.add_argument("--out", default=None)
    parser.add_argument("--urdf", default=os.path.join(ROOT, "models", "sam.urdf"))
    parser.add_argument("--principal-point", type=float, nargs=2, metavar=("CX", "CY"))
    args = parser.parse_args()
    out = args.out or os.path.join(args.src, "samfov_layout")
    try:
        T_W_C, T_W_O = convert(args.src, out, args.urdf, args.principal_point)
    except InputError as e:
        print("convert_visp_apriltag: %s" % e, file=sys.stderr)
        return 2
    np.set_printoptions(precision=4, suppress=True)
    if not os.path.relpath(out).startswith(".."):
        out = os.path.relpath(out)
    print("wrote %s (camera at W %s, box O = tag 0 at W %s); evaluate with\n"
          "  build/bin/samfov eval %s --out /tmp/visp_eval --scene %s --no-plot" %
          (out, T_W_C[:3, 3], T_W_O[:3, 3], out, os.path.join(out, "scene.yaml")))
    return 0


if __name__ == "__main__":
    sys.exit(main())
