#!/usr/bin/env python3
"""Generate mjcf/kinepose_imvip22.xml from the KinePose IMVIP22 chain table.

The chain table (mjcf/kinepose_imvip22_chain.csv) gives, per joint, its parent, its WORLD rest
rotation (row-major; the columns are the joint's x, y, z axes), its WORLD rest position [m], which
Cardan axes rotate (dofs_xyz, 'N' = locked) and the range of motion of each axis [rad].

The model written here:
  * one body per joint, named as in the table and nested per the parent column; MJCF body pos and
    quat are relative to the parent: pos = R_parent^T (p - p_parent), quat = quat(R_parent^T R);
  * a free joint "root" on the root body (the row whose parent is -1);
  * one hinge per rotating axis, declared z, then y, then x, so that MuJoCo (which composes the
    joints of a body in declaration order, each about its axis in the already-rotated frame)
    gives R_world = R_world_parent * R_rel_rest * Rz(psi) * Ry(phi) * Rx(theta);
  * a site at every joint centre, named as the joint;
  * a capsule from each body's origin to each child's origin, and a sphere on each leaf body;
  * contact exclusions for the body pairs whose geoms overlap at rest and that MuJoCo's
    parent-child filter does not already skip;
  * a keyframe "rest" equal to qpos0.

Python 3 standard library only.  Usage (from the repository root):
    python3 tools/make_kinepose_imvip22_mjcf.py [--csv CSV] [--out XML]
"""

import argparse
import math
import os
import sys

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DEFAULT_CSV = os.path.join("mjcf", "kinepose_imvip22_chain.csv")
DEFAULT_OUT = os.path.join("mjcf", "kinepose_imvip22.xml")
SCRIPT = os.path.join("tools", "make_kinepose_imvip22_mjcf.py")

# Capsule radius [m] of the link that ends at the named child joint.
LINK_RADIUS = {
    "HipR": 0.05, "HipL": 0.05,            # pelvis width
    "KneeR": 0.055, "KneeL": 0.055,        # thighs
    "AnkleR": 0.05, "AnkleL": 0.05,        # shanks
    "SpineLow": 0.09,                      # pelvis to lower spine
    "SpineUp": 0.09,                       # lower to upper spine
    "Neck": 0.09,                          # upper spine (chest) to neck
    "Head": 0.05,                          # neck
    "ClavicleL": 0.04, "ClavicleR": 0.04,  # upper spine to sterno-clavicular joint
    "ShoulderL": 0.035, "ShoulderR": 0.035,  # clavicles
    "ElbowL": 0.04, "ElbowR": 0.04,        # upper arms
    "WristL": 0.035, "WristR": 0.035,      # forearms
}
# Sphere radius [m] on each leaf body.
LEAF_RADIUS = {
    "AnkleR": 0.045, "AnkleL": 0.045,
    "WristR": 0.04, "WristL": 0.04,
    "Head": 0.1,
}
# Geoms closer than this at rest [m] count as overlapping and get their bodies excluded.
OVERLAP_TOLERANCE = 1e-6
# Gaps below this [m] are reported on stderr as near-contacts.
NEAR_GAP = 5e-3

AXES = {"x": (1, 0, 0), "y": (0, 1, 0), "z": (0, 0, 1)}


class ChainError(Exception):
    pass


# ---------------------------------------------------------------- small 3x3 / vector helpers
def mat_t(a):
    return [[a[j][i] for j in range(3)] for i in range(3)]


def mat_mul(a, b):
    return [[sum(a[i][k] * b[k][j] for k in range(3)) for j in range(3)] for i in range(3)]


def mat_vec(a, v):
    return [sum(a[i][k] * v[k] for k in range(3)) for i in range(3)]


def sub(a, b):
    return [a[i] - b[i] for i in range(3)]


def add(a, b):
    return [a[i] + b[i] for i in range(3)]


def scale(a, s):
    return [a[i] * s for i in range(3)]


def dot(a, b):
    return sum(a[i] * b[i] for i in range(3))


def det(a):
    return (a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1])
            - a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0])
            + a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0]))


