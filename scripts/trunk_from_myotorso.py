#!/usr/bin/env python3
"""Convert the MyoTorso MuJoCo model (MyoSuite, myo-sim 0.2.3, Apache-2.0) into
the myofatigue model format: writes assets/models/trunk.toml.

Usage (from the crate root):
    python3 scripts/trunk_from_myotorso.py                 # write assets/models/trunk.toml
    python3 scripts/trunk_from_myotorso.py --report        # also print the wrap-replacement errors
    python3 scripts/trunk_from_myotorso.py --check-mujoco  # compare the wrap code with MuJoCo

Only the Python 3 standard library is needed, except for --check-mujoco,
which imports the `mujoco` package (PyPI) to compare the MyoTorso tendon
lengths computed here with MuJoCo's own. The vector helpers and the MuJoCo
wrapping semantics (spheres, cylinders, side sites, 'inside' wraps) are those
of scripts/myosuite_mjcf.py, imported from it.

What the conversion does (every step is documented again in the TOML header):
  * bodies: MyoTorso's sacrum body (pelvis and sacrum, one rigid body) becomes
    `pelvis`, fixed to ground, with a welded `sacrum` segment carrying the
    dorsal sacral attachments; lumbar5..lumbar1 keep their 3-DOF joints (the
    MuJoCo hinges flexion-extension, lateral bending, axial rotation, in that
    intrinsic order); MyoTorso's `torso` (rigid from T12 up, welded to L1)
    becomes `thorax`, with head and neck (and the arms, crossed on the chest)
    lumped into it from de Leva's (1996) tables; the abdominal-wall body
    (`Abdomen`, turned by MyoTorso's Abs_r3 equality constraint) becomes a
    coupled, locked `abdomen` segment; clavicles and scapulae (MyoArm, the
    left side mirrored) are welded to the thorax.
  * kinematic rhythm: MyoTorso's equality polynomials give every lumbar
    joint angle as a multiple of the L5/S1 angle. We divide them by their sum
    so that the three driving coordinates are the thorax's total angles
    relative to the pelvis; the drivers sit on a massless `trunk_drive` frame
    at the rig's rotation centre (L4/L5), locked (nothing acts on it), and
    every lumbar coordinate is coupled to them and balanced by the muscles.
  * muscle paths: MyoTorso tendon sites; where a tendon wraps at the default
    (upright) pose, the wrap's tangent points become via points fixed to the
    wrapping body (exact length and moment arms at that pose); the errors this
    causes away from it are measured against MyoTorso's wrapped paths.
  * the left side is the mirror image of the right (MyoTorso's left sites
    mirror its right ones except for the slips listed in MIRROR_SLIPS; the
    rectus abdominis's sides are named the wrong way round, SIDE_SLIPS).
  * added from the literature: transversus abdominis as an intra-abdominal
    pressure (IAP) equivalent extensor (IAP_* below) and trapezius
    (descendens, transversa, ascendens) from the thoracic spine to the
    MyoArm shoulder girdle.
"""

import argparse
import math
import os
import struct
import sys
import xml.etree.ElementTree as ET

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import myosuite_mjcf as A  # noqa: E402  (vector math, MJCF reading, MuJoCo wrapping)
import trunk_girdle as GIRDLE  # noqa: E402  (the moving shoulder girdle and arms)

CRATE = os.path.dirname(HERE)
DEFAULT_MJCF = os.path.join(CRATE, "..", "shared", "data", "mjcf")
DEFAULT_OUT = os.path.join(CRATE, "assets", "models", "trunk.toml")
DEG = 180.0 / math.pi

add, sub, scl, dot, cross, norm, unit = A.add, A.sub, A.scl, A.dot, A.cross, A.norm, A.unit
matvec, mattvec, matmul, transpose = A.matvec, A.mattvec, A.matmul, A.transpose
IDENTITY = A.IDENTITY


def euler_xyz(e):
    """MuJoCo's default `euler` (eulerseq 'xyz': intrinsic x, then y, then z)."""
    return matmul(matmul(A.axis_angle([1, 0, 0], e[0]), A.axis_angle([0, 1, 0], e[1])),
                  A.axis_angle([0, 0, 1], e[2]))


# --------------------------------------------------------------------------- STL meshes


def read_stl(path):
    """Vertices of a binary or ASCII STL file."""
    with open(path, "rb") as f:
        data = f.read()
    if data[:5] == b"solid" and b"facet" in data[:512]:
        pts = []
        for line in data.decode("ascii", "replace").splitlines():
            line = line.strip()
            if line.startswith("vertex"):
                pts.append([float(v) for v in line.split()[1:4]])
        return pts
    n = struct.unpack("<I", data[80:84])[0]
    pts = []
    for i in range(n):
        v = struct.unpack("<12f", data[84 + 50 * i:84 + 50 * i + 48])
        pts += [list(v[3:6]), list(v[6:9]), list(v[9:12])]
    return pts


# --------------------------------------------------------------------------- MyoTorso reading


class Torso:
    """MyoTorso bodies (frames relative to the sacrum), tendons, peak forces,
    equality couplings and mesh geoms."""

    def __init__(self, mjcf_dir):
        d = os.path.join(mjcf_dir, "torso")
        self.mjcf_dir = mjcf_dir
        chain = ET.parse(os.path.join(d, "myotorso_chain.xml")).getroot()
        self.bodies = {}
        self.meshes = {}  # body -> [(mesh file, pos, rot)]
        mesh_files = {}
        assets = ET.parse(os.path.join(d, "myotorso_assets.xml")).getroot()
        for m in assets.iter("mesh"):
            mesh_files[m.get("name")] = m.get("file")
        # Geom types set by default classes (e.g. the back wraps are cylinders).
        self.class_geom_type = {}
        for dflt in assets.iter("default"):
            g = dflt.find("geom")
            if dflt.get("class") and g is not None and g.get("type"):
                self.class_geom_type[dflt.get("class")] = g.get("type")
        sacrum = next(b for b in chain.iter("body") if b.get("name") == "sacrum")
        self._walk(sacrum, None, mesh_files)
        self.tendons = {}
        for sp in ET.parse(os.path.join(d, "myotorso_tendon.xml")).getroot().iter("spatial"):
            elems = []
            for ch in sp:
                if ch.tag == "site":
                    elems.append(("site", ch.get("site")))
                elif ch.tag == "geom":
                    elems.append(("geom", ch.get("geom"), ch.get("sidesite")))
            self.tendons[sp.get("name")] = elems
        self.f0 = {}
        for el in ET.parse(os.path.join(d, "myotorso_muscle.xml")).getroot().iter("general"):
            gain = A.floats(el.get("gainprm"))
            if A.floats(el.get("biasprm")) != gain:
                raise SystemExit(f"{el.get('name')}: gainprm and biasprm differ; review the F0 rule")
            self.f0[el.get("name")] = (el.get("tendon"), gain[2])
        self.couplings = []  # (joint, driver joint, polynomial)
        for j in ET.parse(os.path.join(d, "myotorso_assets.xml")).getroot().iter("joint"):
            if j.get("joint2"):
                self.couplings.append((j.get("joint1"), j.get("joint2"), A.floats(j.get("polycoef"))))
        # Sum of the rhythm coefficients per driver (the driver itself counts 1).
        self.rhythm_sum = {"flex_extension": 1.0, "lat_bending": 1.0, "axial_rotation": 1.0}
        for j1, j2, c in self.couplings:
            if j1.startswith("L"):
                if any(abs(x) > 0 for k, x in enumerate(c) if k != 1):
                    raise SystemExit(f"{j1}: only linear rhythm polynomials are handled")
                self.rhythm_sum[j2] += c[1]

    def _walk(self, el, parent, mesh_files):
        name = el.get("name")
        b = A.Body(name, parent, A.floats(el.get("pos", "0 0 0")) if parent else [0.0, 0.0, 0.0])
        b.fixed_rot = IDENTITY
        # The sacrum's own orientation maps MyoTorso's OpenSim axes (y up) into
        # MuJoCo's world (z up); our world is the sacrum frame, so it is dropped.
        if parent and el.get("euler"):
            b.fixed_rot = euler_xyz(A.floats(el.get("euler")))
        if parent and el.get("quat"):
            b.fixed_rot = A.quat_to_mat(A.floats(el.get("quat")))
        A.read_body_contents(b, [c for c in el if c.tag not in ("body", "include")])
        for g in el:
            if g.tag == "geom" and g.get("name") and not g.get("type") and g.get("class"):
                b.geoms[g.get("name")]["type"] = self.class_geom_type.get(g.get("class"), "sphere")
        self.bodies[name] = b
        if parent:
            self.bodies[parent].children.append(name)
        for g in el:
            if g.tag == "geom" and g.get("mesh"):
                rot = A.quat_to_mat(A.floats(g.get("quat"))) if g.get("quat") else (
                    euler_xyz(A.floats(g.get("euler"))) if g.get("euler") else IDENTITY)
                self.meshes.setdefault(name, []).append(
                    (mesh_files[g.get("mesh")], A.floats(g.get("pos", "0 0 0")), rot, g.get("name")))
        for ch in el:
            if ch.tag == "body":
                self._walk(ch, name, mesh_files)

    def mesh_points(self, body, geom_name):
        for f, pos, rot, gname in self.meshes.get(body, []):
            if gname == geom_name:
                path = os.path.join(self.mjcf_dir, f)
                return [add(pos, matvec(rot, p)) for p in read_stl(path)]
        raise SystemExit(f"mesh geom {geom_name} not found on {body}")

    def q_of(self, flexion=0.0, lateral=0.0, rotation=0.0):
        """MyoTorso joint values for our total trunk angles (rad): flexion
        positive (MyoTorso's flex_extension is positive in extension), right
        lateral bending positive, axial rotation to the left positive."""
        s = self.rhythm_sum
        q = {"flex_extension": -flexion / s["flex_extension"], "lat_bending": lateral / s["lat_bending"],
             "axial_rotation": rotation / s["axial_rotation"]}
        for j1, j2, c in self.couplings:
            if j2 is None:
                continue
            x = q[j2]
            q[j1] = sum(ck * x ** k for k, ck in enumerate(c))
        return q

    def pose(self, q):
        """World (sacrum-frame) rotation and origin of every body."""
        rot, org = {}, {}

        def visit(name, pr, po):
            b = self.bodies[name]
            o = add(po, matvec(pr, b.pos))
            r = matmul(pr, b.fixed_rot)
            for jname, axis, _ in b.joints:
                if jname.startswith("Abs_t"):
                    continue  # slide joints, locked at 0 by MyoTorso's equality constraints
                r = matmul(r, A.axis_angle(axis, q.get(jname, 0.0)))
            rot[name], org[name] = r, o
            for c in b.children:
                visit(c, r, o)

        visit("sacrum", IDENTITY, [0.0, 0.0, 0.0])
        return rot, org

    def tendon_length(self, tendon, q):
        return A.tendon_path(self.bodies, self.tendons[tendon], self.pose(q))[1]


