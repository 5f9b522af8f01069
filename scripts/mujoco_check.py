#!/usr/bin/env python3
"""MuJoCo as a third, independent engine on quadcog's vehicles (docs/interop.md).

Run by .ci/run after the Rust tests, with the quadcog binary they built:

    .venv/bin/python scripts/mujoco_check.py [--quadcog target/release/quadcog]

1. Physical vehicles (every part and the composite satisfy A + B >= C): the
   files `quadcog export` writes load in MuJoCo unchanged, and MuJoCo's
   compiled mass, CoG and inertia about O agree with `quadcog inspect --json`
   to MASS_PROPERTIES_RELATIVE of each quantity's largest entry; the sites
   (MJCF) and rotor links (URDF) sit at the J_i.
2. Non-physical vehicles are refused by MuJoCo's compiler as they are written
   (checked: the flag in the file is true); they load as docs/interop.md
   says (a placeholder, then the exact inertia written into the compiled
   model), which engines/mujoco/adapter.py does and scripts/engines-check
   flies under the verdict.
3. MJCF import: every file in fixtures/mjcf/ (written as published models
   are: classes, childclass, geom-derived inertia, every way of turning a
   frame) and every exported physical vehicle compiles in MuJoCo, and
   `quadcog import` then `quadcog inspect --json` give MuJoCo's compiled
   mass, CoG and inertia about O (in the free body's frame) and its rotor
   sites to MASS_PROPERTIES_RELATIVE of each quantity's largest entry.
Flights are the verdict's now: MuJoCo flies in closed loop as an outside
engine (engines/mujoco, scripts/engines-check, docs/engines.md), the
non-physical vehicles with the mend of item 2.

Exit status 0 when every check holds, 1 otherwise; one line per check.
"""

import argparse
import json
import pathlib
import re
import subprocess
import sys
import tempfile
import xml.etree.ElementTree as ET

import mujoco
import numpy as np

# The bound on mass properties, relative to each quantity's largest
# entry: the composite is a sum of a dozen parallel-axis terms in either
# program, a few ulps each (measured about 1e-16).
MASS_PROPERTIES_RELATIVE = 1e-12
# Absolute floor of that bound for a quantity whose entries are all zero
# (a CoG at O), m or kg m^2: rounding of sums of order-one numbers.
ZERO_FLOOR = 1e-15
# Sites and rotor links at J_i: one transform of a literal, m.
SITE_TOLERANCE = 1e-15

ROOT = pathlib.Path(__file__).resolve().parent.parent

# Physical vehicles: (label, argument to quadcog, payload-free vehicle text
# edit or None). The edits build payload variants and turned parts that no
# shipped file has.
PAPER = (ROOT / "fixtures/vehicles/paper.toml").read_text()
PHYSICAL_CENTRE = re.sub(r"\ninertia = \[0\.00248.*?\"\"\"\n", "\n", PAPER, flags=re.S)
assert PHYSICAL_CENTRE != PAPER, "the paper file's centre inertia lines moved"
TURNED = PHYSICAL_CENTRE.replace(
    'name = "frame-y"\nmass = 0.02376\nposition = [0.0, 0.0, 0.0]',
    'name = "frame-y"\nmass = 0.02376\nposition = [0.0, 0.0, 0.0]\norientation = [0.1, 0.2, 0.3]',
) + """
[[part]]
name = "battery"
mass = 0.15
position = [0.01, -0.02, -0.03]
inertia_tensor = { ixx = 2e-4, iyy = 3e-4, izz = 4e-4, ixy = 1e-5, ixz = -2e-5, iyz = 3e-5 }
orientation = [0.5, -0.4, 0.3]
"""
assert "orientation = [0.1" in TURNED

def _geom_body_inertia_slip(model):
    b = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "x4")
    model.body_inertia[b][2] *= 1 + 1e-10


def _gimbal_mass_slip(model):
    b = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "gimbal")
    model.body_mass[b] *= 1 + 1e-10


IMPORT_MUTANTS = [
    ("body x4's Izz x (1 + 1e-10)", _geom_body_inertia_slip),
    ("body gimbal's mass x (1 + 1e-10)", _gimbal_mass_slip),
]

def quadcog(binary, *args):
    out = subprocess.run([binary, *args], capture_output=True, text=True)
    if out.returncode != 0:
        sys.exit(f"quadcog {' '.join(args)} failed: {out.stderr.strip()}")
    return out.stdout


