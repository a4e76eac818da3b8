//! The message types, one a topic (or a few topics that share one): their fields are the
//! trace format, and their JSON Schemas are generated from them.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};
use wsan_model::Cell;

use crate::EnergySummary;

/// The layout of the run, written first.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RunStart {
    /// Grid rows.
    pub rows: u32,
    /// Grid columns.
    pub cols: u32,
    /// Cell side in metres.
    pub cell_size_m: f64,
    /// Obstacle cells, row-major.
    pub obstacles: Vec<Cell>,
    /// Which cells hold fuel: one bit per cell, row-major, least significant bit first,
    /// base64-encoded.
    pub fuel: String,
    /// The actors.
    pub actors: Vec<ActorStart>,
    /// `[trace] detail` of this recording.
    pub detail: String,
    /// `[trace] frame_interval_s` in ns.
    pub frame_interval_ns: u64,
    /// How many sensors, when they stand anywhere (numbered from 0, node ids `0..sensors`,
    /// then the corners and the actors); absent when there is one at every cell centre.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sensors: Option<u32>,
}

/// One actor at the start.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ActorStart {
    /// Its start (home) cell.
    pub start: Cell,
    /// Its planner.
    pub planner: String,
}

/// A cell's fire or sensor event.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct CellEvent {
    /// The cell.
    pub cell: Cell,
}

/// A sensor's death.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SensorDied {
    /// The sensor's cell (where it stands).
    pub cell: Cell,
    /// The sensor, by index, when sensors stand anywhere; absent when it is the cell's own.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sensor: Option<u32>,
    /// `fire` (its cell burned too long) or `battery` (it could not pay for what it had to
    /// do next).
    pub cause: String,
}

/// The share of the domain within sensing range of a live sensor: at the start of a run
/// whose scenario names its deployment, and after each sensor's death.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct CoverageMsg {
    /// The share covered by at least one live sensor, 0 to 1 (as the summary's
    /// `coverage.start` and `coverage.end` measure it).
    pub covered: f64,
    /// The sensors alive.
    pub sensors_alive: u64,
}

/// A corner node's death (its battery ran out).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct CornerDied {
    /// 0 top-left, 1 top-right, 2 bottom-left, 3 bottom-right.
    pub corner: u8,
}

/// Every sensor's remaining battery at a view frame's instant.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct EnergyFrame {
    /// One byte per sensor, base64-encoded: its remaining battery in 255ths of its own at
    /// the start (255 full, 0 empty); the sensors row-major, one a cell, or in the order
    /// the deployment gives them where they stand anywhere.
    pub levels: String,
}

impl EnergyFrame {
    /// The levels, one per sensor; `None` if the text is not base64.
    pub fn decode(&self) -> Option<Vec<u8>> {
        use base64::Engine as _;
        base64::engine::general_purpose::STANDARD
            .decode(&self.levels)
            .ok()
    }
}

/// A detection.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Detection {
    /// The burning cell (the alarm's, if it raised one).
    pub cell: Cell,
    /// The sensor that saw it, by index (row-major), when it is not the cell's own: its
    /// sensing range reaches past its cell. Absent for the cell's own sensor.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sensor: Option<u32>,
    /// Whether it raised a new alarm.
    pub raised: bool,
}

/// A transmission. Node ids: sensors `0..rows·cols` row-major, then corners, then actors.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Transmit {
    /// Sender node id.
    pub from: u32,
    /// Receiving actor for a corner's link; `null` for a broadcast.
    pub to: Option<u32>,
    /// The alarm's cell.
    pub alarm: Cell,
}

/// One copy of an alarm: delivered, duplicate or lost.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Copy {
    /// Sender node id.
    pub from: u32,
    /// Receiver node id.
    pub to: u32,
    /// The alarm's cell.
    pub alarm: Cell,
}

/// A corner node's forward.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct CornerForward {
    /// 0 top-left, 1 top-right, 2 bottom-left, 3 bottom-right.
    pub corner: u8,
    /// The alarm's cell.
    pub alarm: Cell,
}

/// An actor's first copy of an alarm.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ActorAlarm {
    /// Actor index.
    pub actor: u32,
    /// The alarm's cell.
    pub alarm: Cell,
    /// Whether the actor took it.
    pub accepted: bool,
}