# --------------------------------------------------------------------------- our segments

LEVELS = [  # (our joint name, MyoTorso child body, MyoTorso hinge names FE, LB, AR)
    ("L5_S1", "lumbar5", ("flex_extension", "lat_bending", "axial_rotation")),
    ("L4_L5", "lumbar4", ("L4_L5_FE", "L4_L5_LB", "L4_L5_AR")),
    ("L3_L4", "lumbar3", ("L3_L4_FE", "L3_L4_LB", "L3_L4_AR")),
    ("L2_L3", "lumbar2", ("L2_L3_FE", "L2_L3_LB", "L2_L3_AR")),
    ("L1_L2", "lumbar1", ("L1_L2_FE", "L1_L2_LB", "L1_L2_AR")),
]
DRIVERS = [("trunk_flexion", "flex_extension"), ("trunk_lateral_bending", "lat_bending"),
           ("trunk_axial_rotation", "axial_rotation")]
# Our coordinate axes: MyoTorso's hinge axes with flexion-extension reversed
# so that flexion is positive.
FE_AXIS, LB_AXIS, AR_AXIS = [0.0, 0.0, -1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]

# Our thorax frame: MyoTorso's torso frame (whose origin lies 89 mm below L1,
# at about the L3 level) moved to the top of L1 (lumbar1 frame origin + 30 mm
# up, the T12/L1 level), so that scaling the thorax stretches it from where it
# joins the lumbar spine. Axes unchanged.
THORAX_JOINT_IN_L1 = [0.0, 0.030, 0.0]

# Points on MyoTorso's sacrum body within this distance of the midline and
# behind x = -0.10 m lie on the dorsal sacrum (sacral multifidus and erector
# spinae origins); the others (iliac crest, pubis, pelvic brim) on the pelvis.
SACRUM_HALF_WIDTH_M = 0.03
SACRUM_X_M = -0.10

# MyoTorso's left-side slips (left = mirror of right is used instead).
MIRROR_SLIPS = {
    "LTpT_T12": "every left LTpT_T12 site lies on the right side (z > 0)",
    "QL_mid_L2-12.1": "left sites listed insertion first (the same fibre, reversed)",
}


# MyoTorso right-named elements that lie left of the midline (and their left
# partners on the right): the names are swapped here.
SIDE_SLIPS = {
    "rect_abd": "MyoTorso's rect_abd_r lies left of the midline and rect_abd_l right of it; the names are swapped",
}


def thorax_origin_in_torso(t):
    return sub(THORAX_JOINT_IN_L1, t.bodies["torso"].pos)


def body_segment(t, body, p):
    """Our segment and point for a point p in MyoTorso body `body`'s frame."""
    if body == "sacrum":
        if abs(p[2]) <= SACRUM_HALF_WIDTH_M and p[0] < SACRUM_X_M:
            return "sacrum", list(p)
        return "pelvis", list(p)
    if body.startswith("lumbar"):
        return body, list(p)
    if body == "torso":
        return "thorax", sub(p, thorax_origin_in_torso(t))
    if body == "Abdomen":
        return "abdomen", list(p)
    raise SystemExit(f"MyoTorso body {body} is not mapped to a segment")


SEGMENT_BODY = {"pelvis": "sacrum", "sacrum": "sacrum", "lumbar5": "lumbar5", "lumbar4": "lumbar4",
                "lumbar3": "lumbar3", "lumbar2": "lumbar2", "lumbar1": "lumbar1", "thorax": "torso",
                "abdomen": "Abdomen"}


def segment_point_in_body(t, seg, p):
    """Inverse of body_segment: a point of our segment in its MyoTorso body's frame."""
    if seg == "thorax":
        return SEGMENT_BODY[seg], add(p, thorax_origin_in_torso(t))
    return SEGMENT_BODY[seg], list(p)


# --------------------------------------------------------------------------- muscles

FAMILIES = [
    # (name prefix, region, description)
    ("Ps_", "psoas", "psoas major"),
    ("rect_abd", "abdomen", "rectus abdominis"),
    ("IL_L", "lower_back", "iliocostalis lumborum pars lumborum (lumbar part of the erector spinae)"),
    ("IL_R", "lower_back", "iliocostalis lumborum pars thoracis (thoracic part of the erector spinae, pelvis to rib)"),
    ("LTpT_", "lower_back", "longissimus thoracis pars thoracis (thoracic part of the erector spinae)"),
    ("LTpL_", "lower_back", "longissimus thoracis pars lumborum (lumbar part of the erector spinae)"),
    ("QL_", "quadratus_lumborum", "quadratus lumborum"),
    ("MF_", "lower_back", "lumbar multifidus"),
    ("EO", "abdomen", "obliquus externus abdominis"),
    ("IO", "obliquus_internus", "obliquus internus abdominis"),
]


def family_of(name):
    for prefix, region, desc in FAMILIES:
        if name.startswith(prefix):
            return region, desc
    raise SystemExit(f"muscle {name} has no family")


# Sample poses (total trunk angles, degrees) for the wrap-replacement errors.
STUDY_POSE_DEG = 12.5
STUDY_RANGE_DEG = [5.0 + k for k in range(21)]        # 5, 6, ..., 25 deg flexion
WIDE_POSES = [(f, lb, ar) for f in (0.0, 12.5, 25.0, 45.0) for lb, ar in
              ((0.0, 0.0), (10.0, 0.0), (-10.0, 0.0), (0.0, 10.0), (0.0, -10.0))]


def level_joints():
    """MyoTorso hinge names of the 15 lumbar coordinates, level by level."""
    return [h for _, _, hinges in LEVELS for h in hinges]


def moment_arms(length_fn, q, joints, h=1e-6):
    """r = -dL/dq for OUR coordinate signs (flexion positive = MyoTorso FE reversed)."""
    out = {}
    for j in joints:
        qp, qm = dict(q), dict(q)
        qp[j] = q.get(j, 0.0) + h
        qm[j] = q.get(j, 0.0) - h
        r = -(length_fn(qp) - length_fn(qm)) / (2 * h)
        out[j] = -r if j.endswith("FE") or j == "flex_extension" else r
    return out


def via_length(t, path, q):
    """Length of one of our paths (segment, point) on MyoTorso's kinematics."""
    rot, org = t.pose(q)
    pts = []
    for seg, p in path:
        body, pb = segment_point_in_body(t, seg, p)
        pts.append(add(org[body], matvec(rot[body], pb)))
    return sum(norm(sub(pts[i + 1], pts[i])) for i in range(len(pts) - 1))


def build_torso_muscles(t):
    """Right-side elements from MyoTorso with via points at the default pose,
    and the errors of the via points against MyoTorso's wrapped paths."""
    q0 = t.q_of()
    pose0 = t.pose(q0)
    rot0, org0 = pose0
    joints = level_joints()
    out = []
    for act, (tendon, f0) in t.f0.items():
        if not act.endswith("_r"):
            continue
        region, desc = family_of(act)
        elems = t.tendons[tendon]
        pts, _ = A.tendon_path(t.bodies, elems, pose0)
        path, vias = [], []
        for body, xw, kind, what in pts:
            local = mattvec(rot0[body], sub(xw, org0[body]))
            seg, p = body_segment(t, body, local)
            path.append((seg, p))
            if kind != "site":
                vias.append((what, kind, seg))
        wraps = sorted({e[1] for e in elems if e[0] == "geom"})
        if sum(p[2] for _, p in path) / len(path) < -1e-3:
            # A right-named element left of the midline (a naming slip in
            # the source): its mirror image is the right one.
            if act[:-2] not in SIDE_SLIPS:
                raise SystemExit(f"{act} lies left of the midline: review SIDE_SLIPS")
            path = [(sg, mirror_point(p)) for sg, p in path]
            # Errors are measured against MyoTorso's partner on this side.
            tendon = tendon.replace("_r_tendon", "_l_tendon")
        m = {"name": act, "base": act[:-2], "region": region, "desc": desc, "f0": f0, "path": path,
             "wraps": wraps, "vias": vias, "tendon": tendon}
        if wraps:
            m["errors"] = wrap_errors(t, tendon, path, joints)
        out.append(m)
    return out


def wrap_errors(t, tendon, path, joints):
    """Worst length and moment-arm differences (m) between our via-point path
    and MyoTorso's wrapped path: at 12.5 deg flexion, over 5..25 deg flexion
    and over WIDE_POSES; moment arms about every lumbar coordinate and about
    the total trunk flexion along the rhythm."""
    def lw(q):
        return t.tendon_length(tendon, q)

    def lv(q):
        return via_length(t, path, q)

    def at(q_total):
        q = t.q_of(*[math.radians(v) for v in q_total])
        dl = abs(lw(q) - lv(q))
        rw, rv = moment_arms(lw, q, joints), moment_arms(lv, q, joints)
        dr = max(abs(rw[j] - rv[j]) for j in joints)
        # along the rhythm: d/dT of the length with every coupled joint following
        h = 1e-6
        f = q_total[0]

        def along(fn, df):
            qq = t.q_of(math.radians(f) + df, math.radians(q_total[1]), math.radians(q_total[2]))
            return fn(qq)
        rtw = -(along(lw, h) - along(lw, -h)) / (2 * h)
        rtv = -(along(lv, h) - along(lv, -h)) / (2 * h)
        return dl, dr, abs(rtw - rtv), rtw, rtv

    e125 = at((STUDY_POSE_DEG, 0.0, 0.0))
    rng = [at((f, 0.0, 0.0)) for f in STUDY_RANGE_DEG]
    wide = [at(p) for p in WIDE_POSES]
    worst = lambda rows, k: max(r[k] for r in rows)  # noqa: E731
    return {
        "at_12_5": e125[:3], "rhythm_arm_12_5": (e125[3], e125[4]),
        "range": tuple(worst(rng, k) for k in range(3)),
        "wide": tuple(worst(wide, k) for k in range(3)),
    }


def mirror_point(p):
    return [p[0], p[1], -p[2]]