def scenario_file(tmp, name, vehicle_text, payload):
    """A scenario file flying `vehicle_text` with `payload` (or none)."""
    vehicle = tmp / f"{name}-vehicle.toml"
    vehicle.write_text(vehicle_text)
    text = f'name = "{name}"\nvehicle = "{vehicle.name}"\nduration = 2.0\n[reference]\n'
    if payload:
        mass, position = payload
        text += f"\n[payload]\nmass = {mass}\nposition = {position}\n"
    path = tmp / f"{name}.toml"
    path.write_text(text)
    return str(path)


def composite(model, data):
    """Mass, CoG and inertia about the world origin (O at rest) of every body."""
    mass, first = 0.0, np.zeros(3)
    I = np.zeros((3, 3))
    for b in range(1, model.nbody):
        m = model.body_mass[b]
        p = data.xipos[b]
        R = data.ximat[b].reshape(3, 3)
        I_c = R @ np.diag(model.body_inertia[b]) @ R.T
        mass += m
        first += m * p
        I += I_c + m * (np.dot(p, p) * np.eye(3) - np.outer(p, p))
    return mass, first / mass, I


def close(a, b, scale_of):
    a, b = np.asarray(a, float), np.asarray(b, float)
    scale = max(np.max(np.abs(scale_of)), 0.0)
    bound = MASS_PROPERTIES_RELATIVE * scale if scale > 0 else ZERO_FLOOR
    return float(np.max(np.abs(a - b))), bound


def check_mass_properties(label, model, inspected, results):
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    mass, cog, I_O = composite(model, data)
    ok = True
    for what, ours, theirs in [
        ("mass", inspected["mass"], mass),
        ("CoG", inspected["p_OG_B"], cog),
        ("I_O", inspected["I_O_B"], I_O),
    ]:
        d, bound = close(theirs, ours, ours)
        ok &= d <= bound
        results.append((label, what, d, bound, d <= bound))
    return data, ok


def physical(binary, tmp, label, arg, results):
    inspected = json.loads(quadcog(binary, "inspect", arg, "--json"))
    assert inspected["physical"], f"{label}: expected a physical vehicle"
    rotors = [np.array(r["p_OJ_B"]) for r in inspected["rotors"]]
    mjcf, urdf = tmp / f"{label}.xml", tmp / f"{label}.urdf"
    quadcog(binary, "export", arg, "--format", "mjcf", "--out", str(mjcf))
    quadcog(binary, "export", arg, "--format", "urdf", "--out", str(urdf))
    # MJCF, as written.
    model = mujoco.MjModel.from_xml_path(str(mjcf))
    data, _ = check_mass_properties(f"{label} (MJCF)", model, inspected, results)
    for i, J in enumerate(rotors, start=1):
        site = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, f"rotor_{i}")
        d = float(np.max(np.abs(data.site_xpos[site] - J)))
        results.append((f"{label} (MJCF)", f"site rotor_{i}", d, SITE_TOLERANCE, d <= SITE_TOLERANCE))
    # URDF: MuJoCo welds a URDF's root to the world; a free joint makes it fly.
    spec = mujoco.MjSpec.from_file(str(urdf))
    spec.compiler.fusestatic = False
    spec.worldbody.first_body().add_freejoint()
    model = spec.compile()
    data, _ = check_mass_properties(f"{label} (URDF)", model, inspected, results)
    for i, J in enumerate(rotors, start=1):
        body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, f"rotor_{i}")
        d = float(np.max(np.abs(data.xpos[body] - J)))
        results.append((f"{label} (URDF)", f"link rotor_{i}", d, SITE_TOLERANCE, d <= SITE_TOLERANCE))


def free_body(model):
    """The body with the free joint."""
    for b in range(1, model.nbody):
        for j in range(model.body_jntadr[b], model.body_jntadr[b] + model.body_jntnum[b]):
            if model.jnt_type[j] == mujoco.mjtJoint.mjJNT_FREE:
                return b
    raise ValueError("no free body")


def subtree_in_body_frame(model, data, root):
    """Mass, CoG and inertia about the body's origin, in its frame, of the
    body `root` and everything below it."""
    p0, R0 = data.xpos[root], data.xmat[root].reshape(3, 3)
    mass, first, I = 0.0, np.zeros(3), np.zeros((3, 3))
    for b in range(1, model.nbody):
        up = b
        while up not in (0, root):
            up = model.body_parentid[up]
        if up != root:
            continue
        m = model.body_mass[b]
        p = R0.T @ (data.xipos[b] - p0)
        R = R0.T @ data.ximat[b].reshape(3, 3)
        mass += m
        first += m * p
        I += R @ np.diag(model.body_inertia[b]) @ R.T + m * (np.dot(p, p) * np.eye(3) - np.outer(p, p))
    return mass, first / mass, I


