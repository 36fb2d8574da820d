#!/usr/bin/env python3
"""Convert the MyoArm MuJoCo model (MyoSuite, myo-sim 0.2.3, Apache-2.0) into
the myofatigue model format: writes assets/models/arm.toml.

The built-in assets/models/arm.toml is made by the Rust recipe
src/import/recipe/arm.rs (`myofatigue model build-builtin`), which
reproduces this conversion; this script stays because
scripts/trunk_from_myotorso.py imports its vector maths, MJCF reading and
wrapping. Running it writes the Python version of the same model.

Usage (from the crate root):
    python3 scripts/arm_from_myoarm.py                 # write assets/models/arm.toml
    python3 scripts/arm_from_myoarm.py --report        # also print moment-arm tables
    python3 scripts/arm_from_myoarm.py --check-mujoco  # compare the wrap code with MuJoCo

Only the Python 3 standard library is needed, except for --check-mujoco,
which imports the `mujoco` package (PyPI) to validate the wrapping geometry
computed here against MuJoCo's own tendon lengths and moment arms.

What the conversion does (every step is documented again in the TOML header):
  * bodies: thorax (MoBL thorax frame = MyoTorso `chest_r`), clavicle and
    scapula welded at the MoBL neutral posture (all shoulder-girdle angles 0,
    which is their value at zero humeral elevation), humerus on a 3-DOF
    glenohumeral joint, ulna (elbow flexion), radius (pronation), hand = lunate
    with every carpal, metacarpal and phalanx merged at zero finger angles.
    MyoArm's bodies carry no rotation, so every segment frame is parallel to
    the thorax at zero angles and merged points only need a translation.
  * muscle paths: MyoArm tendon sites. Tendon wrapping over spheres and
    cylinders is computed here with the semantics of MuJoCo 3.x (the version
    MyoArm names in its header; --check-mujoco with mujoco==3.2.4 reproduces
    every tendon length to 1e-15 m). Where a tendon wraps at the default pose,
    the wrap's tangent points (one point for an 'inside' wrap) become via
    points fixed to the wrapping geom's body; because the wrapped path is a
    geodesic this keeps length and moment arms exact at the default pose
    (envelope theorem). A wrap's via points are left out where that lowers the
    worst moment-arm error against the wrapped path over SAMPLE_POSES by more
    than VIA_CHOICE_MARGIN_M. Sites in DROP_SITES are left out (with reasons).
  * broad muscles are split into several elements whose origins are spread
    along the line through the neighbouring muscles' MyoArm origins (SPLITS);
    girdle-side via points follow, fanned as widely as FAN_TOLERANCE_M allows;
    F0 is divided equally.
"""

import argparse
import math
import os
import sys
import xml.etree.ElementTree as ET

HERE = os.path.dirname(os.path.abspath(__file__))
CRATE = os.path.dirname(HERE)
DEFAULT_MJCF = os.path.join(CRATE, "..", "shared", "data", "mjcf")
DEFAULT_OUT = os.path.join(CRATE, "assets", "models", "arm.toml")

# --------------------------------------------------------------------------- vectors


def add(a, b):
    return [a[0] + b[0], a[1] + b[1], a[2] + b[2]]


def sub(a, b):
    return [a[0] - b[0], a[1] - b[1], a[2] - b[2]]


def scl(a, s):
    return [a[0] * s, a[1] * s, a[2] * s]


def dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def norm(a):
    return math.sqrt(dot(a, a))


def unit(a):
    n = norm(a)
    return [a[0] / n, a[1] / n, a[2] / n]


def matvec(m, v):
    return [dot(m[0], v), dot(m[1], v), dot(m[2], v)]


def mattvec(m, v):
    return [m[0][0] * v[0] + m[1][0] * v[1] + m[2][0] * v[2],
            m[0][1] * v[0] + m[1][1] * v[1] + m[2][1] * v[2],
            m[0][2] * v[0] + m[1][2] * v[1] + m[2][2] * v[2]]


def matmul(a, b):
    return [[sum(a[i][k] * b[k][j] for k in range(3)) for j in range(3)] for i in range(3)]


def transpose(m):
    return [[m[j][i] for j in range(3)] for i in range(3)]


IDENTITY = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]


def axis_angle(axis, angle):
    x, y, z = unit(axis)
    c, s = math.cos(angle), math.sin(angle)
    t = 1 - c
    return [[t * x * x + c, t * x * y - s * z, t * x * z + s * y],
            [t * x * y + s * z, t * y * y + c, t * y * z - s * x],
            [t * x * z - s * y, t * y * z + s * x, t * z * z + c]]


def quat_to_mat(q):
    w, x, y, z = q
    n = math.sqrt(w * w + x * x + y * y + z * z)
    w, x, y, z = w / n, x / n, y / n, z / n
    return [[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]]


def floats(text):
    return [float(t) for t in text.split()]


# --------------------------------------------------------------------------- MJCF reading


class Body:
    def __init__(self, name, parent, pos):
        self.name = name
        self.parent = parent
        self.pos = pos
        self.joints = []  # (name, axis, range)
        self.sites = {}
        self.geoms = {}
        self.mass = None
        self.com = None
        self.inertia = None  # full 3x3 about the COM, body axes
        self.children = []


def read_inertial(body, el):
    body.mass = float(el.get("mass"))
    body.com = floats(el.get("pos", "0 0 0"))
    if el.get("fullinertia"):
        xx, yy, zz, xy, xz, yz = floats(el.get("fullinertia"))
        body.inertia = [[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]]
    else:
        d = floats(el.get("diaginertia"))
        r = quat_to_mat(floats(el.get("quat", "1 0 0 0")))
        # I = R diag(d) R^T: principal axes rotated into the body frame.
        body.inertia = [[sum(r[i][k] * d[k] * r[j][k] for k in range(3)) for j in range(3)] for i in range(3)]


def read_body_contents(body, el):
    for ch in el:
        if ch.tag == "inertial":
            read_inertial(body, ch)
        elif ch.tag == "joint":
            if floats(ch.get("pos", "0 0 0")) != [0.0, 0.0, 0.0] or ch.get("ref"):
                raise SystemExit(f"joint {ch.get('name')}: only joints at the body origin with ref 0 are handled")
            body.joints.append((ch.get("name"), floats(ch.get("axis", "0 0 1")), floats(ch.get("range", "0 0"))))
        elif ch.tag == "site":
            body.sites[ch.get("name")] = floats(ch.get("pos", "0 0 0"))
        elif ch.tag == "geom" and ch.get("name"):
            body.geoms[ch.get("name")] = {
                "type": ch.get("type", "sphere"),
                "size": floats(ch.get("size", "0")),
                "pos": floats(ch.get("pos", "0 0 0")),
                "quat": floats(ch.get("quat", "1 0 0 0")) if ch.get("quat") else None,
                "euler": ch.get("euler"),
            }


def read_arm(mjcf_dir):
    chain = ET.parse(os.path.join(mjcf_dir, "arm", "myoarm_r_chain.xml")).getroot()
    torso = ET.parse(os.path.join(mjcf_dir, "torso", "myotorso_chain.xml")).getroot()
    bodies = {}

    # Thorax: MyoTorso's chest_r holds the MoBL thorax sites and wrap geoms.
    chest = next(b for b in torso.iter("body") if b.get("name") == "chest_r")
    thorax = Body("thorax", None, [0.0, 0.0, 0.0])
    for ch in chest:
        if ch.tag in ("site", "geom"):
            read_body_contents(thorax, [ch])
    cervical = next(b for b in chest.iter("body") if b.get("name") == "cervical_spine")
    attach = next(s for s in cervical.iter("site") if s.get("name") == "arm_attach_r")
    arm_attach = add(floats(cervical.get("pos")), floats(attach.get("pos")))
    torso_body = next(b for b in torso.iter("body") if b.get("name") == "torso")
    arm_attachment = next(b for b in torso_body if b.tag == "body" and b.get("name") == "Arm_attachment")
    ti = torso_body.find("inertial")
    thorax.mass = float(ti.get("mass"))
    thorax.com = sub(floats(ti.get("pos")), floats(arm_attachment.get("pos")))
    d = floats(ti.get("diaginertia"))
    thorax.inertia = [[d[0], 0, 0], [0, d[1], 0], [0, 0, d[2]]]
    bodies["thorax"] = thorax

    def walk(el, parent, pos):
        if el.get("quat") or el.get("euler") or el.get("axisangle"):
            raise SystemExit(f"body {el.get('name')}: rotated body frames are not handled")
        b = Body(el.get("name"), parent, pos)
        read_body_contents(b, el)
        bodies[b.name] = b
        if parent:
            bodies[parent].children.append(b.name)
        for ch in el:
            if ch.tag == "body":
                walk(ch, b.name, floats(ch.get("pos", "0 0 0")))

    clav = next(b for b in chain if b.tag == "body")
    walk(clav, "thorax", add(arm_attach, floats(clav.get("pos", "0 0 0"))))
    thorax.children.append(clav.get("name"))

    tendons = {}
    for sp in ET.parse(os.path.join(mjcf_dir, "arm", "myoarm_r_tendon.xml")).getroot().iter("spatial"):
        elems = []
        for ch in sp:
            if ch.tag == "site":
                elems.append(("site", ch.get("site")))
            elif ch.tag == "geom":
                elems.append(("geom", ch.get("geom"), ch.get("sidesite")))
        tendons[sp.get("name")] = elems

    actuators = {}
    muscle_root = ET.parse(os.path.join(mjcf_dir, "arm", "myoarm_r_muscle.xml")).getroot()
    gains = {}
    for el in muscle_root.iter():
        if el.tag == "general":
            gains[el.get("name")] = (floats(el.get("gainprm")), floats(el.get("biasprm")))
    for el in muscle_root.iter():
        if el.tag == "general":
            gain, bias = gains[el.get("name")]
            f0 = gain[2]
            note = None
            if gain != bias:
                twins = [n for n, (g, _) in gains.items() if n != el.get("name") and g == gain]
                if twins:
                    # The gain vector is a verbatim copy of another muscle's
                    # (a copy slip in the source); MyoArm keeps gain == bias
                    # for every other muscle, so the bias vector holds this
                    # muscle's own parameters.
                    f0 = bias[2]
                    note = f"gainprm copies {twins[0]}'s; F0 from biasprm[2]"
            actuators[el.get("tendon")] = (el.get("name"), f0, note)
        elif el.tag == "muscle":
            actuators[el.get("tendon")] = (el.get("name"), float(el.get("force")), None)
    return bodies, tendons, actuators