def mirror_slips(t):
    """MyoTorso left tendons whose sites are not the mirror of the right ones (> 0.1 mm)."""
    found = {}
    for tendon, elems in t.tendons.items():
        if not tendon.endswith("_r_tendon"):
            continue
        left = t.tendons.get(tendon.replace("_r_tendon", "_l_tendon"))
        base = tendon[:-len("_r_tendon")]
        if left is None or len(left) != len(elems):
            found[base] = "no matching left tendon"
            continue
        for er, el in zip(elems, left):
            if er[0] != el[0]:
                found[base] = "left path differs"
                break
            if er[0] == "site":
                br, pr = A.find_site(t.bodies, er[1])
                bl, pl = A.find_site(t.bodies, el[1])
                if br != bl or norm(sub(mirror_point(pr), pl)) > 1e-4:
                    found[base] = "left site not mirrored"
                    break
    return found


# --------------------------------------------------------------------------- transversus abdominis: IAP equivalent
#
# Mechanism (Daggfeldt & Thorstensson 1997): transversus abdominis (TrA) fibres
# run round the abdomen; their hoop tension pressurises the abdominal cavity
# (Laplace: P = tau / R, tau = tension per unit height of the wall, R = the
# wall's radius of curvature). The pressure pushes the diaphragm and thorax up
# and the pelvic floor down through the centroid of the cavity's cross-section,
# a distance d in front of each lumbar joint: an extensor moment M = P A d
# about every lumbar level (A = cross-section area). TrA's horizontal fibres
# add no flexor moment of their own, which is why it is the abdominal muscle
# whose activation unloads the spine in extension (Daggfeldt & Thorstensson
# 1997; Stokes, Gardner-Morse & Henry 2010).
#
# Equivalent element (one per side): with each side carrying half the hoop,
# P = (f_r + f_l) / (2 h R) for a TrA sheet of height h, so each side's force f
# produces M_j = f A_j d_j / (2 h R) about level j. A muscle element running
# behind every lumbar joint at r_j = A_j d_j / (2 h R), parallel to the local
# spine, has exactly that moment arm (about flexion-extension only). Its F0 is
# the tension that produces P_max: F0 = P_max h R, so both sides at full
# activation give M_j = P_max A_j d_j. The drawn line is the mechanical
# equivalent, not TrA's anatomy.
#
# Geometry from the model at the upright pose: the cavity cross-section at
# level j is an ellipse with lateral semi-axis a (the obliques' widest iliac-crest
# attachment) and antero-posterior semi-axis b_j (from the joint centre, the
# posterior extent of the cavity beside the vertebral bodies, to the rectus
# sheath where MyoTorso's obliques insert); its centroid lies d_j = b_j in
# front of the joint. R is the
# radius of the circle of equal area, sqrt(a b) with b averaged over the levels;
# h is the vertical extent of the lateral abdominal wall between the obliques'
# iliac-crest and lowest costal attachments.
# Three elements per side, one for each of TrA's upper, middle and lower
# regions (Urquhart et al. 2005), as the obliques have several elements each;
# F0 is divided equally and all three share the equivalent line (the pressure
# acts on the whole cavity whichever region makes it).
TRA_PARTS = ("upper", "middle", "lower")
IAP_P_MAX_PA = 10.0e3          # 10 kPa (75 mmHg): the higher pressurisation Stokes et al. (2010) analysed
IAP_VIA_HALF_GAP_M = 0.01      # via points 10 mm below and above each joint
DIAPHRAGM_AREA_M2 = 0.0465     # Morris, Lucas & Bresler (1961), for comparison only


def iap_geometry(t, torso_muscles):
    q0 = t.q_of()
    rot0, org0 = t.pose(q0)
    centres = [org0[b] for _, b, _ in LEVELS]
    top = add(org0["lumbar1"], THORAX_JOINT_IN_L1)
    # Anterior wall: the rectus sheath, where MyoTorso's obliques insert (the
    # attachment sites on its `Abdomen` body); the rectus abdominis line itself
    # is a chord from the pubis to the ribs that runs behind the belly.
    wall = []
    for m in torso_muscles:
        for seg, p in m["path"]:
            if seg == "abdomen":
                wall.append(add(org0["Abdomen"], matvec(rot0["Abdomen"], p)))
    wall_x = sum(w[0] for w in wall) / len(wall)
    # Lateral wall: widest iliac-crest attachment of the obliques; sheet height:
    # from the mean iliac-crest attachment height to the lowest costal one.
    crest, costal = [], []
    for m in torso_muscles:
        if m["base"][:2] in ("EO", "IO"):
            for seg, p in m["path"]:
                body, pb = segment_point_in_body(t, seg, p)
                w = add(org0[body], matvec(rot0[body], pb))
                (crest if seg == "pelvis" else costal if seg == "thorax" else []).append(w)
    a = max(abs(w[2]) for w in crest)
    h = min(w[1] for w in costal) - sum(w[1] for w in crest) / len(crest)
    b = [0.5 * (wall_x - c[0]) for c in centres]
    area = [math.pi * a * bj for bj in b]
    radius = math.sqrt(a * sum(b) / len(b))
    arms = [area[j] * b[j] / (2 * h * radius) for j in range(len(b))]
    f0 = IAP_P_MAX_PA * h * radius
    return {"centres": centres, "top": top, "wall_x": wall_x, "a": a, "b": b, "area": area, "h": h, "R": radius,
            "arms": arms, "f0": f0}


def iap_path(t, g):
    """Via points behind each lumbar joint at r_j, 10 mm below and above it."""
    rot0, org0 = t.pose(t.q_of())
    bodies = ["sacrum"] + [b for _, b, _ in LEVELS]
    path = []
    for j, c in enumerate(g["centres"]):
        nxt = g["centres"][j + 1] if j + 1 < len(g["centres"]) else g["top"]
        tang = unit(sub(nxt, c))
        ant = [tang[1], -tang[0], 0.0]  # anterior normal in the sagittal plane
        base = sub(c, scl(ant, g["arms"][j]))
        for body, s in ((bodies[j], -1.0), (bodies[j + 1], 1.0)):
            w = add(base, scl(tang, s * IAP_VIA_HALF_GAP_M))
            local = mattvec(rot0[body], sub(w, org0[body]))
            seg, p = body_segment(t, body, local)
            if seg == "sacrum":
                seg = "pelvis"
            path.append((seg, p))
    return path


# --------------------------------------------------------------------------- shoulder girdle and trapezius


def girdle(t, mjcf_dir):
    """MyoArm's right clavicle and scapula in our thorax frame (MyoArm's
    thorax = MyoTorso's chest_r, parallel to the torso frame), plus the
    scapula mesh for the trapezius landmarks."""
    bodies, _, _ = A.read_arm(mjcf_dir)
    chest_rot = matmul(t.bodies["Arm_attachment"].fixed_rot, t.bodies["chest_r"].fixed_rot)
    for i in range(3):
        for j in range(3):
            if abs(chest_rot[i][j] - IDENTITY[i][j]) > 1e-9:
                raise SystemExit("chest_r is not parallel to the torso frame")
    chest_in_torso = add(t.bodies["Arm_attachment"].pos, t.bodies["chest_r"].pos)
    chest_in_thorax = sub(chest_in_torso, thorax_origin_in_torso(t))
    clav, scap = bodies["clavicle_r"], bodies["scapula_r"]
    scap_mesh = read_stl(os.path.join(mjcf_dir, "meshes", "scapula.stl"))
    return {
        "chest_in_thorax": chest_in_thorax,
        "clavicle_pos": add(chest_in_thorax, clav.pos),      # in the thorax frame
        "ac": bodies["clavphant_r"].pos,                       # scapula origin in the clavicle frame
        "gh": bodies["scapphant_r"].pos,                       # glenohumeral centre, scapula frame
        "clavicle": clav, "scapula": scap, "scap_mesh": scap_mesh,
    }


def spinous_tips(t):
    """Tip (most posterior vertex) of each thoracic spinous process, thorax frame."""
    out = {}
    for f, pos, rot, gname in t.meshes["torso"]:
        name = os.path.basename(f)
        if not name.startswith("thoracic"):
            continue
        level = int(name[len("thoracic"):].split("_")[0])
        pts = t.mesh_points("torso", gname)
        tip = min(pts, key=lambda p: p[0])
        # The meshes are symmetric to within 1.3 mm; the tips are put on the midline.
        out[level] = sub([tip[0], tip[1], 0.0], thorax_origin_in_torso(t))
    return out


# The rig's pad: over the spinous process of T4 (the study: at the level of
# the scapulae; T4-T6), 15 mm behind the tip (skin and subcutaneous tissue).
# The MyoArm scapula on MyoTorso's thorax spans the T1 to T5 spinous tips
# (superior to inferior angle), so T4 is the level inside that span.
PAD_LEVEL = 4
PAD_SOFT_TISSUE_M = 0.015



def lumbar_spinous_tip(t, level):
    """(segment, tip of the spinous process of lumbar vertebra `level`, on the midline), its body frame."""
    body = f"lumbar{level}"
    f, pos, rot, gname = t.meshes[body][0]
    tip = min(t.mesh_points(body, gname), key=lambda p: p[0])
    return body, [tip[0], tip[1], 0.0]


# --------------------------------------------------------------------------- mirroring

# The left scapula frame is turned 180 deg about y so that the renderer's
# scapula shape (plate extending to -z, medially for a right scapula) points
# medially on the left too; a point's left-frame coordinates are then
# R^T M p = (-x, y, z) for the right-side point p.
LEFT_SCAPULA_ORIENTATION_DEG = [0.0, 180.0, 0.0]


def mirror_segment_point(seg, p):
    if seg.endswith("_r"):
        side = seg[:-2] + "_l"
        if seg == "scapula_r":
            return side, [-p[0], p[1], p[2]]
        return side, mirror_point(p)
    return seg, mirror_point(p)


def mirrored(m):
    out = dict(m)
    out["name"] = m["name"][:-2] + "_l"
    out["path"] = [mirror_segment_point(s, p) for s, p in m["path"]]
    out["side"] = "left"
    return out


# --------------------------------------------------------------------------- anthropometry (lumped masses)

# de Leva P (1996) J Biomech 29:1223-1230, Table 4, males: mass fractions,
# head+neck segment (vertex to cervicale, 242.9 mm of a 1741 mm stature) with
# its COM at 50.02 % from the vertex and radii of gyration 36.2/37.6/31.2 %.
DE_LEVA = {"head_mass": 0.0694, "upper_arm_mass": 0.0271, "forearm_mass": 0.0162, "hand_mass": 0.0061,
           "head_len_mm": 242.9, "stature_mm": 1741.0, "head_r": (0.362, 0.312, 0.376)}
