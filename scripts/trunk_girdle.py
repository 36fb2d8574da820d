"""The trunk model's moving shoulder girdle and arms (right side; the left is
mirrored by trunk_from_myotorso.py).

Bones, joints and glenohumeral muscles come from the arm model
(assets/models/arm.toml, made from MyoArm by the recipe src/import/recipe/arm.rs: MoBL
frames, thorax = MoBL thorax = MyoTorso's chest_r); the muscles that hold the
girdle on the thorax (trapezius, rhomboids, levator scapulae, serratus
anterior, pectoralis minor) come from the thoracoscapular shoulder model of
Seth, Dong, Matias & Delp (2019), whose thorax, clavicle, scapula and humerus
frames are MoBL's (its sternoclavicular joint centre, glenohumeral centre and
elbow centre are MoBL's to 1e-6 m), so its attachment points apply to the
MyoArm bones unchanged. Only the Python 3 standard library is used.
"""

import math
import os
import tomllib

import myosuite_mjcf as A

HERE = os.path.dirname(os.path.abspath(__file__))
ARM_TOML = os.path.join(os.path.dirname(HERE), "assets", "models", "arm.toml")

add, sub, scl, dot, cross, norm, unit = A.add, A.sub, A.scl, A.dot, A.cross, A.norm, A.unit
matvec, matmul, axis_angle, IDENTITY = A.matvec, A.matmul, A.axis_angle, A.IDENTITY
DEG = 180.0 / math.pi

SETH_SOURCE = (
    "Seth A, Dong M, Matias R, Delp SL (2019) Muscle contributions to upper-extremity movement and work from a "
    "musculoskeletal model of the human shoulder. Front Neurorobot 13:90, doi:10.3389/fnbot.2019.00090 "
    "(thoracoscapular shoulder model, parameters from van der Helm and Klein Breteler; model file "
    "ThoracoscapularShoulderModel.osim as distributed with OpenSim (opensim-core, Apache-2.0), released by its authors "
    "on SimTK under CC BY 4.0): attachment points and maximum isometric forces of trapezius, rhomboids, levator "
    "scapulae, serratus anterior and pectoralis minor"
)

# Seth et al. (2019): maximum isometric force (N) and path points (body, point
# in the MoBL body frame, m) of the muscles that hold the girdle. Every one of
# them wraps over Seth's thorax ellipsoid; here they are straight lines (the
# converter reports how deep each line passes inside that ellipsoid).
SETH = {
    "TrapeziusClavicle_S": (201.6, [("thorax", [-0.062265, 0.120309, 0.002446]),
                                    ("clavicle", [-0.030106, 0.0249, 0.090973])]),
    "TrapeziusScapula_S": (1043.0, [("thorax", [-0.07485, 0.045044, -0.003626]),
                                    ("scapula", [-0.05175, 0.00689, -0.024441])]),
    "TrapeziusScapula_M": (470.4, [("thorax", [-0.084489, -0.000371, -0.001767]),
                                   ("scapula", [-0.058246, -0.001957, -0.03632])]),
    "TrapeziusScapula_I": (414.4, [("thorax", [-0.10162, -0.134571, 0.00115]),
                                   ("scapula", [-0.07572, -0.00945, -0.073864])]),
    "Rhomboideus_S": (200.2, [("thorax", [-0.0733, 0.04018, -0.00204]),
                              ("scapula", [-0.082669, -0.022911, -0.101734])]),
    "Rhomboideus_I": (407.4, [("thorax", [-0.09066, -0.00927, -0.00051]),
                              ("scapula", [-0.106256, -0.106713, -0.092724])]),
    "LevatorScapulae": (280.0, [("thorax", [-0.03481, 0.121061, 0.031079]),
                                ("scapula", [-0.07801, -0.00808, -0.102883])]),
    "SerratusAnterior_S": (387.8, [("scapula", [-0.04851, 0.009, -0.08464]),
                                   ("thorax", [-0.028461, -0.014528, 0.099347])]),
    "SerratusAnterior_M": (508.0, [("scapula", [-0.103118, -0.083084, -0.098597]),
                                   ("thorax", [0.016692, -0.076277, 0.114733])]),
    "SerratusAnterior_I": (430.0, [("scapula", [-0.11355, -0.112207, -0.085518]),
                                   ("thorax", [-0.000537, -0.170496, 0.148245])]),
    "PectoralisMinor": (429.8, [("thorax", [0.047729, -0.10401, 0.091178]),
                                ("scapula", [0.010875, -0.035041, -0.022941])]),
}
# Seth's thorax wrapping ellipsoid (MoBL thorax frame): centre, X-Y-Z body
# rotation (rad), semi-axes (m).
SETH_THORAX_ELLIPSOID = ([-0.021999879, -0.146700905, 0.069998363], [-0.17, -0.0383972, 0.212232],
                         [0.0740668, 0.169952, 0.0704834])
