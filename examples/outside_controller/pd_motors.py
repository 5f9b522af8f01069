#!/usr/bin/env python3
"""An outside controller that commands the motors itself, as an
autopilot's software-in-the-loop build does (docs/controllers.md): the PD
of pd.py, mixed here through the paper's "+" mixer into four motor
voltages (`output = "voltages"`), which quadcog clamps but does not mix.
The mixer's arithmetic is quadcog's own, in its order, so that a run is
the same to the bit as the Rust PD's under `[controller] mixer = "paper"`
(tests/adding_a_controller.rs asserts it).
"""

import quadcog_controller as qc
from pd import Pd


class PdMotors(Pd):
    name, version, output = "pd_motors.py", "1", "voltages"

    def __init__(self, hello):
        super().__init__(hello)
        a = hello["actuator"]
        self.a, self.b = a["a"], a["b"]
        self.inv_two_l = 0.5 / hello["arm_length"]
        self.inv_four_k = 0.25 * a["a"] / a["c"]
        self.inv_a = 1.0 / a["a"]

    def demand(self, tick, m, r, pilot):
        thrust, tau_x, tau_y, tau_z = super().demand(tick, m, r, pilot)
        quarter = 0.25 * thrust
        roll, pitch, yaw = tau_x * self.inv_two_l, tau_y * self.inv_two_l, tau_z * self.inv_four_k
        wanted = (quarter - pitch - yaw, quarter - roll + yaw, quarter + pitch - yaw, quarter + roll + yaw)
        return tuple((f - self.b) * self.inv_a for f in wanted)


if __name__ == "__main__":
    qc.serve(PdMotors)