REFERENCE_MASS_KG = 75.0
REFERENCE_HEIGHT_M = 1.74
# Head COM: half-way up the vertex-cervicale line, which leans forward from
# the C7 spinous process (the vertex lies about 60 mm in front of it when
# standing): 30 mm in front of and 121 mm above the C7 tip (taken 25 mm above
# the T1 tip).
HEAD_COM_FROM_T1_TIP_M = [0.030, 0.025 + 0.1215, 0.0]


def lumped_thorax(t, tips):
    """Mass, COM and inertia of MyoTorso's torso plus head and neck (thorax frame); the arms are
    segments of their own."""
    b = t.bodies["torso"]
    o = thorax_origin_in_torso(t)
    parts = []
    parts.append(("torso", b.mass, sub(b.com, o), b.inertia))
    m_head = DE_LEVA["head_mass"] * REFERENCE_MASS_KG
    head_len = DE_LEVA["head_len_mm"] / DE_LEVA["stature_mm"] * REFERENCE_HEIGHT_M
    rs, rl, rt = DE_LEVA["head_r"]
    ih = [[m_head * (rs * head_len) ** 2, 0, 0], [0, m_head * (rl * head_len) ** 2, 0],
          [0, 0, m_head * (rt * head_len) ** 2]]
    parts.append(("head and neck", m_head, add(tips[1], HEAD_COM_FROM_T1_TIP_M), ih))
    return combine(parts)


def combine(parts):
    """Mass, COM, inertia about the COM of rigid parts (name, mass, com, inertia), and the parts."""
    mass = sum(p[1] for p in parts)
    com = scl([sum(p[1] * p[2][k] for p in parts) for k in range(3)], 1.0 / mass)
    inertia = [[0.0] * 3 for _ in range(3)]
    for _, m, c, i in parts:
        d = sub(c, com)
        dd = dot(d, d)
        for r in range(3):
            for s in range(3):
                inertia[r][s] += i[r][s] + m * ((dd if r == s else 0.0) - d[r] * d[s])
    return mass, com, inertia, parts


# --------------------------------------------------------------------------- output


def fmt(x):
    v = round(x, 9)
    if v == 0:
        v = 0.0
    return repr(v)


def vec(v):
    return "[" + ", ".join(fmt(x) for x in v) + "]"


def inertia6(m):
    return [m[0][0], m[1][1], m[2][2], m[0][1], m[0][2], m[1][2]]


LICENSE_TEXT = (
    "Derived from MyoTorso (MyoSuite, PyPI package myo-sim 0.2.3), Copyright 2024 Rohan Walia, Morgane Billot, "
    "Kevin Garzon-Aguirre, Swathika Subramanian, Huiyi Wang, Mohamed Irfan Refai, Guillaume Durandau, Vikash "
    "Kumar, Vittorio Caggiano, modified by the MuscleMimic team, and MyoArm (myo-sim 0.2.3), Copyright 2025 "
    "Vikash Kumar, Vittorio Caggiano. Licensed under the Apache License, Version 2.0 (the \"License\"); you may "
    "not use this file except in compliance with the License. You may obtain a copy of the License at "
    "http://www.apache.org/licenses/LICENSE-2.0 . Unless required by applicable law or agreed to in writing, "
    "software distributed under the License is distributed on an \"AS IS\" BASIS, WITHOUT WARRANTIES OR "
    "CONDITIONS OF ANY KIND, either express or implied. See the License for the specific language governing "
    "permissions and limitations under the License. MyoTorso is derived from the constrained lumbar spine model "
    "(SimTK project 'lumbarspine'; Christophy et al. 2012, Biomech Model Mechanobiol 11:19-34) as described by "
    "Walia et al. (2025, IROS). Changes: converted to the myofatigue model format by "
    "scripts/trunk_from_myotorso.py; pelvis fixed to ground; thorax rigid with head and neck lumped from "
    "de Leva (1996); lumbar rhythm re-parametrised by the total trunk angles; wrapping surfaces replaced by via "
    "points at the upright pose; left side mirrored from the right; lumped abdomen muscles (ercspn, intobl, "
    "extobl) omitted; transversus abdominis added as an intra-abdominal-pressure equivalent extensor; moving shoulder "
    "girdle and arms from MyoArm (through the arm model), latissimus origins moved onto the lumbar spine and iliac "
    "crest; trapezius, rhomboids, levator scapulae, serratus anterior and pectoralis minor from the thoracoscapular "
    "shoulder model of Seth, Dong, Matias and Delp (2019; Creative Commons Attribution 4.0), trapezius split into "
    "elements, every path a straight line."
)


