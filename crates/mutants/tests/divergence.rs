//! A mutant that diverges is stopped with the time and the channel.

use quadcog_harness::{Run, RunError};
use quadcog_mutants::Mutant;
use quadcog_plant::BodyState;

#[test]
fn flipped_reaction_sign_diverges_naming_the_rate_and_a_time_in_the_run() {
    let scenario = quadcog_models::resolve("paper-payload-0.2kg").unwrap();
    // A flipped reaction-torque sign turns the yaw loop into positive
    // feedback (e-folding time ~30 ms with the paper's yaw gains): a yaw
    // error at rounding level grows to a clamped spin-up within about a
    // second, so *when* it starts depends on the rounding of the run
    // (measured: 12.6 s with the body-frame integration, 10.9 s with the
    // principal-axes one). The error must name the rate and a time inside
    // the run.
    let err = Run::record(
        Mutant::FlippedReactionSign.build(&scenario).as_mut(),
        &scenario,
        &BodyState::at_rest_level(),
        &mut |_| {},
    )
    .completed()
    .unwrap_err();
    let RunError::Diverged { time, channel, value, .. } = &err else { panic!("{err}: not a divergence") };
    assert!(*time > 0.0 && *time < 20.0, "{err}");
    assert_eq!(*channel, "norm(w_GB)", "{err}");
    assert!(*value > scenario.limits().max_rate, "{err}");
    let message = err.to_string();
    assert!(message.contains("at t = ") && message.contains("limits.max_rate"), "{message}");
}
