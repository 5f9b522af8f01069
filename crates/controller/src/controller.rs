//! The controller the loop holds: a law, a mixer, the clamps.

use quadcog_plant::{EulerAngles, MOTOR_COUNT, MotorLoads};
use quadcog_vehicle::Actuator;

use crate::law::ControlLaw;
use crate::mixer::Mixer;
use crate::output::{Clamp, ControlOutput, Demand, Measurement};
use crate::pid::{ControllerConfig, Pid};
use crate::reference::Reference;

/// The discrete controller: a [`ControlLaw`] computes the demand, a
/// [`Mixer`] turns it into voltages, the actuator's clamps bound them and
/// the actuator model gives the applied thrusts and reaction torques.
/// [`Controller::new`] is the paper's (its PID and its mixer);
/// [`Controller::of`] any law with any mixer.
#[derive(Debug, Clone)]
pub struct Controller {
    law: Box<dyn ControlLaw>,
    mixer: Mixer,
    actuator: Actuator,
    ts: f64,
}

impl Controller {
    /// The paper's controller of `config`: its PID, with zero integrators,
    /// and its "+" mixer.
    pub fn new(config: ControllerConfig) -> Self {
        let mixer = Mixer::paper(config.arm_length(), config.actuator());
        Self::of(Box::new(Pid::new(config)), mixer, &config)
    }

    /// `law` with `mixer`, clamped to `config`'s actuator, ticking at its
    /// period.
    pub fn of(law: Box<dyn ControlLaw>, mixer: Mixer, config: &ControllerConfig) -> Self {
        Self { law, mixer, actuator: *config.actuator(), ts: config.ts() }
    }

    /// The law's name.
    pub fn name(&self) -> &str {
        self.law.name()
    }

    /// The mixer.
    pub fn mixer(&self) -> &Mixer {
        &self.mixer
    }

    /// Controller period, s.
    pub fn ts(&self) -> f64 {
        self.ts
    }

    /// Compensates `mass` from now on ([`ControlLaw::set_nominal_mass`]).
    pub fn set_nominal_mass(&mut self, mass: f64) {
        self.law.set_nominal_mass(mass);
    }

    /// Why the law could not give its last demand ([`ControlLaw::fault`]).
    pub fn fault(&self) -> Option<String> {
        self.law.fault()
    }

    /// Clears the law's state.
    pub fn reset(&mut self) {
        self.law.reset();
    }

    /// The law's state ([`ControlLaw::state`]).
    pub fn law_state(&self) -> Vec<f64> {
        self.law.state()
    }

    /// Replaces the law's state (for linearisation about a trim).
    pub fn set_law_state(&mut self, state: &[f64]) {
        self.law.set_state(state);
    }

    /// One controller tick: the law, then the mixer with the clamp's own
    /// decisions.
    #[inline]
    pub fn tick(&mut self, reference: &Reference, m: &Measurement) -> ControlOutput {
        let demand = self.law.demand(reference, m, None);
        match self.law.motor_voltages() {
            None => self.mix(&demand),
            Some(v) => {
                let a = &self.actuator;
                self.output(&self.mixer.demand_of(&v, a), v, v.map(|v| Clamp::of(v, a)))
            }
        }
    }

    /// One controller tick that applies a pilot's decisions instead of its
    /// own: its clamp decisions ([`Controller::mix_following`]) and, for a
    /// law that wraps angle errors, the branch of its errors, from the
    /// Euler angles `pilot` it sensed ([`ControlLaw::demand`]).
    #[inline]
    pub fn tick_following(
        &mut self,
        reference: &Reference,
        m: &Measurement,
        clamps: &[Clamp; MOTOR_COUNT],
        pilot: &EulerAngles,
    ) -> ControlOutput {
        let demand = self.law.demand(reference, m, Some(pilot));
        match self.law.motor_voltages() {
            None => self.mix_following(&demand, clamps),
            Some(v) => self.output(&self.mixer.demand_of(&v, &self.actuator), v, *clamps),
        }
    }

    /// The mixer, the voltage clamp and the actuator model.
    #[inline]
    pub fn mix(&self, d: &Demand) -> ControlOutput {
        let a = &self.actuator;
        let unclamped = self.mixer.unclamped(d, a);
        self.output(d, unclamped, unclamped.map(|v| Clamp::of(v, a)))
    }

    /// The mixer and the actuator model with the clamp decisions `clamps`
    /// instead of the clamp's own: a clamped motor gets its limit, a free
    /// one its unclamped command, even where that lies past a limit.
    #[inline]
    pub fn mix_following(&self, d: &Demand, clamps: &[Clamp; MOTOR_COUNT]) -> ControlOutput {
        self.output(d, self.mixer.unclamped(d, &self.actuator), *clamps)
    }