def write_toml(t, g, G, muscles, iap, thorax_mass, slips, out_path, summary):
    rot0, org0 = t.pose(t.q_of())
    L = []
    w = L.append
    w("# Trunk model: pelvis and sacrum fixed to ground, lumbar vertebrae L5-L1 on 3-DOF joints, thorax")
    w("# (head and neck lumped), abdominal wall, a moving shoulder girdle (clavicles, scapulae) and arms on")
    w("# both sides, held by trapezius, rhomboids, levator scapulae, serratus anterior, pectoralis minor,")
    w("# latissimus dorsi and the glenohumeral muscles.")
    w("# GENERATED by scripts/trunk_from_myotorso.py (with scripts/trunk_girdle.py) from ../shared/data/mjcf")
    w("# (MyoTorso, MyoArm), assets/models/arm.toml and Seth et al. (2019); do not edit by hand.")
    w("#")
    w("# Licence and attribution (Apache License 2.0):")
    w("#   Derived from MyoTorso (MyoSuite, myo-sim 0.2.3, Apache License 2.0), Copyright 2024 R. Walia,")
    w("#   M. Billot, K. Garzon-Aguirre, S. Subramanian, H. Wang, M. I. Refai, G. Durandau, V. Kumar,")
    w("#   V. Caggiano, modified by the MuscleMimic team; shoulder girdle from MyoArm (myo-sim 0.2.3,")
    w("#   Apache License 2.0), Copyright 2025 Vikash Kumar, Vittorio Caggiano. MyoTorso is derived from the")
    w("#   constrained lumbar spine model (SimTK 'lumbarspine'; Christophy, Faruk Senan, Lotz, O'Reilly 2012,")
    w("#   Biomech Model Mechanobiol 11:19-34); Walia et al. 2025, MyoBack, IROS 2025.")
    w("#   Licensed under the Apache License, Version 2.0; you may not use this file except in compliance")
    w("#   with the License. You may obtain a copy at http://www.apache.org/licenses/LICENSE-2.0 . Unless")
    w("#   required by applicable law or agreed to in writing, software distributed under the License is")
    w("#   distributed on an \"AS IS\" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or")
    w("#   implied. See the License for the specific language governing permissions and limitations.")
    w("#   Girdle muscle attachments and forces from the thoracoscapular shoulder model of Seth A, Dong M,")
    w("#   Matias R, Delp SL (2019), Front Neurorobot 13:90, doi:10.3389/fnbot.2019.00090 (credits: Ajay Seth,")
    w("#   Meilin Dong, Ricardo Matias, Scott Delp; parameters from van der Helm and Klein Breteler), as")
    w("#   distributed with OpenSim (opensim-core, Apache License 2.0) and released by its authors under the")
    w("#   Creative Commons Attribution 4.0 licence (https://creativecommons.org/licenses/by/4.0/); changed as")
    w("#   described in change 11.")
    w("#")
    w("# Changes made to the source model (this file is a modified version of MyoTorso):")
    w("#   1. Format: converted to the myofatigue model format; angles in degrees, straight-line muscles.")
    w("#      World = MyoTorso's sacrum frame (OpenSim axes: x anterior, y up, z to the right); gravity -y.")
    w("#      Every segment frame is parallel to it at the upright pose (all angles 0).")
    w("#   2. Pelvis: MyoTorso's sacrum body (pelvis and sacrum) is fixed to ground, as the rig fixes pelvis")
    w("#      and legs; a welded `sacrum` segment carries the points on the dorsal sacrum (within")
    w(f"#      {SACRUM_HALF_WIDTH_M * 1000:.0f} mm of the midline, behind x = {SACRUM_X_M} m); iliac, pubic and pelvic-brim points are on")
    w("#      `pelvis`. Both are fixed, so their masses have no effect.")
    w("#   3. Lumbar joints: lumbar5..lumbar1 keep MyoTorso's three hinges per level (flexion-extension about z,")
    w("#      lateral bending about x, axial rotation about y, intrinsic, at the body origin) as spherical joints;")
    w("#      the flexion axis is reversed so that flexion is positive. Lateral bending positive = to the right,")
    w("#      axial rotation positive = to the left (the right shoulder moves forward), MyoTorso's signs.")
    s = t.rhythm_sum
    w("#   4. Kinematic rhythm: MyoTorso's equality constraints make every lumbar angle a multiple of the L5/S1")
    w(f"#      angle (FE 1 : 0.185 : 0.204 : 0.231 : 0.255 for L5/S1 : L4/L5 : L3/L4 : L2/L3 : L1/L2, sum {s['flex_extension']:.4f};")
    w(f"#      LB 1 : 0.1811 : 0.2453 : 0.2501 : 0.188, sum {s['lat_bending']:.4f}; AR 1 : 0.03778 : 0.03778 : 0.03111 : 0.02889,")
    w(f"#      sum {s['axial_rotation']:.5f}), so the thorax turns by the sum times the L5/S1 angle. Dividing each")
    w("#      coefficient by the sum makes the drivers trunk_flexion, trunk_lateral_bending and trunk_axial_rotation")
    w("#      the thorax's total angles relative to the pelvis (the angle a trunk rig measures). With MyoTorso's")
    w(f"#      rhythm L5/S1 takes {100 / s['flex_extension']:.1f} % of the flexion, the other levels 10-14 % each. The drivers sit on")
    w("#      `trunk_drive`, a massless frame fixed to the pelvis at the")
    w("#      rig's rotation centre (L4/L5 at the upright pose): nothing acts on it, so they are `locked`, and a")
    w("#      protocol's torque about trunk_flexion is the torque about the rig axis. Every lumbar coordinate is")
    w("#      coupled to its driver and balanced by the muscles (couplings are drivers, not constraints).")
    w("#      MyoTorso's abdominal-wall body (`Abdomen`, turned by 0.6429 x the L5/S1 angle, slides locked) is")
    w("#      `abdomen`, coupled to trunk_flexion and locked: its joint moment is carried by the abdominal wall")
    w("#      (as MyoTorso's equality constraint does), not by the muscles inserting on it.")
    w("#      Coordinate ranges: MyoTorso's joint ranges; a driver's range is the largest total angle that keeps")
    w("#      every coupled level inside its own range.")
    w("#   5. Thorax: MyoTorso's `torso` (rigid from T12 up, welded to L1), its frame moved to the T12/L1 level")
    w("#      (top of L1) so that scaling stretches it from there. Head and neck are lumped into it with de Leva's")
    w("#      (1996) male mass fraction (6.94 %); the head's COM half-way up the vertex-cervicale line (30 mm in")
    w("#      front of, 146 mm above the T1 spinous tip); inertia: MyoTorso's torso, de Leva's head radii of")
    w("#      gyration, by the parallel-axis theorem. The arms are segments of their own (change 6).")
    for name, m, c, _ in thorax_mass[3]:
        w(f"#        {name}: {m:.3f} kg at {vec([round(x, 4) for x in c])} m (thorax frame)")
    w("#   6. Shoulder girdle and arms (scripts/trunk_girdle.py), right side; the left mirrored (z -> -z; the left")
    w("#      scapula frame turned 180 deg about y so that the drawn plate points medially, the humerus frame")
    w("#      turned back): segments, masses, inertias and visuals of the arm model (assets/models/arm.toml:")
    w("#      MyoArm, MoBL frames; its thorax is MyoTorso's chest_r). Clavicle on the sternoclavicular joint with")
    w("#      MoBL's two hinges (clavicle_protraction, clavicle_elevation; MoBL and Seth et al. have no rotation")
    w("#      about the clavicle's long axis); scapula on the acromioclavicular joint with MoBL's three hinges")
    w("#      (scapula_internal_rotation, scapula_upward_rotation, scapula_posterior_tilt), positive senses named")
    w("#      by the motion they give; ranges MoBL's, widened 10 deg past the neutral posture (MoBL's are one-sided")
    w("#      from it). Scapulothoracic constraint: scapula_posterior_tilt is locked, its moment held by the")
    w("#      contact with the ribcage (Seth et al.'s scapulothoracic joint, the scapula gliding on an ellipsoid,")
    w("#      has elevation, abduction, upward rotation and winging but no tilt); every other girdle coordinate")
    w("#      is balanced by the muscles. Humerus on the arm model's glenohumeral joint (shoulder_flexion ->")
    w("#      shoulder_abduction -> shoulder_rotation about MoBL's axes). Forearm (ulna, radius) and hand welded.")
    w("#      Posture (the rig's; the study does not give one): girdle at MoBL's neutral (every girdle angle 0),")
    w(f"#      arms crossed on the chest: shoulder flexion {GIRDLE.ARM_POSTURE_DEG['shoulder_flexion']:g} deg, abduction "
      f"{GIRDLE.ARM_POSTURE_DEG['shoulder_abduction']:g}, internal rotation {GIRDLE.ARM_POSTURE_DEG['shoulder_rotation']:g}, "
      f"elbow {GIRDLE.ELBOW_FLEXION_DEG:g} deg (welded).")
    w("#      The glenohumeral angles stay inside the poses over which the arm model chose its via points, so its")
    w("#      muscle paths keep the errors it lists. Gravity acts on every segment; the arms' weight hangs on the")
    w("#      girdle.")
    w("#   7. Muscle paths: MyoTorso tendon sites. Wrapping surfaces are replaced by via points: where a tendon")
    w("#      wraps at the upright pose, the wrap's tangent points (one point for an 'inside' wrap) become via")
    w("#      points fixed to the wrapping body, which keeps length and moment arms exact at that pose. Active")
    w("#      there: Chest_ellipsoid (LTpT_T1..T5) and back_cylinder_s (IL_R6, inside). The other wraps")
    w("#      (Cylinder_abdomen for rect_abd, back_cylinder_s/_l for IL_L1..L4, IL_R5, LTpT_R12, LTpL_L1) are")
    w("#      inactive upright and are left out. Errors against MyoTorso's wrapped paths (this script's MuJoCo-3.x")
    w("#      wrap code), worst over every muscle with a wrap, moment arms about all 15 lumbar coordinates:")
    w(f"#        at 12.5 deg flexion: length {summary['at_12_5'][0] * 1000:.3f} mm, moment arm {summary['at_12_5'][1] * 1000:.3f} mm, "
      f"about trunk_flexion along the rhythm {summary['at_12_5'][2] * 1000:.3f} mm")
    w(f"#        over 5..25 deg flexion: length {summary['range'][0] * 1000:.3f} mm, moment arm {summary['range'][1] * 1000:.3f} mm, "
      f"along the rhythm {summary['range'][2] * 1000:.3f} mm")
    w(f"#        over 0..45 deg flexion with +-10 deg lateral bending or axial rotation: length {summary['wide'][0] * 1000:.2f} mm,")
    w(f"#        moment arm {summary['wide'][1] * 1000:.2f} mm, along the rhythm {summary['wide'][2] * 1000:.2f} mm")
    w("#      Each muscle with a wrap lists its own figures. `python3 scripts/trunk_from_myotorso.py --check-mujoco`")
    w("#      compares the wrap code with MuJoCo itself: with mujoco 3.2.4 every MyoTorso tendon length agrees to")
    w("#      1e-15 m at five poses (upright; 12.5 and 25 deg flexion; two poses with lateral bending and rotation).")
    w("#   8. Left side: the mirror image of the right (z -> -z). MyoTorso's own left sites mirror the right ones")
    w("#      except:")
    for k, v in sorted(slips.items()):
        reason = MIRROR_SLIPS.get(k, v)
        w(f"#        {k}: {reason}")
    for k, v in sorted(SIDE_SLIPS.items()):
        w(f"#        {k}: {v}")
    w("#   9. Strength: F0 = MyoTorso peak force (gainprm[2]; equal on both sides). Omitted: MyoTorso's lumped")
    w("#      abdomen muscles (myotorso_abdomen_*: ercspn, intobl, extobl, single-line versions of the erector")
    w("#      spinae and obliques the detailed fascicles already model).")
    w("#  10. Added: transversus abdominis as an intra-abdominal-pressure (IAP) equivalent extensor, one element")
    w("#      per TrA region and side (upper, middle, lower: Urquhart, Barker, Hodges, Story, Briggs 2005, Clin")
    w("#      Biomech 20:233-241; F0 divided equally, one shared line). Mechanism: Daggfeldt & Thorstensson 1997,")
    w("#      J Biomech 30:1149-1155; Stokes, Gardner-Morse & Henry 2010, Clin Biomech 25:859-866. Transversus")
    w("#      hoop tension pressurises the abdomen (Laplace: P = tension per unit height / R); the pressure")
    w("#      pushes the thorax up through the centroid of the cavity's cross-section, d_j in front of each")
    w("#      lumbar joint: an extensor moment P A_j d_j. With each side carrying half the hoop, a side's force f")
    w("#      gives f A_j d_j / (2 h R), the moment of an element running r_j = A_j d_j / (2 h R) behind joint j")
    w("#      parallel to the spine (via points 10 mm below and above each joint), which is what the TrA_*")
    w("#      elements are. F0 = P_max h R (per side) is the tension that makes")
    w(f"#      P_max = {IAP_P_MAX_PA / 1000:.0f} kPa (75 mmHg, the higher pressure Stokes et al. analysed), so both sides at")
    w("#      full activation give P_max A_j d_j. Geometry at the upright pose: cavity ellipse of lateral semi-axis")
    w(f"#      a = {iap['a']:.4f} m (widest iliac-crest attachment of the obliques) and depth semi-axis b_j from the joint")
    w(f"#      centre to the rectus sheath (mean x of the obliques' attachments on `abdomen`, {iap['wall_x']:.4f} m; centroid")
    w("#      d_j = b_j in front of the joint), R = sqrt(a mean b),")
    w(f"#      h = {iap['h']:.4f} m (lateral wall from the obliques' mean iliac-crest to their lowest costal attachment).")
    for k, (lvl, _, _) in enumerate(LEVELS):
        w(f"#        {lvl}: b = d = {iap['b'][k]:.4f} m, A = {iap['area'][k] * 1e4:.0f} cm^2, r = {iap['arms'][k] * 1000:.1f} mm, "
          f"max IAP moment {IAP_P_MAX_PA * iap['area'][k] * iap['b'][k]:.1f} N m")
    w(f"#        R = {iap['R']:.4f} m, F0 = {iap['f0']:.1f} N per side (for comparison: Morris, Lucas & Bresler 1961")
    w(f"#        took {DIAPHRAGM_AREA_M2 * 1e4:.0f} cm^2 as the diaphragm area). Not modelled: the spinal unloading itself (no joint")
    w("#        forces are computed), IAP from the obliques, the pressure-volume behaviour of the cavity.")
    w("#  11. Added, the muscles that hold the girdle (Seth et al. 2019; their thorax, clavicle, scapula and")
    w("#      humerus frames are MoBL's: sternoclavicular, glenohumeral and elbow centres agree to 1e-6 m, and")
    w("#      Seth's C7 and T8 markers lie within 2 and 6 mm of MyoTorso's spinous tips, so the points are used")
    w("#      unchanged), straight lines (Seth wraps them over a thorax ellipsoid; how deep each line passes inside")
    w("#      it is listed at the muscle): trapezius pars descendens (Seth TrapeziusClavicle_S) as 6 elements with")
    w("#      origins spread evenly down the ligamentum nuchae from Seth's origin to the C7 spinous tip (25 mm above")
    w("#      the T1 tip), F0 / 6 each; the scapular trapezius (TrapeziusScapula_S, _M, _I) as 2 elements each from")
    w("#      the spinous tips of the levels each part spans (C7 and T1, T2 and T3, T6 and T10), F0 / 2, to Seth's")
    w("#      insertions; rhomboid minor and major (Rhomboideus_S, _I), levator scapulae, serratus anterior")
    w("#      (superior, middle, inferior) and pectoralis minor as in Seth. Glenohumeral muscles: the arm model's")
    w("#      (DELT, SUPSP, INFSP, SUBSC, TMIN, TMAJ, PECM, CORB; MyoArm's wraps as via points). Latissimus dorsi:")
    w("#      the arm model's LAT1-3 (MoBL keeps every origin on its thorax, the lowest at T12/L1) with the")
    w("#      lumbar part's origin moved to the L3 spinous tip (the thoracolumbar fascia) and the iliac part's to")
    w("#      the posterior iliac crest (the most lateral iliocostalis lumborum origin), so both span the lumbar")
    w("#      joints; MoBL's thoracic points, its via point at the inferior angle of the scapula and its humeral")
    w("#      path are kept. Muscles crossing the welded elbow are left out. The regions are listed below.")
    w("#")
    w("# Regions (the trunk study's Table 2.2, SCIENCE.md section 1): upper_back = trapezius only (TRAP_*);")
    w("#   lower_back = multifidus (MF) and the erector spinae, lumbar and thoracic parts (LTpL, IL_L, LTpT, IL_R);")
    w("#   abdomen = rectus abdominis and obliquus externus (EO); every other muscle has a region of its own:")
    w("#   obliquus_internus = IO; transversus = TrA_* (IAP equivalent); psoas = psoas major;")
    w("#   quadratus_lumborum = QL; latissimus = LAT*; shoulder_girdle = rhomboids, levator scapulae, serratus")
    w("#   anterior, pectoralis minor; shoulder = the glenohumeral muscles. How each region can contribute to")
    w("#   holding a posterior pad load at 5-25 deg flexion: lower_back extends every lumbar level (its IL_R and")
    w("#   sacral LTpT fascicles span all five joints from the pelvis to the ribs, 28-61 mm at 12.5 deg; the")
    w("#   lumbar parts the joints below each fascicle's vertebra, 22-60 mm); transversus extends every level")
    w("#   through IAP (55-78 mm); QL extends (3-32 mm) but acts mostly in lateral bending; psoas flexes the")
    w("#   lower levels; abdomen and obliquus_internus flex (the task's antagonists); latissimus's lumbar and")
    w("#   iliac parts extend the lumbar joints and pull the humerus down and back, which the glenohumeral")
    w("#   muscles and, through the scapula, the girdle muscles and the trapezius must hold: the trapezius's")
    w("#   path to the lumbar load. The trapezius and the girdle muscles also hold the arms' weight.")
    w("#   Endurance joints: trunk for the trunk regions and latissimus, shoulder for the girdle and")
    w("#   glenohumeral muscles.")
    w("#   Psoas, QL and obliquus internus use the trunk fatigue rate (their regions are in the study model's")
    w("#   trunk list).")
    w("")
    w("format_version = 1")
    w('name = "trunk"')
    w(f'description = "Trunk (MyoTorso): pelvis fixed, L5-L1 on 3-DOF joints driven by a lumbar rhythm from trunk_flexion, '
      f'trunk_lateral_bending and trunk_axial_rotation; thorax with head and neck; moving shoulder girdle and arms crossed on '
      f'the chest; {len(muscles)} muscle elements."')
    w("sources = [")
    w('  "MyoTorso, MyoSuite myo-sim 0.2.3 (Apache-2.0): body frames, joint axes and ranges, lumbar rhythm (equality constraints), inertial parameters, tendon sites and wrapping surfaces, peak forces; Walia R, Garzon K, Billot M, et al. (2025) MyoBack: a musculoskeletal model of the human back with integrated exoskeleton. IROS 2025",')
    w('  "Christophy M, Faruk Senan NA, Lotz JC, O\'Reilly OM (2012) A musculoskeletal model for the lumbar spine. Biomech Model Mechanobiol 11:19-34 (the model MyoTorso derives from)",')
    w('  "MyoArm, MyoSuite myo-sim 0.2.3 (Apache-2.0), through assets/models/arm.toml: clavicle, scapula, humerus, forearm and hand frames, masses, joints (MoBL sternoclavicular, acromioclavicular and glenohumeral axes and ranges), glenohumeral and latissimus muscle paths and peak forces (MoBL: Holzbaur, Murray, Delp 2005, Ann Biomed Eng 33:829-840)",')
    w(f'  "{GIRDLE.SETH_SOURCE}",')
    w('  "de Leva P (1996) Adjustments to Zatsiorsky-Seluyanov\'s segment inertia parameters. J Biomech 29:1223-1230 (head, neck and arm masses, head centre of mass and radii of gyration)",')
    w('  "Daggfeldt K, Thorstensson A (1997) The role of intra-abdominal pressure in spinal unloading. J Biomech 30:1149-1155 (IAP extensor mechanism of transversus abdominis)",')
    w('  "Stokes IAF, Gardner-Morse MG, Henry SM (2010) Intra-abdominal pressure and abdominal wall muscular function: spinal unloading mechanism. Clin Biomech 25:859-866 (pressure levels 5 and 10 kPa)",')
    w('  "Urquhart DM, Barker PJ, Hodges PW, Story IH, Briggs CA (2005) Regional morphology of the transversus abdominis and obliquus internus and externus abdominis muscles. Clin Biomech 20:233-241 (upper, middle and lower regions of transversus abdominis)",')
    w('  "Morris JM, Lucas DB, Bresler B (1961) Role of the trunk in stability of the spine. J Bone Joint Surg Am 43:327-351 (diaphragm area, for comparison)",')
    w("]")
    w('license = """' + LICENSE_TEXT + '"""')
    w("gravity_m_s2 = [0.0, -9.80665, 0.0]")
    w("")
    w("# Reference body: the MyoSuite body MyoTorso and MyoArm share (the arm model's 1.74 m, 75 kg).")
    w(f"# Upper-body mass above L5/S1: {summary['upper_mass']:.1f} kg = {100 * summary['upper_mass'] / REFERENCE_MASS_KG:.1f} % of the body mass.")
    w("[reference]")
    w(f"height_m = {fmt(REFERENCE_HEIGHT_M)}")
    w(f"mass_kg = {fmt(REFERENCE_MASS_KG)}")
    w("")

    # Coordinates
    rng = {}
    for lvl, body, hinges in LEVELS:
        b = t.bodies[body]
        for h in hinges:
            rng[h] = next(j[2] for j in b.joints if j[0] == h)
    coef = {"flex_extension": 1.0, "lat_bending": 1.0, "axial_rotation": 1.0}
    driver_of = {"flex_extension": "flex_extension", "lat_bending": "lat_bending", "axial_rotation": "axial_rotation"}
    for j1, j2, c in t.couplings:
        if j1.startswith("L"):
            coef[j1] = c[1]
            driver_of[j1] = j2
    kinds = [("flexion", 0, "FE"), ("lateral_bending", 1, "LB"), ("axial_rotation", 2, "AR")]
    for (dname, dhinge), (kind, k, _) in zip(DRIVERS, kinds):
        # total range: the largest total angle keeping every level in range
        lo, hi = -math.inf, math.inf
        for lvl, body, hinges in LEVELS:
            h = hinges[k]
            r0, r1 = rng[h]
            c = coef[h] / s[dhinge]
            if k == 0:  # our flexion = -MyoTorso FE
                r0, r1 = -r1, -r0
            lo, hi = max(lo, r0 / c), min(hi, r1 / c)
        w("[[coordinates]]")
        w(f'name = "{dname}"')
        w("default_deg = 0.0")
        w(f"range_deg = [{fmt(round(lo * DEG, 2))}, {fmt(round(hi * DEG, 2))}]   # total {kind.replace('_', ' ')} of the thorax relative to the pelvis")
        w("locked = true   # on the massless trunk_drive frame: nothing to balance")
        w("")
    for lvl, body, hinges in LEVELS:
        for (dname, dhinge), (kind, k, _), h in zip(DRIVERS, kinds, hinges):
            r0, r1 = rng[h]
            if k == 0:
                r0, r1 = -r1, -r0
            c = coef[h] / s[dhinge]
            w("[[coordinates]]")
            w(f'name = "{lvl}_{kind}"')
            w("default_deg = 0.0")
            w(f"range_deg = [{fmt(round(r0 * DEG, 3))}, {fmt(round(r1 * DEG, 3))}]   # MyoTorso {h}")
            w(f'coupling = {{ driver = "{dname}", polynomial = [0.0, {repr(c)}] }}   # {coef[h]} / {s[dhinge]:.5f}')
            w("")
    abs_c = next(c[1] for j1, _, c in t.couplings if j1 == "Abs_r3")
    abs_r = next(j[2] for j in t.bodies["Abdomen"].joints if j[0] == "Abs_r3")
    w("[[coordinates]]")
    w('name = "abdomen_flexion"')
    w("default_deg = 0.0")
    w(f"range_deg = [{fmt(round(-abs_r[1] * DEG, 3))}, {fmt(round(-abs_r[0] * DEG, 3))}]   # MyoTorso Abs_r3")
    w(f'coupling = {{ driver = "trunk_flexion", polynomial = [0.0, {repr(abs_c / s["flex_extension"])}] }}   # {abs_c} / {s["flex_extension"]:.4f}')
    w("locked = true   # carried by the abdominal wall, as MyoTorso's equality constraint does")
    w("")
    write_girdle_coordinates(w, G)

    def segment(name, parent, joint, mass, com, inertia, length, axis, group, visual, comment):
        w(f"# {comment}")
        w("[[segments]]")
        w(f'name = "{name}"')
        w(f'parent = "{parent}"')
        w(f"joint = {joint}")
        w(f"mass_kg = {fmt(mass)}")
        w(f"com_m = {vec(com)}")
        w(f"inertia_kg_m2 = {vec(inertia6(inertia))}")
        w(f"length_m = {fmt(length)}")
        w(f'long_axis = "{axis}"')
        if group:
            w(f'length_group = "{group}"')
        if visual:
            w(f"visual = {visual}")
        w("")

    sac = t.bodies["sacrum"]
    sacrum_mass = 0.3
    segment("pelvis", "ground", '{ type = "fixed", position_in_parent_m = [0.0, 0.0, 0.0] }',
            sac.mass - sacrum_mass, sac.com, sac.inertia, 0.2, "y", None,
            '{ shape = "pelvis", start_m = [-0.04, -0.05, 0.0], radius_m = 0.15 }',
            "Pelvis = MyoTorso sacrum body (OpenSim pelvis frame), fixed to ground as in the rig. Visual: origin "
            "between the hip joints (estimated 40 mm behind and 50 mm below the frame origin), width 0.30 m "
            "(iliac-crest attachments at +-0.127 m).")
    s1 = sacrum_visual(t)
    segment("sacrum", "pelvis", '{ type = "fixed", position_in_parent_m = [0.0, 0.0, 0.0] }',
            sacrum_mass, s1, [[1e-4, 0, 0], [0, 1e-4, 0], [0, 0, 1e-4]], 0.12, "y", None,
            f'{{ shape = "vertebra", start_m = {vec(s1)}, end_m = {vec(add(s1, [0.0, 0.03, 0.0]))}, radius_m = 0.024 }}',
            "Sacrum, welded to the pelvis (nominal 0.3 kg taken from the pelvis; both fixed). Visual: the S1 body "
            "under L5.")
    L45 = add(t.bodies["lumbar5"].pos, t.bodies["lumbar4"].pos)
    w("# Massless frame carrying the three trunk drivers (locked), its centre at the rig's rotation centre: L4/L5")
    w("# at the upright pose. Nothing is attached to it; the small sphere marks the rig axis.")
    segment("trunk_drive", "pelvis",
            f'{{ type = "spherical", position_in_parent_m = {vec(L45)}, coordinates = ["trunk_flexion", '
            f'"trunk_lateral_bending", "trunk_axial_rotation"], axes = [{vec(FE_AXIS)}, {vec(LB_AXIS)}, {vec(AR_AXIS)}] }}',
            1e-6, [0.0, 0.0, 0.0], [[0, 0, 0], [0, 0, 0], [0, 0, 0]], 0.01, "y", None,
            '{ shape = "sphere", start_m = [0.0, 0.0, 0.0], radius_m = 0.008 }',
            "trunk_drive: the rig axis.")
    parent = "sacrum"
    for lvl, body, hinges in LEVELS:
        b = t.bodies[body]
        nxt = next((c for c in b.children if c.startswith("lumbar")), None)
        length = norm(t.bodies[nxt].pos) if nxt else THORAX_JOINT_IN_L1[1]
        vc = vertebra_centre(t, body)
        coords = ", ".join(f'"{lvl}_{k}"' for _, _, k in [(0, 0, "flexion"), (0, 0, "lateral_bending"), (0, 0, "axial_rotation")])
        segment(body, parent,
                f'{{ type = "spherical", position_in_parent_m = {vec(b.pos)}, coordinates = [{coords}], '
                f'axes = [{vec(FE_AXIS)}, {vec(LB_AXIS)}, {vec(AR_AXIS)}] }}',
                b.mass, b.com, b.inertia, length, "y", None,
                f'{{ shape = "vertebra", start_m = {vec(vc)}, end_m = {vec(add(vc, [0.0, 0.03, 0.0]))}, radius_m = 0.022 }}',
                f"{body.capitalize()} on the {lvl.replace('_', '/')} joint (MyoTorso {', '.join(hinges)}). Mass: MyoTorso's "
                "(the vertebra with its slice of the trunk).")
        parent = body
    ab = t.bodies["Abdomen"]
    segment("abdomen", "lumbar5",
            f'{{ type = "revolute", position_in_parent_m = {vec(ab.pos)}, coordinates = ["abdomen_flexion"], axes = [{vec(FE_AXIS)}] }}',
            ab.mass, ab.com, ab.inertia, 0.1, "y", None,
            '{ shape = "sphere", start_m = [0.0, 0.0, 0.0], radius_m = 0.004 }',
            "Abdominal wall (MyoTorso `Abdomen`): attachments of EO1-4 and IO1-3 on the rectus sheath; a small "
            "sphere marks its frame.")
    tm, tc, ti, _ = thorax_mass
    top, bottom, half_w, cx = thorax_visual(t)
    segment("thorax", "lumbar1", f'{{ type = "fixed", position_in_parent_m = {vec(THORAX_JOINT_IN_L1)} }}',
            tm, tc, ti, summary["thorax_length"], "y", "thorax",
            f'{{ shape = "thorax", start_m = {vec([cx, top, 0.0])}, end_m = {vec([cx, bottom, 0.0])}, radius_m = {fmt(half_w)} }}',
            "Thorax (MyoTorso torso: T12-T1 and ribcage) with head and neck lumped (see header). length_m: "
            "from the MoBL thorax origin (MyoTorso chest_r, the arm model's thorax frame) to the T12 vertebra, as "
            "in the arm model, so a measured `thorax` length scales both alike. Visual: the ribcage mesh's extent.")
    write_girdle_segments(w, G)

    pad = summary["pad"]
    w(f"# The rig's pad: on the back over the T{PAD_LEVEL} spinous process (the study: at the level of the scapulae;")
    w(f"# T4-T6; the MyoArm scapula spans the T1 to T5 spinous tips here), {PAD_SOFT_TISSUE_M * 1000:.0f} mm behind the tip (skin and")
    w("# subcutaneous tissue). Its height scales with the subject's thorax length.")
    w("[[nodes]]")
    w('name = "force_pad"')
    w('segment = "thorax"')
    w(f"position_m = {vec(pad)}")
    w("")
    pad_r = GIRDLE.scapula_pad(PAD_SOFT_TISSUE_M)
    w("# The rig's pad on the scapulae instead (a protocol's node \"scapula_pad_r+scapula_pad_l\" shares the force")
    w("# equally): the middle of each scapula's posterior surface (the centroid of Seth et al.'s landmarks trigonum")
    w(f"# spinae, angulus inferior and angulus acromialis), {PAD_SOFT_TISSUE_M * 1000:.0f} mm out along its posterior normal; left mirrored.")
    for side, (seg, p) in (("r", ("scapula_r", pad_r)), ("l", mirror_segment_point("scapula_r", pad_r))):
        w("[[nodes]]")
        w(f'name = "scapula_pad_{side}"')
        w(f'segment = "{seg}"')
        w(f"position_m = {vec(p)}")
        w("")
    w("# The rig's rotation centre: L4/L5 at the upright pose (the trunk_drive joint centre).")
    w("[[nodes]]")
    w('name = "rig_centre"')
    w('segment = "pelvis"')
    w(f"position_m = {vec(L45)}")
    w("")
    w("# Default load (for render colours without a protocol): 100 N forward at the pad.")
    w("[[default_loads]]")
    w('node = "force_pad"')
    w("force_n = [100.0, 0.0, 0.0]")
    w('frame = "global"')
    w("")

    for m in muscles:
        side = "right" if m["name"].endswith("_r") else "left"
        from_torso = not m["base"].startswith(("TRAP", "TrA")) and m.get("source") is None
        w(f"# {m['name']}: {m['desc']}" + (f" (MyoTorso {m['base']}_{m['name'][-1]})" if from_torso else "") + ".")
        if m.get("ellipsoid_depth"):
            w(f"#   straight line; passes {100 * m['ellipsoid_depth']:.0f} % deep into Seth's thorax wrapping ellipsoid")
        if m.get("wraps"):
            e = m["errors"]
            kept = ", ".join(f"{what} ({kind})" for what, kind, _ in m["vias"]) or "none (inactive upright)"
            w(f"#   MyoTorso wraps: {', '.join(m['wraps'])}; via points kept: {kept}")
            w(f"#   vs wrapped path: 12.5 deg: dL {e['at_12_5'][0] * 1000:.3f} mm, dr {e['at_12_5'][1] * 1000:.3f} mm; "
              f"5..25 deg: dL {e['range'][0] * 1000:.3f} mm, dr {e['range'][1] * 1000:.3f} mm; "
              f"wide poses: dL {e['wide'][0] * 1000:.2f} mm, dr {e['wide'][1] * 1000:.2f} mm")
        if m.get("note"):
            w(f"#   {m['note']}")
        w("[[muscles]]")
        w(f'name = "{m["name"]}"')
        w(f'side = "{side}"')
        w(f'region = "{m["region"]}"')
        w(f'endurance_joint = "{m.get("joint", "trunk")}"')
        w(f"f0_n = {fmt(round(m['f0'], 4))}")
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


