//! A quadcog vehicle in the formats of other tools.
//!
//! - [`inspect`]: the composite mass properties a user checks before
//!   trusting a file (mass, the CoG from O, the inertia about O and about
//!   the CoG, the principal axes, whether each part and the composite is
//!   a physical rigid body, the rotor points).
//! - [`to_mjcf`] and [`to_urdf`]: the vehicle with the exact numbers of
//!   every part, for MuJoCo and for ROS tools; what a format cannot carry
//!   is said in a comment in the file, and a non-physical inertia is
//!   written exactly and flagged (docs/interop.md says how to load one).
//! - [`from_urdf`]: a vehicle description from a URDF's links and fixed
//!   joints, with the actuator of a vehicle file it is like.
//!
//! No I/O here: text in, text out; the command line reads and writes.
//!
//! ```
//! use quadcog_vehicle::Vehicle;
//! let vehicle = Vehicle::paper();
//! let report = quadcog_interop::inspect(&vehicle);
//! assert!(!report.physical); // the paper's centre breaks A + B >= C
//! let urdf = quadcog_interop::to_urdf(&vehicle, "paper.toml").unwrap();
//! let like = vehicle.spec();
//! let rotors = quadcog_interop::EXPORTED_ROTOR_LINKS.map(String::from);
//! let back = quadcog_interop::from_urdf(&urdf, "paper.urdf", like, &rotors).unwrap();
//! let back = Vehicle::from_spec(&back, "paper.urdf".as_ref()).unwrap();
//! let (a, b) = (vehicle.mass_properties(), back.mass_properties());
//! assert!((a.I_O_B - b.I_O_B).amax() <= 1e-14 * a.I_O_B.amax());
//! ```
#![allow(non_snake_case)]

mod dom;
mod error;
mod import;
mod inspect;
mod mjcf;
mod mjcf_in;
mod urdf;
mod xml;

pub use dom::root_element;
pub use error::InteropError;
pub use import::{MAX_ORIGIN_ANGLE, MAX_ORIGIN_DISTANCE, MAX_XML_DEPTH, ROTOR_AXIS_TOLERANCE, from_urdf};
pub use inspect::{Inspection, PartReport, RotorReport, inspect};
pub use mjcf::to_mjcf;
pub use mjcf_in::{MJCF_AXIS_TOLERANCE, Mjcf, MjcfRotor, QUADCOG_CUSTOM_PREFIX, read_mjcf};
pub use urdf::{EXPORTED_ROTOR_LINKS, QUADCOG_URDF_NAMESPACE, exported_rotor_links, to_urdf};