def quat_from_mat(r):
    """Unit quaternion (w, x, y, z), w >= 0, of rotation matrix r (Shepperd's method)."""
    tr = r[0][0] + r[1][1] + r[2][2]
    if tr >= max(r[0][0], r[1][1], r[2][2]):
        s = 2.0 * math.sqrt(1.0 + tr)
        q = [0.25 * s, (r[2][1] - r[1][2]) / s, (r[0][2] - r[2][0]) / s, (r[1][0] - r[0][1]) / s]
    elif r[0][0] >= r[1][1] and r[0][0] >= r[2][2]:
        s = 2.0 * math.sqrt(1.0 + r[0][0] - r[1][1] - r[2][2])
        q = [(r[2][1] - r[1][2]) / s, 0.25 * s, (r[0][1] + r[1][0]) / s, (r[0][2] + r[2][0]) / s]
    elif r[1][1] >= r[2][2]:
        s = 2.0 * math.sqrt(1.0 + r[1][1] - r[0][0] - r[2][2])
        q = [(r[0][2] - r[2][0]) / s, (r[0][1] + r[1][0]) / s, 0.25 * s, (r[1][2] + r[2][1]) / s]
    else:
        s = 2.0 * math.sqrt(1.0 + r[2][2] - r[0][0] - r[1][1])
        q = [(r[1][0] - r[0][1]) / s, (r[0][2] + r[2][0]) / s, (r[1][2] + r[2][1]) / s, 0.25 * s]
    if q[0] < 0:
        q = [-c for c in q]
    n = math.sqrt(sum(c * c for c in q))
    return [c / n for c in q]


def segment_distance(p1, q1, p2, q2):
    """Smallest distance between segments p1-q1 and p2-q2 (either may be a point)."""
    d1, d2, r = sub(q1, p1), sub(q2, p2), sub(p1, p2)
    a, e, f = dot(d1, d1), dot(d2, d2), dot(d2, r)
    eps = 1e-15
    if a <= eps and e <= eps:
        s = t = 0.0
    elif a <= eps:
        s, t = 0.0, min(max(f / e, 0.0), 1.0)
    else:
        c = dot(d1, r)
        if e <= eps:
            t, s = 0.0, min(max(-c / a, 0.0), 1.0)
        else:
            b = dot(d1, d2)
            denom = a * e - b * b
            s = min(max((b * f - c * e) / denom, 0.0), 1.0) if denom > eps else 0.0
            t = (b * s + f) / e
            if t < 0.0:
                t, s = 0.0, min(max(-c / a, 0.0), 1.0)
            elif t > 1.0:
                t, s = 1.0, min(max((b - c) / a, 0.0), 1.0)
    c1, c2 = add(p1, scale(d1, s)), add(p2, scale(d2, t))
    return math.sqrt(dot(sub(c1, c2), sub(c1, c2)))


def fmt(x):
    """Shortest text that reads back as the same double (repr; at least %.17g's precision)."""
    x = float(x)
    if x == int(x) and abs(x) < 1e15:
        return str(int(x))  # also writes -0 as 0
    return repr(x)


def fmt_vec(v):
    return " ".join(fmt(c) for c in v)


# ---------------------------------------------------------------- chain table
def parse_range(text, where):
    text = text.strip()
    if text in ("full", "none"):
        return text
    parts = text.split(":")
    if len(parts) != 2:
        raise ChainError(f"{where}: range '{text}' is not 'lo:hi', 'full' or 'none'")
    lo, hi = float(parts[0]), float(parts[1])
    if lo > hi:
        raise ChainError(f"{where}: range '{text}' has lo > hi")
    return (lo, hi)


def read_chain(path):
    with open(path, newline="") as f:
        lines = [ln.strip() for ln in f if ln.strip() and not ln.lstrip().startswith("#")]
    header = lines[0].split(",")
    expected = ["index", "joint", "parent", "rotation_at_rest_row_major", "position_at_rest_m",
                "dofs_xyz", "rom_x_rad", "rom_y_rad", "rom_z_rad"]
    if header != expected:
        raise ChainError(f"{path}: header {header} is not {expected}")
    joints = []
    for number, line in enumerate(lines[1:], start=1):
        cells = line.split(",")
        if len(cells) != len(expected):
            raise ChainError(f"{path}: row {number} has {len(cells)} cells, not {len(expected)}")
        name = cells[1].strip()
        where = f"{path}: joint {name}"
        rot = [float(v) for v in cells[3].split()]
        pos = [float(v) for v in cells[4].split()]
        if len(rot) != 9 or len(pos) != 3:
            raise ChainError(f"{where}: needs 9 rotation and 3 position numbers")
        r = [rot[0:3], rot[3:6], rot[6:9]]
        rtr = mat_mul(mat_t(r), r)
        if any(abs(rtr[i][j] - (i == j)) > 1e-9 for i in range(3) for j in range(3)) \
                or det(r) < 0:
            raise ChainError(f"{where}: rest rotation is not a proper rotation")
        dofs = cells[5].strip()
        if len(dofs) != 3 or any(dofs[i] not in ("N", "XYZ"[i]) for i in range(3)):
            raise ChainError(f"{where}: dofs_xyz '{dofs}' must be 3 letters from X|N, Y|N, Z|N")
        roms = {axis: parse_range(cells[6 + i], f"{where} rom_{axis}")
                for i, axis in enumerate("xyz")}
        joints.append({
            "index": int(cells[0]), "name": name, "parent": int(cells[2]),
            "R": r, "p": pos, "dofs": dofs, "roms": roms,
        })
    for i, j in enumerate(joints):
        if j["index"] != i:
            raise ChainError(f"{path}: joint {j['name']} has index {j['index']}, expected {i}")
        if j["parent"] >= i:
            raise ChainError(f"{path}: joint {j['name']} must come after its parent")
    roots = [j for j in joints if j["parent"] == -1]
    if len(roots) != 1 or roots[0]["index"] != 0:
        raise ChainError(f"{path}: exactly one root (parent -1), as the first row, is required")
    names = [j["name"] for j in joints]
    if len(set(names)) != len(names):
        raise ChainError(f"{path}: joint names are not unique")
    for j in joints:
        j["children"] = [c["index"] for c in joints if c["parent"] == j["index"]]
        if j["parent"] == -1:
            continue
        for axis, letter in zip("xyz", j["dofs"]):
            rom = j["roms"][axis]
            if letter != "N" and not isinstance(rom, tuple):
                raise ChainError(f"{path}: joint {j['name']} axis {axis} rotates but has "
                                 f"range '{rom}'")
    return joints


