//! Every check passes on every shipped vehicle and fails on a vehicle built
//! to break it: a flipped reaction, two rotors swapped, rotors renumbered,
//! a rotor turned, hover beyond the limit, the CoG outside the polygon, the
//! yaw-gear error of Menagerie's Skydio X2, a stated spin that contradicts
//! the reaction sign.

use std::path::Path;

use nalgebra::Vector3;
use quadcog_controller::ControllerConfig;
use quadcog_conventions::{Check, Conventions, Layout, RotorLayout, check};
use quadcog_vehicle::{RotorAction, Spin, Vehicle, VehicleSpec};

/// The hover commands against the closed form `(m g / 4 - b) / a`, relative:
/// a 4x4 inverse of order-one entries, a few ulps.
const HOVER_RELATIVE: f64 = 1e-12;

fn fixtures() -> &'static Path {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../../fixtures"))
}

fn judged(vehicle: &Vehicle) -> Conventions {
    let config = ControllerConfig::paper(vehicle);
    check(&Layout::of(vehicle, config.gravity()), Some(&config))
}

fn edited(edit: impl FnOnce(&mut VehicleSpec)) -> Vehicle {
    let mut spec = Vehicle::paper().spec().clone();
    edit(&mut spec);
    Vehicle::from_spec(&spec, Path::new("<edited>")).expect("valid")
}

fn finding(c: &Conventions, check: Check) -> &quadcog_conventions::Finding {
    c.findings.iter().find(|f| f.check == check).expect("every check reports")
}

/// The problems of `check`, asserted to be there and each one line.
fn failed(c: &Conventions, check: Check) -> String {
    let f = finding(c, check);
    assert!(!f.holds, "{:?} holds: {}", check, c.text());
    assert!(!f.problems.is_empty());
    for p in &f.problems {
        assert!(!p.contains('\n'), "{p}");
    }
    f.problems.join(" | ")
}

#[test]
fn every_shipped_vehicle_holds_every_convention() {
    let mut vehicles: Vec<Vehicle> =
        ["paper", "paper-drag", "paper-lagged", "paper-all-effects", "crazyflie2-plus"]
            .iter()
            .map(|v| Vehicle::load(fixtures().join(format!("vehicles/{v}.toml"))).expect("shipped"))
            .collect();
    let paper = Vehicle::paper();
    vehicles.push(paper.with_payload(&quadcog_testkit::paper_payload(0.2)));
    vehicles.push(paper.with_payload(&quadcog_testkit::lateral_payload()));
    vehicles.push(quadcog_testkit::turned_vehicle());
    for vehicle in &vehicles {
        let c = judged(vehicle);
        assert!(c.holds(), "{}: {}", vehicle.name(), c.text());
        assert!(c.findings.iter().all(|f| f.holds), "{}: the mixer fits too: {}", vehicle.name(), c.text());
        assert_eq!(c.allocation.rank, 4);
        assert!(c.preflight_lines().is_empty());
        let hover = c.hover.as_ref().expect("solved");
        assert!(hover.feasible && hover.margins.iter().all(|[up, down]| *up > 0.0 && *down > 0.0));
    }
    // The paper vehicle hovers with every motor at one voltage: m g / 4 = a v + b.
    let c = judged(&paper);
    let act = paper.actuator();
    let v = (paper.mass_properties().mass * 9.81 / 4.0 - act.b) / act.a;
    for u in &c.hover.as_ref().expect("solved").commands {
        assert!((u - v).abs() <= HOVER_RELATIVE * v, "{u} vs {v}");
    }
    // A lateral payload: thrust also rolls and pitches about the CoG, named.
    let lateral = judged(&paper.with_payload(&quadcog_testkit::lateral_payload()));
    assert!(
        finding(&lateral, Check::Mixer).summary.contains("which the integrators trim"),
        "{}",
        lateral.text()
    );
}