# --------------------------------------------------------------------------- MyoArm kinematics

# Equality constraints of MyoArm that matter here: shoulder1_r2 = -elv_angle.
# The shoulder-girdle joints are coupled to shoulder_elv with zero offset, so
# at the poses used by this script (girdle held at its neutral) they stay 0.


def myoarm_pose(bodies, q):
    """World rotation and origin of every MyoArm body; q: joint name -> rad."""
    rot, org = {}, {}

    def visit(name, parent_rot, parent_org):
        b = bodies[name]
        o = add(parent_org, matvec(parent_rot, b.pos))
        r = parent_rot
        for jname, axis, _ in b.joints:
            r = matmul(r, axis_angle(axis, q.get(jname, 0.0)))
        rot[name], org[name] = r, o
        for c in b.children:
            visit(c, r, o)

    visit("thorax", IDENTITY, [0.0, 0.0, 0.0])
    return rot, org


def find_site(bodies, site):
    for b in bodies.values():
        if site in b.sites:
            return b.name, b.sites[site]
    raise SystemExit(f"site {site} not found")


def find_geom(bodies, geom):
    for b in bodies.values():
        if geom in b.geoms:
            return b.name, b.geoms[geom]
    raise SystemExit(f"geom {geom} not found")


# --------------------------------------------------------------------------- wrapping
# Straight-line tendons wrapped over spheres and (infinite) cylinders with the
# semantics of MuJoCo's spatial tendons: the wrap is solved in a 2D plane
# (sphere: the plane through the centre and both end points; cylinder: the
# cross-section, with the axial coordinate interpolated along the unrolled
# path). A side site selects the side; a side site inside the geom makes an
# 'inside' wrap (the path must pass through the disc, touching its rim).


def _segments_cross(p1, p2, p3, p4):
    det = (p4[1] - p3[1]) * (p2[0] - p1[0]) - (p4[0] - p3[0]) * (p2[1] - p1[1])
    if abs(det) < 1e-15:
        return False
    a = ((p4[0] - p3[0]) * (p1[1] - p3[1]) - (p4[1] - p3[1]) * (p1[0] - p3[0])) / det
    b = ((p2[0] - p1[0]) * (p1[1] - p3[1]) - (p2[1] - p1[1]) * (p1[0] - p3[0])) / det
    return 0 <= a <= 1 and 0 <= b <= 1


def _circle_wrap(a, b, side, r):
    la, lb = a[0] ** 2 + a[1] ** 2, b[0] ** 2 + b[1] ** 2
    if la < r * r or lb < r * r:
        return None
    d = (b[0] - a[0], b[1] - a[1])
    dd = d[0] ** 2 + d[1] ** 2
    if dd < 1e-15:
        return None
    t = min(1.0, max(0.0, -(d[0] * a[0] + d[1] * a[1]) / dd))
    near = (a[0] + t * d[0], a[1] + t * d[1])
    if near[0] ** 2 + near[1] ** 2 > r * r and (side is None or side[0] * near[0] + side[1] * near[1] >= 0):
        return None
    ra, rb = math.sqrt(la - r * r), math.sqrt(lb - r * r)
    best = None
    for k, sgn in enumerate((1.0, -1.0)):
        # Tangent points from a and from b, on the same turning side.
        ta = ((a[0] * r * r + sgn * r * a[1] * ra) / la, (a[1] * r * r - sgn * r * a[0] * ra) / la)
        tb = ((b[0] * r * r - sgn * r * b[1] * rb) / lb, (b[1] * r * r + sgn * r * b[0] * rb) / lb)
        if side is not None:
            m = (ta[0] + tb[0], ta[1] + tb[1])
            mn = math.hypot(*m) or 1.0
            good = (m[0] * side[0] + m[1] * side[1]) / mn
        else:
            good = -((ta[0] - tb[0]) ** 2 + (ta[1] - tb[1]) ** 2)
        if _segments_cross(a, ta, b, tb):
            good = -1e4
        if best is None or good > best[0]:
            best = (good, k, ta, tb)
    _, k, ta, tb = best
    if _segments_cross(a, ta, b, tb):
        return None
    ang = math.acos(max(-1.0, min(1.0, (ta[0] * tb[0] + ta[1] * tb[1]) / (r * r))))
    turn = ta[1] * tb[0] - ta[0] * tb[1]
    if (turn > 0 and k == 1) or (turn < 0 and k == 0):
        ang = 2 * math.pi - ang
    return ta, tb, r * ang


def _inside_wrap(a, b, r):
    la, lb = math.hypot(*a), math.hypot(*b)
    if la <= r or lb <= r:
        return None
    d = (b[0] - a[0], b[1] - a[1])
    dd = d[0] ** 2 + d[1] ** 2
    if dd > 1e-15:
        t = -(d[0] * a[0] + d[1] * a[1]) / dd
        if 0 < t < 1 and math.hypot(a[0] + t * d[0], a[1] + t * d[1]) <= r:
            return None  # the straight path already passes through the disc
    # Shortest path a -> rim -> b: minimise over the rim angle (unimodal on
    # the arc between the directions of a and b), golden-section search.
    th_a, th_b = math.atan2(a[1], a[0]), math.atan2(b[1], b[0])
    span = (th_b - th_a + math.pi) % (2 * math.pi) - math.pi

    def length(s):
        th = th_a + s * span
        p = (r * math.cos(th), r * math.sin(th))
        return math.hypot(a[0] - p[0], a[1] - p[1]) + math.hypot(b[0] - p[0], b[1] - p[1])

    lo, hi = 0.0, 1.0
    g = (math.sqrt(5) - 1) / 2
    x1, x2 = hi - g * (hi - lo), lo + g * (hi - lo)
    f1, f2 = length(x1), length(x2)
    for _ in range(100):
        if f1 < f2:
            hi, x2, f2 = x2, x1, f1
            x1 = hi - g * (hi - lo)
            f1 = length(x1)
        else:
            lo, x1, f1 = x1, x2, f2
            x2 = lo + g * (hi - lo)
            f2 = length(x2)
    th = th_a + 0.5 * (lo + hi) * span
    p = (r * math.cos(th), r * math.sin(th))
    return p, p, 0.0