# ---------------------------------------------------------------- geometry and contacts
def geoms_of(joints):
    """Per joint, a list of (geom name, kind, world endpoints, radius, child index or None)."""
    out = {}
    for j in joints:
        gl = []
        for c in j["children"]:
            child = joints[c]
            if child["name"] not in LINK_RADIUS:
                raise ChainError(f"no capsule radius for the link ending at {child['name']}")
            gl.append((f"{j['name']}_to_{child['name']}_geom", "capsule",
                       (j["p"], child["p"]), LINK_RADIUS[child["name"]], c))
        if not j["children"]:
            if j["name"] not in LEAF_RADIUS:
                raise ChainError(f"no sphere radius for the leaf {j['name']}")
            gl.append((f"{j['name']}_geom", "sphere", (j["p"], j["p"]),
                       LEAF_RADIUS[j["name"]], None))
        out[j["index"]] = gl
    return out


def contact_exclusions(joints, geoms):
    """Body pairs with overlapping rest geoms that MuJoCo's own filter would not skip.

    MuJoCo 2.2.2 never collides geoms of the same weld body (a body without joints is welded to
    its parent) and, by default, skips a pair when one weld body is the weld parent of the other.
    Returns (excluded pairs, near-miss notes).
    """
    def moves(j):
        return j["parent"] == -1 or any(letter != "N" for letter in j["dofs"])

    weld = {}
    for j in joints:  # parents come first
        weld[j["index"]] = j["index"] if moves(j) else weld[j["parent"]]

    def body_id(i):  # MuJoCo body id: the world is 0, joints follow in table order
        return 0 if i == -1 else i + 1

    def weld_body(i):
        return body_id(weld[i])

    def weld_parent(i):
        parent = joints[weld[i]]["parent"]
        return 0 if parent == -1 else weld_body(parent)

    excluded, notes = [], []
    for a in joints:
        for b in joints:
            ia, ib = a["index"], b["index"]
            if ib <= ia:
                continue
            wa, wb = weld_body(ia), weld_body(ib)
            if wa == wb or (wa == weld_parent(ib) or wb == weld_parent(ia)):
                continue
            worst = None
            for ga in geoms[ia]:
                for gb in geoms[ib]:
                    gap = segment_distance(*ga[2], *gb[2]) - ga[3] - gb[3]
                    if worst is None or gap < worst[0]:
                        worst = (gap, ga[0], gb[0])
            if worst is None:
                continue
            if worst[0] < OVERLAP_TOLERANCE:
                excluded.append((a["name"], b["name"], worst))
            elif worst[0] < NEAR_GAP:
                notes.append(f"{worst[1]} and {worst[2]} are {worst[0] * 1000:.2f} mm apart")
    return excluded, notes