#[test]
fn a_flipped_reaction_fails_the_spin_and_the_mixer_names_it() {
    let flipped = edited(|s| s.rotors[2].reaction_sign = 1.0);
    let c = judged(&flipped);
    let spin = failed(&c, Check::Spin);
    assert!(spin.contains("neighbours and turn the body the same way"), "{spin}");
    assert!(!c.holds());
    // Yaw can still be commanded (the matrix keeps rank 4), but the
    // mixer's yaw command now pitches and changes thrust.
    assert!(finding(&c, Check::Allocation).holds);
    let mixer = failed(&c, Check::Mixer);
    assert!(
        mixer.contains("rotor 3 turns the body +1 where the mixer takes rotor 3's reaction sign as -1"),
        "{mixer}"
    );
    assert!(c.preflight_lines().iter().any(|l| l.starts_with("FAIL spin: ")));
    // All four alike: yaw follows thrust, the matrix loses a rank.
    let alike = edited(|s| s.rotors.iter_mut().for_each(|r| r.reaction_sign = -1.0));
    let c = judged(&alike);
    assert!(failed(&c, Check::Spin).contains("all four rotors turn the body the same way"));
    let allocation = failed(&c, Check::Allocation);
    assert!(allocation.contains("yaw cannot be commanded without thrust"), "{allocation}");
    assert_eq!(c.allocation.rank, 3);
    assert!(!c.allocation.commandable.contains(&"yaw") && c.allocation.commandable.contains(&"roll"));
}

#[test]
fn rotors_in_another_order_fail_the_mixer_not_the_vehicle() {
    // Renumbered: rotor 1 is the right one, rotor 2 the front one, each
    // with its own reaction sign. A sound vehicle, the mixer misfits.
    let renumbered = edited(|s| {
        let (a, b) = (s.rotors[0].joint, s.rotors[1].joint);
        let (sa, sb) = (s.rotors[0].reaction_sign, s.rotors[1].reaction_sign);
        s.rotors[0].joint = b;
        s.rotors[1].joint = a;
        s.rotors[0].reaction_sign = sb;
        s.rotors[1].reaction_sign = sa;
        for r in &mut s.rotors {
            r.motor = None;
            r.propeller = None;
        }
    });
    let c = judged(&renumbered);
    assert!(c.holds(), "the vehicle itself is sound: {}", c.text());
    let mixer = failed(&c, Check::Mixer);
    assert!(mixer.contains("a roll command also pitches by"), "{mixer}");
    assert!(mixer.contains("rotor 1 sits at -90 degrees about the rotors' centre, where the mixer puts rotor 1 (front, +x, 0 degrees)"), "{mixer}");
    assert!(c.preflight_lines().iter().all(|l| l.starts_with("note mixer: ")));
    // Swapped points, signs kept: the same-spin rotors become neighbours.
    let swapped = edited(|s| {
        let (a, b) = (s.rotors[0].joint, s.rotors[1].joint);
        s.rotors[0].joint = b;
        s.rotors[1].joint = a;
        for r in &mut s.rotors {
            r.motor = None;
            r.propeller = None;
        }
    });
    let c = judged(&swapped);
    assert!(failed(&c, Check::Spin).contains("rotors 2 and 4 are neighbours"), "{}", c.text());
}

/// An X with Menagerie's Skydio X2's yaw gears before its fix: the rotors
/// on each side spin the same way, so yaw and roll are one row.
fn x_layout(signs: [f64; 4]) -> Layout {
    let points = [(-0.14, -0.18), (-0.14, 0.18), (0.14, 0.18), (0.14, -0.18)];
    Layout {
        name: "x".into(),
        mass: 1.325,
        p_OC_B: Vector3::new(0.0, 0.0, 0.0),
        gravity: 9.81,
        unit: "N".into(),
        rotors: (0..4)
            .map(|i| RotorLayout {
                label: format!("rotor {}", i + 1),
                number: i + 1,
                action: RotorAction {
                    p_OJ_B: Vector3::new(points[i].0, points[i].1, 0.05),
                    n_B: Vector3::z(),
                    a: 1.0,
                    b: 0.0,
                    c: 0.0201 * signs[i],
                    d: 0.0,
                    range: [0.0, 13.0],
                },
                spin: None,
            })
            .collect(),
    }
}

