#!/usr/bin/env python3
"""Write studies/geri_6dof.toml from Schmidt's coefficient set (studies/geri/geri.json)
and the mode shapes already in studies/geri_schmidt.toml (standard library only).

usage: python3 tools/geri-6dof.py > studies/geri_6dof.toml
       python3 tools/geri-6dof.py --geometry > studies/geri_6dof_geometry.toml

With --geometry: the same aircraft with its derivative tables derived from the
planform and flap layout of studies/geri.toml (`derivatives = "geometry"`), the
lateral rows the lattice gives included; Schmidt's values stay only where the
planar lattice has nothing to say (side forces, sideslip, Cn_r, CD of the body
axes). The thrust input is left out (every control is then a flap pair).
"""
import json, math, os, re, sys

GEOMETRY = "--geometry" in sys.argv[1:]

root = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
d = json.load(open(os.path.join(root, "studies/geri/geri.json")))
m, a, c = d["massProp"], d["aeroProp"], d["coeffdata"]
schmidt = open(os.path.join(root, "studies/geri_schmidt.toml")).read()
# the shape lines of each [[modes]] block of the longitudinal file, in order
blocks = schmidt.split("[[modes]]")[1:]
shapes = [[l for l in b.splitlines() if l.startswith("shape.")] for b in blocks]
assert len(shapes) == 6 and all(len(s) == 4 for s in shapes)
# the FEM's roll rotation rx (rad, about its x axis, which points aft) at the
# centerline node 3000 (the elastic axis at y = 0), FEM modes 7-12 [SM]: a body
# roll (x forward) of -rx
fem = json.load(open(os.path.join(root, "studies/geri/geri_modes.json")))
roll = [-{p["id"]: p for p in fem["modes"][str(k)]}[3000]["rx"] for k in range(7, 13)]
fem_cg = {p["id"]: p for p in fem["points"]}[18888]


def g(x):
    return repr(float(x))


def arr(xs):
    return "[" + ", ".join(g(x) for x in xs) + "]"