def wrap(x0, x1, centre, rot, geom, side):
    """Tangent points (world) and wrapped arc length, or None if no wrap."""
    radius = geom["size"][0]
    cyl = geom["type"] == "cylinder"
    p0 = mattvec(rot, sub(x0, centre))
    p1 = mattvec(rot, sub(x1, centre))
    if cyl:
        e0, e1 = [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]
    else:
        e0 = unit(p0)
        n = cross(p0, p1)
        if norm(n) < 1e-12:
            i = max(range(3), key=lambda k: abs(e0[k]))
            helper = [1.0, 1.0, 1.0]
            helper[i] = 0.0
            n = cross(e0, helper)
        e1 = unit(cross(unit(n), e0))
    a = (dot(p0, e0), dot(p0, e1))
    b = (dot(p1, e0), dot(p1, e1))
    sd, inside = None, False
    if side is not None:
        s = mattvec(rot, sub(side, centre))
        sd = (dot(s, e0), dot(s, e1))
        ns = math.hypot(*sd)
        if ns >= radius:
            sd = (sd[0] / ns * radius, sd[1] / ns * radius)
        else:
            inside = True
    res = _inside_wrap(a, b, radius) if inside else _circle_wrap(a, b, sd, radius)
    if res is None:
        return None
    ta, tb, arc = res
    q0 = add(scl(e0, ta[0]), scl(e1, ta[1]))
    q1 = add(scl(e0, tb[0]), scl(e1, tb[1]))
    if cyl:
        l0 = math.hypot(p0[0] - q0[0], p0[1] - q0[1])
        l1 = math.hypot(p1[0] - q1[0], p1[1] - q1[1])
        total = l0 + arc + l1
        q0[2] = p0[2] + (p1[2] - p0[2]) * l0 / total
        q1[2] = p0[2] + (p1[2] - p0[2]) * (l0 + arc) / total
        arc = math.hypot(arc, q1[2] - q0[2])
    w0 = add(matvec(rot, q0), centre)
    w1 = add(matvec(rot, q1), centre)
    return w0, w1, arc


def geom_rot(geom, name):
    if geom["euler"] is not None:
        raise SystemExit(f"geom {name}: euler orientation not handled")
    return quat_to_mat(geom["quat"]) if geom["quat"] else IDENTITY


def tendon_path(bodies, tendon, pose):
    """World path of a MyoArm tendon at a pose: list of (body, world point,
    kind, site or geom name) with kind 'site', 'wrap' or 'inside', plus its
    MuJoCo length."""
    rot, org = pose

    def world(body, p):
        return add(org[body], matvec(rot[body], p))

    pts, length, pending = [], 0.0, None
    for el in tendon:
        if el[0] == "site":
            body, p = find_site(bodies, el[1])
            x = world(body, p)
            if pending is not None:
                gname, side = pending
                gbody, g = find_geom(bodies, gname)
                centre = world(gbody, g["pos"])
                grot = matmul(rot[gbody], geom_rot(g, gname))
                side_w = None
                if side:
                    sbody, sp = find_site(bodies, side)
                    side_w = world(sbody, sp)
                res = wrap(pts[-1][1], x, centre, grot, g, side_w)
                if res is not None:
                    w0, w1, arc = res
                    if arc == 0.0:
                        pts.append((gbody, w0, "inside", gname))
                        length += norm(sub(w0, pts[-2][1]))
                    else:
                        length += norm(sub(w0, pts[-1][1])) + arc
                        pts.append((gbody, w0, "wrap", gname))
                        pts.append((gbody, w1, "wrap", gname))
                pending = None
            if pts:
                length += norm(sub(x, pts[-1][1]))
            pts.append((body, x, "site", el[1]))
        else:
            pending = (el[1], el[2])
    return pts, length


# --------------------------------------------------------------------------- our model

# MyoArm body -> our segment. Bodies mapped to one segment are rigidly fixed
# to it at the reference posture; every frame is parallel, so a point moves
# into the segment frame by the sum of the body offsets.
SEGMENT_OF = {
    "thorax": "thorax",
    "clavicle_r": "clavicle",
    "clavphant_r": "scapula",
    "scapula_r": "scapula",
    "scapphant_r": "humerus",
    "humphant_r": "humerus",
    "humphant1_r": "humerus",
    "humerus_r": "humerus",
    "ulna_r": "ulna",
    "radius_r": "radius",
}
SEGMENT_ROOT = {"thorax": "thorax", "clavicle": "clavicle_r", "scapula": "scapula_r",
                "humerus": "humerus_r", "ulna": "ulna_r", "radius": "radius_r", "hand": "lunate_r"}


def segment_of(bodies, body):
    b = body
    while b not in SEGMENT_OF:
        if b == "lunate_r":
            return "hand"
        b = bodies[b].parent
        if b is None:
            raise SystemExit(f"body {body} is not mapped to a segment")
    return SEGMENT_OF[b]


def offset_to_root(bodies, body, root):
    """Position of `body`'s origin in the frame of `root` at zero angles."""
    off = [0.0, 0.0, 0.0]
    b = body
    while b != root:
        off = add(off, bodies[b].pos)
        b = bodies[b].parent
        if b is None:
            # root is a descendant (a phantom body sharing the origin)
            return scl(offset_to_root(bodies, root, body), -1.0)
    return off


def point_in_segment(bodies, body, p):
    seg = segment_of(bodies, body)
    return seg, add(offset_to_root(bodies, body, SEGMENT_ROOT[seg]), p)


# Reference pose: the model's default (upper arm hanging, elbow at 90 deg,
# forearm neutral, wrist straight); via points are taken here.
REFERENCE_Q = {"elbow_flexion_r": math.pi / 2}

MUSCLES = [
    # MyoArm tendon, region, endurance joint
    ("DELT1", "shoulder", "shoulder"), ("DELT2", "shoulder", "shoulder"), ("DELT3", "shoulder", "shoulder"),
    ("SUPSP", "shoulder", "shoulder"), ("INFSP", "shoulder", "shoulder"), ("SUBSC", "shoulder", "shoulder"),
    ("TMIN", "shoulder", "shoulder"), ("TMAJ", "shoulder", "shoulder"),
    ("PECM1", "shoulder", "shoulder"), ("PECM2", "shoulder", "shoulder"), ("PECM3", "shoulder", "shoulder"),
    ("LAT1", "shoulder", "shoulder"), ("LAT2", "shoulder", "shoulder"), ("LAT3", "shoulder", "shoulder"),
    ("CORB", "shoulder", "shoulder"),
    ("BIClong", "arm_flexor", "elbow"), ("BICshort", "arm_flexor", "elbow"),
    ("BRA", "arm_flexor", "elbow"), ("BRD", "arm_flexor", "elbow"),
    ("TRIlong", "arm_extensor", "elbow"), ("TRIlat", "arm_extensor", "elbow"),
    ("TRImed", "arm_extensor", "elbow"), ("ANC", "arm_extensor", "elbow"),
    ("SUP", "forearm", "grip"), ("PT", "forearm", "grip"), ("PQ", "forearm", "grip"),
    ("FCR", "wrist_flexor", "grip"), ("FCU", "wrist_flexor", "grip"), ("PL", "wrist_flexor", "grip"),
    ("ECRL", "wrist_extensor", "grip"), ("ECRB", "wrist_extensor", "grip"), ("ECU", "wrist_extensor", "grip"),
]

DESCRIPTIONS = {
    "DELT1": "deltoid, anterior (clavicular) part", "DELT2": "deltoid, middle (acromial) part",
    "DELT3": "deltoid, posterior (spinal) part", "SUPSP": "supraspinatus", "INFSP": "infraspinatus",
    "SUBSC": "subscapularis", "TMIN": "teres minor", "TMAJ": "teres major",
    "PECM1": "pectoralis major, clavicular part", "PECM2": "pectoralis major, sternal (thoracic) part",
    "PECM3": "pectoralis major, costal (thoracic) part", "LAT1": "latissimus dorsi, thoracic part",
    "LAT2": "latissimus dorsi, lumbar part", "LAT3": "latissimus dorsi, iliac part",
    "CORB": "coracobrachialis", "BIClong": "biceps brachii, long head", "BICshort": "biceps brachii, short head",
    "BRA": "brachialis", "BRD": "brachioradialis", "TRIlong": "triceps brachii, long head",
    "TRIlat": "triceps brachii, lateral head", "TRImed": "triceps brachii, medial head", "ANC": "anconeus",
    "SUP": "supinator", "PT": "pronator teres", "PQ": "pronator quadratus",
    "FCR": "flexor carpi radialis", "FCU": "flexor carpi ulnaris", "PL": "palmaris longus",
    "ECRL": "extensor carpi radialis longus", "ECRB": "extensor carpi radialis brevis",
    "ECU": "extensor carpi ulnaris",
}

# Broad muscles split into elements. (muscle, n, upper neighbour origin site,
# lower neighbour origin site): the origin band runs U -> O -> D through the
# MyoArm origins of the neighbouring parts; a missing neighbour is mirrored
# (U = 2 O - D). Elements sit at the centres of n equal parts of the band
# from half-way-to-U to half-way-to-D: n = 2 gives O + (U-O)/4 and
# O + (D-O)/4, n = 3 gives O + (U-O)/3, O and O + (D-O)/3.
SPLITS = {
    "DELT1": (2, None, "DELT2_DELT2-P4_r"),
    "DELT2": (2, "DELT1_DELT1-P4_r", "DELT3_DELT3-P1_r"),
    "DELT3": (2, "DELT2_DELT2-P4_r", None),
    "PECM1": (2, "DELT1_DELT1-P4_r", None),
    "INFSP": (3, "SUPSP_SUPSP-P3_r", "TMIN_TMIN-P3_r"),
    "SUBSC": (3, "SUPSP_SUPSP-P3_r", "TMAJ_TMAJ-P4_r"),
}