def imported(binary, tmp, label, path, results, spoil=None):
    """MuJoCo's compiled numbers of the MJCF file `path` against quadcog's
    import of it; with `spoil` (a name and a function that changes the
    compiled model), the comparison must fail instead."""
    model = mujoco.MjModel.from_xml_path(str(path))
    if spoil:
        spoil[1](model)
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    root = free_body(model)
    mass, cog, I_O = subtree_in_body_frame(model, data, root)
    vehicle = tmp / f"{label}-imported.toml"
    # --despite-check: the yaw-gear error file fails its conventions on purpose.
    quadcog(binary, "import", str(path), "--out", str(vehicle), "--despite-check")
    inspected = json.loads(quadcog(binary, "inspect", str(vehicle), "--json"))
    worst = []
    for what, ours, theirs in [
        ("mass", inspected["mass"], mass),
        ("CoG", inspected["p_OG_B"], cog),
        ("I_O", inspected["I_O_B"], I_O),
    ]:
        d, bound = close(theirs, ours, ours)
        worst.append((d / bound, d, bound))
        if not spoil:
            results.append((f"{label} (import)", what, d, bound, d <= bound))
    if spoil:
        ratio, d, bound = max(worst)
        results.append((f"{label} (import) mutant", f"{spoil[0]} caught", d, bound, ratio > 1))
        return
    # The rotor sites in the order of their first actuator.
    sites = []
    for a in range(model.nu):
        if model.actuator_trntype[a] == mujoco.mjtTrn.mjTRN_SITE and model.actuator_trnid[a][0] not in sites:
            sites.append(model.actuator_trnid[a][0])
    p0, R0 = data.xpos[root], data.xmat[root].reshape(3, 3)
    theirs = [R0.T @ (data.site_xpos[s] - p0) for s in sites]
    ours = [r["p_OJ_B"] for r in inspected["rotors"]]
    d, bound = close(theirs, ours, ours)
    results.append((f"{label} (import)", "rotor sites", d, bound, d <= bound))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quadcog", default=str(ROOT / "target/release/quadcog"))
    args = parser.parse_args()
    results = []
    with tempfile.TemporaryDirectory() as tmp:
        tmp = pathlib.Path(tmp)
        cases = [
            ("crazyflie2-plus", str(ROOT / "fixtures/vehicles/crazyflie2-plus.toml")),
            ("crazyflie-plus-payload", "crazyflie-plus-payload"),
            ("paper-physical-centre", scenario_file(tmp, "pc", PHYSICAL_CENTRE, None)),
            ("paper-physical-centre-0.2kg", scenario_file(tmp, "pc2", PHYSICAL_CENTRE, (0.2, [0.02, 0.03, -0.15]))),
            ("paper-turned-battery-0.3kg", scenario_file(tmp, "tb", TURNED, (0.3, [-0.05, 0.04, -0.1]))),
        ]
        for label, arg in cases:
            physical(args.quadcog, tmp, label, arg, results)
        for path in sorted((ROOT / "fixtures/mjcf").glob("*.xml")):
            imported(args.quadcog, tmp, path.stem, path, results)
        for label, _ in cases:
            imported(args.quadcog, tmp, f"{label} exported", tmp / f"{label}.xml", results)
        # The comparison can fail: MuJoCo's compiled model a hair off.
        x4 = ROOT / "fixtures/mjcf/x4-published.xml"
        for spoil in IMPORT_MUTANTS:
            imported(args.quadcog, tmp, "x4-published", x4, results, spoil)
        # The paper's own vehicle is refused as written (its centre).
        paper_xml = tmp / "paper.xml"
        quadcog(args.quadcog, "export", str(ROOT / "fixtures/vehicles/paper.toml"), "--format", "mjcf", "--out", str(paper_xml))
        try:
            mujoco.MjModel.from_xml_path(str(paper_xml))
            results.append(("paper (MJCF)", "refused as written", 0.0, 0.0, False))
        except ValueError as e:
            results.append(("paper (MJCF)", "refused as written", 0.0, 0.0, "A + B >= C" in str(e)))
    failed = [r for r in results if not r[4]]
    for label, what, d, bound, ok in results:
        op = ">" if what.endswith("caught") else "<="
        print(f"{'ok  ' if ok else 'FAIL'} {label:34} {what:34} {d:.3e} {op} {bound:.1e}")
    print(f"{len(results) - len(failed)} of {len(results)} MuJoCo checks hold")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