def geometry_file():
    """The geometry-derived variant (--geometry)."""
    geri = open(os.path.join(root, "studies/geri.toml")).read()
    # [geometry] of the longitudinal file, its comments and flaps, up to its controls
    start = geri.index("# Planform [OL]")
    end = geri.index("# Controls (symmetric pairs")
    geometry = geri[start:end].rstrip() + "\n"
    # twice the longitudinal file's strips: a flap edge's derivative jumps where
    # it crosses a strip boundary (the coverage is linear in each strip), by
    # an amount that halves with the strip width; the roll placement study
    # moves the edges continuously (studies/geri_roll_placement.toml)
    assert "panels = { spanwise = 24, chordwise = 8 }" in geometry
    geometry = geometry.replace("panels = { spanwise = 24, chordwise = 8 }",
                                "panels = { spanwise = 48, chordwise = 8 }   # 24 in studies/geri.toml: finer for moving edges")
    flaps = re.findall(r'\[\[geometry\.flaps\]\]\ncontrol = "(delta_\d)"[^\n]*\n(y_in = [^\n]*\ny_out = [^\n]*\nchord = [^\n]*)\n', geometry)
    assert [f[0] for f in flaps] == ["delta_1", "delta_2", "delta_3", "delta_4"], flaps
    pairs = ["L1-R1 body flap", "L2-R2 wing flap", "L3-R3 wing flap", "L4-R4 wing flap (outboard)"]
    o = []
    p = o.append
    p(f"""# Geri six-DOF, GEOMETRY-DERIVED: the aircraft of studies/geri_6dof.toml with its
# derivative tables derived by the aero layer from the planform and flap layout of
# studies/geri.toml (derivatives = "geometry"), lateral rows included (docs/six-dof.md,
# "Lateral derivatives from the geometry"). Written by tools/geri-6dof.py --geometry;
# do not edit by hand.
# Sources: [SD] = studies/geri/geri.json (Schmidt's coefficient set); [SM] = the FEM
# mode shapes (studies/geri_schmidt.toml); [OL], [CV] as in studies/geri.toml.
# From [SD] only what a planar lattice cannot give: the side forces, the sideslip
# derivatives, Cn_r (profile drag and fin), the body-axis CD_alpha and CD_q. Schmidt's
# thrust input is left out. Each flap pair appears twice under [geometry]: once for its
# symmetric control delta_k, once for its antisymmetric control delta_ak.
name = "Geri six-DOF (geometry)"
description = "Geri (mAEWing1, FEM v5.2): six-DOF, derivatives from the planform and flap layout, 23 m/s, body axes at 2 deg"
units = "us"
elastic_rates = "per_V"   # [SD] elastic rates per (rate / V)

[reference]
area = {g(a['S'])}    # ft^2 [SD aeroProp.S]
chord = {g(a['cbar'])}   # ft [SD aeroProp.cbar]
span = {g(a['b'])}   # ft [SD aeroProp.b]

[mass]
mass = {g(m['m'])}   # slug [SD massProp.m]
iyy = {g(m['Iyy'])}   # slug ft^2 [SD massProp.Iyy]
ixx = {g(m['Ixx'])}   # slug ft^2 [SD massProp.Ixx]
izz = {g(m['Izz'])}   # slug ft^2 [SD massProp.Izz]
ixz = 0.0   # none in [SD]
x_cg = {g((fem_cg["x_in"] + 15.55) / 12)}   # ft aft of the nose: FEM node 18888 [SM], as studies/geri_6dof.toml

[flight]
speed = {g(a['V'])}   # ft/s (23 m/s) [SD aeroProp.V]
density = {g(a['rho'])}   # slug/ft^3 [SD aeroProp.rho]
gravity = 32.17   # ft/s^2, as Schmidt's code [SD]

[six_dof]
axes = "body"
alpha0_deg = {g(math.degrees(a['alpha']))}   # [SD aeroProp.alpha] (0.0349 rad)
theta0_deg = 0.0
altitude = true
heading = false

[lateral]   # [SD coeffdata]; Cl_p, Cl_r, Cn_p from the geometry
CY_beta = {g(c['CY_beta'])}
CY_p = {g(c['CY_p'])}
CY_r = {g(c['CY_r'])}
Cl_beta = {g(c['Cl_beta'])}
Cn_beta = {g(c['Cn_beta'])}
Cn_r = {g(c['Cn_r'])}

[rigid]   # CL_alpha, CL_q, CM_alpha, CM_q from the geometry; body-axis CD = -CX [SD]
CD_0 = 0.0   # none in [SD]
CD_alpha = {g(-c['CX_alpha'])}
CD_q = {g(-c['CX_q'])}

""")
    p(geometry)
    for k, (_, edges) in enumerate(flaps):
        p(f"""
[[geometry.flaps]]
control = "delta_a{k + 1}"   # {pairs[k]}, the same surface moved antisymmetrically
{edges}""")
    p("")
    for k in range(4):
        p(f"""[[controls]]
name = "delta_{k + 1}"
description = "{pairs[k]}, symmetric"
""")
    for k in range(4):
        p(f"""[[controls]]   # [SD CY_Li]; Cl, Cn from the geometry
name = "delta_a{k + 1}"
description = "{pairs[k]}, antisymmetric (right trailing edge down)"
symmetry = "antisymmetric"
lateral = {{ CY = {g(c['CY_Li'][k])} }}
""")
    for i in range(6):
        om = m["omega"][i]
        p(f"""[[modes]]
name = "FEM mode {i + 7}"
frequency_hz = {g(om / (2 * math.pi))}   # omega = {om:.4f} rad/s [SD]
damping = {g(m['zeta'][i])}   # [SD]
generalized_mass = {g(1 / 12)}   # FEM inch normalization [SD]
# [SD] CY_eta_i, CY_etadt_i, CQ_beta; roll_slope = -rx of FEM node 3000 [SM]
lateral = {{ CY_eta = {g(c['CY_eta_i'][i])}, CY_etadot = {g(c['CY_etadt_i'][i])}, CQ_beta = {g(c['CQ_beta'][i])}, roll_slope = {g(roll[i])} }}
# [SM] mode shape (full span; pitch slope at the centerline from its twist)
""" + "\n".join(shapes[i]) + "\n")
    print("\n".join(o))


if GEOMETRY:
    geometry_file()
    sys.exit(0)