def split_origins(o, u, d, n):
    if u is None:
        u = sub(scl(o, 2.0), d)
    if d is None:
        d = sub(scl(o, 2.0), u)
    if n == 2:
        return [add(o, scl(sub(u, o), 0.25)), add(o, scl(sub(d, o), 0.25))]
    if n == 3:
        return [add(o, scl(sub(u, o), 1 / 3)), list(o), add(o, scl(sub(d, o), 1 / 3))]
    raise SystemExit("only splits into 2 or 3 elements are defined")


def segment_depth(seg):
    return ["thorax", "clavicle", "scapula", "humerus", "ulna", "radius", "hand"].index(seg)


# Sites left out of a path, with the reason (stated again in the TOML).
DROP_SITES = {
    "TRIlong_TRIlong-P1b_r": "MyoArm's TRIlong-P1b sits on the humerus 3 mm from the scapular origin, so the "
                             "shoulder line of action hangs on a 3 mm segment: +31 mm flexion moment arm at the "
                             "neutral pose, -33 mm at 45 deg flexion. MoBL's path has no such point; without it "
                             "TRIlong extends (-35 mm) and adducts (-26 mm) the shoulder, smoothly over the range.",
}

# Poses (offsets from the default, radians) over which a muscle's via-point
# choice is judged against MyoArm's wrapped path.
SAMPLE_POSES = [{}] + [{c: math.radians(v)} for c, vals in [
    ("elbow_flexion", [30, 60, 120]), ("shoulder_flexion", [-30, 45, 90]), ("shoulder_abduction", [30, 60]),
    ("shoulder_rotation", [-45, 45]), ("forearm_pronation", [-60, 60]), ("wrist_flexion", [-30, 30]),
    ("wrist_deviation", [-15, 8])] for v in vals]
COORD_SEGMENT = {"shoulder_flexion": "humerus", "shoulder_abduction": "humerus", "shoulder_rotation": "humerus",
                 "elbow_flexion": "ulna", "forearm_pronation": "radius", "wrist_flexion": "hand",
                 "wrist_deviation": "hand"}
# Keep the exact-at-default via points unless leaving some out lowers the
# worst moment-arm error over SAMPLE_POSES by more than this (m).
VIA_CHOICE_MARGIN_M = 0.003


def effective_tendon(tendons, tname):
    return [e for e in tendons[tname] if not (e[0] == "site" and e[1] in DROP_SITES)]


def crossed_coordinates(path):
    lo, hi = segment_depth(path[0][0]), segment_depth(path[-1][0])
    return [c for c in COORDS if lo < segment_depth(COORD_SEGMENT[c]) <= hi]


def choose_via_points(bodies, axes, tendon, full, probe):
    """Pick which wraps active at the default pose keep their via points:
    returns (kept wrap names, worst error with all, worst error chosen)."""
    geoms = sorted({g for _, _, k, g in full if k != "site"})
    coords = crossed_coordinates(full)
    if not geoms or not coords:
        return set(geoms), 0.0, 0.0
    ref = {}
    for i, pq in enumerate(SAMPLE_POSES):
        q = full_q(pq)
        for c in coords:
            ref[i, c] = moment_arm(lambda qq: myoarm_length(bodies, tendon, qq, axes), q, c)

    def worst(keep):
        m = {"path": [(s, p) for s, p, k, g in full if k == "site" or g in keep]}
        e = 0.0
        for i, pq in enumerate(SAMPLE_POSES):
            q = full_q(pq)
            for c in coords:
                e = max(e, abs(moment_arm(lambda qq: probe.length(m, qq), q, c) - ref[i, c]))
        return e

    subsets = [set()]
    for g in geoms:
        subsets += [s | {g} for s in subsets]
    scored = sorted(((worst(s), -len(s), sorted(s)) for s in subsets))
    e_all = worst(set(geoms))
    e_best, _, best = scored[0]
    if e_best < e_all - VIA_CHOICE_MARGIN_M:
        return set(best), e_all, e_best
    return set(geoms), e_all, e_all


def fan_split(path, new_origin, factor=1.0):
    """Element path with its origin moved to new_origin: the girdle-side
    points (thorax, clavicle, scapula: one rigid body, parallel frames) move
    by the origin offset scaled by their path distance from the first point
    past the shoulder, so the elements fan out from the common insertion."""
    d = sub(new_origin, path[0][1])
    k = next(i for i, (s, _) in enumerate(path) if segment_depth(s) >= 3)
    if k == 0:
        raise SystemExit("split muscle has no girdle-side origin")
    # Girdle frames differ by translations only; distances need one frame.
    pts = [add(OFFSETS[s], p) for s, p in path[:k + 1]] if OFFSETS else None
    dist = [0.0] * (k + 1)
    for i in range(k - 1, -1, -1):
        dist[i] = dist[i + 1] + norm(sub(pts[i + 1], pts[i]))
    out = []
    for i, (s, p) in enumerate(path):
        if i < k:
            f = 1.0 if i == 0 else factor * dist[i] / dist[0]
            out.append((s, add(p, scl(d, f))))
        else:
            out.append((s, p))
    return out


OFFSETS = {}

# Split elements may turn the whole muscle's line of action by at most this
# much (moment arm, m) at any sample pose; the fan is narrowed until they do.
FAN_TOLERANCE_M = 0.002
FAN_FACTORS = [1.0, 0.5, 0.25, 0.125, 0.0]


def choose_fan(probe, path, origins):
    coords = crossed_coordinates(path)
    base = {"path": path}
    ref = {(i, c): moment_arm(lambda qq: probe.length(base, qq), full_q(pq), c)
           for i, pq in enumerate(SAMPLE_POSES) for c in coords}
    for f in FAN_FACTORS:
        ok = True
        for o in origins:
            m = {"path": fan_split(path, o, f)}
            for (i, c), r in ref.items():
                if abs(moment_arm(lambda qq: probe.length(m, qq), full_q(SAMPLE_POSES[i]), c) - r) > FAN_TOLERANCE_M:
                    ok = False
                    break
            if not ok:
                break
        if ok:
            return f
    return 0.0


def build_muscles(bodies, tendons, actuators, axes):
    pose = myoarm_pose(bodies, REFERENCE_Q)
    rot, org = pose
    probe = OurModel(bodies, axes, [])
    for seg in ["thorax", "clavicle", "scapula"]:
        OFFSETS[seg] = segment_origin_in_thorax(bodies, seg)
    # The humerus frame origin (glenohumeral centre) in thorax axes, for the
    # first moving point of a fanned path.
    OFFSETS["humerus"] = add(OFFSETS["scapula"], bodies["scapphant_r"].pos)
    out = []
    for name, region, joint in MUSCLES:
        tname = name + "_tendon"
        act, f0, note = actuators[tname]
        tendon = effective_tendon(tendons, tname)
        dropped = [e[1] for e in tendons[tname] if e[0] == "site" and e[1] in DROP_SITES]
        pts, _ = tendon_path(bodies, tendon, pose)
        full = []
        for body, xw, kind, what in pts:
            local = mattvec(rot[body], sub(xw, org[body]))
            seg, p = point_in_segment(bodies, body, local)
            full.append((seg, p, kind, what))
        if segment_depth(full[0][0]) > segment_depth(full[-1][0]):
            full.reverse()
        wraps = sorted({el[1] for el in tendon if el[0] == "geom"})
        active = sorted({g for _, _, k, g in full if k != "site"})
        kept, e_all, e_chosen = choose_via_points(bodies, axes, tendon, full, probe)
        path = [(s, p) for s, p, k, g in full if k == "site" or g in kept]
        n_via = sum(1 for _, _, k, g in full if k != "site" and g in kept)
        elements = [(name, path)]
        fan = None
        if name in SPLITS:
            n, usite, dsite = SPLITS[name]

            def origin_in(site, seg):
                body, p = find_site(bodies, site)
                s2, q = point_in_segment(bodies, body, p)
                # clavicle, scapula and thorax are one rigid body here
                return add(q, sub(OFFSETS[s2], OFFSETS[seg]))

            oseg, o = path[0]
            u = origin_in(usite, oseg) if usite else None
            d = origin_in(dsite, oseg) if dsite else None
            origins = split_origins(o, u, d, n)
            fan = choose_fan(probe, path, origins)
            elements = [(f"{name}_{k + 1}", fan_split(path, p, fan)) for k, p in enumerate(origins)]
        for ename, epath in elements:
            out.append({
                "name": ename, "source": name, "region": region, "joint": joint,
                "f0": f0 / len(elements), "path": epath, "wraps": wraps, "active": active,
                "kept": sorted(kept), "n_via": n_via, "err_all": e_all, "err_chosen": e_chosen,
                "note": note, "actuator": act, "dropped": dropped,
                "fan": fan if name in SPLITS else None,
            })
    return out


