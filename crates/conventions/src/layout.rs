use super::*;

/// One rotor as the checks see it, in {B}.
#[derive(Debug, Clone, PartialEq)]
pub struct RotorLayout {
    /// How messages name it: `rotor 1`, or with its site.
    pub label: String,
    /// Its number in motor order, 1-based.
    pub number: usize,
    /// How it acts.
    pub action: RotorAction,
    /// The propeller's spin, seen from above, where the file states it.
    pub spin: Option<Spin>,
}

/// What the checks need of a vehicle.
#[derive(Debug, Clone, PartialEq)]
pub struct Layout {
    /// The vehicle's name.
    pub name: String,
    /// Its total mass, kg.
    pub mass: f64,
    /// Its CoG C from O, in {B}, m.
    pub p_OC_B: Vector3<f64>,
    /// Gravity, m/s^2.
    pub gravity: f64,
    /// The unit of the command (`V` for a quadcog vehicle).
    pub unit: String,
    /// The rotors in motor order.
    pub rotors: Vec<RotorLayout>,
}

impl Layout {
    /// The layout of a validated vehicle (its payload, if any, aboard):
    /// every thrust along +z of {B}, one actuator for all four, the
    /// reaction signs and any `spin` its file states.
    pub fn of(vehicle: &Vehicle, gravity: f64) -> Self {
        let act = vehicle.actuator();
        let mp = vehicle.mass_properties();
        let rotors = vehicle
            .rotors()
            .iter()
            .map(|r| RotorLayout {
                label: format!("rotor {}", r.index),
                number: r.index,
                action: RotorAction {
                    p_OJ_B: r.p_OJ_B,
                    n_B: Vector3::z(),
                    a: act.a,
                    b: act.b,
                    c: r.reaction_sign * act.c,
                    d: r.reaction_sign * act.d,
                    range: [act.v_min, act.v_max],
                },
                spin: vehicle.spec().rotors.iter().find(|s| s.index as usize == r.index).and_then(|s| s.spin),
            })
            .collect();
        Self {
            name: vehicle.name().to_owned(),
            mass: mp.mass,
            p_OC_B: mp.p_OC_B,
            gravity,
            unit: "V".into(),
            rotors,
        }
    }
}
