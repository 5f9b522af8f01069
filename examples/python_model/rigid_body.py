"""A model written in Python, judged in-process (docs/python.md): the vehicle
as one rigid body in numpy, explicit Euler on the state of its CoG C, the
thrusts at the propeller joints J_i. Two subclasses are wrong on purpose."""
import numpy as np


def rot(q):
    """R_GB of the quaternion q_GB = (w, x, y, z)."""
    w, x, y, z = q
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


class RigidBody:
    name, version, order, dt = "rigid-body", "1", 1.0, 1e-3
    features = ["non_physical_inertia", "payload_events"]
    reaction, inertia = 1.0, "I_C_B"   # the faults' switches

    def __init__(self, hello):
        v = hello["vehicle"]
        self.h, self.g, self.act = hello["dt"], v["gravity"], v["actuator"]
        self.signs = self.reaction * np.array([r["reaction_sign"] for r in v["rotors"]])
        self.joints = np.array([r["p_OJ_B"] for r in v["rotors"]])
        self.body(v["mass"], v["p_OC_B"], np.array(v[self.inertia]))

    def body(self, mass, c, I):
        self.m, self.c, self.I, self.I_inv = mass, np.asarray(c), I, np.linalg.inv(I)
        self.arms = np.cross(self.joints - self.c, [0.0, 0.0, 1.0])   # torque about C per newton

    def reset(self, state):
        p, self.q, v, self.w = state[0:3], state[3:7], state[7:10], state[10:13]
        R = rot(self.q)
        self.p_C, self.v_C = p + R @ self.c, R @ (v + np.cross(self.w, self.c))
        self.F = np.zeros(4)
        return self.answer()

    def carry(self, mass, c, I6, state):
        xx, yy, zz, xy, xz, yz = I6
        self.body(mass, c, np.array([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]]))
        F = self.F
        self.reset(state)
        self.F = F
        return self.answer()

    def advance(self, ts, volts, wind):
        a = self.act
        self.F = a["a"] * volts + a["b"]
        tau = self.F @ self.arms
        tau[2] += self.signs @ (a["c"] * volts + a["d"])
        h = self.h
        for _ in range(round(ts / h)):
            R, w = rot(self.q), self.w
            acc = R[:, 2] * self.F.sum() / self.m - [0.0, 0.0, self.g]
            dw = self.I_inv @ (tau - np.cross(w, self.I @ w))
            qw, qx, qy, qz = self.q
            dq = 0.5 * np.array([-qx * w[0] - qy * w[1] - qz * w[2], qw * w[0] + qy * w[2] - qz * w[1],
                                 qw * w[1] - qx * w[2] + qz * w[0], qw * w[2] + qx * w[1] - qy * w[0]])
            self.p_C = self.p_C + h * self.v_C
            self.v_C = self.v_C + h * acc
            q = self.q + h * dq
            self.q = q / np.linalg.norm(q)
            self.w = w + h * dw
        return self.answer()

    def answer(self):
        R = rot(self.q)
        p, v = self.p_C - R @ self.c, R.T @ self.v_C - np.cross(self.w, self.c)
        return np.concatenate([p, self.q, v, self.w, self.F])


class ReactionSignFlipped(RigidBody):
    """Wrong on purpose: every rotor's reaction torque spins the other way."""
    name, reaction = "rigid-reaction-flipped", -1.0


class InertiaAboutO(RigidBody):
    """Wrong on purpose: the inertia about O taken for the one about C."""
    name, inertia = "rigid-inertia-about-o", "I_O_B"