# --------------------------------------------------------------------------- girdle output


GIRDLE_COMMENTS = {
    "clavicle": "clavicle (MyoArm), on the sternoclavicular joint: MoBL's two hinges (protraction about the vertical, "
                "elevation about the anterior axis; no rotation about the clavicle's long axis, as in MoBL and Seth et al.)",
    "scapula": "scapula (MyoArm), on the acromioclavicular joint: MoBL's three hinges (internal rotation, upward rotation, "
               "posterior tilt); visual from the glenoid to the inferior angle",
    "humerus": "humerus (MyoArm), on the glenohumeral joint: the arm model's flexion -> abduction -> internal rotation "
               "about MoBL's axes; the posture the rig imposes is its default",
    "ulna": "ulna (MyoArm) with the forearm's mass, welded to the humerus at the rig posture's elbow flexion",
    "radius": "radius (MyoArm), welded at forearm neutral",
    "hand": "hand (de Leva's male values, as in the arm model), welded with the wrist straight",
}


def mirror_axis(a):
    """A rotation axis under the mirror z -> -z (an axial vector: -M a), so that
    a left coordinate's positive sense mirrors the right one's."""
    return [-a[0], -a[1], a[2]]


def turned_axis(a):
    """The mirrored axis expressed in the left scapula's turned frame (R^T (-M a), R = Ry(180))."""
    return [a[0], -a[1], -a[2]]