# Seth's scapular landmarks (markers of the model, MoBL scapula frame):
# trigonum spinae, angulus inferior and angulus acromialis, the corners of the
# scapula's posterior surface.
SETH_SCAPULA_LANDMARKS = {"ts": [-0.092186033, -0.002484038, -0.105886839],
                          "ai": [-0.115392863, -0.116437283, -0.091023778],
                          "aa": [-0.044806884, 0.003469836, 0.017242822]}
# Seth's C7 spinous marker (MoBL thorax frame), for the spinous-process registration.
SETH_C7 = [-0.089906234, 0.032756918, 0.0]

# The arms' posture in the rig: crossed on the chest (the usual posture on a
# trunk dynamometer; the study does not say): upper arm flexed 30 deg and
# rotated 45 deg inward, elbow flexed 120 deg, forearm neutral, wrist straight.
# The glenohumeral angles stay within the poses over which the arm model's
# via points were judged against MyoArm's wrapped paths (flexion to 45-90,
# rotation +-45 deg), so those paths hold here to the errors listed per muscle.
ARM_POSTURE_DEG = {"shoulder_flexion": 30.0, "shoulder_abduction": 0.0, "shoulder_rotation": 45.0}
ELBOW_FLEXION_DEG = 120.0

# Girdle coordinates: MyoArm's (MoBL's) sternoclavicular and acromioclavicular
# hinges, in MoBL's order and with its axes, named by the motion their positive
# sense gives (checked against the inferior angle and the clavicle's lateral end).
CLAVICLE_COORDS = [("clavicle_protraction", "sternoclavicular_r2_r", 1.0),
                   ("clavicle_elevation", "sternoclavicular_r3_r", 1.0)]
SCAPULA_COORDS = [("scapula_internal_rotation", "acromioclavicular_r2_r", 1.0),
                  ("scapula_upward_rotation", "acromioclavicular_r3_r", 1.0),
                  ("scapula_posterior_tilt", "acromioclavicular_r1_r", 1.0)]
# The scapulothoracic constraint: the thorax holds the scapula's tilt. Seth et
# al.'s scapulothoracic joint (the scapula gliding on an ellipsoid) has four
# coordinates, elevation, abduction, upward rotation and winging, and no
# tilt: the contact with the ribcage carries it. Here the tilt coordinate is
# locked (its moment is the contact's, not the muscles'); the other four girdle
# coordinates per side, like Seth's, are balanced by the muscles. (Unlocked,
# no muscle combination gives an anterior tilt moment: the straight-line
# pectoralis minor cannot.)
LOCKED_BY_CONTACT = {"scapula_posterior_tilt"}
# MoBL's girdle ranges are one-sided from the neutral (0) posture, their
# value with the arm at the side; they are widened by this much so that the
# neutral posture lies inside the range.
RANGE_MARGIN_DEG = 10.0

