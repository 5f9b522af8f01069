//! A vehicle's conventions, checked before any flight (`quadcog check`):
//! the errors that published models carry and no simulation shows until a
//! controller meets them.
//!
//! A [`Layout`] is what the checks need: the mass and CoG, and per rotor
//! its point, thrust axis, thrust and moment per unit of command and the
//! command's range, as a file states them ([`Layout::of`] for a quadcog
//! vehicle; the CLI builds one from an MJCF file as it stands). [`check`]
//! returns [`Conventions`]: one [`Finding`] per check, each a summary and
//! one line per failure naming the rotors, the numbers and what a
//! controller would suffer.
//!
//! - **allocation**: the matrix of each rotor's thrust and roll, pitch and
//!   yaw moments about the CoG per unit of command; its rank, its
//!   conditioning, which axes can be commanded alone; a rank below 4 names
//!   the rows that are parallel and the rotors that make them so.
//! - **spin**: same-spin rotors on the diagonals; the reaction sign
//!   consistent with the spin the file states.
//! - **thrust axes**: parallel, along +z of {B}, rising with the command.
//! - **hover**: feasible inside the command's range, and the margin left
//!   on each axis from there.
//! - **cog**: inside the rotors' polygon.
//! - **mixer**: whether the controller's mixer (docs/model.md section 4:
//!   rotor 1 front, 2 right, 3 rear, 4 left, reaction signs -, +, -, +)
//!   fits the vehicle, and what it would get wrong if not. Reported, but
//!   it does not decide [`Conventions::holds`]: a vehicle is not defective
//!   because the paper's mixer was written for another layout.
//!
//! ```
//! use quadcog_conventions::{Layout, check};
//! use quadcog_controller::ControllerConfig;
//! use quadcog_vehicle::Vehicle;
//! let paper = Vehicle::paper();
//! let config = ControllerConfig::paper(&paper);
//! let layout = Layout::of(&paper, config.gravity());
//! let conventions = check(&layout, Some(&config));
//! assert!(conventions.holds());
//! assert_eq!(conventions.allocation.rank, 4);
//! ```
//!
//! One check a file: `allocation.rs`, `spin.rs`, `axes.rs`, `hover.rs`,
//! `cog.rs` and `mixer.rs`; `layout.rs` is what they read, `findings.rs`
//! what they say, and [`check`] here runs them all.
#![allow(non_snake_case)]

use std::fmt::Write;

use nalgebra::{DMatrix, Matrix4, Vector3, Vector4};
use quadcog_controller::{ControllerConfig, Demand, Mixer};
use quadcog_input::short;
use quadcog_vehicle::{Actuator, RotorAction, Spin, Vehicle};
use serde::Serialize;

mod allocation;
mod axes;
mod cog;
mod findings;
mod hover;
mod layout;
mod mixer;
mod spin;

pub use allocation::{AXES, MAX_SVD_ITERATIONS, RANK_TOLERANCE};
use allocation::{allocation, bias, matrix};
pub use axes::AXIS_TOLERANCE;
use axes::thrust_axes;
use cog::cog;
pub use findings::{Allocation, Check, Conventions, Finding, Hover};
use findings::{list, sign, words};
use hover::hover;
pub use layout::{Layout, RotorLayout};
use mixer::mixer_fit;
pub use mixer::{MIXER_FIT_TOLERANCE, MixerFit};
use spin::spin;

/// Every check of `layout`; the paper's mixer's fit when `controller` is
/// given.
pub fn check(layout: &Layout, controller: Option<&ControllerConfig>) -> Conventions {
    check_with(layout, controller.map(MixerFit::Paper))
}

/// Every check of `layout`; the fit of the mixer `fit` names, when given.
pub fn check_with(layout: &Layout, fit: Option<MixerFit<'_>>) -> Conventions {
    let A = matrix(layout);
    let (allocation, allocation_finding) = allocation(layout, &A);
    let rank = allocation.rank;
    let (hover_result, hover_finding) = hover(layout, &A, rank);
    let mut findings =
        vec![allocation_finding, spin(layout), thrust_axes(layout), hover_finding, cog(layout)];
    if let Some(fit) = fit {
        findings.push(mixer_fit(layout, &A, fit));
    }
    Conventions {
        vehicle: layout.name.clone(),
        mass: layout.mass,
        p_OC_B: layout.p_OC_B.into(),
        allocation,
        hover: hover_result,
        findings,
    }
}