def write_girdle_segments(w, G):
    segs = G["segments"]
    flip = lambda p: [-p[0], p[1], p[2]]  # noqa: E731  (R^T M p for the turned left scapula frame)
    for side in ("r", "l"):
        for name_r, s in segs.items():
            base = name_r[:-2]
            name = f"{base}_{side}"
            parent = s["parent"] if s["parent"] == "thorax" else s["parent"][:-2] + "_" + side
            j = s["joint"]
            pos, com = j["position_in_parent_m"], s["com_m"]
            vis = dict(s["visual"])
            inertia = s["inertia_kg_m2"]
            axes = j.get("axes", [])
            quat = j.get("orientation_in_parent_quat")
            orient = None
            if side == "l":
                in_turned_parent = s["parent"] == "scapula_r"
                pos = flip(pos) if in_turned_parent else mirror_point(pos)
                # The left scapula's frame is turned; every other left frame is
                # the plain mirror (a child of the turned scapula turns back).
                turned = base == "scapula"
                if turned or in_turned_parent:
                    orient = LEFT_SCAPULA_ORIENTATION_DEG
                point = flip if turned else mirror_point
                axis = turned_axis if turned else mirror_axis
                mirror_full = turned_left_inertia if turned else mirror_inertia
                axes = [axis(a) for a in axes]
                com = point(com)
                for k in ("start_m", "end_m"):
                    if k in vis:
                        vis[k] = point(vis[k])
                xx, yy, zz, xy, xz, yz = inertia
                inertia = inertia6(mirror_full([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]]))
                if quat is not None:
                    quat = [quat[0], -quat[1], -quat[2], quat[3]]
                    if orient is not None:
                        raise SystemExit(f"{name}: a turned parent and a weld rotation together are not handled")
            parts = [f'type = "{j["type"]}"', f"position_in_parent_m = {vec(pos)}"]
            if orient is not None:
                parts.append(f"orientation_in_parent_deg = {vec(orient)}")
            if quat is not None:
                parts.append(f"orientation_in_parent_quat = {vec(quat)}")
            if j.get("coordinates"):
                coords = ", ".join(f'"{c[:-2]}_{side}"' for c in j["coordinates"])
                parts.append(f"coordinates = [{coords}]")
                parts.append("axes = [" + ", ".join(vec(a) for a in axes) + "]")
            vparts = [f'shape = "{vis["shape"]}"'] + [f"{k} = {vec(vis[k])}" for k in ("start_m", "end_m") if k in vis]
            if "radius_m" in vis:
                vparts.append(f"radius_m = {fmt(vis['radius_m'])}")
            w(f"# {'Right' if side == 'r' else 'Left'} {GIRDLE_COMMENTS[base]}" + ("." if side == "r" else ", mirrored."))
            w("[[segments]]")
            w(f'name = "{name}"')
            w(f'parent = "{parent}"')
            w("joint = { " + ", ".join(parts) + " }")
            w(f"mass_kg = {fmt(s['mass_kg'])}")
            w(f"com_m = {vec(com)}")
            w(f"inertia_kg_m2 = {vec(inertia)}")
            w(f"length_m = {fmt(s['length_m'])}")
            w(f'long_axis = "{s["long_axis"]}"')
            w("visual = { " + ", ".join(vparts) + " }")
            w("")