/// A plan.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PlanMsg {
    /// Actor index.
    pub actor: u32,
    /// "fire" or "home".
    pub goal: String,
    /// Planner name.
    pub planner: String,
    /// Start.
    pub from: Cell,
    /// Goal cell.
    pub to: Cell,
    /// The path (or the cells visited until the planner stopped).
    pub path: Vec<Cell>,
    /// Steps.
    pub moves: u64,
    /// Length in cells, rounded to 6 decimals.
    pub length: f64,
    /// Whether it reaches the goal.
    pub reached: bool,
    /// `livelock`, `no-free-neighbour`, `unreachable` or null.
    pub failure: Option<String>,
    /// The failure in words.
    pub detail: Option<String>,
    /// Why it was made: `task` (it took a task), `blocked` (what it knew blocked its path)
    /// or `shorter` (a cell it knew of became free). Absent in traces before replanning:
    /// `task`.
    #[serde(default = "task")]
    pub reason: String,
    /// Search nodes expanded to make it (absent in older traces: 0).
    #[serde(default)]
    pub expanded: u64,
}

fn task() -> String {
    "task".into()
}

/// A cell that became blocked or free for the actors.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct WorldChange {
    /// The cell.
    pub cell: Cell,
    /// Whether it is blocked now (a fallen tree), else free.
    pub blocked: bool,
}

/// What a `sensed` actor learned in one cell: the cells it did not know as they are.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Sensed {
    /// Actor index.
    pub actor: u32,
    /// The cell it stood in.
    pub at: Cell,
    /// What it learned, row-major.
    pub cells: Vec<SensedCell>,
}

/// One cell as a `sensed` actor now believes it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SensedCell {
    /// The cell.
    pub cell: Cell,
    /// Whether it is an obstacle.
    pub blocked: bool,
    /// Whether it burns (learned only by actors that avoid burning cells).
    pub burning: bool,
}

/// One step of an actor.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Move {
    /// Actor index.
    pub actor: u32,
    /// From.
    pub from: Cell,
    /// To.
    pub to: Cell,
}

/// An actor at a cell (extinguishing, extinguished, returned).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ActorCell {
    /// Actor index.
    pub actor: u32,
    /// The cell.
    pub cell: Cell,
}

/// A fire given to an actor.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Assign {
    /// Actor index.
    pub actor: u32,
    /// The fire's cell.
    pub cell: Cell,
    /// The dispatch policy: `nearest-start`, `nearest`, `hungarian` or `auction`.
    pub policy: String,
    /// What the policy compared, in cells: the octile distance from the actor's start
    /// (`nearest-start`), else the planned path length (via its start when it must refill
    /// first); exact to 10⁻⁹.
    pub cost: f64,
    /// Whether the fire was another actor's before.
    pub reassigned: bool,
}

/// An auction bid from one actor to another.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Bid {
    /// The bidder.
    pub from: u32,
    /// The receiving actor.
    pub to: u32,
    /// The fire's cell.
    pub cell: Cell,
    /// The bidder's planned path length in cells, exact to 10⁻⁹.
    pub cost: f64,
    /// Whether the bidder had a fire already (idle bidders win over busy ones).
    pub busy: bool,
    /// Whether the link lost it.
    pub lost: bool,
}

/// An actor refilling its water at its start.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Refill {
    /// Actor index.
    pub actor: u32,
    /// Its start cell.
    pub cell: Cell,
    /// `false` when it begins, `true` when it is full again.
    pub done: bool,
}

/// The end of the run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Finished {
    /// Corners every one of whose sensors died.
    pub isolated_corners: Vec<u8>,
    /// Whether `until_s` stopped the run.
    pub cut_short: bool,
    /// The `run.stop_when` state that ended the run; absent when none did.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stopped_by: Option<String>,
    /// The energy account; absent without an energy model and status reports.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub energy: Option<Box<EnergySummary>>,
    /// Each actor's time busy, ns (absent in traces of versions before it).
    #[serde(default)]
    pub busy_ns: Vec<u64>,
    /// The fires an actor heard of that no actor was ever given, and why; absent when none.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub unserved: Vec<crate::UnservedFire>,
    /// Cells that caught fire whose alarm no actor heard; absent when none.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub unheard_cells: u64,
}

fn is_zero(n: &u64) -> bool {
    *n == 0
}
