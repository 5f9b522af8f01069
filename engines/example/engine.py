"""A minimal outside engine (docs/engines.md): the vehicle as one rigid body,
explicit Euler on the state of its CoG C, loads at the propeller joints.

Faults on purpose (QUADCOG_ENGINE_FAULT): `reaction-sign` flips every
reaction torque, `thrust-at-o` applies the thrusts at O instead of J_i,
`no-carry` takes a payload change's state but keeps the old mass
properties.
"""

import math

import quadcog_engine as qe
from quadcog_engine import cross, inverse, mat, rot


class Example(qe.Engine):
    name, version, order, features = "example", "1", 1.0, ["non_physical_inertia", "payload_events"]

    def __init__(self, hello):
        super().__init__(hello)
        v = self.vehicle
        self.g, self.act = v["gravity"], v["actuator"]
        flip = -1.0 if self.fault == "reaction-sign" else 1.0
        self.signs = [flip * r["reaction_sign"] for r in v["rotors"]]
        self.body(v["mass"], v["p_OC_B"], v["I_C_B"])

    def body(self, mass, c, I):
        """The rigid body's mass properties: the mass, C from O, the
        inertia about C; the thrusts' arms about C."""
        self.m, self.c = mass, tuple(c)
        self.I, self.I_inv = I, inverse(I)
        at_o = self.fault == "thrust-at-o"
        self.arms = [cross(tuple(-x for x in self.c) if at_o else tuple(j - c for j, c in zip(r["p_OJ_B"], self.c)), (0, 0, 1))
                     for r in self.vehicle["rotors"]]

    def carry(self, mass, c, I, p, q, v, w):
        if self.fault != "no-carry":
            self.body(mass, c, I)
        F = self.F
        self.reset(p, q, v, w)
        self.F = F
        return self.answer()

    def reset(self, p, q, v, w):
        R = rot(q)
        self.q, self.w = q, w
        self.p_C = tuple(a + b for a, b in zip(p, mat(R, self.c)))
        self.v_C = mat(R, tuple(a + b for a, b in zip(v, cross(w, self.c))))
        self.F = [0.0] * 4
        return self.answer()

    def advance(self, ts, volts, wind):
        a = self.act
        self.F = [a["a"] * u + a["b"] for u in volts]
        M = [s * (a["c"] * u + a["d"]) for s, u in zip(self.signs, volts)]
        tau = [sum(f * arm[i] for f, arm in zip(self.F, self.arms)) for i in range(3)]
        tau[2] += sum(M)
        h = self.dt
        for _ in range(self.steps(ts)):
            R = rot(self.q)
            acc = (R[0][2] * sum(self.F) / self.m, R[1][2] * sum(self.F) / self.m, R[2][2] * sum(self.F) / self.m - self.g)
            w = self.w
            dw = mat(self.I_inv, tuple(t - g for t, g in zip(tau, cross(w, mat(self.I, w)))))
            qw, qx, qy, qz = self.q
            dq = (-qx * w[0] - qy * w[1] - qz * w[2], qw * w[0] + qy * w[2] - qz * w[1],
                  qw * w[1] - qx * w[2] + qz * w[0], qw * w[2] + qx * w[1] - qy * w[0])
            self.p_C = tuple(p + h * v for p, v in zip(self.p_C, self.v_C))
            self.v_C = tuple(v + h * d for v, d in zip(self.v_C, acc))
            q = tuple(x + 0.5 * h * d for x, d in zip(self.q, dq))
            n = math.sqrt(sum(x * x for x in q))
            self.q = tuple(x / n for x in q)
            self.w = tuple(x + h * d for x, d in zip(w, dw))
        return self.answer()

    def answer(self):
        R = rot(self.q)
        Rt = tuple(zip(*R))
        p = tuple(a - b for a, b in zip(self.p_C, mat(R, self.c)))
        v = tuple(a - b for a, b in zip(mat(Rt, self.v_C), cross(self.w, self.c)))
        return p, self.q, v, self.w, self.F


qe.serve(Example)