def write_girdle_coordinates(w, G):
    for side in ("r", "l"):
        for c in G["coordinates"]:
            name = c["name"][:-2] + "_" + side
            w("[[coordinates]]")
            w(f'name = "{name}"')
            w(f"default_deg = {fmt(c['default'])}")
            lo, hi = c["range"]
            if c["mobl"]:
                note = (f"MyoArm {c['mobl']}: {fmt(round(c['mobl_range'][0], 3))}..{fmt(round(c['mobl_range'][1], 3))} deg, "
                        f"widened by {GIRDLE.RANGE_MARGIN_DEG:g} deg past the neutral posture")
            else:
                note = "the arm model's range; default: the rig posture (arms crossed on the chest)"
            w(f"range_deg = [{fmt(round(lo, 3))}, {fmt(round(hi, 3))}]   # {note}")
            if c.get("locked"):
                w("locked = true   # held by the scapulothoracic contact (Seth et al.'s scapulothoracic joint has no tilt)")
            w("")


def mirror_inertia(i):
    m = [1.0, 1.0, -1.0]
    return [[i[r][s] * m[r] * m[s] for s in range(3)] for r in range(3)]


def turned_left_inertia(i):
    # R^T M I M R with M = diag(1, 1, -1), R = Ry(180) = diag(-1, 1, -1): R^T M = diag(-1, 1, 1)
    m = [-1.0, 1.0, 1.0]
    return [[i[r][s] * m[r] * m[s] for s in range(3)] for r in range(3)]


def vertebra_centre(t, body):
    """Centre of the vertebral body (the anterior 35 mm of the mesh), body frame."""
    f, pos, rot, gname = t.meshes[body][0]
    pts = t.mesh_points(body, gname)
    xmax = max(p[0] for p in pts)
    front = [p for p in pts if p[0] > xmax - 0.035]
    return [0.5 * (min(p[k] for p in front) + max(p[k] for p in front)) for k in range(3)]


def sacrum_visual(t):
    """S1 body: top of the sacrum mesh, under L5 (pelvis frame)."""
    l5 = t.bodies["lumbar5"].pos
    return [l5[0] - 0.005, l5[1] - 0.022, 0.0]


def thorax_visual(t):
    """Top, bottom, half width and centre x of the ribcage mesh (thorax frame)."""
    gname = next(g for f, _, _, g in t.meshes["torso"] if os.path.basename(f) == "thorax.stl")
    pts = [sub(p, thorax_origin_in_torso(t)) for p in t.mesh_points("torso", gname)]
    xs = [p[0] for p in pts]
    return (max(p[1] for p in pts), min(p[1] for p in pts), max(abs(p[2]) for p in pts),
            0.5 * (min(xs) + max(xs)))


# --------------------------------------------------------------------------- MuJoCo check


def check_mujoco(t, mjcf_dir):
    """Compare this script's MyoTorso kinematics and wrapping with MuJoCo."""
    import mujoco  # noqa: only for this optional check
    import re
    import tempfile
    d = os.path.abspath(os.path.join(mjcf_dir, "torso"))
    with open(os.path.join(d, "myotorso_chain.xml"), encoding="utf-8") as f:
        chain = f.read()
    chain = re.sub(r'<include file="[^"]*myohead[^"]*"/>', "", chain)
    tmpdir = tempfile.mkdtemp()
    for name, text in [("chain.xml", chain)]:
        with open(os.path.join(tmpdir, name), "w", encoding="utf-8") as f:
            f.write(text)
    xml = f"""<mujoco><compiler meshdir="{os.path.abspath(mjcf_dir)}" angle="radian"/>
<include file="{d}/myotorso_assets.xml"/>
<worldbody><include file="{tmpdir}/chain.xml"/></worldbody>
<include file="{d}/myotorso_tendon.xml"/></mujoco>"""
    path = os.path.join(tmpdir, "model.xml")
    with open(path, "w", encoding="utf-8") as f:
        f.write(xml)
    model = mujoco.MjModel.from_xml_path(path)
    data = mujoco.MjData(model)
    worst = 0.0
    for total in [(0.0, 0.0, 0.0), (12.5, 0.0, 0.0), (25.0, 0.0, 0.0), (40.0, 10.0, -8.0), (-15.0, -12.0, 15.0)]:
        q = t.q_of(*[math.radians(v) for v in total])
        data.qpos[:] = 0
        for k, v in q.items():
            data.qpos[model.jnt_qposadr[model.joint(k).id]] = v
        mujoco.mj_kinematics(model, data)
        mujoco.mj_comPos(model, data)
        mujoco.mj_tendon(model, data)
        for name in t.tendons:
            mine = t.tendon_length(name, q)
            theirs = data.ten_length[model.tendon(name).id]
            err = abs(mine - theirs)
            worst = max(worst, err)
            if err > 1e-6:
                print(f"  {name}: length {mine:.6f} here vs {theirs:.6f} MuJoCo at {total}")
    print(f"largest tendon-length difference to MuJoCo {mujoco.__version__}: {worst:.2e} m")
    return worst


# --------------------------------------------------------------------------- main


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--mjcf", default=DEFAULT_MJCF, help="folder with torso/, arm/ and meshes/ (default ../shared/data/mjcf)")
    ap.add_argument("--out", default=DEFAULT_OUT, help="output TOML (default assets/models/trunk.toml)")
    ap.add_argument("--report", action="store_true", help="print the wrap-replacement errors per muscle")
    ap.add_argument("--check-mujoco", action="store_true", help="validate the wrapping against MuJoCo")
    args = ap.parse_args()
    t = Torso(args.mjcf)
    torso_muscles = build_torso_muscles(t)
    slips = mirror_slips(t)
    unknown = set(slips) - set(MIRROR_SLIPS)
    if unknown:
        raise SystemExit(f"MyoTorso left sides not mirrored for {sorted(unknown)}: review MIRROR_SLIPS")
    iap = iap_geometry(t, torso_muscles)
    path = iap_path(t, iap)
    tra = [{"name": f"TrA_{part}_r", "base": f"TrA_{part}", "region": "transversus",
            "f0": iap["f0"] / len(TRA_PARTS), "path": path,
            "desc": f"transversus abdominis, {part} region, intra-abdominal-pressure equivalent extensor (see header, "
                    "change 10): the line is its mechanical equivalent behind the lumbar joints, not its anatomy",
            "wraps": [], "vias": []} for part in TRA_PARTS]
    g = girdle(t, args.mjcf)
    tips = spinous_tips(t)
    il_origins = [m["path"][0] for m in torso_muscles if m["base"].startswith("IL_L") and m["path"][0][0] == "pelvis"]
    if not il_origins:
        raise SystemExit("no iliocostalis lumborum origin on the pelvis")
    iliac = max(il_origins, key=lambda sp: abs(sp[1][2]))
    G = GIRDLE.build(t, tips, g["chest_in_thorax"], lambda lv: lumbar_spinous_tip(t, lv), iliac, args.mjcf)
    right = torso_muscles + tra + G["muscles"]
    for m in right:
        m["side"] = "right"
    muscles = []
    for m in right:
        muscles.append(m)
        muscles.append(mirrored(m))
    thorax_mass = lumped_thorax(t, tips)
    wrapped = [m for m in torso_muscles if m.get("wraps")]
    summary = {k: tuple(max(m["errors"][k][i] for m in wrapped) for i in range(3)) for k in ("at_12_5", "range", "wide")}
    upper = thorax_mass[0] + sum(t.bodies[b].mass for _, b, _ in LEVELS) + t.bodies["Abdomen"].mass \
        + 2 * sum(s["mass_kg"] for s in G["segments"].values())
    summary["upper_mass"] = upper
    chest_y = g["chest_in_thorax"][1]
    t12 = sub(next(p for f, p, _, _ in t.meshes["torso"] if os.path.basename(f) == "thoracic12_s.stl"),
              thorax_origin_in_torso(t))
    summary["thorax_length"] = round(chest_y - t12[1], 6)
    summary["pad"] = add(tips[PAD_LEVEL], [-PAD_SOFT_TISSUE_M, 0.0, 0.0])
    write_toml(t, g, G, muscles, iap, thorax_mass, slips, args.out, summary)
    print(f"wrote {args.out}: {len(muscles)} muscle elements; upper body {upper:.2f} kg; "
          f"TrA F0 {iap['f0']:.1f} N, r {', '.join(f'{1000 * r:.1f}' for r in iap['arms'])} mm")
    print("wrap replacement, worst over muscles with wraps (length mm, moment arm mm, rhythm arm mm):")
    for k, label in (("at_12_5", "12.5 deg"), ("range", "5..25 deg"), ("wide", "wide poses")):
        print(f"  {label:>10}: " + ", ".join(f"{1000 * v:.3f}" for v in summary[k]))
    if args.report:
        for m in wrapped:
            e = m["errors"]
            print(f"  {m['name']:<12} wraps {','.join(m['wraps']):<34} 12.5: dL {1000 * e['at_12_5'][0]:.3f} dr "
                  f"{1000 * e['at_12_5'][1]:.3f} | 5-25: dL {1000 * e['range'][0]:.3f} dr {1000 * e['range'][1]:.3f} "
                  f"| wide: dL {1000 * e['wide'][0]:.2f} dr {1000 * e['wide'][1]:.2f} | rhythm arm at 12.5 "
                  f"wrapped {1000 * e['rhythm_arm_12_5'][0]:.2f} ours {1000 * e['rhythm_arm_12_5'][1]:.2f} mm")
    if args.check_mujoco:
        check_mujoco(t, args.mjcf)


if __name__ == "__main__":
    sys.exit(main())
