"""MuJoCo as an outside engine of quadcog (docs/engines.md).

Flies the MJCF that `quadcog export` writes: the vehicle's bodies under a
free joint, a thrust and a reaction actuator per rotor at its site (filter
actuators with the motor lag), RK4 at the step quadcog asks for. Rotor
drag, body drag and wind are forces at J_i and the centre of pressure,
added in a passive callback at every RK4 stage. A non-physical vehicle (the
paper's centre) is compiled with a placeholder and its exact inertia
written into the compiled model (docs/interop.md).

Faults on purpose: `reaction-sign` flips every reaction actuator's gear,
`thrust-at-o` moves the rotor sites (where the thrusts act) to O,
`placeholder-inertia` keeps the compiler's placeholder in place of a
non-physical part's exact inertia, `no-carry` takes a payload change's
state but keeps the old mass properties.
"""

import xml.etree.ElementTree as ET

import mujoco
import numpy as np

import quadcog_engine as qe


def exact_inertia(element):
    if "fullinertia" in element.attrib:
        xx, yy, zz, xy, xz, yz = map(float, element.attrib["fullinertia"].split())
        return np.array([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]])
    return np.diag(list(map(float, element.attrib["diaginertia"].split())))


def breaks_triangle(moments):
    a, b, c = sorted(moments)
    return c > a + b + 8 * np.finfo(float).eps * (a + b + c)


def load(path, mend=True):
    """The model of the exported file, mended where MuJoCo refuses an
    inertia (without `mend`, the placeholder is kept: a fault)."""
    try:
        return mujoco.MjModel.from_xml_path(path)
    except ValueError as refused:
        if "A + B >= C" not in str(refused) and "triangle" not in str(refused):
            raise
    spec = mujoco.MjSpec.from_file(path)
    spec.compiler.balanceinertia = True
    model = spec.compile()
    if not mend:
        return model
    for body in ET.parse(path).getroot().iter("body"):
        inertial = body.find("inertial")
        if inertial is None:
            continue
        I = exact_inertia(inertial)
        if not breaks_triangle(np.linalg.eigvalsh(I)):
            continue
        b = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, body.attrib["name"])
        model.body_inertia[b], model.body_iquat[b] = principal(I)
    return model


def principal(I):
    """The principal moments of the inertia I and the quaternion of its
    principal axes in the body (a right-handed frame; none for a diagonal
    I, whose axes are the body's)."""
    if np.count_nonzero(I - np.diag(np.diag(I))) == 0:
        return np.diag(I).copy(), np.array([1.0, 0.0, 0.0, 0.0])
    moments, axes = np.linalg.eigh(I)
    if np.linalg.det(axes) < 0:
        axes[:, 2] = -axes[:, 2]
    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, axes.flatten())
    return moments, quat


