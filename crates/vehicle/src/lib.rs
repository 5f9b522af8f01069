//! The quadrotor as data, shared by every model.
//!
//! A [`Vehicle`] is read from TOML (`fixtures/vehicles/paper.toml` is the
//! vehicle of docs/model.md section 2-3), validated once, and then gives the
//! composite [`MassProperties`] about the body origin O. A [`Payload`] is a
//! part like any other: [`Vehicle::with_payload`] returns the vehicle that
//! carries it, and [`Vehicle::nominal_mass_properties`] are those without
//! it. Both models build from the same validated parts, so the only thing
//! they can disagree on is dynamics.
//!
//! ```
//! use nalgebra::Vector3;
//! use quadcog_vehicle::{Payload, Vehicle};
//!
//! let vehicle = Vehicle::paper();
//! let payload = Payload::new(0.2, Vector3::new(0.02, 0.0, -0.15)).unwrap();
//! let mp = vehicle.with_payload(&payload).mass_properties();
//! assert!((mp.mass - 1.81).abs() < 1e-12);
//! assert!(mp.p_OC_B.z < 0.0); // the payload hangs below O
//! ```
//!
//! Errors name the file and the field path on one line:
//!
//! ```
//! use quadcog_vehicle::Vehicle;
//! let text = quadcog_vehicle::PAPER_VEHICLE_TOML.replace("mass = 0.11304", "mass = -1.0");
//! let err = Vehicle::from_toml_str(&text, "edited.toml").unwrap_err();
//! assert_eq!(err.to_string(), "edited.toml: rotor[0].motor.mass: must be positive, got -1");
//! ```
#![allow(non_snake_case)]

mod change;
pub mod description;
mod error;
pub mod mass;
mod number;
mod slip;
mod vehicle;

pub use change::{PayloadChange, VehiclePlant, change_payload, state_after};
pub use description::{
    Actuator, AeroSpec, Axis, InertiaTensorSpec, MotorSpec, PartSpec, PayloadSpec, RotorAction, RotorSpec,
    SEA_LEVEL_AIR_DENSITY, ShapeSpec, Spin, VehicleSpec,
};
pub use error::VehicleError;
pub use mass::MassProperties;
pub use number::{BOUNDED_SECTION_FIELDS, Number, PartNumber, RotorBody};
pub use vehicle::{
    ARM_LENGTH_FIELD, Aero, PAPER_VEHICLE_TOML, PAYLOAD_PART_NAME, PLAUSIBLE_AIR_DENSITY,
    PLAUSIBLE_ARM_LENGTH, PLAUSIBLE_MOTOR_TIME_CONSTANT, PLAUSIBLE_REACH_ARM_LENGTHS, Part, PartRole,
    Payload, ROTOR_COUNT, Rotor, RotorParts, Vehicle, principal_moments, rotation_rpy,
};