    #[inline]
    fn output(
        &self,
        d: &Demand,
        unclamped: [f64; MOTOR_COUNT],
        clamps: [Clamp; MOTOR_COUNT],
    ) -> ControlOutput {
        let a = &self.actuator;
        let volts: [f64; MOTOR_COUNT] = std::array::from_fn(|i| clamps[i].apply(unclamped[i], a));
        ControlOutput {
            demand: *d,
            volts,
            unclamped,
            clamps,
            loads: MotorLoads { thrust: volts.map(|v| a.thrust(v)), reaction: volts.map(|v| a.reaction(v)) },
            saturated: clamps.iter().any(|&c| c != Clamp::Free),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Gains, Mixer, Reference};
    use proptest::prelude::*;
    use quadcog_vehicle::Vehicle;

    /// Sums and differences of four thrusts of order 10 N (and torques of
    /// order 0.1 N m): a few ulps, N or N m.
    const MIXER_ROUNDING: f64 = 1e-12;

    fn controller() -> Controller {
        Controller::new(ControllerConfig::paper(&Vehicle::paper()))
    }

    proptest! {
        /// Away from the clamps the mixer is the exact inverse of the rotor
        /// moment equations of docs/model.md section 3.
        #[test]
        fn mixer_inverts_the_moment_equations(t in 8.0f64..24.0, tx in -0.3f64..0.3, ty in -0.3f64..0.3, tz in -0.05f64..0.05) {
            let c = controller();
            let out = c.mix(&Demand { thrust: t, tau_x: tx, tau_y: ty, tau_z: tz });
            prop_assert!(!out.saturated);
            let (f, m) = (out.loads.thrust, out.loads.reaction);
            let l = 0.285;
            prop_assert!((f.iter().sum::<f64>() - t).abs() < MIXER_ROUNDING);
            prop_assert!((l * (f[3] - f[1]) - tx).abs() < MIXER_ROUNDING);
            prop_assert!((l * (f[2] - f[0]) - ty).abs() < MIXER_ROUNDING);
            prop_assert!((m[1] + m[3] - m[0] - m[2] - tz).abs() < MIXER_ROUNDING);
        }
    }

    #[test]
    fn clamps_and_recomputes() {
        let c = controller();
        let out = c.mix(&Demand { thrust: 100.0, tau_x: 0.0, tau_y: 0.0, tau_z: 0.0 });
        assert!(out.saturated);
        assert_eq!(out.volts, [11.1; 4]);
        assert_eq!(out.loads.thrust, [0.8 * 11.1; 4]);
        let out = c.mix(&Demand { thrust: -5.0, ..Demand::default() });
        assert_eq!(out.volts, [0.0; 4]);
        let out = c.mix(&Demand { thrust: f64::NAN, ..Demand::default() });
        assert_eq!(out.volts, [0.0; 4]);
        assert_eq!(out.clamps, [Clamp::Low; 4]);
    }

    /// Following decisions: a clamped motor gets its limit whatever it
    /// asks, a free one its command even past a limit; following the
    /// clamp's own decisions is the plain mixer, bit for bit.
    #[test]
    fn following_applies_the_given_decisions() {
        let c = controller();
        let over = Demand { thrust: 40.0, tau_x: 0.1, ..Demand::default() };
        let own = c.mix(&over);
        assert_eq!(c.mix_following(&over, &own.clamps), own);
        let free = c.mix_following(&over, &[Clamp::Free; 4]);
        assert_eq!(free.volts, free.unclamped);
        assert!(free.volts.iter().all(|&v| v > 11.1), "{:?}", free.volts);
        assert!(!free.saturated);
        let calm = Demand { thrust: 16.0, ..Demand::default() };
        let held = c.mix_following(&calm, &[Clamp::High, Clamp::Free, Clamp::Low, Clamp::Free]);
        assert_eq!([held.volts[0], held.volts[2]], [11.1, 0.0]);
        assert_eq!(held.volts[1], held.unclamped[1]);
        assert!(held.saturated);
    }

    #[test]
    fn integral_uses_current_error_and_derivative_the_measured_rate() {
        let mut c = controller();
        let m = Measurement { z_dot: 0.5, ..Default::default() };
        let out = c.tick(&Reference { z: 1.0, ..Reference::default() }, &m);
        // e = 1: kp 3 + ki 0.45 * (1 * 0.001) - kd 0.6 * 0.5
        let expected = 1.61 * 9.81 + 3.0 + 0.45e-3 - 0.3;
        assert!((out.demand.thrust - expected).abs() < MIXER_ROUNDING);
    }

    #[test]
    fn rejects_bad_config() {
        let config = ControllerConfig::paper(&Vehicle::paper());
        let mut gains = Gains::default();
        gains.roll.kd = f64::NAN;
        let err = config.with_gains(gains).unwrap_err();
        assert_eq!(err.to_string(), "controller: gains.roll.kd: must be finite, got NaN");
        assert_eq!(config.with_ts(0.0).unwrap_err().field, "ts");
        assert_eq!(config.with_gravity(f64::INFINITY).unwrap_err().field, "gravity");
        assert_eq!(config.with_ts(2e-3).unwrap().ts(), 2e-3);
    }
    /// Roll and yaw sensed across the cut at pi: the pilot a hair short of
    /// it, a follower a hair past it (sensed near -pi). On its own the follower's
    /// roll error is 2 pi from the pilot's and its moments far apart; on
    /// the pilot's branch they differ by the hair times the gains. A
    /// follower on the pilot's side is exactly the plain tick.
    #[test]
    fn a_follower_takes_its_angle_errors_on_the_pilots_branch() {
        use std::f64::consts::PI;
        let at = |phi: f64, psi: f64| Measurement {
            euler: EulerAngles { phi, theta: 0.1, psi },
            cos_phi_cos_theta: 0.5,
            ..Measurement::default()
        };
        let reference = Reference::default();
        let hair = 1e-6;
        let pilot = at(PI - hair, PI - hair).euler;
        // In truth at pi + hair: sensed in (-pi, pi].
        let follower = at(-PI + hair, -PI + hair);
        let free = [Clamp::Free; MOTOR_COUNT];
        let pilots = controller().tick_following(&reference, &at(PI - hair, PI - hair), &free, &pilot);
        let own = controller().tick(&reference, &follower);
        let following = controller().tick_following(&reference, &follower, &free, &pilot);
        let torque = |o: &ControlOutput| {
            let (f, m) = (o.loads.thrust, o.loads.reaction);
            (0.285 * (f[3] - f[1]), m[1] + m[3] - m[0] - m[2])
        };
        let (p, o, f) = (torque(&pilots), torque(&own), torque(&following));
        // Two hairs apart: the moments move by the gains (kp 5) times 2e-6,
        // 1e-5 N m; 2 pi moves them by the gains times 6.3, over 1 N m.
        const HAIRS_APART: f64 = 1e-4;
        const TURN_APART: f64 = 1.0;
        assert!(
            (f.0 - p.0).abs() < HAIRS_APART && (f.1 - p.1).abs() < HAIRS_APART,
            "following {f:?}, pilot {p:?}"
        );
        assert!((o.0 - p.0).abs() > TURN_APART && (o.1 - p.1).abs() > TURN_APART, "own {o:?}, pilot {p:?}");
        // On the pilot's side of the cut: the plain tick, bit for bit.
        let same_side = at(PI - 2.0 * hair, PI - 2.0 * hair);
        let plain = controller().tick(&reference, &same_side);
        assert_eq!(controller().tick_following(&reference, &same_side, &plain.clamps, &pilot), plain);
    }

    /// The vehicle's allocation of the paper's vehicle is the paper's
    /// mixer: the same volts for any demand away from the clamps, to the
    /// rounding of a 4x4 inverse (a few ulps of volts of order 5).
    const ALLOCATION_ROUNDING_V: f64 = 1e-12;

    proptest! {
        #[test]
        fn the_paper_vehicles_allocation_is_the_paper_mixer(t in 8.0f64..24.0, tx in -0.3f64..0.3, ty in -0.3f64..0.3, tz in -0.05f64..0.05) {
            let vehicle = Vehicle::paper();
            let config = ControllerConfig::paper(&vehicle);
            let allocation = Mixer::of_vehicle(&vehicle).expect("a '+' inverts");
            let d = Demand { thrust: t, tau_x: tx, tau_y: ty, tau_z: tz };
            let paper = Mixer::paper(config.arm_length(), config.actuator()).unclamped(&d, config.actuator());
            let own = allocation.unclamped(&d, config.actuator());
            for (p, o) in paper.iter().zip(own) {
                prop_assert!((p - o).abs() < ALLOCATION_ROUNDING_V, "{paper:?} against {own:?}");
            }
        }
    }

    /// The paper's vehicle with its rotors turned 45 degrees about z.
    fn x_vehicle() -> Vehicle {
        let text = quadcog_vehicle::PAPER_VEHICLE_TOML
            .replace("joint = [0.285, 0.0, 0.02]", "joint = [0.2015254, -0.2015254, 0.02]")
            .replace("joint = [0.0, -0.285, 0.02]", "joint = [-0.2015254, -0.2015254, 0.02]")
            .replace("joint = [-0.285, 0.0, 0.02]", "joint = [-0.2015254, 0.2015254, 0.02]")
            .replace("joint = [0.0, 0.285, 0.02]", "joint = [0.2015254, 0.2015254, 0.02]");
        Vehicle::from_toml_str(&text, "x.toml").expect("an x vehicle")
    }

    proptest! {
        /// Each mixer's forward map undoes it: the demand of the voltages
        /// it asks for is the demand, to the rounding of a 4x4 inverse.
        #[test]
        fn the_demand_of_a_mixers_voltages_is_the_demand(t in 8.0f64..24.0, tx in -0.3f64..0.3, ty in -0.3f64..0.3, tz in -0.05f64..0.05) {
            /// Volts of order 5 through two 4x4 maps with entries of order
            /// 1 to 10: a few ulps of the thrust.
            const ROUND_TRIP: f64 = 1e-11;
            let d = Demand { thrust: t, tau_x: tx, tau_y: ty, tau_z: tz };
            for vehicle in [Vehicle::paper(), x_vehicle()] {
                let config = ControllerConfig::paper(&vehicle);
                let a = config.actuator();
                for mixer in [Mixer::paper(config.arm_length(), a), Mixer::of_vehicle(&vehicle).expect("inverts")] {
                    let back = mixer.demand_of(&mixer.unclamped(&d, a), a);
                    let err = [back.thrust - t, back.tau_x - tx, back.tau_y - ty, back.tau_z - tz];
                    prop_assert!(err.iter().all(|e| e.abs() < ROUND_TRIP), "{mixer:?}: {back:?} for {d:?}");
                }
            }
        }
    }

    /// An "x" (the paper's rotors turned 45 degrees): the allocation makes
    /// exactly the moments asked for, where the paper's mixer couples roll
    /// and pitch (each gets cos 45 of what it asks, and the other axis as
    /// much).
    #[test]
    fn the_allocation_flies_an_x_and_the_paper_mixer_does_not() {
        let x = x_vehicle();
        assert!(x.rotors()[0].p_OJ_B.y < 0.0, "the joints moved: {:?}", x.rotors()[0].p_OJ_B);
        let config = ControllerConfig::paper(&x);
        let roll = Demand { thrust: 16.0, tau_x: 0.1, ..Demand::default() };
        let moments_of = |m: Mixer, d: &Demand| {
            let out = Controller::of(Box::new(Pid::new(config)), m, &config).mix(d);
            let f = out.loads.thrust;
            let r = x.rotors();
            let tau_x: f64 = (0..4).map(|i| r[i].p_OJ_B.y * f[i]).sum();
            let tau_y: f64 = (0..4).map(|i| -r[i].p_OJ_B.x * f[i]).sum();
            (tau_x, tau_y)
        };
        let own = Mixer::of_vehicle(&x).expect("an x inverts");
        let both = Demand { tau_y: 0.05, ..roll };
        let (own_x, own_y) = moments_of(own, &both);
        assert!(
            (own_x - 0.1).abs() < MIXER_ROUNDING && (own_y - 0.05).abs() < MIXER_ROUNDING,
            "{own_x} {own_y}"
        );
        let (paper_x, paper_y) = moments_of(Mixer::paper(config.arm_length(), config.actuator()), &roll);
        // The joints are written to seven digits: cos 45 holds to 1e-7 of
        // the moment; 1e-6 leaves room.
        const JOINTS_ROUNDED_RELATIVE: f64 = 1e-6;
        let cos45 = std::f64::consts::FRAC_1_SQRT_2;
        let near = |a: f64, b: f64| (a - b).abs() < JOINTS_ROUNDED_RELATIVE * b;
        assert!(near(paper_x, 0.1 * cos45) && near(paper_y.abs(), 0.1 * cos45), "{paper_x} {paper_y}");
    }

    /// A "+" and an "x" of alternating reaction signs have the condition
    /// [`crate::MIN_ALLOCATION_CONDITION`]'s comment says, 1 / sqrt 2 (to
    /// the rounding of an SVD, and the x's joints written to seven digits).
    #[test]
    fn a_plus_and_an_x_have_the_condition_the_comment_gives() {
        const SVD_AND_JOINTS_ROUNDED: f64 = 1e-6;
        for (name, vehicle) in [("+", Vehicle::paper()), ("x", x_vehicle())] {
            let c = crate::allocation_condition(&vehicle);
            assert!((c - std::f64::consts::FRAC_1_SQRT_2).abs() < SVD_AND_JOINTS_ROUNDED, "{name}: {c}");
        }
    }

    /// Four rotors turning alike give no yaw command: the allocation is
    /// singular and [`Mixer::of_vehicle`] says so.
    #[test]
    fn a_singular_allocation_is_refused() {
        let text = quadcog_vehicle::PAPER_VEHICLE_TOML.replace("reaction_sign = -1.0", "reaction_sign = 1.0");
        let alike = Vehicle::from_toml_str(&text, "alike.toml").expect("a vehicle");
        assert!(alike.rotors().iter().all(|r| r.reaction_sign == 1.0));
        let e = Mixer::of_vehicle(&alike).expect_err("singular");
        assert!(e.contains("cannot be inverted"), "{e}");
    }
}
