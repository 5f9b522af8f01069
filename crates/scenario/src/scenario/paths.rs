//! A scenario's path (`[reference] path`), checked: finite, positive
//! sizes and times, waypoints in time order, a flip of at least ten
//! ticks, and plausible in reach.

use super::*;

/// The path of `spec`, checked, on the tick grid of `ts`: positions
/// within [`plausible::MAX_ALTITUDE_STEP`] of O's start (one key,
/// `reference`, acknowledges a larger one), sizes and periods positive,
/// times not negative, waypoints in increasing time.
pub(super) fn path(
    f: &Fields<'_>,
    ack: &Acknowledged,
    spec: &PathSpec,
    ts: f64,
) -> Result<FlightPath, FieldError> {
    let field = "reference.path";
    let at = |name: &str| format!("{field}.{name}");
    let reach = |name: &str, p: [f64; 3]| -> Result<Vector3<f64>, FieldError> {
        for (i, x) in p.iter().enumerate() {
            f.finite(&format!("{}[{i}]", at(name)), *x)?;
        }
        let v = Vector3::from(p);
        let most = plausible::MAX_ALTITUDE_STEP;
        ack.check_as(f, &at(name), "reference", v.amax() <= most, || {
            format!("{} m from O's start is more than {} m", short(v.amax()), short(most))
        })?;
        Ok(v)
    };
    let time = |name: &str, t: f64| f.finite(&at(name), t).and_then(|t| f.non_negative(&at(name), t));
    let kind = match spec {
        PathSpec::Circle { centre, radius, period, start } => PathKind::Circle {
            centre: reach("centre", *centre)?,
            radius: f.positive(&at("radius"), *radius)?,
            period: f.positive(&at("period"), *period)?,
            start: time("start", *start)?,
        },
        PathSpec::FigureEight { centre, radius, period, start } => PathKind::FigureEight {
            centre: reach("centre", *centre)?,
            radius: f.positive(&at("radius"), *radius)?,
            period: f.positive(&at("period"), *period)?,
            start: time("start", *start)?,
        },
        PathSpec::MinimumJerk { waypoints } => {
            if waypoints.is_empty() {
                return Err(f.invalid(&at("waypoints"), "a minimum-jerk path needs at least one waypoint"));
            }
            let mut out: Vec<Waypoint> = Vec::with_capacity(waypoints.len());
            for (i, w) in waypoints.iter().enumerate() {
                let name = format!("waypoints[{i}]");
                let when = time(&format!("{name}.at"), w.at)?;
                if let Some(last) = out.last().filter(|last| when <= last.at) {
                    return Err(f.invalid(
                        &at(&format!("{name}.at")),
                        format!(
                            "{} s is not after the waypoint before it ({} s)",
                            short(when),
                            short(last.at)
                        ),
                    ));
                }
                out.push(Waypoint { at: when, position: reach(&format!("{name}.position"), w.position)? });
            }
            PathKind::MinimumJerk { waypoints: out }
        }
        PathSpec::Flip { position, start, duration, thrust } => {
            // A turn in fewer ticks than this is no longer a reference
            // the loop can follow: the attitude would move by more than a
            // radian a tick.
            const MIN_FLIP_TICKS: f64 = 10.0;
            let duration = f.positive(&at("duration"), *duration)?;
            if duration < MIN_FLIP_TICKS * ts {
                return Err(f.invalid(
                    &at("duration"),
                    format!(
                        "{} s is fewer than {MIN_FLIP_TICKS} controller periods ({} s)",
                        short(duration),
                        short(MIN_FLIP_TICKS * ts)
                    ),
                ));
            }
            PathKind::Flip {
                position: reach("position", *position)?,
                start: time("start", *start)?,
                duration,
                thrust: f.positive(&at("thrust"), *thrust)?,
            }
        }
    };
    Ok(FlightPath { kind, ts })
}
