"""Drake as an outside engine of quadcog (docs/engines.md).

Flies a MultibodyPlant of the URDF that `quadcog export` writes (physical
vehicles only: Drake validates every inertia), continuous, with a fixed-step
RK3 at the step quadcog asks for (error control off). Each rotor is two
Drake Propellers at its joint J_i: one whose command is the thrust
`F = a V + b` (thrust ratio 1), one whose command is the reaction torque
`s (c V + d)` (moment ratio 1); an AffineSystem maps the four voltages to
those eight commands exactly, after a FirstOrderLowPassFilter of the motor
time constant when the vehicle has one.

Rotor drag, body drag and the wind (docs/model.md section 8) are forces at
each J_i and at the centre of pressure from a system of this file
(`Air`, a LeafSystem), which Drake evaluates at every RK3
stage with that stage's state and acting thrusts, applied as the free
joint's generalized force beside the propellers' spatial forces.

A payload grasped or released (a carry frame) sets the mass parameters in
the plant's context: the root body takes the new composite (its mass, CoG
and inertia about C) and every body welded to it none; the state is the
carry's, the motor filter's carries on.

Faults on purpose: `reaction-sign` flips every reaction torque,
`thrust-at-o` puts the thrust propellers at O instead of J_i, `still-air`
takes the airspeed as O's velocity, the wind left out, `no-carry` takes a
payload change's state but keeps the old mass properties.
"""

from importlib.metadata import version

import numpy as np
from pydrake.common.eigen_geometry import Quaternion
from pydrake.math import RigidTransform
from pydrake.multibody.math import SpatialVelocity
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant, Propeller, PropellerInfo
from pydrake.multibody.tree import BodyIndex, RotationalInertia, SpatialInertia
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator, SimulatorConfig
from pydrake.systems.framework import DiagramBuilder, LeafSystem
from pydrake.systems.primitives import AffineSystem, FirstOrderLowPassFilter

import quadcog_engine as qe


