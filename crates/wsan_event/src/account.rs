//! The energy account of a run (`energy` in the summary): plain values, below both the
//! events that carry it and the summary that shows it.

use serde::{Deserialize, Serialize};
use wsan_model::SimTime;

/// Joules spent, by kind.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct SpentJ {
    /// Sending packets.
    pub transmit: f64,
    /// Receiving packets.
    pub receive: f64,
    /// Temperature samples.
    pub sample: f64,
    /// Idle drain.
    pub idle: f64,
    /// All of it (summed exactly, then converted).
    pub total: f64,
}

/// The least, mean and greatest of a quantity over the sensors.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct MinMeanMax {
    /// Least.
    pub min: f64,
    /// Mean.
    pub mean: f64,
    /// Greatest.
    pub max: f64,
}

/// Sensors dead, by cause.
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema,
)]
pub struct DeadBy {
    /// Their cell burned too long.
    pub fire: u64,
    /// Their battery ran out.
    pub battery: u64,
}

/// The sensors' status reports.
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema,
)]
pub struct Reports {
    /// Reports sensors made (one per live sensor per period).
    pub sent: u64,
    /// Reports that reached a corner node.
    pub delivered: u64,
    /// Reports lost on a hop: to link loss, or with a relay whose battery could not send it.
    pub lost: u64,
    /// Reports that could go no nearer their corner (every live neighbour farther away, or
    /// every corner dead).
    pub unreachable: u64,
    /// Reports still on their way when the run ended.
    pub in_flight: u64,
}

/// The energy account of a run (`energy` in the summary).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct EnergySummary {
    /// `[energy] model`.
    pub model: String,
    /// Joules spent by every battery-powered node (sensors, and corners with batteries).
    pub spent_j: SpentJ,
    /// The sensors' remaining battery in joules, dead ones included (what they held when
    /// they died); `null` without an energy model.
    pub remaining_j: Option<MinMeanMax>,
    /// When the first sensor died, of any cause.
    pub first_death_ns: Option<SimTime>,
    /// The cells whose sensors died at that instant, in the order they died.
    #[serde(default)]
    pub first_dead: Vec<wsan_model::Cell>,
    /// When half the sensors (rounded up) were dead.
    pub half_dead_ns: Option<SimTime>,
    /// When some live sensor could first no longer reach any live corner node over live
    /// sensors.
    pub partitioned_ns: Option<SimTime>,
    /// Sensors dead by cause.
    pub dead: DeadBy,
    /// Corner nodes whose battery ran out.
    pub corners_dead: u64,
    /// Status reports.
    pub reports: Reports,
}
