//! An [`Mjcf`] as the vehicle description, where the schema can hold it.

use super::*;

impl Mjcf {
    /// The vehicle description, refused in one line where the schema
    /// cannot carry the file: not four rotors, a thrust not along +z of
    /// {B}, rotors with different gains, ranges or lags. `--like`'s
    /// `[aero]` is used when the file has none of its own.
    pub fn to_spec(&self, origin: &str, like_aero: Option<AeroSpec>) -> Result<VehicleSpec, InteropError> {
        self.four_alike(origin)?;
        let first = &self.rotors[0];
        let sign = first.action.c.signum();
        let rotors = self
            .rotors
            .iter()
            .enumerate()
            .map(|(i, r)| RotorSpec {
                index: i as u32 + 1,
                joint: r.action.p_OJ_B.into(),
                reaction_sign: r.action.c.signum(),
                spin: None,
                motor: None,
                propeller: None,
            })
            .collect();
        let sites: Vec<&str> = self.rotors.iter().map(|r| r.site.as_str()).collect();
        Ok(VehicleSpec {
            name: self.model.clone(),
            description: format!(
                "Imported from {origin} (MJCF model '{}', body '{}') by quadcog import, rotors at the sites {} in motor order.",
                self.model,
                self.body,
                sites.join(", ")
            ),
            parts: self.parts.clone(),
            rotors,
            actuator: Actuator {
                a: first.action.a,
                b: first.action.b,
                c: first.action.c.abs(),
                d: first.action.d * sign,
                v_min: first.action.range[0],
                v_max: first.action.range[1],
            },
            motor: first.time_constant.map(|time_constant| MotorSpec { time_constant }),
            aero: self.aero.or(like_aero),
            implausible: BTreeMap::new(),
        })
    }

    /// Four rotors, each thrusting along +z of {B} with a reaction moment,
    /// and all four with one actuator's law, range and lag: what the
    /// vehicle schema can hold.
    fn four_alike(&self, origin: &str) -> Result<(), InteropError> {
        let error = |element: String, problem: String| InteropError::element(origin, element, problem);
        if self.rotors.len() != 4 {
            let sites: Vec<&str> = self.rotors.iter().map(|r| r.site.as_str()).collect();
            return Err(error(
                "<actuator>".into(),
                format!(
                    "drives {} ({}): a quadrotor has four, each a thrust on a site",
                    counted(self.rotors.len(), "rotor", "rotors"),
                    if sites.is_empty() { "none".to_owned() } else { sites.join(", ") }
                ),
            ));
        }
        let first = &self.rotors[0];
        for (i, r) in self.rotors.iter().enumerate() {
            let what = format!("rotor {} (site '{}')", i + 1, r.site);
            if (r.action.n_B - Vector3::z()).amax() > MJCF_AXIS_TOLERANCE {
                return Err(error(
                    what,
                    format!(
                        "thrusts along {} of {{B}}: the vehicle schema carries thrust along +z of {{B}} only (`quadcog check` judges the file as it is)",
                        shorts(r.action.n_B.as_slice())
                    ),
                ));
            }
            if r.action.c == 0.0 {
                return Err(error(
                    what,
                    "has no reaction moment about its axis: its yaw gear is 0, so yaw cannot be commanded"
                        .into(),
                ));
            }
            let same = r.action.a == first.action.a
                && r.action.b == first.action.b
                && r.action.c.abs() == first.action.c.abs()
                && r.action.d * r.action.c.signum() == first.action.d * first.action.c.signum();
            if !same {
                return Err(error(
                    what,
                    format!(
                        "F = {} u + {}, M = {} u + {} differs from rotor 1's F = {} u + {}, M = {} u + {}: the vehicle schema has one actuator for all four",
                        short(r.action.a),
                        short(r.action.b),
                        short(r.action.c),
                        short(r.action.d),
                        short(first.action.a),
                        short(first.action.b),
                        short(first.action.c),
                        short(first.action.d)
                    ),
                ));
            }
            if r.action.range != first.action.range || r.time_constant != first.time_constant {
                return Err(error(
                    what,
                    format!(
                        "its control range {} or lag {:?} s differs from rotor 1's {}, {:?} s",
                        shorts(&r.action.range),
                        r.time_constant.map(short),
                        shorts(&first.action.range),
                        first.time_constant.map(short)
                    ),
                ));
            }
        }
        Ok(())
    }
}
