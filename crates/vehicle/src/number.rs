//! The vehicle's slippable numbers and their paths: the one table. A slip
//! (`--slip MODEL:PATH=FACTOR`), the detection-power probes, the
//! campaign's drawn slips and the vehicle file's optional sections all
//! name a number through [`Number`], which prints as its path and parses
//! from it.

use std::fmt;

use quadcog_input::{FieldError, Fields};

use crate::description::InertiaTensorSpec;

/// One number of a part's description.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum PartNumber {
    /// `mass`, kg.
    Mass,
    /// `inertia.I`: a principal moment about the part's CoG, kg m^2.
    Inertia(usize),
    /// `inertia_tensor.KEY`: one entry of a full tensor (one of
    /// [`InertiaTensorSpec::KEYS`]).
    InertiaTensor(&'static str),
    /// `position.I`: the part's CoG from O in {B}, m.
    Position(usize),
}

/// One number of a vehicle (or its payload) that a slip can change.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub enum Number {
    /// `part.NAME.…`: a part of the frame, or a rotor's motor or propeller
    /// body by its name.
    Part(String, PartNumber),
    /// `rotor.N.joint.I`: the propeller joint's position from O, m.
    RotorJoint(u32, usize),
    /// `rotor.N.motor.…`, `rotor.N.propeller.…`: a rotor's body.
    RotorBody(u32, RotorBody, PartNumber),
    /// `rotor.N.reaction_sign`: the sign of the rotor's reaction torque.
    ReactionSign(u32),
    /// `payload.mass`, kg.
    PayloadMass,
    /// `payload.position.I`, m.
    PayloadPosition(usize),
    /// `motor.time_constant`, s.
    MotorTimeConstant,
    /// `aero.rotor_drag`, N s/m.
    RotorDrag,
    /// `aero.drag_area.I`, m^2.
    DragArea(usize),
    /// `aero.centre_of_pressure.I`, m.
    CentreOfPressure(usize),
    /// `aero.air_density`, kg/m^3.
    AirDensity,
}

/// Which body of a rotor.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum RotorBody {
    /// `motor`.
    Motor,
    /// `propeller`.
    Propeller,
}

impl RotorBody {
    /// `motor` or `propeller`.
    pub fn name(self) -> &'static str {
        match self {
            RotorBody::Motor => "motor",
            RotorBody::Propeller => "propeller",
        }
    }
}

/// The fields of the vehicle file's optional sections (`[motor]`,
/// `[aero]`) whose plausible bounds an `[implausible]` entry may waive,
/// as the file names them: what an import carries over from the vehicle it
/// is like.
pub const BOUNDED_SECTION_FIELDS: [&str; 3] =
    ["motor.time_constant", "aero.centre_of_pressure", "aero.air_density"];

impl Number {
    /// The field of the vehicle file the number sits in, for the numbers
    /// of the optional sections (`motor.time_constant`,
    /// `aero.drag_area`, ...); the payload's in a scenario file's
    /// `[payload]`. A part's or a rotor's number has its section's name
    /// only (`part`, `rotor`): the file names parts by position in a list.
    pub const fn field(&self) -> &'static str {
        match self {
            Number::Part(..) => "part",
            Number::RotorJoint(..) | Number::RotorBody(..) | Number::ReactionSign(_) => "rotor",
            Number::PayloadMass => "payload.mass",
            Number::PayloadPosition(_) => "payload.position",
            Number::MotorTimeConstant => "motor.time_constant",
            Number::RotorDrag => "aero.rotor_drag",
            Number::DragArea(_) => "aero.drag_area",
            Number::CentreOfPressure(_) => "aero.centre_of_pressure",
            Number::AirDensity => "aero.air_density",
        }
    }

    /// The number at `path` (`part.centre.mass`, `rotor.2.joint.1`, ...);
    /// an error naming the path (origin `slip`) when it names nothing.
    pub fn parse(path: &str) -> Result<Number, FieldError> {
        let nothing = |what: &str| FIELDS.invalid(path, format!("names nothing: {what}"));
        let parts: Vec<&str> = path.split('.').collect();
        Ok(match parts.as_slice() {
            ["payload", "mass"] => Number::PayloadMass,
            ["payload", "position", i] => Number::PayloadPosition(index(path, i)?),
            ["payload", ..] => return Err(nothing("expected payload.mass or payload.position.<i>")),
            ["part", name, rest @ ..] => Number::Part((*name).to_owned(), part_number(path, rest)?),
            ["rotor", n, rest @ ..] => {
                let n: u32 =
                    n.parse().map_err(|_| FIELDS.invalid(path, format!("no rotor with index {n}")))?;
                match rest {
                    ["joint", i] => Number::RotorJoint(n, index(path, i)?),
                    ["motor", what @ ..] => Number::RotorBody(n, RotorBody::Motor, part_number(path, what)?),
                    ["propeller", what @ ..] => {
                        Number::RotorBody(n, RotorBody::Propeller, part_number(path, what)?)
                    }
                    ["reaction_sign"] => Number::ReactionSign(n),
                    _ => {
                        return Err(nothing(
                            "expected joint.<i>, motor.<field>, propeller.<field> or reaction_sign",
                        ));
                    }
                }
            }
            ["motor", "time_constant"] => Number::MotorTimeConstant,
            ["aero", "rotor_drag"] => Number::RotorDrag,
            ["aero", "drag_area", i] => Number::DragArea(index(path, i)?),
            ["aero", "centre_of_pressure", i] => Number::CentreOfPressure(index(path, i)?),
            ["aero", "air_density"] => Number::AirDensity,
            ["aero", ..] => {
                return Err(nothing(
                    "expected aero.rotor_drag, aero.drag_area.<i>, aero.centre_of_pressure.<i> or \
                     aero.air_density",
                ));
            }
            _ => {
                return Err(nothing(
                    "paths start with part., rotor., payload., aero. or motor.time_constant",
                ));
            }
        })
    }
}