#[test]
fn the_x2_yaw_gear_error_is_named_with_its_rotors() {
    let fixed = check(&x_layout([-1.0, 1.0, -1.0, 1.0]), None);
    assert!(fixed.holds(), "{}", fixed.text());
    let broken = check(&x_layout([-1.0, 1.0, 1.0, -1.0]), None);
    let allocation = failed(&broken, Check::Allocation);
    assert!(
        allocation.contains("yaw cannot be commanded without roll: rotors 2 and 3 spin the same way on the same side (left, +y); rotors 1 and 4 spin the same way on the same side (right, -y)"),
        "{allocation}"
    );
    assert_eq!(broken.allocation.rank, 3);
    assert_eq!(broken.allocation.commandable, ["thrust", "pitch"]);
    assert!(failed(&broken, Check::Spin).contains("rotors 1 and 4 are neighbours"));
    assert!(failed(&broken, Check::Hover).contains("singular"));
    // Under the paper's "+" mixer an X does not fit, and it says where.
    let config = ControllerConfig::paper(&Vehicle::paper());
    let x = check(&x_layout([-1.0, 1.0, -1.0, 1.0]), Some(&config));
    assert!(x.holds() && !finding(&x, Check::Mixer).holds);
}

#[test]
fn a_turned_rotor_fails_the_thrust_axes() {
    let mut layout = Layout::of(&Vehicle::paper(), 9.81);
    let tilt = 5f64.to_radians();
    layout.rotors[1].action.n_B = Vector3::new(tilt.sin(), 0.0, tilt.cos());
    let c = check(&layout, None);
    let axes = failed(&c, Check::ThrustAxes);
    assert!(axes.contains("rotor 2's thrust axis is 5 degrees from rotor 1's"), "{axes}");
    layout.rotors[1].action.n_B = -Vector3::z();
    assert!(failed(&check(&layout, None), Check::ThrustAxes).contains("rotor 2 thrusts down"));
    // All four leaning alike: parallel, but not along z.
    for r in &mut layout.rotors {
        r.action.n_B = Vector3::new(0.0, tilt.sin(), tilt.cos());
    }
    assert!(failed(&check(&layout, None), Check::ThrustAxes).contains("every thrust axis leans 5 degrees"));
}

#[test]
fn hover_beyond_the_limit_and_a_cog_outside_the_polygon_fail() {
    let paper = Vehicle::paper();
    let mut heavy = Layout::of(&paper, 9.81);
    heavy.mass *= 3.0;
    let c = check(&heavy, None);
    let hover = failed(&c, Check::Hover);
    assert!(hover.contains("hover needs") && hover.contains("above its range [0, 11.1] V"), "{hover}");
    assert!(finding(&c, Check::Cog).holds);
    let mut aside = Layout::of(&paper, 9.81);
    aside.p_OC_B = Vector3::new(0.35, 0.0, 0.0);
    let c = check(&aside, None);
    let cog = failed(&c, Check::Cog);
    assert!(cog.contains("lies 0.0459619 m outside the rotors' polygon"), "{cog}"); // (0.35 - 0.285) / sqrt 2
    assert!(failed(&c, Check::Hover).contains("below its range"), "{}", c.text());
    // Just inside: the margin to the nearest edge.
    aside.p_OC_B = Vector3::new(0.1, 0.0, 0.0);
    assert!(finding(&check(&aside, None), Check::Cog).holds);
}

#[test]
fn a_stated_spin_must_agree_with_the_reaction_sign() {
    let agrees = edited(|s| {
        s.rotors[0].spin = Some(Spin::Ccw);
        s.rotors[1].spin = Some(Spin::Cw);
    });
    assert!(judged(&agrees).holds());
    let contradicts = edited(|s| s.rotors[0].spin = Some(Spin::Cw));
    let spin = failed(&judged(&contradicts), Check::Spin);
    assert!(spin.contains("rotor 1 spins clockwise (seen from above) but its reaction sign is -1"), "{spin}");
}

/// Found by the generated MJCF files' long campaign (docs/robustness.md):
/// a gear of 1e300 beside gears of 1 made `check` hang in the SVD, which
/// iterated without a bound. Now the check ends, and says why.
#[test]
fn an_absurd_gain_ends_the_check_with_a_failure_not_a_hang() {
    let mut layout = Layout::of(&Vehicle::paper(), 9.81);
    layout.rotors[1].action.n_B = Vector3::new(1.0, -2.6e-300, 0.0);
    layout.rotors[1].action.a = 1e300;
    let c = check(&layout, Some(&ControllerConfig::paper(&Vehicle::paper())));
    assert!(!c.holds(), "{}", c.text());
    layout.rotors[1].action.a = f64::INFINITY;
    let allocation = failed(&check(&layout, None), Check::Allocation);
    assert!(allocation.contains("cannot be decomposed: it has a non-finite entry"), "{allocation}");
}
