//! Verdict campaigns: the verdict's false-alarm and miss rates, measured on
//! scenarios drawn from the envelope a user would fly (none of them
//! shipped), with confidence bounds (docs/scale-out.md).
//!
//! Case `id` of seed `S` is drawn from its own random stream (ChaCha8 keyed
//! by `S`, stream `id`), so any case can be drawn alone, on any machine, in
//! any shard. Each case is judged twice: with the models as they are (a
//! FAIL is a false alarm) and with one slip of a given size in one drawn
//! number and model the case can show ([`visible_numbers`]; a PASS is a
//! miss). INCONCLUSIVE is counted apart from both.
//!
//! The envelope ([`draw`]): the paper's vehicle; a controller period of
//! 0.5, 1 or 2 ms; 2 to 8 s of flight; a payload of 0.01-0.5 kg anywhere
//! in a box under the frame (x, y within 0.1 m of O, z from 0.05 to 0.25 m
//! below it) in three cases of four, else none; a grasp (when none is
//! aboard) or a release (when one is) in flight in half the cases; every
//! gain 0.5-2x Table V; an altitude step of 0.5-2 m and roll, pitch and yaw
//! doublets of 0.05-0.2 rad of either sign at random times; actuator
//! offsets b within -0.2..0.3 N and d within +-2 mN m, a voltage limit of
//! 8-11.1 V; divergence limits of 0.8-1.5 rad of tilt and 20-60 rad/s.
//! Half the cases fly the effects of docs/model.md section 8: motor lag of
//! 10-100 ms in half of those, always rotor drag of 0-0.05 s/m and drag
//! areas of 0-0.06 m^2 at a centre of pressure within 3 cm of O, in a
//! steady wind of up to 4 m/s per axis with one gust of up to 3 m/s per
//! axis.
//!
//! The models are a value ([`Registry`]): the campaign flies the models
//! it flies (`--models`, outside engines included). A case an outside
//! engine cannot fly (a feature it lacks: payload events, drag, wind) is
//! judged without that engine, and its record says so ([`LeftOut`]); the
//! slip is drawn among the models that fly the case.
//!
//! A file a part: `envelope.rs` the ranges drawn from, `case.rs` a drawn
//! case and its scenario, `visible.rs` the numbers a slip may take,
//! `judge.rs` a case judged twice, `record.rs` what a campaign keeps,
//! `rates.rs` the exact bounds of its rates.

use std::sync::Arc;

use crate::Slip;
use quadcog_flights::{Flights, verdict_runs};
use quadcog_registry::{ModelKind, Place, Registry};
use quadcog_scenario::Scenario;
use quadcog_vehicle::{Number, PAPER_VEHICLE_TOML, PartNumber, Vehicle};
use quadcog_verdict::{ModelVerdict, Verdict};
use rand::rngs::ChaCha8Rng;
use rand::{RngExt, SeedableRng};
use serde::{Deserialize, Serialize};

mod case;
mod envelope;
mod judge;
mod rates;
mod record;
mod visible;

pub use case::{Case, DEFAULT_SLIP, Doublet, Effects, EventKind, MAX_LEVELS, draw, draw_in};

pub use envelope::{CRAZYFLIE_VEHICLE_TOML, Envelope, GAIN_AXES};

pub use record::{Found, Judged, LeftOut, ModelJudged, Record, SlipRecord};
pub use visible::{
    VISIBLE_AREA, VISIBLE_OFFSET, VISIBLE_ROTOR_DRAG, VISIBLE_WIND, visible_numbers, visible_numbers_in,
};

pub use judge::run_case;

pub use rates::{CONFIDENCE, Counts, Rate, clopper_pearson, correct_counts, slipped_counts, slipped_ratio};

#[cfg(test)]
mod tests;