const FIELDS: Fields<'static> = Fields::new("slip");

fn index(path: &str, text: &str) -> Result<usize, FieldError> {
    match text.parse::<usize>() {
        Ok(i) if i < 3 => Ok(i),
        _ => Err(FIELDS.invalid(path, format!("{text:?} is not an index 0..3"))),
    }
}

fn part_number(path: &str, what: &[&str]) -> Result<PartNumber, FieldError> {
    Ok(match what {
        ["mass"] => PartNumber::Mass,
        ["inertia", i] => PartNumber::Inertia(index(path, i)?),
        ["inertia_tensor", key] => {
            PartNumber::InertiaTensor(InertiaTensorSpec::KEYS.into_iter().find(|k| k == key).ok_or_else(
                || FIELDS.invalid(path, format!("{key:?} is not one of {:?}", InertiaTensorSpec::KEYS)),
            )?)
        }
        ["position", i] => PartNumber::Position(index(path, i)?),
        _ => {
            return Err(FIELDS.invalid(
                path,
                "names nothing: expected mass, inertia.<i>, inertia_tensor.<entry> or position.<i>",
            ));
        }
    })
}

impl fmt::Display for PartNumber {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            PartNumber::Mass => f.write_str("mass"),
            PartNumber::Inertia(i) => write!(f, "inertia.{i}"),
            PartNumber::InertiaTensor(key) => write!(f, "inertia_tensor.{key}"),
            PartNumber::Position(i) => write!(f, "position.{i}"),
        }
    }
}

/// The path: what [`Number::parse`] reads back.
impl fmt::Display for Number {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Number::Part(name, n) => write!(f, "part.{name}.{n}"),
            Number::RotorJoint(r, i) => write!(f, "rotor.{r}.joint.{i}"),
            Number::RotorBody(r, body, n) => write!(f, "rotor.{r}.{}.{n}", body.name()),
            Number::ReactionSign(r) => write!(f, "rotor.{r}.reaction_sign"),
            Number::PayloadMass => f.write_str("payload.mass"),
            Number::PayloadPosition(i) => write!(f, "payload.position.{i}"),
            Number::MotorTimeConstant => f.write_str("motor.time_constant"),
            Number::RotorDrag => f.write_str("aero.rotor_drag"),
            Number::DragArea(i) => write!(f, "aero.drag_area.{i}"),
            Number::CentreOfPressure(i) => write!(f, "aero.centre_of_pressure.{i}"),
            Number::AirDensity => f.write_str("aero.air_density"),
        }
    }
}

impl std::str::FromStr for Number {
    type Err = FieldError;
    fn from_str(path: &str) -> Result<Self, FieldError> {
        Number::parse(path)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every form prints as the path it parses from.
    #[test]
    fn a_number_prints_as_the_path_it_parses_from() {
        for path in [
            "part.centre.mass",
            "part.frame-x.inertia.2",
            "part.centre.inertia_tensor.ixy",
            "part.motor-1.position.0",
            "rotor.3.joint.1",
            "rotor.2.motor.mass",
            "rotor.4.propeller.inertia.0",
            "rotor.1.reaction_sign",
            "payload.mass",
            "payload.position.2",
            "motor.time_constant",
            "aero.rotor_drag",
            "aero.drag_area.1",
            "aero.centre_of_pressure.2",
            "aero.air_density",
        ] {
            assert_eq!(Number::parse(path).unwrap().to_string(), path);
        }
        for path in ["part.centre", "rotor.x.joint.0", "rotor.1.joint.3", "aero.colour", "wings.0", ""] {
            let e = Number::parse(path).unwrap_err().to_string();
            assert!(e.starts_with(&format!("slip: {path}: ")) && !e.contains('\n'), "{e}");
        }
    }

    /// The waivable fields are the fields of the numbers they bound.
    #[test]
    fn the_bounded_fields_are_the_numbers_fields() {
        let numbers = [Number::MotorTimeConstant, Number::CentreOfPressure(0), Number::AirDensity];
        assert_eq!(BOUNDED_SECTION_FIELDS, numbers.map(|n| n.field()));
    }
}
