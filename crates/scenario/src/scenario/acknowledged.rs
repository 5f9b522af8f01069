use super::*;

/// The `[implausible]` acknowledgements of a file, checked.
#[derive(Debug, Clone, Default, PartialEq)]
pub(super) struct Acknowledged(pub(super) std::collections::BTreeMap<String, String>);

impl Acknowledged {
    pub(super) fn new(
        f: &Fields<'_>,
        table: &std::collections::BTreeMap<String, String>,
        registry: &Registry,
    ) -> Result<Self, FieldError> {
        let fields = plausible::fields(registry);
        for (field, reason) in table {
            let key = format!("implausible.{field}");
            if !fields.contains(field) {
                // The list is two dozen names long: the nearest is said.
                let nearest = fields
                    .iter()
                    .min_by_key(|known| strsim::levenshtein(known, field))
                    .map_or(String::new(), |n| format!("; the nearest is {n:?}"));
                return Err(
                    f.invalid(&key, format!("names no bounded field (of the {}{nearest})", fields.len()))
                );
            }
            f.not_blank(&key, reason)?;
        }
        Ok(Self(table.clone()))
    }

    /// Ok if `ok`, or if the file acknowledges `field`; else the error
    /// says what is implausible and how to acknowledge it.
    pub(super) fn check(
        &self,
        f: &Fields<'_>,
        field: &str,
        ok: bool,
        problem: impl FnOnce() -> String,
    ) -> Result<(), FieldError> {
        self.check_as(f, field, field, ok, problem)
    }

    /// [`Acknowledged::check`] of `field` acknowledged as `key` (one key
    /// for a list's elements: `events`, `wind`).
    pub(super) fn check_as(
        &self,
        f: &Fields<'_>,
        field: &str,
        key: &str,
        ok: bool,
        problem: impl FnOnce() -> String,
    ) -> Result<(), FieldError> {
        if ok || self.0.contains_key(key) {
            return Ok(());
        }
        Err(f.invalid(
            field,
            format!(
                "{}; if that is meant, say why in the file: [implausible] \"{key}\" = \"...\"",
                problem()
            ),
        ))
    }
}

/// A payload `p` aboard `vehicle` (without its own payload) as a scenario
/// file's payload is checked: within the vehicle's plausible reach of O and
/// no heavier than its rotors can lift with it (each unless `acknowledged`).
/// What a file's `[payload]`, `sweep`'s heaviest and `linearise`'s masses
/// all pass, the composite then checked a rigid body
/// ([`Vehicle::composite_problem`]); `f` names where it came from.
pub(super) fn payload_plausible(
    vehicle: &Vehicle,
    p: &Payload,
    acknowledged: &Acknowledged,
    f: &Fields<'_>,
) -> Result<(), ScenarioError> {
    let reach = vehicle.plausible_reach();
    // Scaled by its largest component first: 1e300 m squared is inf.
    let p_OL_B = p.p_OL_B();
    let scale = p_OL_B.amax();
    let distance = if scale > 0.0 { scale * (p_OL_B / scale).norm() } else { 0.0 };
    acknowledged.check(f, Number::PayloadPosition(0).field(), distance <= reach, || {
        format!(
            "{} m from O is more than {} arm lengths ({} m)",
            short(distance),
            plausible::REACH_ARM_LENGTHS,
            short(reach)
        )
    })?;
    let a = vehicle.actuator();
    let full = quadcog_vehicle::ROTOR_COUNT as f64 * (a.a * a.v_max + a.b) / STANDARD_GRAVITY;
    let own = vehicle.nominal_mass_properties().mass;
    // A vehicle its rotors cannot lift is the vehicle's fault, not
    // the payload's.
    if own >= full {
        return Err(f
            .invalid(
                "vehicle",
                format!(
                    "{}: its mass {} kg is more than its rotors can lift ({} kg at full voltage)",
                    vehicle.origin().display(),
                    short(own),
                    short(full)
                ),
            )
            .into());
    }
    let lift = full - own;
    acknowledged.check(f, Number::PayloadMass.field(), p.mass() <= lift, || {
        format!(
            "{} kg is more than the rotors can lift with the vehicle ({} kg at full voltage)",
            short(p.mass()),
            short(lift)
        )
    })?;
    Ok(())
}
