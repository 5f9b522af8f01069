//! The dynamics beyond the paper (docs/model.md section 8), checked against
//! closed-form answers in every model. Motor lag: the step response of the
//! loads acting is `B + (A - B) exp(-t / tau)`; it starts at the first
//! command, restarts after a `set_state`, and carries on across a payload
//! change.

use nalgebra::Vector3;
use quadcog_plant::{BodyState, Input, MotorLoads};
use quadcog_vehicle::{Payload, PayloadChange, Vehicle, change_payload};

/// Controller period, s.
const TS: f64 = 1e-3;

/// The equation model's lag is the closed form itself: rounding of an
/// exponential and an affine map of loads of a few newtons.
const CLOSED_FORM_ROUNDING: f64 = 1e-12;

fn lagged() -> Vehicle {
    let path = quadcog_scenario::fixtures_dir().join("vehicles/paper-lagged.toml");
    Vehicle::load(&path).expect("the lagged paper vehicle")
}

fn loads(thrust: f64) -> MotorLoads {
    MotorLoads { thrust: [thrust; 4], reaction: [0.02 * thrust; 4] }
}

/// The bound on a lag integrated by the trapezoidal rule at step `h`
/// against the exponential, for a step of size `jump`: one step's factor
/// `(1 - c/2) / (1 + c/2)` (`c = h / tau`) is `exp(-c)` to `c^3 / 12`, so
/// after n steps the two differ by about `n c^3 / 12 exp(-n c)`, whose
/// largest value over n is `c^2 / (12 e)`; doubled for safety.
fn discretisation_bound(h: f64, tau: f64, jump: f64) -> f64 {
    (h / tau).powi(2) / (6.0 * std::f64::consts::E) * jump + CLOSED_FORM_ROUNDING
}

#[test]
fn the_loads_follow_a_step_command_as_one_minus_exp() {
    let vehicle = lagged();
    let tau = vehicle.motor_time_constant().expect("the lagged vehicle lags");
    let (a, b) = (loads(3.0), loads(4.0));
    for (name, mut plant, h) in quadcog_tests::every_model(&vehicle) {
        plant.set_state(&BodyState::at_rest_level());
        // The motors start at the first command.
        assert_eq!(plant.acting(&a), a, "{name}: the lag starts at the first command");
        plant.advance(&Input::still_air(a), TS);
        let bound = if h == 0.0 { CLOSED_FORM_ROUNDING } else { discretisation_bound(h, tau, 1.0) };
        let mut worst = 0.0f64;
        for k in 0..300 {
            let t = k as f64 * TS;
            let expected = 4.0 - (-t / tau).exp();
            let got = plant.acting(&b);
            for i in 0..4 {
                worst = worst.max((got.thrust[i] - expected).abs());
                worst = worst.max((got.reaction[i] - 0.02 * expected).abs());
            }
            plant.advance(&Input::still_air(b), TS);
        }
        println!(
            "{name}: largest departure from 4 - exp(-t / tau) over 0.3 s: {worst:.3e} N (bound {bound:.1e})"
        );
        assert!(worst <= bound, "{name}: {worst:e} N from the closed form, bound {bound:e}");
        // set_state restarts the lag: the next command acts at once.
        plant.set_state(&BodyState::at_rest_level());
        assert_eq!(plant.acting(&a), a, "{name}: set_state restarts the lag");
    }
}

#[test]
fn the_motors_carry_on_across_a_payload_change() {
    let vehicle = lagged();
    let payload = Payload::new(0.15, Vector3::new(0.02, 0.0, -0.12)).unwrap();
    let (a, b) = (loads(3.0), loads(4.0));
    for (name, mut plant, _) in quadcog_tests::every_model(&vehicle) {
        plant.set_state(&BodyState::at_rest_level());
        plant.advance(&Input::still_air(a), TS);
        for _ in 0..20 {
            plant.advance(&Input::still_air(b), TS);
        }
        let before = plant.acting(&b);
        assert!(before.thrust[0] > 3.0 && before.thrust[0] < 4.0, "{name}: mid-lag {:?}", before.thrust);
        change_payload(plant.as_mut(), &PayloadChange::Grasp(payload));
        assert_eq!(plant.acting(&b), before, "{name}: the grasp reset the motors");
        change_payload(plant.as_mut(), &PayloadChange::Release);
        assert_eq!(plant.acting(&b), before, "{name}: the release reset the motors");
    }
}

#[test]
fn without_a_motor_section_the_command_acts_at_once() {
    let vehicle = Vehicle::paper();
    assert_eq!(vehicle.motor_time_constant(), None);
    for (name, mut plant, _) in quadcog_tests::every_model(&vehicle) {
        plant.set_state(&BodyState::at_rest_level());
        plant.advance(&Input::still_air(loads(3.0)), TS);
        assert_eq!(plant.acting(&loads(4.0)), loads(4.0), "{name}");
    }
}

/// `docs/effects.md` holds the table `quadcog effects` writes today: the
/// claims' metrics of the paper scenario with and without each effect.
#[test]
fn the_effects_doc_holds_the_table_the_study_writes() {
    let scenario = quadcog_models::resolve("paper-payload-0.2kg").unwrap();
    let effects = Vehicle::load(quadcog_scenario::fixtures_dir().join("vehicles/paper-all-effects.toml"))
        .expect("the shipped vehicle with every effect");
    let study = quadcog_control_studies::effects::measure(&scenario, &effects).expect("every variant flies");
    let table = quadcog_report::effects::effects_table(&study);
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/effects.md");
    let doc = std::fs::read_to_string(&path).unwrap();
    assert!(
        doc.contains(table.trim()),
        "docs/effects.md does not hold today's table; regenerate with \
         `cargo run --release -p quadcog -- effects --out out/effects` and paste it:\n{table}"
    );
    // The study measures something: the lag raises the altitude overshoot,
    // the drag shortens the drift, the wind tilts the vehicle without payload.
    let row = |payload: bool, name: &str| {
        study.runs.iter().find(|r| r.payload == payload && r.variant.name == name).expect("every variant")
    };
    assert!(
        row(true, "motor lag").metrics.altitude.overshoot > row(true, "paper").metrics.altitude.overshoot
    );
    assert!(row(true, "drag, still air").drift().0 < row(true, "paper").drift().0);
    assert!(
        row(false, "drag, wind").metrics.pitch_initial_peak > row(false, "paper").metrics.pitch_initial_peak
    );
}