# Trapezius elements (Seth's parts split along their origin band; F0 divided
# equally): pars descendens (Seth's clavicular part) as six elements whose
# origins are spread evenly along the ligamentum nuchae from Seth's origin
# down to the C7 spinous process, all to Seth's insertion on the lateral
# clavicle; the scapular parts as two elements each, from the spinous
# processes of the levels each part spans (C7-T1, T2-T3, T4-T12: the centres
# of the two halves) to Seth's insertions on the acromion and the spine of
# the scapula.
TRAP_SCAPULAR_LEVELS = {"TrapeziusScapula_S": ("C7", "T1"), "TrapeziusScapula_M": ("T2", "T3"),
                        "TrapeziusScapula_I": ("T6", "T10")}
C7_ABOVE_T1_M = 0.025  # C7 spinous tip above the T1 tip (the trunk converter's rule)

# Latissimus dorsi: MoBL attaches all three parts to its single thorax body,
# the lowest at the T12/L1 level. Here each part's origin is where anatomy puts
# it (thoracic part: T7-T12 spinous processes, kept at MoBL's origin; lumbar
# part: the lumbar spinous processes through the thoracolumbar fascia, at the
# L3 spinous tip; iliac part: the posterior iliac crest, at the most lateral
# iliocostalis lumborum origin on the pelvis, the crest lateral to the erector
# spinae), so the lumbar and iliac parts span the lumbar joints. MoBL's other
# thoracic points (over the lower ribs), its via point at the inferior angle of
# the scapula and its humeral path are kept.
LAT_ORIGINS = {"LAT1": "mobl", "LAT2": "L3 spinous tip", "LAT3": "iliac crest"}

GIRDLE_REGIONS = {
    "TRAP": "upper_back", "RHOM": "shoulder_girdle", "LEV": "shoulder_girdle", "SERR": "shoulder_girdle",
    "PMIN": "shoulder_girdle", "LAT": "latissimus",
}


def read_arm_toml(path=ARM_TOML):
    with open(path, "rb") as f:
        arm = tomllib.load(f)
    segs = {s["name"]: s for s in arm["segments"]}
    coords = {c["name"]: c for c in arm["coordinates"]}
    muscles = [m for m in arm["muscles"] if m["region"] == "shoulder"]
    lat = {m["name"]: m for m in muscles if m["name"].startswith("LAT")}
    gh = [m for m in muscles if not m["name"].startswith("LAT")]
    return segs, coords, gh, lat, arm


def quat_of_matrix(r):
    """Unit quaternion [w, x, y, z] of a rotation matrix."""
    tr = r[0][0] + r[1][1] + r[2][2]
    if tr > 0:
        s = math.sqrt(tr + 1.0) * 2
        w, x, y, z = 0.25 * s, (r[2][1] - r[1][2]) / s, (r[0][2] - r[2][0]) / s, (r[1][0] - r[0][1]) / s
    elif r[0][0] > r[1][1] and r[0][0] > r[2][2]:
        s = math.sqrt(1.0 + r[0][0] - r[1][1] - r[2][2]) * 2
        w, x, y, z = (r[2][1] - r[1][2]) / s, 0.25 * s, (r[0][1] + r[1][0]) / s, (r[0][2] + r[2][0]) / s
    elif r[1][1] > r[2][2]:
        s = math.sqrt(1.0 + r[1][1] - r[0][0] - r[2][2]) * 2
        w, x, y, z = (r[0][2] - r[2][0]) / s, (r[0][1] + r[1][0]) / s, 0.25 * s, (r[1][2] + r[2][1]) / s
    else:
        s = math.sqrt(1.0 + r[2][2] - r[0][0] - r[1][1]) * 2
        w, x, y, z = (r[1][0] - r[0][1]) / s, (r[0][2] + r[2][0]) / s, (r[1][2] + r[2][1]) / s, 0.25 * s
    return [w, x, y, z]


