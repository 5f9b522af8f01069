"""Drake as an outside engine of quadcog (docs/engines.md).

Flies a MultibodyPlant of the URDF that `quadcog export` writes (physical
vehicles only: Drake validates every inertia), continuous, with a fixed-step
RK3 at the step quadcog asks for (error control off). Each rotor is two
Drake Propellers at its joint J_i: one whose command is the thrust
`F = a V + b` (thrust ratio 1), one whose command is the reaction torque
`s (c V + d)` (moment ratio 1); an AffineSystem maps the four voltages to
those eight commands exactly, after a FirstOrderLowPassFilter of the motor
time constant when the vehicle has one.

Faults on purpose: `reaction-sign` flips every reaction torque,
`thrust-at-o` puts the thrust propellers at O instead of J_i.
"""

from importlib.metadata import version

import numpy as np
from pydrake.common.eigen_geometry import Quaternion
from pydrake.math import RigidTransform
from pydrake.multibody.math import SpatialVelocity
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant, Propeller, PropellerInfo
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator, SimulatorConfig
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import AffineSystem, FirstOrderLowPassFilter

import quadcog_engine as qe


class Drake(qe.Engine):
    name = "drake"
    version = version("drake")
    order = 3.0
    features = ["motor_lag"]

    def __init__(self, hello):
        super().__init__(hello)
        v = self.vehicle
        if self.fault not in (None, "reaction-sign", "thrust-at-o"):
            raise SystemExit(f"drake: unknown fault {self.fault!r}")
        if hello["files"]["urdf"] is None:
            raise SystemExit("drake: the vehicle is not physical, and Drake validates every inertia")
        builder = DiagramBuilder()
        self.plant = plant = builder.AddSystem(MultibodyPlant(0.0))
        Parser(plant).AddModels(hello["files"]["urdf"])
        plant.Finalize()
        self.base = base = plant.GetBodyByName("base")
        at_o = self.fault == "thrust-at-o"
        joints = [np.zeros(3) if at_o else np.array(r["p_OJ_B"]) for r in v["rotors"]]
        infos = [PropellerInfo(base.index(), RigidTransform(p), 1.0, 0.0) for p in joints]
        infos += [PropellerInfo(base.index(), RigidTransform(r["p_OJ_B"]), 0.0, 1.0) for r in v["rotors"]]
        propellers = builder.AddSystem(Propeller(infos))
        builder.Connect(propellers.get_spatial_forces_output_port(), plant.get_applied_spatial_force_input_port())
        builder.Connect(plant.get_body_poses_output_port(), propellers.get_body_poses_input_port())
        act = v["actuator"]
        self.a, self.b = act["a"], act["b"]
        flip = -1.0 if self.fault == "reaction-sign" else 1.0
        s = np.array([flip * r["reaction_sign"] for r in v["rotors"]])
        D = np.vstack([act["a"] * np.eye(4), np.diag(s * act["c"])])
        y0 = np.concatenate([np.full(4, act["b"]), s * act["d"]])
        loads = builder.AddSystem(
            AffineSystem(np.zeros((0, 0)), np.zeros((0, 4)), np.zeros(0), np.zeros((8, 0)), D, y0))
        builder.Connect(loads.get_output_port(), propellers.get_command_input_port())
        tau = v["motor_time_constant"]
        self.filter = None
        if tau is not None:
            self.filter = builder.AddSystem(FirstOrderLowPassFilter(tau, 4))
            builder.Connect(self.filter.get_output_port(), loads.get_input_port())
            builder.ExportInput(self.filter.get_input_port(), "volts")
        else:
            builder.ExportInput(loads.get_input_port(), "volts")
        self.diagram = builder.Build()
        self.simulator = Simulator(self.diagram)
        ApplySimulatorConfig(
            SimulatorConfig(integration_scheme="runge_kutta3", max_step_size=self.dt,
                            use_error_control=False, target_realtime_rate=0.0),
            self.simulator)
        self.context = self.simulator.get_mutable_context()
        self.plant_context = plant.GetMyMutableContextFromRoot(self.context)
        self.volts = np.zeros(4)
        self.fresh = True

    def reset(self, p, q, v, w):
        X = RigidTransform(Quaternion(np.array(q) / np.linalg.norm(q)), np.array(p))
        self.plant.SetFreeBodyPose(self.plant_context, self.base, X)
        R = X.rotation().matrix()
        self.plant.SetFreeBodySpatialVelocity(
            self.base, SpatialVelocity(R @ np.array(w), R @ np.array(v)), self.plant_context)
        self.fresh = True
        self.periods = 0
        self.context.SetTime(0.0)
        self.simulator.Initialize()
        return self.answer()

    def advance(self, ts, volts, wind):
        self.volts = np.array(volts)
        self.diagram.get_input_port(0).FixValue(self.context, self.volts)
        if self.fresh and self.filter is not None:
            # The motors start at the first command.
            self.filter.set_initial_output_value(self.filter.GetMyMutableContextFromRoot(self.context), self.volts)
        self.fresh = False
        # Period k ends at (k + 1) Ts, computed, not summed: the integrator's
        # last step of a period stretches over a rounding gap, never adds one.
        self.periods += 1
        self.simulator.AdvanceTo(self.periods * ts)
        return self.answer()

    def answer(self):
        X = self.plant.GetFreeBodyPose(self.plant_context, self.base)
        R = X.rotation().matrix()
        V = self.plant.EvalBodySpatialVelocityInWorld(self.plant_context, self.base)
        q = X.rotation().ToQuaternion()
        u = self.volts
        if self.filter is not None and not self.fresh:
            u = self.filter.get_output_port().Eval(self.filter.GetMyContextFromRoot(self.context))
        return (tuple(X.translation()), (q.w(), q.x(), q.y(), q.z()),
                tuple(R.T @ V.translational()), tuple(R.T @ V.rotational()), tuple(self.a * np.asarray(u) + self.b))


qe.serve(Drake)
