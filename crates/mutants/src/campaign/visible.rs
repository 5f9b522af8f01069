use super::*;

/// A payload coordinate smaller than this (1 mm) moves the CoG by under
/// 0.1 mm: its relative slip is too small a moment to show in a short case.
pub const VISIBLE_OFFSET: f64 = 1e-3;

/// A steady wind component (m/s), a drag area (m^2) and a rotor drag (s/m)
/// under these make drags of under ~1e-2 N, whose 1e-4 slip moves the
/// short case by less than its bands can show; over them, the drag's
/// numbers act from t = 0 like the masses.
pub const VISIBLE_WIND: f64 = 1.0;

/// See [`VISIBLE_WIND`].
pub const VISIBLE_AREA: f64 = 0.01;

/// See [`VISIBLE_WIND`].
pub const VISIBLE_ROTOR_DRAG: f64 = 0.005;

/// The numbers a case may slip, from every family, each one that acts once
/// the case's doublets have moved every axis: masses (the controller's
/// nominal mass meets the true weight at once), the motors' and
/// propellers' masses, the centre's inertias (each axis has a doublet), the
/// motors' radial positions and the joints' in-plane coordinates (their
/// moments), the payload's mass and lever arm in x and y while it is
/// aboard from the start, the drag's numbers where the wind makes them act.
/// The joints' z cannot be seen (the thrust acts along it:
/// docs/cross-validation.md). For the paper's vehicle, which the default
/// envelope flies.
pub fn visible_numbers(s: &Scenario) -> Vec<String> {
    visible_numbers_in(Envelope::Paper, s)
}

/// [`visible_numbers`] of a case of `envelope`: the Crazyflie's one part,
/// its mass and its tensor's diagonal, in place of the paper's parts.
pub fn visible_numbers_in(envelope: Envelope, s: &Scenario) -> Vec<String> {
    let part = |name: String, n: PartNumber| Number::Part(name, n);
    let mut out = Vec::new();
    match envelope {
        Envelope::Paper => {
            out.push(part("centre".into(), PartNumber::Mass));
            out.extend((1..=4).map(|i| part(format!("motor-{i}"), PartNumber::Mass)));
            out.extend((1..=4).map(|i| part(format!("propeller-{i}"), PartNumber::Mass)));
            out.extend((0..3).map(|i| part("centre".into(), PartNumber::Inertia(i))));
            out.push(part("motor-1".into(), PartNumber::Position(0)));
            out.push(part("motor-2".into(), PartNumber::Position(1)));
        }
        Envelope::Crazyflie => {
            out.push(part("base_link".into(), PartNumber::Mass));
            out.extend(["ixx", "iyy", "izz"].map(|k| part("base_link".into(), PartNumber::InertiaTensor(k))));
        }
    }
    let e = envelope.ranges();
    out.extend([(1, 0), (2, 1), (3, 0), (4, 1)].map(|(r, i)| Number::RotorJoint(r, i)));
    if let Some(p) = s.payload() {
        out.push(Number::PayloadMass);
        let l = p.p_OL_B();
        out.extend((0..2).filter(|&i| l[i].abs() > VISIBLE_OFFSET).map(Number::PayloadPosition));
    }
    if let Some(a) = s.vehicle().aero() {
        let w = s.wind().steady_G();
        if a.rotor_drag > e.visible_rotor_drag && w.xy().amax() > e.visible_wind {
            out.push(Number::RotorDrag);
        }
        out.extend(
            (0..3)
                .filter(|&i| a.drag_area[i] > e.visible_area && w[i].abs() > e.visible_wind)
                .map(Number::DragArea),
        );
    }
    out.iter().map(Number::to_string).collect()
}
