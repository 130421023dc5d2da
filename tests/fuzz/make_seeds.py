#!/usr/bin/env python3
"""Writes the fuzz targets' seed corpora into tests/fuzz/corpus/<target>/ from the repository's own
files (the shipped layouts and models), the examples in ../shared/data and the small inputs the
reader tests use. Run it from anywhere; it overwrites the seeds it makes and leaves others alone."""
import os
import struct
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
CORPUS = os.path.join(ROOT, "tests", "fuzz", "corpus")
SHARED = os.path.join(os.path.dirname(ROOT), "shared", "data")
H36M = ["pelvis", "hip_r", "knee_r", "ankle_r", "hip_l", "knee_l", "ankle_l", "spine", "thorax", "nose", "head",
        "shoulder_l", "elbow_l", "wrist_l", "shoulder_r", "elbow_r", "wrist_r"]
TRC = ["Hip", "RHip", "RKnee", "RAnkle", "LHip", "LKnee", "LAnkle", "spine", "thorax", "nose", "head",
       "LShoulder", "LElbow", "LWrist", "RShoulder", "RElbow", "RWrist"]
# A standing pose of the h36m17 keypoints (metres, z up), then two more frames moved a little.
STAND = [(0, 0, 0.93), (0, -0.09, 0.92), (0, -0.1, 0.5), (0, -0.1, 0.08), (0, 0.09, 0.92), (0, 0.1, 0.5),
         (0, 0.1, 0.08), (0, 0, 1.15), (0, 0, 1.4), (0.08, 0, 1.55), (0, 0, 1.7), (0, 0.18, 1.4),
         (0, 0.2, 1.12), (0.05, 0.2, 0.88), (0, -0.18, 1.4), (0, -0.2, 1.12), (0.05, -0.2, 0.88)]
FRAMES = [[(x + 0.01 * f, y, z) for x, y, z in STAND] for f in range(3)]


def write(target, name, data):
    folder = os.path.join(CORPUS, target)
    os.makedirs(folder, exist_ok=True)
    with open(os.path.join(folder, name), "wb") as out:
        out.write(data if isinstance(data, bytes) else data.encode())


def npy(shape, values, dtype="<f8"):
    header = "{'descr': '%s', 'fortran_order': False, 'shape': (%s), }" % (
        dtype, ", ".join(map(str, shape)) + ("," if len(shape) == 1 else ""))
    header += " " * (63 - (10 + len(header)) % 64) + "\n"
    pack = "<%d%s" % (len(values), "d" if dtype == "<f8" else "f")
    return b"\x93NUMPY\x01\x00" + struct.pack("<H", len(header)) + header.encode() + struct.pack(pack, *values)


def shared(name, limit=None):
    path = os.path.join(SHARED, name)
    if not os.path.exists(path):
        return None
    with open(path, "rb") as f:
        return f.read() if limit is None else f.read(limit)


def keypoints():
    rows = "".join("%g %g %g\n" % p for frame in FRAMES for p in frame)
    write("keypoints_txt", "three_frames.txt", "# x y z per keypoint, frame after frame\n" + rows)
    write("keypoints_txt", "commas.txt", "".join("%g,%g,%g\r\n" % p for p in FRAMES[0]))
    cyclist = shared("motionbert_cyclist_fall_15f_h36m17.txt")
    if cyclist:
        lines = cyclist.decode().splitlines(True)
        write("keypoints_txt", "cyclist_two_frames.txt", "".join(lines[:2 * 17 + 2]))
    flat = [c for frame in FRAMES for p in frame for c in p]
    write("keypoints_npy", "three_frames_f8.npy", npy((3, 17, 3), flat))
    write("keypoints_npy", "three_frames_f4.npy", npy((3, 17, 3), flat, "<f4"))
    conf = [c for frame in FRAMES for p in frame for c in p + (0.9,)]
    write("keypoints_npy", "confidence.npy", npy((3, 17, 4), conf))
    baseball = shared("motionbert_baseball_277f_h36m17.npy", 128 + 4 * 17 * 3 * 4)
    if baseball:
        write("keypoints_npy", "baseball_prefix.npy", baseball)
    named = "frame," + ",".join("%s_x,%s_y,%s_z,%s_c" % (n, n, n, n) for n in H36M) + "\n"
    for f, frame in enumerate(FRAMES):
        named += str(f) + "," + ",".join("%g,%g,%g,0.95" % p for p in frame) + "\n"
    write("keypoints_csv", "named.csv", named)
    positional = "frame,time," + ",".join("v%d" % i for i in range(51)) + "\n"
    positional += "0,0," + ",".join("%g" % c for p in FRAMES[0] for c in p) + "\n"
    positional += "1,0.033," + ",".join("" if i == 5 else "%g" % c for i, c in enumerate(c for p in FRAMES[1] for c in p)) + "\n"
    write("keypoints_csv", "positional_gap.csv", positional)
    header = ("PathFileType\t4\t(X/Y/Z)\tseed.trc\n"
              "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\tOrigNumFrames\n"
              "60.00\t60.00\t3\t17\tmm\t60.00\t1\t3\n"
              "Frame#\tTime\t" + "".join(n + "\t\t\t" for n in TRC) + "\n"
              "\t\t" + "\t".join("X%d\tY%d\tZ%d" % (i, i, i) for i in range(1, 18)) + "\n\n")
    rows = "".join("%d\t%.4f\t" % (f + 1, f / 60) + "\t".join("%g\t%g\t%g" % (1000 * y, 1000 * z, 1000 * x) for x, y, z in frame) + "\n"
                   for f, frame in enumerate(FRAMES))
    write("keypoints_trc", "opensim_mm.trc", header + rows)
    pose2sim = shared("pose2sim_demo_participant1_static_12f_body25b.trc", 4096)
    if pose2sim:
        write("keypoints_trc", "pose2sim_prefix.trc", pose2sim)