# ---------------------------------------------------------------- MJCF
def generate(joints, csv_rel):
    geoms = geoms_of(joints)
    excluded, notes = contact_exclusions(joints, geoms)
    root = joints[0]
    nhinge = sum(letter != "N" for j in joints[1:] for letter in j["dofs"])
    qpos0 = root["p"] + quat_from_mat(root["R"]) + [0.0] * nhinge

    out = []
    w = out.append
    w("<!--")
    w(f"  KinePose IMVIP22 kinematic chain (Gildea et al., IMVIP 2022) as an MJCF humanoid.")
    w(f"  GENERATED from {csv_rel} by {SCRIPT}; do not edit by hand.")
    w(f"  Regenerate from the repository root with:  python3 {SCRIPT}")
    w("")
    w("  Bodies are named after the chain's joints; each body frame is the joint's rest frame.")
    w("  Hinges are declared z, y, x so that R_world = R_world_parent * R_rel_rest * Rz * Ry * Rx")
    w("  (the chain's Cardan convention); each hinge range is the joint's range of motion [rad].")
    w("  Sites mark the joint centres and share the body names (names are unique per object type).")
    w("-->")
    w('<mujoco model="kinepose_imvip22">')
    w('  <compiler angle="radian" autolimits="false" inertiafromgeom="true"/>')
    w("")
    w("  <worldbody>")

    def emit(i, depth):
        j = joints[i]
        ind = "  " * depth
        if j["parent"] == -1:
            rel_p, rel_r = j["p"], j["R"]
        else:
            par = joints[j["parent"]]
            rt = mat_t(par["R"])
            rel_p, rel_r = mat_vec(rt, sub(j["p"], par["p"])), mat_mul(rt, j["R"])
        w(f'{ind}<body name="{j["name"]}" pos="{fmt_vec(rel_p)}" '
          f'quat="{fmt_vec(quat_from_mat(rel_r))}">')
        if j["parent"] == -1:
            w(f'{ind}  <freejoint name="root"/>')
        else:
            for axis in "zyx":
                if j["dofs"]["xyz".index(axis)] == "N":
                    continue
                lo, hi = j["roms"][axis]
                w(f'{ind}  <joint name="{j["name"]}_{axis}" type="hinge" '
                  f'axis="{fmt_vec(AXES[axis])}" limited="true" range="{fmt(lo)} {fmt(hi)}"/>')
        w(f'{ind}  <site name="{j["name"]}" pos="0 0 0" size="0.01"/>')
        rt = mat_t(j["R"])
        for name, kind, (pa, pb), radius, _child in geoms[i]:
            if kind == "sphere":
                w(f'{ind}  <geom name="{name}" type="sphere" pos="0 0 0" size="{fmt(radius)}"/>')
            else:
                to = mat_vec(rt, sub(pb, pa))
                w(f'{ind}  <geom name="{name}" type="capsule" '
                  f'fromto="0 0 0 {fmt_vec(to)}" size="{fmt(radius)}"/>')
        for c in j["children"]:
            emit(c, depth + 1)
        w(f"{ind}</body>")

    emit(0, 2)
    w("  </worldbody>")
    w("")
    w("  <!--")
    w("  Contact exclusions: body pairs whose geoms overlap in the rest pose and that MuJoCo's")
    w("  parent-child filter (applied to weld bodies: a body without joints counts as its")
    w("  parent) does not already skip.")
    if excluded:
        for a, b, (gap, ga, gb) in excluded:
            w(f"    {a} / {b}: {ga} and {gb} overlap by {-gap * 1000:.1f} mm")
    else:
        w("    none needed: with these radii no unfiltered pair touches at rest.")
    w("  -->")
    if excluded:
        w("  <contact>")
        for a, b, _ in excluded:
            w(f'    <exclude body1="{a}" body2="{b}"/>')
        w("  </contact>")
        w("")
    w("  <keyframe>")
    w(f'    <key name="rest" qpos="{fmt_vec(qpos0)}"/>')
    w("  </keyframe>")
    w("</mujoco>")
    return "\n".join(out) + "\n", excluded, notes


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--csv", default=os.path.join(REPO, DEFAULT_CSV), help="chain table")
    ap.add_argument("--out", default=os.path.join(REPO, DEFAULT_OUT), help="MJCF file to write")
    args = ap.parse_args(argv)
    try:
        joints = read_chain(args.csv)
        csv_rel = os.path.relpath(os.path.abspath(args.csv), REPO)
        if csv_rel.startswith(".."):
            csv_rel = os.path.basename(args.csv)
        text, excluded, notes = generate(joints, csv_rel)
    except (ChainError, OSError, ValueError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    for note in notes:
        print(f"note: near contact at rest: {note}", file=sys.stderr)
    tmp = args.out + ".tmp"
    with open(tmp, "w") as f:
        f.write(text)
    os.replace(tmp, args.out)
    print(f"wrote {args.out}: {len(joints)} bodies, "
          f"{sum(l != 'N' for j in joints[1:] for l in j['dofs'])} hinges, "
          f"{len(excluded)} contact exclusions")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