def segment_origin_in_thorax(bodies, seg):
    return offset_to_root(bodies, SEGMENT_ROOT[seg], "thorax")


# --------------------------------------------------------------------------- joints and coordinates

DEG = 180.0 / math.pi


def coordinate_axes(bodies):
    """Our joint axes, with signs chosen so positive = flexion / abduction /
    internal rotation / elbow flexion / pronation / wrist flexion / ulnar
    deviation; checked against the geometry."""
    hum = bodies["humerus_r"].joints[0][1]          # shoulder_rot: humeral long axis (up)
    elv = bodies["humphant1_r"].joints[0][1]        # shoulder_elv at plane 0: abduction
    a_y, a_e = unit(hum), unit(elv)
    a_f = unit(cross(a_y, a_e))                     # elevation axis of the flexion plane
    elbow = bodies["ulna_r"].joints[0][1]
    pro = bodies["radius_r"].joints[0][1]
    dev = next(j[1] for j in bodies["lunate_r"].joints if j[0] == "deviation_r")
    flex = next(j[1] for j in bodies["lunate_r"].joints if j[0] == "flexion_r")

    # Geometric sign checks (frames are parallel to the thorax at zero):
    # x anterior, y up, z right (lateral for this right arm).
    down = [0.0, -1.0, 0.0]
    assert cross(a_f, down)[0] > 0.9, "flexion must swing the hanging arm forward (+x)"
    assert cross(a_e, down)[2] > 0.9, "abduction must swing the hanging arm laterally (+z)"
    assert cross(a_y, [1.0, 0.0, 0.0])[2] < -0.9, "internal rotation turns the forearm medially (-z)"
    assert cross(elbow, down)[0] > 0.9, "elbow flexion swings the hanging forearm forward"
    radius_tip = bodies["lunate_r"].pos                 # wrist centre in the radius frame
    assert cross(pro, radius_tip)[2] < 0, "pronation swings the (anterior) distal radius medially"
    # Hand: radial side = thumb (trapezium); palmar side = flexor tunnel.
    mcp3 = offset_to_root(bodies, "3proxph_r", "lunate_r")
    radial = sub(offset_to_root(bodies, "trapezium_r", "lunate_r"), offset_to_root(bodies, "hamate_r", "lunate_r"))
    palmar = [0.0, 0.0, -1.0]
    dev_sign = -1.0 if dot(cross(dev, mcp3), radial) > 0 else 1.0  # ulnar deviation positive
    flex_sign = 1.0 if dot(cross(flex, mcp3), palmar) > 0 else -1.0
    assert dev_sign == -1.0 and flex_sign == 1.0, "MyoArm wrist signs changed: review the ranges below"
    return {
        "shoulder": [a_f, a_e, a_y],
        "elbow": elbow,
        "pro": pro,
        "wrist": [scl(dev, dev_sign), scl(flex, flex_sign)],
        "dev_sign": dev_sign,
        "flex_sign": flex_sign,
    }


def joint_range(bodies, body, joint):
    return next(j[2] for j in bodies[body].joints if j[0] == joint)


def coordinates(bodies, axes):
    elv = joint_range(bodies, "humphant1_r", "shoulder_elv_r")
    plane = joint_range(bodies, "humphant_r", "elv_angle_r")
    rot = joint_range(bodies, "humerus_r", "shoulder_rot_r")
    elbow = joint_range(bodies, "ulna_r", "elbow_flexion_r")
    pro = joint_range(bodies, "radius_r", "pro_sup_r")
    dev = joint_range(bodies, "lunate_r", "deviation_r")
    flex = joint_range(bodies, "lunate_r", "flexion_r")
    dev_r = sorted(x * axes["dev_sign"] for x in dev)
    flex_r = sorted(x * axes["flex_sign"] for x in flex)
    r = lambda v: round(v * DEG, 1)
    return [
        ("shoulder_flexion", 0.0, [-90.0, r(elv[1])],
         f"MoBL elevation limit {r(elv[1])} deg in the flexion plane; extension capped at 90 deg "
         f"(MoBL's elevation plane reaches {r(plane[0])} deg, which would allow elevation behind the body up to the same limit)"),
        ("shoulder_abduction", 0.0, [90.0 - r(plane[1]), r(elv[1])],
         f"MoBL elevation 0..{r(elv[1])} deg in the frontal plane; negative = horizontal adduction up to "
         f"{r(plane[1]) - 90.0:.1f} deg (MoBL plane of elevation limit {r(plane[1])} deg minus 90)"),
        ("shoulder_rotation", 0.0, [r(rot[0]), r(rot[1])], "MoBL shoulder_rot, same axis and sign (internal positive)"),
        ("elbow_flexion", 90.0, [r(elbow[0]), r(elbow[1])], "MoBL elbow_flexion"),
        ("forearm_pronation", 0.0, [r(pro[0]), r(pro[1])], "MoBL pro_sup; 0 = neutral (thumb up at elbow 90 deg)"),
        ("wrist_flexion", 0.0, [r(flex_r[0]), r(flex_r[1])], "MyoArm flexion_r"),
        ("wrist_deviation", 0.0, [r(dev_r[0]), r(dev_r[1])],
         "MyoArm deviation_r with the sign flipped (MyoArm's positive is radial deviation): "
         f"{-r(dev_r[0])} deg radial to {r(dev_r[1])} deg ulnar"),
    ]


# --------------------------------------------------------------------------- our kinematics (for the report)

class OurModel:
    """Forward kinematics of the converted model, for moment-arm reports."""

    def __init__(self, bodies, axes, muscles):
        b = bodies
        self.joint = {
            "thorax": (None, [0.0, 0.0, 0.0], []),
            "clavicle": ("thorax", b["clavicle_r"].pos, []),
            "scapula": ("clavicle", b["clavphant_r"].pos, []),
            "humerus": ("scapula", b["scapphant_r"].pos,
                        [("shoulder_flexion", axes["shoulder"][0]), ("shoulder_abduction", axes["shoulder"][1]),
                         ("shoulder_rotation", axes["shoulder"][2])]),
            "ulna": ("humerus", b["ulna_r"].pos, [("elbow_flexion", axes["elbow"])]),
            "radius": ("ulna", b["radius_r"].pos, [("forearm_pronation", axes["pro"])]),
            "hand": ("radius", b["lunate_r"].pos,
                     [("wrist_deviation", axes["wrist"][0]), ("wrist_flexion", axes["wrist"][1])]),
        }
        self.muscles = muscles

    def pose(self, q):
        rot, org = {}, {}
        for seg in ["thorax", "clavicle", "scapula", "humerus", "ulna", "radius", "hand"]:
            parent, pos, dofs = self.joint[seg]
            r = rot[parent] if parent else IDENTITY
            o = add(org[parent], matvec(r, pos)) if parent else [0.0, 0.0, 0.0]
            for c, a in dofs:
                r = matmul(r, axis_angle(a, q.get(c, 0.0)))
            rot[seg], org[seg] = r, o
        return rot, org

    def length(self, m, q):
        rot, org = self.pose(q)
        pts = [add(org[s], matvec(rot[s], p)) for s, p in m["path"]]
        return sum(norm(sub(pts[i + 1], pts[i])) for i in range(len(pts) - 1))


def moment_arm(length_fn, q, c, h=1e-6):
    qp, qm = dict(q), dict(q)
    qp[c] = q.get(c, 0.0) + h
    qm[c] = q.get(c, 0.0) - h
    return -(length_fn(qp) - length_fn(qm)) / (2 * h)


COORDS = ["shoulder_flexion", "shoulder_abduction", "shoulder_rotation", "elbow_flexion",
          "forearm_pronation", "wrist_flexion", "wrist_deviation"]


def myoarm_length(bodies, tendon, q, axes):
    """MyoArm tendon length (with wrapping) at our coordinates q. The MoBL
    shoulder chain is held at zero and our flexion and abduction rotations
    are applied at the glenohumeral centre before MoBL's axial rotation,
    which reproduces our spherical joint exactly; the girdle stays neutral."""
    mq = {"elbow_flexion_r": q["elbow_flexion"], "pro_sup_r": q["forearm_pronation"],
          "flexion_r": q["wrist_flexion"] * axes["flex_sign"],
          "deviation_r": q["wrist_deviation"] * axes["dev_sign"],
          "shoulder_rot_r": q["shoulder_rotation"],
          "our_flexion": q["shoulder_flexion"], "our_abduction": q["shoulder_abduction"]}
    hp = bodies["humphant_r"]
    saved = hp.joints
    hp.joints = [("our_flexion", axes["shoulder"][0], [0, 0]), ("our_abduction", axes["shoulder"][1], [0, 0])] + saved
    try:
        return tendon_path(bodies, tendon, myoarm_pose(bodies, mq))[1]
    finally:
        hp.joints = saved