class Air(LeafSystem):
    """The air's loads on the free body, as the free joint's generalized
    force (the torque about O and the force, both in {G}), of the plant's
    state (q_GB, p_GO_G, w in {G}, v_GO_G), the eight load commands (the
    acting thrusts first) and the wind w_G: rotor drag at each joint J_i
    (against the airspeed of J_i in the rotor plane, by the acting thrust),
    body drag at the centre of pressure Cp (quadratic in each axis of {B}),
    the airspeed being O's velocity less the wind. Drake calls it at every
    RK3 stage; it is plain Python on floats, 20 us a call, where numpy on
    3-vectors took 550 us and a SymbolicVectorSystem more."""

    def __init__(self, aero, rotors):
        LeafSystem.__init__(self)
        self.k_r = aero["rotor_drag"]
        self.half_rho_cda = tuple(0.5 * aero["air_density"] * a for a in aero["drag_area"])
        self.p_OCp_B = tuple(aero["p_OCp_B"])
        self.p_OJ_B = [tuple(r["p_OJ_B"]) for r in rotors]
        self.state = self.DeclareVectorInputPort("state", 13)
        self.commands = self.DeclareVectorInputPort("commands", 8)
        self.wind = self.DeclareVectorInputPort("wind", 3)
        self.DeclareVectorOutputPort("generalized force", 6, self.wrench)

    def wrench(self, context, output):
        w, i, j, k, _, _, _, wx, wy, wz, vx, vy, vz = self.state.Eval(context).tolist()
        ax, ay, az = self.wind.Eval(context).tolist()
        n = 1.0 / (w * w + i * i + j * j + k * k) ** 0.5
        w, i, j, k = w * n, i * n, j * n, k * n
        R = ((1 - 2 * (j * j + k * k), 2 * (i * j - w * k), 2 * (i * k + w * j)),
             (2 * (i * j + w * k), 1 - 2 * (i * i + k * k), 2 * (j * k - w * i)),
             (2 * (i * k - w * j), 2 * (j * k + w * i), 1 - 2 * (i * i + j * j)))
        (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = R
        # The body rate and O's airspeed in {B}: R^T of theirs in {G}.
        p, q, r = r00 * wx + r10 * wy + r20 * wz, r01 * wx + r11 * wy + r21 * wz, r02 * wx + r12 * wy + r22 * wz
        ux, uy, uz = vx - ax, vy - ay, vz - az
        ax, ay, az = r00 * ux + r10 * uy + r20 * uz, r01 * ux + r11 * uy + r21 * uz, r02 * ux + r12 * uy + r22 * uz
        fx, fy, fz, tx, ty, tz = qe.air_loads_B((ax, ay, az), (p, q, r), self.k_r,
                                                lambda: self.commands.Eval(context).tolist(),
                                                self.p_OJ_B, self.half_rho_cda, self.p_OCp_B)
        output.SetFromVector([r00 * tx + r01 * ty + r02 * tz, r10 * tx + r11 * ty + r12 * tz,
                              r20 * tx + r21 * ty + r22 * tz, r00 * fx + r01 * fy + r02 * fz,
                              r10 * fx + r11 * fy + r12 * fz, r20 * fx + r21 * fy + r22 * fz])


class Drake(qe.Engine):
    name = "drake"
    version = version("drake")
    order = 3.0
    features = ["motor_lag", "rotor_drag", "body_drag", "wind", "payload_events"]

    def __init__(self, hello):
        super().__init__(hello)
        v = self.vehicle
        if self.fault not in (None, "reaction-sign", "thrust-at-o", "still-air", "no-carry"):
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
        builder.Connect(plant.get_body_poses_output_port(), propellers.get_body_poses_input_port())
        builder.Connect(propellers.get_spatial_forces_output_port(), plant.get_applied_spatial_force_input_port())
        aero = v["aero"]
        self.air = None
        if aero is not None:
            # The free joint alone: q = (q_GB, p_GO_G), v = (w in {G}, v_GO_G).
            assert (plant.num_positions(), plant.num_velocities()) == (7, 6), "one free body"
            self.air = builder.AddSystem(Air(aero, v["rotors"]))
            builder.Connect(plant.get_state_output_port(), self.air.state)
            builder.Connect(self.air.get_output_port(), plant.get_applied_generalized_force_input_port())
        act = v["actuator"]
        self.a, self.b = act["a"], act["b"]
        flip = -1.0 if self.fault == "reaction-sign" else 1.0
        s = np.array([flip * r["reaction_sign"] for r in v["rotors"]])
        D = np.vstack([act["a"] * np.eye(4), np.diag(s * act["c"])])
        y0 = np.concatenate([np.full(4, act["b"]), s * act["d"]])
        loads = builder.AddSystem(
            AffineSystem(np.zeros((0, 0)), np.zeros((0, 4)), np.zeros(0), np.zeros((8, 0)), D, y0))
        builder.Connect(loads.get_output_port(), propellers.get_command_input_port())
        if self.air is not None:
            builder.Connect(loads.get_output_port(), self.air.commands)
        tau = v["motor_time_constant"]
        self.filter = None
        if tau is not None:
            self.filter = builder.AddSystem(FirstOrderLowPassFilter(tau, 4))
            builder.Connect(self.filter.get_output_port(), loads.get_input_port())
            builder.ExportInput(self.filter.get_input_port(), "volts")
        else:
            builder.ExportInput(loads.get_input_port(), "volts")
        if self.air is not None:
            builder.ExportInput(self.air.wind, "wind")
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

    def set_state(self, p, q, v, w):
        """Puts the free body at the state of O (v and w in {B}, as quadcog
        sends them; Drake's in {G})."""
        X = RigidTransform(Quaternion(np.array(q) / np.linalg.norm(q)), np.array(p))
        self.plant.SetFreeBodyPose(self.plant_context, self.base, X)
        R = X.rotation().matrix()
        self.plant.SetFreeBodySpatialVelocity(
            self.base, SpatialVelocity(R @ np.array(w), R @ np.array(v)), self.plant_context)

    def carry(self, mass, c, I, p, q, v, w):
        """A payload grasped or released: the root body holds the new
        composite from now on, the bodies welded to it none (one rigid
        body); the state of O is the one after the change, the motors'
        filter state and the clock carry on."""
        if self.fault != "no-carry":
            ctx, plant = self.plant_context, self.plant
            for b in range(plant.num_bodies()):
                body = plant.get_body(BodyIndex(b))
                if body.index() not in (plant.world_body().index(), self.base.index()):
                    body.SetSpatialInertiaInBodyFrame(ctx, SpatialInertia.Zero())
            central = RotationalInertia(I[0][0], I[1][1], I[2][2], I[0][1], I[0][2], I[1][2])
            self.base.SetSpatialInertiaInBodyFrame(ctx, SpatialInertia.MakeFromCentralInertia(mass, np.array(c), central))
        self.set_state(p, q, v, w)
        return self.answer()

    def reset(self, p, q, v, w):
        self.set_state(p, q, v, w)
        self.fresh = True
        self.periods = 0
        self.context.SetTime(0.0)
        self.simulator.Initialize()
        return self.answer()

    def advance(self, ts, volts, wind):
        self.volts = np.array(volts)
        self.diagram.get_input_port(0).FixValue(self.context, self.volts)
        if self.air is not None:
            still = self.fault == "still-air"
            self.diagram.get_input_port(1).FixValue(self.context, np.zeros(3) if still else np.array(wind))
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