class MuJoCo(qe.Engine):
    name = "mujoco"
    version = mujoco.__version__
    order = 4.0
    features = ["motor_lag", "rotor_drag", "body_drag", "wind", "non_physical_inertia", "payload_events"]

    def __init__(self, hello):
        super().__init__(hello)
        v = self.vehicle
        # The callback is MuJoCo's global: an earlier run's (of this
        # process, protocol 2) would be called with this run's model.
        mujoco.set_mjcb_passive(None)
        self.model = m = load(hello["files"]["mjcf"], mend=self.fault != "placeholder-inertia")
        m.opt.timestep = self.dt
        m.opt.integrator = mujoco.mjtIntegrator.mjINT_RK4
        self.data = mujoco.MjData(m)
        act = v["actuator"]
        self.a, self.b = act["a"], act["b"]
        ids = lambda kind, names: [mujoco.mj_name2id(m, kind, n) for n in names]
        self.thrust = np.array(ids(mujoco.mjtObj.mjOBJ_ACTUATOR, [f"thrust_{i}" for i in range(1, 5)]))
        self.reaction = ids(mujoco.mjtObj.mjOBJ_ACTUATOR, [f"reaction_{i}" for i in range(1, 5)])
        self.sites = ids(mujoco.mjtObj.mjOBJ_SITE, [f"rotor_{i}" for i in range(1, 5)])
        self.body = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "vehicle")
        self.lagged = v["motor_time_constant"] is not None
        if self.fault == "reaction-sign":
            for r in self.reaction:
                m.actuator_gear[r][5] *= -1
        elif self.fault == "thrust-at-o":
            for s in self.sites:
                m.site_pos[s] = 0
        elif self.fault and self.fault not in ("placeholder-inertia", "no-carry"):
            raise SystemExit(f"mujoco: unknown fault {self.fault!r}")
        aero = v["aero"]
        self.wind = (0.0, 0.0, 0.0)
        self.k_r = aero["rotor_drag"] if aero else 0.0
        self.half_rho_cda = tuple(0.5 * aero["air_density"] * a for a in aero["drag_area"]) if aero else (0.0,) * 3
        self.p_OCp_B = tuple(aero["p_OCp_B"]) if aero else (0.0,) * 3
        self.p_OJ_B = [tuple(r["p_OJ_B"]) for r in v["rotors"]]
        self.force_G, self.torque_G = np.zeros(3), np.zeros(3)
        self.act_of_thrust = np.array([m.actuator_actadr[t] for t in self.thrust])
        mujoco.set_mjcb_passive(self.passive if aero else None)
        self.fresh = True

    def thrusts(self):
        d = self.data
        u = d.act[self.act_of_thrust] if self.lagged else d.ctrl[self.thrust]
        return self.a * u + self.b

    def passive(self, m, d):
        """The air's loads at this RK4 stage (docs/model.md section 8), as
        one wrench about O (`qe.air_loads_B`, plain floats: numpy on
        3-vectors made a case with air loads cost 4.5 times), applied in
        {G}."""
        r00, r01, r02, r10, r11, r12, r20, r21, r22 = d.xmat[self.body].tolist()
        vx, vy, vz, p, q, r = d.qvel[0:6].tolist()
        wx, wy, wz = self.wind
        # O's airspeed in {B}: R^T of (v_GO_G - wind); MuJoCo's w is in {B}.
        ux, uy, uz = vx - wx, vy - wy, vz - wz
        ax, ay, az = r00 * ux + r10 * uy + r20 * uz, r01 * ux + r11 * uy + r21 * uz, r02 * ux + r12 * uy + r22 * uz
        fx, fy, fz, tx, ty, tz = qe.air_loads_B((ax, ay, az), (p, q, r), self.k_r, lambda: self.thrusts().tolist(),
                                                self.p_OJ_B, self.half_rho_cda, self.p_OCp_B)
        self.force_G[:] = (r00 * fx + r01 * fy + r02 * fz, r10 * fx + r11 * fy + r12 * fz, r20 * fx + r21 * fy + r22 * fz)
        self.torque_G[:] = (r00 * tx + r01 * ty + r02 * tz, r10 * tx + r11 * ty + r12 * tz, r20 * tx + r21 * ty + r22 * tz)
        mujoco.mj_applyFT(m, d, self.force_G, self.torque_G, d.xpos[self.body], self.body, d.qfrc_passive)

    def reset(self, p, q, v, w):
        d = self.data
        mujoco.mj_resetData(self.model, d)
        self.fresh = True
        return self.set_state(p, q, v, w)

    def set_state(self, p, q, v, w):
        """Puts the free joint at the state of O (v in {B}, as quadcog
        sends it; MuJoCo's in {G}) and answers with it."""
        d = self.data
        d.qpos[0:3], d.qpos[3:7] = p, q
        R = np.zeros(9)
        mujoco.mju_quat2Mat(R, np.array(q))
        d.qvel[0:3] = R.reshape(3, 3) @ np.array(v)
        d.qvel[3:6] = w
        mujoco.mj_forward(self.model, d)
        return self.answer()

    def carry(self, mass, c, I, p, q, v, w):
        """A payload grasped or released: from now on the vehicle's bodies
        fly as one, the root body holding the new composite (mass, CoG,
        inertia about C in its principal axes) and the others none (they
        are welded to it: the same rigid body); the state of O is the one
        after the change, the actuators' states carry on."""
        m = self.model
        if self.fault != "no-carry":
            for b in range(1, m.nbody):
                if b != self.body and m.body_rootid[b] == self.body:
                    m.body_mass[b] = 0.0
                    m.body_inertia[b] = 0.0
            m.body_mass[self.body] = mass
            m.body_ipos[self.body] = c
            m.body_inertia[self.body], m.body_iquat[self.body] = principal(np.array(I))
            # The compiler marks a body whose inertial frame is its own
            # (`sameframe`) and then reads neither ipos nor iquat.
            m.body_sameframe[self.body] = mujoco.mjtSameFrame.mjSAMEFRAME_NONE
        return self.set_state(p, q, v, w)

    def advance(self, ts, volts, wind):
        d = self.data
        for t, r, u in zip(self.thrust, self.reaction, volts):
            d.ctrl[t] = d.ctrl[r] = u
        if self.fresh and self.lagged:
            # The motors start at the first command.
            for t, r, u in zip(self.thrust, self.reaction, volts):
                d.act[self.model.actuator_actadr[t]] = d.act[self.model.actuator_actadr[r]] = u
        self.fresh = False
        self.wind = tuple(map(float, wind))
        for _ in range(self.steps(ts)):
            mujoco.mj_step(self.model, d)
        return self.answer()

    def answer(self):
        d = self.data
        q = d.qpos[3:7] / np.linalg.norm(d.qpos[3:7])
        R = np.zeros(9)
        mujoco.mju_quat2Mat(R, q)
        v_B = R.reshape(3, 3).T @ d.qvel[0:3]
        return tuple(d.qpos[0:3]), tuple(q), tuple(v_B), tuple(d.qvel[3:6]), tuple(self.thrusts())


if __name__ == "__main__":
    qe.serve(MuJoCo)