# --------------------------------------------------------------------------- TOML output


def fmt(x):
    v = round(x, 9)
    if v == 0:
        v = 0.0
    s = repr(v)
    return s


def vec(v):
    return "[" + ", ".join(fmt(x) for x in v) + "]"


LICENSE_TEXT = (
    "Derived from MyoArm (MyoSuite, PyPI package myo-sim 0.2.3), Copyright 2025 Vikash Kumar, "
    "Vittorio Caggiano, and MyoTorso (myo-sim 0.2.3), Copyright 2024 Rohan Walia, Morgane Billot, "
    "Kevin Garzon-Aguirre, Swathika Subramanian, Huiyi Wang, Mohamed Irfan Refai, Guillaume Durandau, "
    "Vikash Kumar, Vittorio Caggiano; modified by the MuscleMimic team. Licensed under the Apache License, "
    "Version 2.0 (the \"License\"); you may not use this file except in compliance with the License. You may "
    "obtain a copy of the License at http://www.apache.org/licenses/LICENSE-2.0 . Unless required by applicable "
    "law or agreed to in writing, software distributed under the License is distributed on an \"AS IS\" BASIS, "
    "WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied. See the License for the specific "
    "language governing permissions and limitations under the License. MyoArm is derived from the MoBL "
    "upper-extremity OpenSim model (Holzbaur, Murray and Delp 2005, Ann Biomed Eng 33:829-840). Changes: "
    "converted to the myofatigue model format by scripts/arm_from_myoarm.py; shoulder girdle welded at its "
    "neutral posture; glenohumeral joint re-parametrised as flexion/abduction/rotation; hand bones merged; "
    "wrapping surfaces replaced by via points at the default pose; broad muscles split into elements; finger "
    "muscles and ligaments omitted; hand mass from de Leva (1996)."
)

# de Leva (1996) J Biomech 29:1223-1230, Table 4, males (stature 1741 mm):
# segment lengths between joint centres (mm) and mass fractions.
DE_LEVA = {"stature_mm": 1741.0, "upper_arm_mm": 281.7, "forearm_mm": 268.9, "hand_mm": 86.2,
           "upper_arm_mass": 0.0271, "forearm_mass": 0.0162, "hand_mass": 0.0061,
           "hand_com": 0.7900, "hand_r_sag": 0.628, "hand_r_trans": 0.513, "hand_r_long": 0.401}
REFERENCE_MASS_KG = 75.0