def layouts():
    for name in ("h36m17", "coco17", "body25"):
        with open(os.path.join(ROOT, "models", name + ".xml"), "rb") as f:
            write("layout_xml", name + ".xml", f.read())


def qpos():
    names = ["root_x", "root_y", "root_z", "root_qw", "root_qx", "root_qy", "root_qz"]
    # The humanoid's hinges by name, in qpos order, read from its MJCF.
    import re
    with open(os.path.join(ROOT, "mjcf", "humanoid.xml")) as f:
        hinges = re.findall(r'<joint name="([^"]+)"[^>]*type="hinge"|<joint name="([^"]+)"', f.read())
    joints = [a or b for a, b in hinges]
    joints = [j for j in joints if j != "root"]
    row = [0, 0, 0.93, 1, 0, 0, 0] + [0] * len(joints)
    text = "frame,time," + ",".join(names + joints) + "\n"
    text += "".join("%d,%g," % (f, f / 30) + ",".join("%g" % v for v in row) + "\n" for f in range(2))
    write("qpos_csv", "two_frames.csv", text)
    write("qpos_csv", "values_only.csv", ",".join("%g" % v for v in row) + "\n")
    write("qpos_npy", "two_frames.npy", npy((2, len(row)), row * 2))
    write("qpos_npy", "one_row.npy", npy((len(row),), row))
    return text, row


def specs(qpos_text, row):
    for i, text in enumerate(["rest", "tpose", "missing_key", "mjcf/humanoid.xml#rest"]):
        write("init_spec", "name_%d" % i, b"\x00" + text.encode())
    key = '<mujoco><keyframe><key name="frame_0" qpos="%s"/></keyframe></mujoco>\n' % " ".join("%.17g" % v for v in row)
    write("init_spec", "keyframe_file", b"\x01" + key.encode())
    write("init_spec", "keyframe_named", b"\x04" + key.encode())
    write("init_spec", "qpos_csv", b"\x02" + qpos_text.encode())
    write("init_spec", "qpos_npy", b"\x03" + npy((len(row),), row))
    for i, text in enumerate(["none", "auto", "1.05", "0.9", "torso=1.1,thigh_l=0.95", "AUTO", "pelvis=0"]):
        write("scale_spec", "spec_%d" % i, text)
    for i, text in enumerate(["", "2:8", "-3:", ":5", "0:10", "-10:-2", "5:5", "3"]):
        write("frames_spec", "spec_%d" % i, text)


def compare_inputs():
    write("storage_mot", "tabs_in_degrees.mot",
          "kinefit joint angles\nversion=1\nnRows=2\nnColumns=3\ninDegrees=yes\nendheader\n"
          "time\tknee_r_flexion\telbow_r_flexion\n0.000000\t10.5\t-2\n0.033333\t11\t-1.5\n")
    write("storage_mot", "spaces_radians.sto",
          "Coordinates\nversion=1\nnRows=1\nnColumns=3\ninDegrees=no\n\n"
          "Units are S.I. units (second, meters, Newtons, ...)\nAngles are in radians.\n\nendheader\n"
          "   time   knee_angle_r   hip_flexion_r\n   0.0    0.5   0.25\n")
    write("storage_mot", "time_only.mot", "endheader\ntime\n0\n")
    with open(os.path.join(ROOT, "models", "opensim_coordinates.csv")) as f:
        write("coordinate_map", "shipped.csv", f.read())
    write("coordinate_map", "two_lines.csv", "knee_angle_r,knee_r_flexion\nankle,ankle_r_dorsiflexion,-1 # a comment\n")


def main():
    keypoints()
    compare_inputs()
    layouts()
    qpos_text, row = qpos()
    specs(qpos_text, row)
    print("seeds written to", CORPUS, file=sys.stderr)


if __name__ == "__main__":
    main()