out = []
w = out.append
w("""# Geri six-DOF: SCHMIDT'S COMPLETE COEFFICIENT SET (studies/geri/geri.json, [SD]) as a
# 21-state body-axis model (u, w, theta, q, h, beta, phi, p, r, eta_1..6, etadot_1..6),
# following the conventions of Schmidt's model code for that set (docs/six-dof.md).
# Written by tools/geri-6dof.py; do not edit by hand.
# Sources of the values:
#   [SD] = studies/geri/geri.json (Schmidt's model code: GerimassProp.mat,
#          GeriaeroPropNOM.mat, GericoeffsNOM.mat, repository padmassun/mAEWing1);
#   [SM] = the mode shapes of studies/geri_schmidt.toml (Geri_Database.mat, FEM
#          elastic-axis points and mode shapes 7-12; lengths in ft, FEM z up).
# Body axes at alpha0 = 2 deg: the file's CL, CD are the body-axis -C_Z, -C_X of [SD]
# (CL_alpha = -CZ_alpha, CD_alpha = -CX_alpha, ...); CL_eta = -CZ_eta_i, CL_etadot =
# -CZ_etadt_i. Lateral derivatives by qbar S b, rates per p b/2V, r b/2V [SD].
name = "Geri six-DOF (Schmidt tables)"
description = "Geri (mAEWing1, FEM v5.2): Schmidt's six-DOF coefficient set, 23 m/s, body axes at 2 deg"
units = "us"
elastic_rates = "per_V"   # [SD] elastic rates per (rate / V)
""")
w(f"""[reference]
area = {g(a['S'])}    # ft^2 [SD aeroProp.S]
chord = {g(a['cbar'])}   # ft [SD aeroProp.cbar]
span = {g(a['b'])}   # ft [SD aeroProp.b]

[mass]
mass = {g(m['m'])}   # slug [SD massProp.m]
iyy = {g(m['Iyy'])}   # slug ft^2 [SD massProp.Iyy]
ixx = {g(m['Ixx'])}   # slug ft^2 [SD massProp.Ixx]
izz = {g(m['Izz'])}   # slug ft^2 [SD massProp.Izz]
ixz = 0.0   # none in [SD]
x_cg = {g((fem_cg["x_in"] + 15.55) / 12)}   # ft aft of the nose (the shapes' frame): FEM node 18888 at x = 8.2 in, the nose 15.55 in ahead of the FEM origin [SM geri_modes.json; id 18888 taken as the cg, as studies/geri_schmidt.toml]

[flight]
speed = {g(a['V'])}   # ft/s (23 m/s) [SD aeroProp.V]
density = {g(a['rho'])}   # slug/ft^3 [SD aeroProp.rho]
gravity = 32.17   # ft/s^2, as Schmidt's code [SD]

[six_dof]
axes = "body"
alpha0_deg = {g(math.degrees(a['alpha']))}   # [SD aeroProp.alpha] (0.0349 rad)
theta0_deg = 0.0   # reference attitude 0: flight-path angle -alpha0 [SD]
altitude = true   # the h state (a zero eigenvalue), as Schmidt's model
heading = false

[lateral]   # [SD coeffdata]
CY_beta = {g(c['CY_beta'])}
CY_p = {g(c['CY_p'])}
CY_r = {g(c['CY_r'])}
Cl_beta = {g(c['Cl_beta'])}
Cl_p = {g(c['Cl_p'])}
Cl_r = {g(c['Cl_r'])}
Cn_beta = {g(c['Cn_beta'])}
Cn_p = {g(c['Cn_p'])}
Cn_r = {g(c['Cn_r'])}

[rigid]   # [SD coeffdata], body axes: CL = -CZ, CD = -CX
CL_alpha = {g(-c['CZ_alpha'])}
CL_q = {g(-c['CZ_q'])}
CM_alpha = {g(c['Cm_alpha'])}
CM_q = {g(c['Cm_q'])}
CD_0 = 0.0   # none in [SD]
CD_alpha = {g(-c['CX_alpha'])}
CD_q = {g(-c['CX_q'])}

[gust]   # [SD CZ_gust, CX_gust, Cm_gust, CY_gust, Cl_gust, Cn_gust] per ft/s, times V: per rad of gust angle
CL = {g(-c['CZ_gust'] * a['V'])}
CD = {g(-c['CX_gust'] * a['V'])}   # -(CX_alpha + C_Ltrim): the rotation of the trim lift
CM = {g(c['Cm_gust'] * a['V'])}
lateral = {{ CY = {g(c['CY_gust'] * a['V'])}, Cl = {g(c['Cl_gust'] * a['V'])}, Cn = {g(c['Cn_gust'] * a['V'])} }}
""")
pairs = ["L1-R1 body flap", "L2-R2 wing flap", "L3-R3 wing flap", "L4-R4 wing flap (outboard)"]
for k in range(4):
    w(f"""[[controls]]   # [SD CZ_Li, CX_Li, Cm_Li]
name = "delta_{k + 1}"
description = "{pairs[k]}, symmetric"
CL = {g(-c['CZ_Li'][k])}
CD = {g(-c['CX_Li'][k])}
CM = {g(c['Cm_Li'][k])}
""")
w(f"""[[controls]]   # [SD CZ_Li, CX_Li, Cm_Li], fifth input
name = "thrust"
description = "thrust input of Schmidt's model (per unit of its input)"
CL = {g(-c['CZ_Li'][4])}
CD = {g(-c['CX_Li'][4])}
CM = {g(c['Cm_Li'][4])}
""")
for k in range(4):
    w(f"""[[controls]]   # [SD CY_Li, Cl_Li, Cn_Li]
name = "delta_a{k + 1}"
description = "{pairs[k]}, antisymmetric (Schmidt's sign: positive rolls right wing down, right trailing edge up)"
symmetry = "antisymmetric"
CL = 0.0
CM = 0.0
lateral = {{ CY = {g(c['CY_Li'][k])}, Cl = {g(c['Cl_Li'][k])}, Cn = {g(c['Cn_Li'][k])} }}
""")
for i in range(6):
    om = m["omega"][i]
    cqd = list(c["CQ_Li_long"][i]) + list(c["CQ_Li_lat"][i])
    w(f"""[[modes]]
name = "FEM mode {i + 7}"
frequency_hz = {g(om / (2 * math.pi))}   # omega = {om:.4f} rad/s [SD]
damping = {g(m['zeta'][i])}   # [SD]
generalized_mass = {g(1 / 12)}   # FEM inch normalization [SD]
# [SD] CZ_eta_i, CZ_etadt_i, Cm_eta_i, Cm_etadt_i, CQ_alpha, CQ_q, CQ_eta_i, CQ_etadot_i,
# CQ_Li_long (symmetric pairs, thrust) and CQ_Li_lat (antisymmetric pairs, by qbar S b)
CL_eta = {g(-c['CZ_eta_i'][i])}
CL_etadot = {g(-c['CZ_etadt_i'][i])}
CM_eta = {g(c['Cm_eta_i'][i])}
CM_etadot = {g(c['Cm_etadt_i'][i])}
CQ_alpha = {g(c['CQ_alpha'][i])}
CQ_q = {g(c['CQ_q'][i])}
CQ_eta = {arr(c['CQ_eta_i'][i])}
CQ_etadot = {arr(c['CQ_etadot_i'][i])}
CQ_delta = {arr(cqd)}
CQ_gust = {g(c['CQ_Li_gust'][i] * a['V'])}   # [SD CQ_Li_gust] times V
# [SD] CY_eta_i, CY_etadt_i, Cl_eta_i, Cl_etadt_i, Cn_eta_i, Cn_etadt_i, CQ_beta, CQ_p, CQ_r;
# roll_slope = -rx of FEM node 3000 (the centerline) [SM geri_modes.json]
lateral = {{ CY_eta = {g(c['CY_eta_i'][i])}, CY_etadot = {g(c['CY_etadt_i'][i])}, Cl_eta = {g(c['Cl_eta_i'][i])}, Cl_etadot = {g(c['Cl_etadt_i'][i])}, Cn_eta = {g(c['Cn_eta_i'][i])}, Cn_etadot = {g(c['Cn_etadt_i'][i])}, CQ_beta = {g(c['CQ_beta'][i])}, CQ_p = {g(c['CQ_p'][i])}, CQ_r = {g(c['CQ_r'][i])}, roll_slope = {g(roll[i])} }}
# [SM] mode shape (full span; pitch slope at the centerline from its twist)
""")
    out[-1] += "\n".join(shapes[i]) + "\n"
print("\n".join(out))