def write_toml(bodies, muscles, axes, coords, out_path, mjcf_dir):
    b = bodies
    elbow_c = b["ulna_r"].pos                                  # in the humerus frame
    radius_o = b["radius_r"].pos                               # in the ulna frame
    wrist_in_ulna = add(radius_o, b["lunate_r"].pos)
    forearm_len = norm(wrist_in_ulna)
    humerus_len = norm(elbow_c)
    mcp3 = offset_to_root(b, "3proxph_r", "lunate_r")
    hand_len = norm(mcp3)
    stature = (humerus_len + forearm_len) / (DE_LEVA["upper_arm_mm"] + DE_LEVA["forearm_mm"]) * DE_LEVA["stature_mm"]
    stature = round(stature, 2)
    mass = REFERENCE_MASS_KG

    # Hand: de Leva mass, COM on the wrist -> MCP3 line, radii of gyration.
    hand_mass = DE_LEVA["hand_mass"] * mass
    hand_com = scl(mcp3, DE_LEVA["hand_com"])
    ixx = hand_mass * (DE_LEVA["hand_r_sag"] * hand_len) ** 2     # flexion axis ~ x
    izz = hand_mass * (DE_LEVA["hand_r_trans"] * hand_len) ** 2   # deviation axis ~ z
    iyy = hand_mass * (DE_LEVA["hand_r_long"] * hand_len) ** 2

    u = unit(wrist_in_ulna)
    load_in_ulna = scl(u, 0.15)
    load_in_radius = sub(load_in_ulna, radius_o)

    L = []
    w = L.append
    w("# Right upper-extremity model: thorax, shoulder girdle, humerus, ulna, radius, hand.")
    w("# GENERATED by scripts/arm_from_myoarm.py from ../shared/data/mjcf (MyoArm, MyoTorso); do not edit by hand.")
    w("#")
    w("# Licence and attribution (Apache License 2.0):")
    w("#   Derived from MyoArm (MyoSuite, myo-sim 0.2.3, Apache License 2.0), Copyright 2025 Vikash Kumar,")
    w("#   Vittorio Caggiano; thorax data from MyoTorso (myo-sim 0.2.3, Apache License 2.0), Copyright 2024")
    w("#   R. Walia, M. Billot, K. Garzon-Aguirre, S. Subramanian, H. Wang, M. I. Refai, G. Durandau, V. Kumar,")
    w("#   V. Caggiano, modified by the MuscleMimic team. MyoArm is derived from the MoBL upper-extremity")
    w("#   OpenSim model (Holzbaur, Murray, Delp 2005, Ann Biomed Eng 33:829-840) and the MyoHand model.")
    w("#   Licensed under the Apache License, Version 2.0; you may not use this file except in compliance")
    w("#   with the License. You may obtain a copy at http://www.apache.org/licenses/LICENSE-2.0 . Unless")
    w("#   required by applicable law or agreed to in writing, software distributed under the License is")
    w("#   distributed on an \"AS IS\" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or")
    w("#   implied. See the License for the specific language governing permissions and limitations.")
    w("#")
    w("# Changes made to the source model (this file is a modified version of MyoArm):")
    w("#   1. Format: converted to the myofatigue model format; angles in degrees, straight-line muscles.")
    w("#   2. Shoulder girdle: clavicle and scapula are welded to the thorax at MoBL's neutral posture (every")
    w("#      sternoclavicular and acromioclavicular angle 0, their value at zero humeral elevation). The")
    w("#      scapulohumeral rhythm (MoBL couples the girdle to shoulder_elv) is NOT modelled.")
    w("#   3. Glenohumeral joint: MoBL's plane-of-elevation / elevation / axial-rotation chain is replaced by a")
    w("#      spherical joint with intrinsic rotations flexion -> abduction -> internal rotation about MoBL's")
    w("#      axes (rotation axis = MoBL shoulder_rot axis, abduction axis = MoBL shoulder_elv axis, flexion")
    w("#      axis = their cross product). Abduction alone equals MoBL elevation in plane 0, flexion alone")
    w("#      equals MoBL elevation in plane 90 deg. The sequence is singular at abduction +-90 deg.")
    w("#   4. Hand: the lunate and every carpal, metacarpal and phalanx are merged (fingers at 0). Hand mass,")
    w("#      centre of mass and inertia are de Leva's (1996) male values (MyoArm's hand masses are nominal).")
    w("#   5. Muscle paths: MyoArm tendon sites. Wrapping surfaces are replaced by via points: where a tendon")
    w("#      wraps at the default pose (elbow 90 deg, everything else 0), the wrap's tangent points (one point")
    w("#      for MyoArm's 'inside' torus-like wraps) become via points fixed to the wrapping body. This keeps")
    w("#      lengths and moment arms exact at the default pose; away from it, wraps that engage or release")
    w("#      are not followed. Where leaving a wrap's via points out lowers the worst moment-arm error")
    w("#      against MyoArm's wrapped path over a set of sample poses (elbow 30-120 deg, shoulder flexion")
    w("#      -30..90, abduction 30/60, rotation +-45, pronation +-60, wrist +-30 / -15..8 deg) by more than")
    w(f"#      {1000 * VIA_CHOICE_MARGIN_M:.0f} mm, they are left out (SUBSC, BIClong at the shoulder, ANC). Each muscle's comment")
    w("#      lists its wraps, the via points kept and that worst error.")
    w("#   6. Broad muscles split into elements (DELT1-3, PECM1: 2 each; INFSP, SUBSC: 3 each): the origin is")
    w("#      spread along the band through the neighbouring parts' MyoArm origins (see the converter's SPLITS),")
    w("#      F0 divided equally. The girdle-side via points follow the origin shift, scaled by their path")
    w("#      distance from the shoulder and by a fan factor (1, 1/2, 1/4, 1/8 or 0), the widest that keeps")
    w(f"#      every element's moment arms within {1000 * FAN_TOLERANCE_M:.0f} mm of the whole muscle's at the sample poses.")
    w("#   6b. TRIlong: MyoArm site TRIlong-P1b is left out (reason at the muscle).")
    w("#   7. Omitted: finger and thumb muscles, intrinsic hand muscles, glenohumeral ligaments.")
    w("#   The wrapping geometry used for the via points follows MuJoCo 3.x (MyoArm names MuJoCo 3.2.4);")
    w("#   `python3 scripts/arm_from_myoarm.py --check-mujoco` (needs the mujoco package) compares it:")
    w("#   with mujoco 3.2.4 every tendon length agrees to 1e-15 m at four poses.")
    w("#   8. Strength: F0 = MyoArm peak force (general actuators: gainprm[2]; muscle actuators: force).")
    w("#      SUPSP's gainprm is a verbatim copy of SUP's (a slip in the source); its biasprm[2] is used.")
    w("#")
    w("# Frames: world = MoBL thorax frame: x anterior, y up, z to the right; gravity -y. Every segment")
    w("# frame is parallel to the thorax when all angles are 0 (upper arm hanging, elbow extended, forearm")
    w("# neutral: thumb forward). Segment origins are the joint centres of MyoArm.")
    w("# Wrist deviation in MyoArm spans 10 deg ulnar to 25 deg radial (its joint range about +z with the")
    w("# thumb at +x); we keep that range with ulnar deviation positive.")
    w("")
    w("format_version = 1")
    w('name = "arm"')
    w('description = "Right arm (MoBL/MyoArm): 7 DOF (glenohumeral 3, elbow, pronation, wrist 2), '
      f'{len(muscles)} muscle elements, shoulder girdle fixed to the thorax."')
    w("sources = [")
    w('  "MyoArm, MyoSuite myo-sim 0.2.3 (Apache-2.0): body frames, joint axes and ranges, inertial parameters, tendon sites and wrapping surfaces, peak forces",')
    w('  "MyoTorso, MyoSuite myo-sim 0.2.3 (Apache-2.0): thorax sites, wrapping spheres and mass",')
    w('  "Holzbaur KRS, Murray WM, Delp SL (2005) A model of the upper extremity for simulating musculoskeletal surgery and analyzing neuromuscular control. Ann Biomed Eng 33:829-840",')
    w('  "de Leva P (1996) Adjustments to Zatsiorsky-Seluyanov\'s segment inertia parameters. J Biomech 29:1223-1230 (hand mass, centre of mass and radii of gyration; reference stature from segment length ratios)",')
    w("]")
    w("license = \"\"\"" + LICENSE_TEXT + "\"\"\"")
    w("gravity_m_s2 = [0.0, -9.80665, 0.0]")
    w("")
    w("# Reference body: MoBL describes a 50th-percentile adult male. Stature: the height for which de Leva's")
    w(f"# (1996) male ratios reproduce this model's humerus + forearm length ({humerus_len:.4f} + {forearm_len:.4f} m);")
    w(f"# mass 75 kg: MyoArm's humerus ({b['humerus_r'].mass:.3f} kg) and forearm "
      f"({b['ulna_r'].mass + b['radius_r'].mass:.3f} kg) are {100 * b['humerus_r'].mass / mass:.2f} % and "
      f"{100 * (b['ulna_r'].mass + b['radius_r'].mass) / mass:.2f} % of it")
    w("# (de Leva: 2.71 % and 1.62 %).")
    w("[reference]")
    w(f"height_m = {fmt(stature)}")
    w(f"mass_kg = {fmt(mass)}")
    w("")

    for name, default, rng, why in coords:
        w("[[coordinates]]")
        w(f'name = "{name}"')
        w(f"default_deg = {fmt(default)}")
        w(f"range_deg = [{fmt(rng[0])}, {fmt(rng[1])}]   # {why}")
        w("")

    def inertia6(m):
        return [m[0][0], m[1][1], m[2][2], m[0][1], m[0][2], m[1][2]]

    def segment(name, parent, joint, body_mass, com, inertia, length, axis, group, visual, comment):
        w(f"# {comment}")
        w("[[segments]]")
        w(f'name = "{name}"')
        w(f'parent = "{parent}"')
        w(f"joint = {joint}")
        w(f"mass_kg = {fmt(body_mass)}")
        w(f"com_m = {vec(com)}")
        w(f"inertia_kg_m2 = {vec(inertia6(inertia))}")
        w(f"length_m = {fmt(length)}")
        w(f'long_axis = "{axis}"')
        if group:
            w(f'length_group = "{group}"')
        w(f"visual = {visual}")
        w("")

    th = b["thorax"]
    segment("thorax", "ground", '{ type = "fixed", position_in_parent_m = [0.0, 0.0, 0.0] }', th.mass, th.com,
            th.inertia, 0.251, "y", "thorax",
            '{ shape = "thorax", start_m = [-0.03, 0.0, 0.0], end_m = [-0.03, -0.251, 0.0], radius_m = 0.14 }',
            "Thorax = MoBL thorax frame (MyoTorso chest_r), welded to the ground. Mass and inertia: MyoTorso 'torso' body "
            "(includes the upper trunk; it carries no load here). length_m: thorax origin to the T12 vertebra of MyoTorso.")
    cl = b["clavicle_r"]
    ac = b["clavphant_r"].pos
    segment("clavicle", "thorax", f'{{ type = "fixed", position_in_parent_m = {vec(cl.pos)} }}', cl.mass, cl.com,
            cl.inertia, norm(ac), "z", None,
            f'{{ shape = "clavicle", start_m = [0.0, 0.0, 0.0], end_m = {vec(ac)}, radius_m = 0.008 }}',
            "Clavicle, welded at the sternoclavicular joint (MoBL neutral posture).")
    sc = b["scapula_r"]
    gh = b["scapphant_r"].pos
    inf_angle = b["scapula_r"].sites["TMAJ_TMAJ-P4_r"]
    segment("scapula", "clavicle", f'{{ type = "fixed", position_in_parent_m = {vec(ac)} }}', sc.mass, sc.com,
            sc.inertia, abs(inf_angle[1]), "y", None,
            f'{{ shape = "scapula", start_m = {vec(gh)}, end_m = {vec(inf_angle)}, radius_m = 0.04 }}',
            "Scapula, welded at the acromioclavicular joint; visual from the glenoid to the inferior angle (TMAJ origin).")
    hu = b["humerus_r"]
    ax = axes["shoulder"]
    segment("humerus", "scapula",
            f'{{ type = "spherical", position_in_parent_m = {vec(gh)}, coordinates = ["shoulder_flexion", '
            f'"shoulder_abduction", "shoulder_rotation"], axes = [{vec(ax[0])}, {vec(ax[1])}, {vec(ax[2])}] }}',
            hu.mass, hu.com, hu.inertia, humerus_len, "y", "upper_arm",
            f'{{ shape = "long_bone", start_m = [0.0, 0.0, 0.0], end_m = {vec(elbow_c)}, radius_m = 0.012 }}',
            "Humerus on the glenohumeral joint (humeral head centre); frame origin at the head centre.")
    ul = b["ulna_r"]
    ulna_tip = b["ulna_r"].sites["Ulna_marker_r"]
    segment("ulna", "humerus",
            f'{{ type = "revolute", position_in_parent_m = {vec(elbow_c)}, coordinates = ["elbow_flexion"], '
            f'axes = [{vec(axes["elbow"])}] }}',
            ul.mass, ul.com, ul.inertia, forearm_len, "y", "forearm",
            f'{{ shape = "long_bone", start_m = [0.0, 0.0, 0.0], end_m = {vec(ulna_tip)}, radius_m = 0.009 }}',
            "Ulna on the elbow (humero-ulnar) axis. length_m: elbow centre -> wrist centre (forearm length), the same "
            "for ulna and radius so a measured forearm scales both alike.")
    ra = b["radius_r"]
    segment("radius", "ulna",
            f'{{ type = "revolute", position_in_parent_m = {vec(radius_o)}, coordinates = ["forearm_pronation"], '
            f'axes = [{vec(axes["pro"])}] }}',
            ra.mass, ra.com, ra.inertia, forearm_len, "y", "forearm",
            f'{{ shape = "long_bone", start_m = [0.0, 0.0, 0.0], end_m = {vec(b["lunate_r"].pos)}, radius_m = 0.01 }}',
            "Radius on MoBL's pronation-supination axis (through the radial head).")
    wa = axes["wrist"]
    segment("hand", "radius",
            f'{{ type = "universal", position_in_parent_m = {vec(b["lunate_r"].pos)}, coordinates = ["wrist_deviation", '
            f'"wrist_flexion"], axes = [{vec(wa[0])}, {vec(wa[1])}] }}',
            hand_mass, hand_com, [[ixx, 0, 0], [0, iyy, 0], [0, 0, izz]], hand_len, "y", "hand",
            f'{{ shape = "hand", start_m = [0.0, 0.0, 0.0], end_m = {vec(mcp3)}, radius_m = 0.042 }}',
            "Hand (lunate + carpals, metacarpals, fingers merged). MyoArm order: deviation, then flexion. Mass 0.61 %, "
            "COM at 79.0 % of wrist -> MCP3, radii of gyration 62.8/40.1/51.3 % (de Leva 1996, male).")

    w("# Load point of the study: on the radius, 0.15 m distal of the elbow centre along the elbow -> wrist line.")
    w("[[nodes]]")
    w('name = "hand_load"')
    w('segment = "radius"')
    w(f"position_m = {vec(load_in_radius)}")
    w("")
    for name, seg, p in [("elbow_centre", "ulna", [0.0, 0.0, 0.0]), ("shoulder_centre", "humerus", [0.0, 0.0, 0.0]),
                         ("wrist_centre", "hand", [0.0, 0.0, 0.0]), ("hand_centre", "hand", hand_com)]:
        w("[[nodes]]")
        w(f'name = "{name}"')
        w(f'segment = "{seg}"')
        w(f"position_m = {vec(p)}")
        w("")
    w("[[default_loads]]")
    w('node = "hand_load"')
    w("force_n = [0.0, -50.0, 0.0]")
    w('frame = "global"')
    w("")

    for m in muscles:
        src = m["source"]
        w(f"# {m['name']}: {DESCRIPTIONS[src]} (MyoArm {m['actuator']}).")
        if m["wraps"]:
            line = f"#   MyoArm wraps: {', '.join(m['wraps'])}"
            if not m["active"]:
                line += "; none active at the default pose, no via points"
            else:
                line += f"; active at the default pose: {', '.join(m['active'])}"
                line += f"; via points kept: {', '.join(m['kept']) or 'none'} ({m['n_via']} point(s))"
            w(line)
            if m["active"]:
                w(f"#   worst moment-arm error vs MyoArm over the sample poses: {1000 * m['err_chosen']:.1f} mm"
                  + ("" if m["kept"] == m["active"] else f" (all via points: {1000 * m['err_all']:.1f} mm)"))
        for site in m["dropped"]:
            w(f"#   site {site} left out: {DROP_SITES[site]}")
        if src in SPLITS:
            w(f"#   element {m['name'][-1]} of {SPLITS[src][0]}: origin spread along the neighbouring parts' origins,"
              f" girdle-side via points fanned by {m['fan']} of it (see header)")
        if m["note"]:
            w(f"#   {m['note']}")
        w("[[muscles]]")
        w(f'name = "{m["name"]}"')
        w('side = "right"')
        w(f'region = "{m["region"]}"')
        w(f'endurance_joint = "{m["joint"]}"')
        w(f"f0_n = {fmt(round(m['f0'], 3))}")
        w("path = [")
        for seg, p in m["path"]:
            w(f'  {{ segment = "{seg}", position_m = {vec(p)} }},')
        w("]")
        w("")

    text = "\n".join(L)
    tmp = out_path + ".tmp"
    with open(tmp, "w", encoding="utf-8") as f:
        f.write(text)
    os.replace(tmp, out_path)
    return {"stature": stature, "forearm": forearm_len, "humerus": humerus_len, "hand": hand_len}


