//! The quadrotor assembled from its parts as rigid bodies in rapier
//! (`rapier3d-f64`), the referee that checks the equation model.
//!
//! This is the only crate of the workspace that imports rapier.
#![allow(non_snake_case)]

mod convert;
mod model;
mod parts;

pub use model::{
    Assembly, DEFAULT_COMPOUND_DT, DEFAULT_COMPOUND_SUBSTEPS, DEFAULT_WELDED_DT, MultibodyError,
    MultibodyModel, MultibodyOptions,
};
