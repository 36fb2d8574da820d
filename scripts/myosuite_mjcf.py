"""MyoSuite MJCF helpers shared by the trunk converters
(scripts/trunk_from_myotorso.py, scripts/trunk_girdle.py): vector maths,
reading MyoArm's bodies, tendons and actuators (hung from MyoTorso's
chest_r), and tendon wrapping over spheres and cylinders with the semantics
of MuJoCo 3.x (MyoArm names MuJoCo 3.2.4).

They came from the Python converter of the built-in arm, which the Rust
recipe src/import/recipe/arm.rs (`myofatigue model build-builtin`) replaced;
src/model/wrap.rs is the Rust wrapping, compared with MuJoCo by
tests/import_mujoco_reference.rs. Only the Python 3 standard library is
needed.
"""

import math
import os
import xml.etree.ElementTree as ET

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


# --------------------------------------------------------------------------- look-up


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


# --------------------------------------------------------------------------- muscle names

# MyoArm tendon -> what the muscle is (the trunk's girdle muscles taken from
# the arm are described with these).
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