# --------------------------------------------------------------------------- reports and checks

REPORT_POSES = [
    ("default", {}),
    ("elbow 30", {"elbow_flexion": math.radians(30)}),
    ("elbow 120", {"elbow_flexion": math.radians(120)}),
    ("flexion 45", {"shoulder_flexion": math.radians(45)}),
    ("abduction 30", {"shoulder_abduction": math.radians(30)}),
    ("abduction 45", {"shoulder_abduction": math.radians(45)}),
]


def full_q(q):
    out = {c: 0.0 for c in COORDS}
    out["elbow_flexion"] = math.pi / 2
    out.update(q)
    return out


def report(bodies, tendons, muscles, axes):
    ours = OurModel(bodies, axes, muscles)
    print("moment arms (mm), ours (straight lines + via points) / MyoArm (wrapping surfaces, this script's wrap code);")
    print("split elements are compared with their whole MyoArm muscle")
    for pname, pq in REPORT_POSES:
        q = full_q(pq)
        print(f"\n== {pname}")
        print(f"{'muscle':<11} " + " ".join(f"{c[:15]:>15}" for c in COORDS))
        for m in muscles:
            t = tendons[m["source"] + "_tendon"]
            row = []
            for c in COORDS:
                r_ours = moment_arm(lambda qq: ours.length(m, qq), q, c) * 1000
                r_myo = moment_arm(lambda qq: myoarm_length(bodies, t, qq, axes), q, c) * 1000
                row.append(f"{r_ours:6.1f}/{r_myo:6.1f}")
            print(f"{m['name']:<11} " + " ".join(f"{x:>15}" for x in row))


def check_mujoco(bodies, tendons, mjcf_dir):
    """Compare this script's MyoArm kinematics and wrapping with MuJoCo."""
    import mujoco  # noqa: only for this optional check
    import tempfile
    torso = ET.parse(os.path.join(mjcf_dir, "torso", "myotorso_chain.xml")).getroot()
    chest = next(b for b in torso.iter("body") if b.get("name") == "chest_r")
    parts = []
    for ch in chest:
        if ch.tag in ("geom", "site"):
            c = dict(ch.attrib)
            c.pop("class", None)
            if ch.tag == "geom":
                c.update({"group": "3", "contype": "0", "conaffinity": "0"})
            parts.append(ET.tostring(ET.Element(ch.tag, c)).decode())
    attach = bodies["clavicle_r"].pos
    d = os.path.abspath(mjcf_dir)
    xml = f"""<mujoco><include file="{d}/arm/myoarm_r_assets.xml"/><compiler meshdir="{d}"/>
<worldbody><body name="thorax"><inertial pos="0 0 0" mass="1" diaginertia="1 1 1"/>{''.join(parts)}
<body name="arm_attach" pos="{attach[0]} {attach[1]} {attach[2]}"><include file="{d}/arm/myoarm_r_chain.xml"/></body>
</body></worldbody><include file="{d}/arm/myoarm_r_tendon.xml"/><include file="{d}/arm/myoarm_r_muscle.xml"/></mujoco>"""
    with tempfile.NamedTemporaryFile("w", suffix=".xml", delete=False) as f:
        f.write(xml)
        path = f.name
    model = mujoco.MjModel.from_xml_path(path)
    data = mujoco.MjData(model)
    poses = [REFERENCE_Q, {}, {"elbow_flexion_r": 2.0, "pro_sup_r": 0.5, "flexion_r": 0.3, "deviation_r": -0.1},
             {"elbow_flexion_r": 1.0, "shoulder_elv_r": 0.8, "elv_angle_r": 0.6, "shoulder1_r2_r": -0.6,
              "shoulder_rot_r": 0.4, "pro_sup_r": -0.7, "deviation_r": 0.3}]
    worst = 0.0
    for q in poses:
        data.qpos[:] = 0
        for k, v in q.items():
            data.qpos[model.jnt_qposadr[model.joint(k).id]] = v
        mujoco.mj_forward(model, data)
        pose = myoarm_pose(bodies, q)
        for name, _, _ in MUSCLES:
            t = model.tendon(name + "_tendon").id
            _, mine = tendon_path(bodies, tendons[name + "_tendon"], pose)
            err = abs(mine - data.ten_length[t])
            worst = max(worst, err)
            if err > 1e-6:
                print(f"  {name}: length {mine:.6f} here vs {data.ten_length[t]:.6f} MuJoCo at {q}")
    print(f"largest tendon-length difference to MuJoCo {mujoco.__version__}: {worst:.2e} m")
    return worst


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--mjcf", default=DEFAULT_MJCF, help="folder with arm/ and torso/ (default ../shared/data/mjcf)")
    ap.add_argument("--out", default=DEFAULT_OUT, help="output TOML (default assets/models/arm.toml)")
    ap.add_argument("--report", action="store_true", help="print moment-arm tables")
    ap.add_argument("--check-mujoco", action="store_true", help="validate the wrapping against MuJoCo")
    args = ap.parse_args()
    bodies, tendons, actuators = read_arm(args.mjcf)
    axes = coordinate_axes(bodies)
    muscles = build_muscles(bodies, tendons, actuators, axes)
    coords = coordinates(bodies, axes)
    info = write_toml(bodies, muscles, axes, coords, args.out, args.mjcf)
    print(f"wrote {args.out}: {len(muscles)} muscle elements, reference stature {info['stature']} m")
    if args.check_mujoco:
        check_mujoco(bodies, tendons, args.mjcf)
    if args.report:
        report(bodies, tendons, muscles, axes)


if __name__ == "__main__":
    sys.exit(main())
