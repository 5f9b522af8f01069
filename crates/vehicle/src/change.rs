//! Payload changes in flight, and the plants that fly a vehicle.
//!
//! A change is applied by the loop, once, for every plant, through
//! [`change_payload`]: the vehicle after the change comes from
//! [`Vehicle::after`], the state of O after it from
//! [`state_after`] (the one state mapping), and the plant takes
//! both through [`VehiclePlant::carry`]. A plant only says how it takes new
//! mass properties (rebuilt, or in place).

use quadcog_plant::{BodyState, Plant};

use crate::mass::{MassProperties, grasp_velocities};
use crate::vehicle::{Payload, Vehicle};

/// A payload picked up or dropped in flight (at a tick boundary).
///
/// - **Release**: the payload leaves with the velocity it had; the
///   vehicle's velocity field does not change, so the state of O is
///   continuous and only the mass properties switch.
/// - **Grasp**: a point mass at rest in {G} at the point `O + R p_OL_B`
///   becomes rigidly attached (a perfectly inelastic impulsive attach):
///   linear momentum and angular momentum about the point of {G} that
///   coincides with O are conserved, so the state of O jumps
///   ([`crate::mass::grasp_velocities`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PayloadChange {
    /// A payload (validated) attaches where it says.
    Grasp(Payload),
    /// The payload aboard leaves.
    Release,
}

impl Vehicle {
    /// The vehicle after `change`: the grasped payload aboard, or none
    /// after a release.
    pub fn after(&self, change: &PayloadChange) -> Self {
        match change {
            PayloadChange::Grasp(payload) => self.with_payload(payload),
            PayloadChange::Release => self.without_payload(),
        }
    }
}

/// The state of O just after `change`, for a model whose mass properties
/// go from `before` to `after`: continuous at a release, the velocities of
/// [`grasp_velocities`] at a grasp (the pose never jumps).
pub fn state_after(
    change: &PayloadChange,
    before: &MassProperties,
    after: &MassProperties,
    s: &BodyState,
) -> BodyState {
    match change {
        PayloadChange::Grasp(_) => {
            let (v_GO_B, w_GB_B) = grasp_velocities(before, after, &s.v_GO_B, &s.w_GB_B);
            BodyState { v_GO_B, w_GB_B, ..*s }
        }
        PayloadChange::Release => *s,
    }
}

/// A plant built from a [`Vehicle`]: what the loop needs to change its
/// payload.
pub trait VehiclePlant: Plant {
    /// The vehicle the plant flies now (its payload, if any, aboard).
    fn vehicle(&self) -> &Vehicle;
    /// Takes `vehicle` (the same vehicle with another payload) in place of
    /// its own, and `state` as the state of O: the mass properties switch,
    /// the pose and velocities of O are `state`'s, and the plant's own
    /// states beyond O's (motor dynamics) carry on unchanged. A plant may
    /// rebuild itself or update in place.
    fn carry(&mut self, vehicle: &Vehicle, state: &BodyState);
}

/// Applies `change` to `plant` now: the vehicle after it, the state of O
/// mapped as [`PayloadChange`] says, taken by the plant. The caller (a
/// scenario's validated events) guarantees that a grasp finds no payload
/// aboard and a release finds one.
pub fn change_payload(plant: &mut dyn VehiclePlant, change: &PayloadChange) {
    let next = plant.vehicle().after(change);
    let state =
        state_after(change, &plant.vehicle().mass_properties(), &next.mass_properties(), &plant.state());
    plant.carry(&next, &state);
}
