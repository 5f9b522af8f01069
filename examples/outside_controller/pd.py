#!/usr/bin/env python3
"""An outside controller (docs/controllers.md): the PD of
examples/adding_a_controller.rs, in Python, in a process of its own, over
the lockstep protocol's controller role. The same arithmetic in the same
order as the Rust PD, so that a run under either is the same to the bit
(tests/outside_controller.rs asserts it).

    quadcog compare examples/outside_controller/paper-pd.toml

Its one parameter: `scale`, a factor on every gain (1 by default).
"""

import quadcog_controller as qc


class Pd(qc.Controller):
    name, version = "pd.py", "1"

    def __init__(self, hello):
        super().__init__(hello)
        self.scale = float(self.parameters.get("scale", 1.0))

    def demand(self, tick, m, r, pilot):
        g, scale = self.gains, self.scale

        def pd(k, error, rate):
            return scale * (k["kp"] * error - k["kd"] * rate)

        out_z = pd(g["altitude"], r.z - m.z, m.z_dot)
        return (
            (self.mass * self.gravity + out_z) / m.cos_phi_cos_theta,
            pd(g["roll"], r.phi - m.phi, m.phi_dot),
            pd(g["pitch"], r.theta - m.theta, m.theta_dot),
            pd(g["yaw"], qc.wrap_angle(r.psi - m.psi), m.psi_dot),
        )


if __name__ == "__main__":
    qc.serve(Pd)