def euler_xyz_matrix(e):
    rx, ry, rz = (axis_angle(a, v) for a, v in zip(([1, 0, 0], [0, 1, 0], [0, 0, 1]), e))
    return matmul(matmul(rx, ry), rz)


def ellipsoid_depth(a, b, centre, rot, radii):
    """Largest depth (in units of the ellipsoid's scale: 0 on the surface, 1 at
    the centre) by which segment a-b passes inside the ellipsoid; 0 if it
    stays outside."""
    def local(p):
        d = sub(p, centre)
        q = [sum(rot[r][k] * d[r] for r in range(3)) for k in range(3)]  # R^T d
        return [q[k] / radii[k] for k in range(3)]
    la, lb = local(a), local(b)
    d = sub(lb, la)
    t = 0.0 if dot(d, d) == 0 else max(0.0, min(1.0, -dot(la, d) / dot(d, d)))
    closest = add(la, scl(d, t))
    return max(0.0, 1.0 - norm(closest))


def build(t, tips, chest_in_thorax, lumbar_tip, iliac_crest, mjcf_dir):
    """Right-side girdle: segments (as dicts), coordinates and muscles.

    t: the MyoTorso reader; tips: thoracic spinous tips (level -> point, trunk
    thorax frame); chest_in_thorax: MoBL thorax origin in the trunk thorax
    frame; lumbar_tip(level) and iliac_crest: LAT origins (segment, point)."""
    segs, arm_coords, gh_muscles, lat, _ = read_arm_toml()
    bodies, _, _ = A.read_arm(mjcf_dir)
    to_trunk = lambda p: add(chest_in_thorax, p)  # noqa: E731  MoBL thorax -> trunk thorax

    # --- coordinates
    coords = []

    def hinge(name, mobl, sign):
        for b in ("clavicle_r", "scapula_r"):
            for jn, axis, rng in bodies[b].joints:
                if jn == mobl:
                    lo, hi = sorted(v * DEG * sign for v in rng)
                    return {"name": name + "_r", "axis": scl(unit(axis), sign), "range": [min(lo, -RANGE_MARGIN_DEG),
                            max(hi, RANGE_MARGIN_DEG)], "default": 0.0, "mobl": mobl,
                            "mobl_range": [lo, hi], "locked": name in LOCKED_BY_CONTACT}
        raise SystemExit(f"MyoArm joint {mobl} not found")

    clav_c = [hinge(*c) for c in CLAVICLE_COORDS]
    scap_c = [hinge(*c) for c in SCAPULA_COORDS]
    hum = segs["humerus"]
    gh_axes = hum["joint"]["axes"]
    gh_c = []
    for name, axis in zip(hum["joint"]["coordinates"], gh_axes):
        c = arm_coords[name]
        gh_c.append({"name": name + "_r", "axis": axis, "range": c["range_deg"],
                     "default": ARM_POSTURE_DEG[name], "mobl": None})
    coords = clav_c + scap_c + gh_c

    # --- segments (frames parallel to the thorax at the neutral posture)
    out = {}
    clav, scap = segs["clavicle"], segs["scapula"]
    out["clavicle_r"] = dict(clav, name="clavicle_r", parent="thorax",
                             joint={"type": "universal", "position_in_parent_m": to_trunk(clav["joint"]["position_in_parent_m"]),
                                    "coordinates": [c["name"] for c in clav_c], "axes": [c["axis"] for c in clav_c]})
    out["scapula_r"] = dict(scap, name="scapula_r", parent="clavicle_r",
                            joint={"type": "spherical", "position_in_parent_m": scap["joint"]["position_in_parent_m"],
                                   "coordinates": [c["name"] for c in scap_c], "axes": [c["axis"] for c in scap_c]})
    out["humerus_r"] = dict(hum, name="humerus_r", parent="scapula_r",
                            joint={"type": "spherical", "position_in_parent_m": hum["joint"]["position_in_parent_m"],
                                   "coordinates": [c["name"] for c in gh_c], "axes": gh_axes})
    ulna = segs["ulna"]
    elbow_axis = ulna["joint"]["axes"][0]
    elbow_rot = axis_angle(unit(elbow_axis), ELBOW_FLEXION_DEG / DEG)
    out["ulna_r"] = dict(ulna, name="ulna_r", parent="humerus_r",
                         joint={"type": "fixed", "position_in_parent_m": ulna["joint"]["position_in_parent_m"],
                                "orientation_in_parent_quat": quat_of_matrix(elbow_rot)})
    out["radius_r"] = dict(segs["radius"], name="radius_r", parent="ulna_r",
                           joint={"type": "fixed", "position_in_parent_m": segs["radius"]["joint"]["position_in_parent_m"]})
    out["hand_r"] = dict(segs["hand"], name="hand_r", parent="radius_r",
                         joint={"type": "fixed", "position_in_parent_m": segs["hand"]["joint"]["position_in_parent_m"]})
    for s in out.values():
        s.pop("length_group", None)

    seg_name = {"thorax": "thorax", "clavicle": "clavicle_r", "scapula": "scapula_r", "humerus": "humerus_r"}

    # --- glenohumeral muscles: the arm model's, unchanged
    muscles = []
    for m in gh_muscles:
        muscles.append({
            "name": m["name"] + "_r", "base": m["name"], "region": "shoulder", "joint": "shoulder", "f0": m["f0_n"],
            "desc": f"{A.DESCRIPTIONS[m['name'].split('_')[0]]} (arm model {m['name']}: MyoArm, wraps as via points)",
            "path": [(seg_name[p["segment"]], to_trunk(p["position_m"]) if p["segment"] == "thorax" else p["position_m"])
                     for p in m["path"]],
            "wraps": [], "vias": [], "source": "arm"})

    # --- latissimus dorsi with anatomical origins
    for name, how in LAT_ORIGINS.items():
        m = lat[name]
        pts = [(seg_name[p["segment"]], to_trunk(p["position_m"]) if p["segment"] == "thorax" else p["position_m"])
               for p in m["path"]]
        note = "origin: MoBL's (T7-T12 spinous processes)"
        if how == "L3 spinous tip":
            pts[0] = lumbar_tip(3)
            note = "origin moved from MoBL's thorax point to the L3 spinous tip (lumbar spinous processes through the thoracolumbar fascia)"
        elif how == "iliac crest":
            pts[0] = iliac_crest
            note = "origin moved from MoBL's thorax point to the posterior iliac crest (the most lateral iliocostalis lumborum origin)"
        muscles.append({"name": name + "_r", "base": name, "region": "latissimus", "joint": "trunk", "f0": m["f0_n"],
                        "desc": f"{A.DESCRIPTIONS[name]} (arm model {name}; {note})", "path": pts, "wraps": [],
                        "vias": [], "source": "arm"})

    # --- muscles from Seth et al. 2019
    def c7():
        return add(tips[1], [0.0, C7_ABOVE_T1_M, 0.0])

    def tip(level):
        if level == "C7":
            return c7()
        return tips[int(level[1:])]

    def seth_path(name):
        return [(seg_name[b], to_trunk(p) if b == "thorax" else list(p)) for b, p in SETH[name][1]]

    f0, path = SETH["TrapeziusClavicle_S"][0], seth_path("TrapeziusClavicle_S")
    top, bottom = path[0][1], c7()
    for k in range(6):
        f = (k + 0.5) / 6
        o = add(top, scl(sub(bottom, top), f))
        muscles.append({"name": f"TRAP_clav{k + 1}_r", "base": "TrapeziusClavicle_S", "region": "upper_back",
                        "joint": "trunk", "f0": f0 / 6,
                        "desc": f"trapezius pars descendens, element {k + 1} of 6 (Seth et al. 2019 TrapeziusClavicle_S; origin "
                                f"{f:.3f} of the way down the ligamentum nuchae from Seth's origin to the C7 spinous tip)",
                        "path": [("thorax", o), path[1]], "wraps": [], "vias": [], "source": "seth"})
    k = 0
    for part, levels in TRAP_SCAPULAR_LEVELS.items():
        f0, path = SETH[part][0], seth_path(part)
        for lv in levels:
            k += 1
            muscles.append({"name": f"TRAP_scap{k}_r", "base": part, "region": "upper_back", "joint": "trunk",
                            "f0": f0 / len(levels),
                            "desc": f"trapezius, scapular part, element {k} of 6 (Seth et al. 2019 {part}; origin the {lv} "
                                    "spinous tip)",
                            "path": [("thorax", tip(lv)), path[1]], "wraps": [], "vias": [], "source": "seth"})
    others = [("Rhomboideus_S", "RHOM_min", "rhomboid minor"), ("Rhomboideus_I", "RHOM_maj", "rhomboid major"),
              ("LevatorScapulae", "LEV_SCAP", "levator scapulae"),
              ("SerratusAnterior_S", "SERR_ant_s", "serratus anterior, superior part"),
              ("SerratusAnterior_M", "SERR_ant_m", "serratus anterior, middle part"),
              ("SerratusAnterior_I", "SERR_ant_i", "serratus anterior, inferior part"),
              ("PectoralisMinor", "PMIN", "pectoralis minor")]
    for seth_name, ours, desc in others:
        f0, path = SETH[seth_name][0], seth_path(seth_name)
        if path[0][0] != "thorax":
            path.reverse()
        muscles.append({"name": ours + "_r", "base": seth_name, "region": "shoulder_girdle", "joint": "shoulder",
                        "f0": f0, "desc": f"{desc} (Seth et al. 2019 {seth_name})", "path": path, "wraps": [],
                        "vias": [], "source": "seth"})

    # How deep each straight line from Seth's model passes inside Seth's thorax
    # wrapping ellipsoid (trunk thorax frame), for the header.
    centre, erot, radii = SETH_THORAX_ELLIPSOID
    rot = euler_xyz_matrix(erot)
    centre = to_trunk(centre)
    for m in muscles:
        if m["source"] != "seth":
            continue
        world = [girdle_point_in_thorax(out, s, p) for s, p in m["path"]]
        m["ellipsoid_depth"] = max(ellipsoid_depth(world[i], world[i + 1], centre, rot, radii)
                                   for i in range(len(world) - 1))
    return {"segments": out, "coordinates": coords, "muscles": muscles, "c7": c7()}


def scapula_pad(soft_tissue_m):
    """The rig's pad on the right scapula (scapula frame): the centroid of the
    triangle of Seth's landmarks TS, AI and AA (the middle of the posterior
    surface, on the infraspinous fossa), moved `soft_tissue_m` out along the
    triangle's posterior normal (at the neutral posture the scapula frame is
    parallel to the thorax, whose x points forward)."""
    ts, ai, aa = (SETH_SCAPULA_LANDMARKS[k] for k in ("ts", "ai", "aa"))
    centroid = scl(add(add(ts, ai), aa), 1.0 / 3.0)
    normal = unit(cross(sub(ai, ts), sub(aa, ts)))
    if normal[0] > 0.0:
        normal = scl(normal, -1.0)
    return add(centroid, scl(normal, soft_tissue_m))


def girdle_point_in_thorax(segs, seg, p):
    """A girdle point in the trunk thorax frame at the neutral posture (every
    girdle frame parallel to the thorax)."""
    off = [0.0, 0.0, 0.0]
    s = seg
    while s != "thorax":
        off = add(off, segs[s]["joint"]["position_in_parent_m"])
        s = segs[s]["parent"]
    return add(off, p)
