use super::*;

/// Runs case `case` of campaign `seed` with a slip of `size`: the verdict
/// with the models as they are, then with the slip, re-running only the
/// runs that fly the slipped model (the others are the same runs). A panic
/// is recorded as [`Found::Crashed`] (the default hook has printed it), so
/// that one defect does not cost a shard its other cases.
pub fn run_case(seed: u64, case: &Case, size: f64, registry: &Arc<Registry>) -> Record {
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| judge_case(seed, case, size, registry)))
        .unwrap_or_else(|payload| {
            let message = payload
                .downcast_ref::<&str>()
                .map(|s| (*s).to_owned())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "a panic without a message".into());
            Record { case: case.clone(), found: Found::Crashed(message) }
        })
}

fn judge_case(seed: u64, case: &Case, size: f64, registry: &Arc<Registry>) -> Record {
    let refused = case.refusals(seed, registry);
    let fleet = Arc::new(registry.leaving_out(&refused.iter().map(|(m, _)| *m).collect::<Vec<_>>()));
    if fleet.engines().is_empty() {
        let why = refused.into_iter().map(|(_, why)| why).collect::<Vec<_>>().join("; ");
        return Record { case: case.clone(), found: Found::Refused(why) };
    }
    let scenario = match case.scenario(seed, &fleet) {
        Ok(s) => s,
        Err(e) => return Record { case: case.clone(), found: Found::Invalid(e) },
    };
    let mut flights = Flights::fly(&scenario, &verdict_runs(scenario.registry()), &|_, _| {});
    let correct = flights.refined_verdict(&scenario, MAX_LEVELS, &|_, _| {});
    if let Some(e) = flights.engine_fault() {
        return Record { case: case.clone(), found: Found::EngineFailed(e.to_string()) };
    }
    let correct = Judged::of(&correct);
    let slip = case.slip(&scenario, size);
    let slipped = match slip.apply(&scenario) {
        Ok(s) => s,
        Err(e) => return Record { case: case.clone(), found: Found::Invalid(e.to_string()) },
    };
    // The slipped copy may ask what the engine cannot fly (a slipped
    // inertia past the triangle inequality, for an engine of physical
    // vehicles only).
    if let Some(why) = slipped.refusal(slip.model) {
        return Record { case: case.clone(), found: Found::Refused(why) };
    }
    let mut slipped_flights = flights.slipped(&slipped, slip.model);
    let slipped_verdict = slipped_flights.refined_verdict(&slipped, MAX_LEVELS, &|_, _| {});
    if let Some(e) = slipped_flights.engine_fault() {
        return Record { case: case.clone(), found: Found::EngineFailed(e.to_string()) };
    }
    let slipped_verdict = Judged::of(&slipped_verdict);
    Record {
        case: case.clone(),
        found: Found::Judged {
            slip: SlipRecord { model: slip.model, path: slip.path, factor: slip.factor },
            correct: Box::new(correct),
            slipped: Box::new(slipped_verdict),
            left_out: refused.into_iter().map(|(model, why)| LeftOut { model, why }).collect(),
        },
    }
}
