//! The trace's messages: one JSON type per topic, whose JSON Schema is generated from the
//! Rust type, and [`Msg`], the one place where an event becomes a message and a message is
//! read back.

use schemars::JsonSchema;
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};
use wsan_model::Cell;

pub use crate::topic::Topic;
use crate::topic::TraceMessage;
use crate::{Cause, EnergySummary, Event, Summary};

/// A message that does not fit its topic.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("bad message on {topic} at {time_ns} ns: {reason}")]
pub struct MessageError {
    /// The topic.
    pub topic: &'static str,
    /// Its time.
    pub time_ns: u64,
    /// What is wrong.
    pub reason: String,
}

impl Topic {
    /// The JSON Schema of the topic's messages.
    pub fn schema(self) -> Vec<u8> {
        // Titled by the schema's name, with plain JSON Schema ranges for numbers.
        let gen = |schema: schemars::Schema| -> Vec<u8> {
            let mut v =
                wsan_model::schema::strict(serde_json::to_value(schema).unwrap_or_default());
            if let Some(o) = v.as_object_mut() {
                o.insert("title".into(), self.schema_name().into());
            }
            serde_json::to_vec(&v).unwrap_or_default()
        };
        match self {
            Topic::Start => gen(schemars::schema_for!(RunStart)),
            Topic::Ignition | Topic::BurnOut => gen(schemars::schema_for!(CellEvent)),
            Topic::SensorDied => gen(schemars::schema_for!(SensorDied)),
            Topic::CornerDied => gen(schemars::schema_for!(CornerDied)),
            Topic::EnergyFrame => gen(schemars::schema_for!(EnergyFrame)),
            Topic::Detection => gen(schemars::schema_for!(Detection)),
            Topic::Transmit => gen(schemars::schema_for!(Transmit)),
            Topic::Delivery | Topic::Duplicate | Topic::Loss => gen(schemars::schema_for!(Copy)),
            Topic::CornerForward => gen(schemars::schema_for!(CornerForward)),
            Topic::ActorAlarm => gen(schemars::schema_for!(ActorAlarm)),
            Topic::Plan => gen(schemars::schema_for!(PlanMsg)),
            Topic::Move => gen(schemars::schema_for!(Move)),
            Topic::ExtinguishStart | Topic::Extinguished | Topic::Returned | Topic::BrokeDown => {
                gen(schemars::schema_for!(ActorCell))
            }
            Topic::Assign => gen(schemars::schema_for!(Assign)),
            Topic::Bid => gen(schemars::schema_for!(Bid)),
            Topic::Refill => gen(schemars::schema_for!(Refill)),
            Topic::WorldChange => gen(schemars::schema_for!(WorldChange)),
            Topic::Sensed => gen(schemars::schema_for!(Sensed)),
            Topic::Coverage => gen(schemars::schema_for!(CoverageMsg)),
            Topic::Finished => gen(schemars::schema_for!(Finished)),
            Topic::Summary => gen(schemars::schema_for!(Summary)),
            Topic::ViewGrid | Topic::ViewEnergy => include_bytes!("../schemas/Grid.json").to_vec(),
            Topic::ViewScene => include_bytes!("../schemas/SceneUpdate.json").to_vec(),
        }
    }
}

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
    /// The sensor's cell.
    pub cell: Cell,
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
    /// One byte per sensor, row-major, base64-encoded: its remaining battery in 255ths of
    /// its own at the start (255 full, 0 empty).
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
    /// The sensor's cell.
    pub cell: Cell,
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

/// A fixed-point cost (10⁹ per cell) in cells.
fn cells(cost: u64) -> f64 {
    cost as f64 / 1e9
}

/// A message of the run itself (every topic but the two view topics, which are pictures
/// derived from these): what an event becomes, and what a reader gets back.
#[derive(Clone, Debug, PartialEq)]
pub enum Msg {
    /// `/run/start`.
    Start(RunStart),
    /// `/fire/ignition`.
    Ignition(CellEvent),
    /// `/fire/burn_out`.
    BurnOut(CellEvent),
    /// `/sensors/died`.
    SensorDied(SensorDied),
    /// `/corners/died`.
    CornerDied(CornerDied),
    /// `/sensors/energy`.
    EnergyFrame(EnergyFrame),
    /// `/sensors/detection`.
    Detection(Detection),
    /// `/radio/transmit`.
    Transmit(Transmit),
    /// `/radio/delivery`.
    Delivery(Copy),
    /// `/radio/duplicate`.
    Duplicate(Copy),
    /// `/radio/loss`.
    Loss(Copy),
    /// `/corners/forward`.
    CornerForward(CornerForward),
    /// `/actors/alarm`.
    ActorAlarm(ActorAlarm),
    /// `/actors/plan`.
    Plan(PlanMsg),
    /// `/actors/move`.
    Move(Move),
    /// `/actors/extinguish_start`.
    ExtinguishStart(ActorCell),
    /// `/actors/extinguished`.
    Extinguished(ActorCell),
    /// `/actors/returned`.
    Returned(ActorCell),
    /// `/dispatch/assign`.
    Assign(Assign),
    /// `/dispatch/bid`.
    Bid(Bid),
    /// `/actors/refill`.
    Refill(Refill),
    /// `/actors/breakdown`.
    BrokeDown(ActorCell),
    /// `/world/change`.
    WorldChange(WorldChange),
    /// `/actors/sensed`.
    Sensed(Sensed),
    /// `/sensors/coverage`.
    Coverage(CoverageMsg),
    /// `/run/finished`.
    Finished(Finished),
    /// `/run/summary`.
    Summary(Box<Summary>),
}

impl Msg {
    /// The message an event is recorded as.
    pub fn of(ev: &Event<'_>) -> Msg {
        match *ev {
            Event::Ignition { cell } => Msg::Ignition(CellEvent { cell }),
            Event::BurnOut { cell } => Msg::BurnOut(CellEvent { cell }),
            Event::SensorDied { cell, cause } => Msg::SensorDied(SensorDied {
                cell,
                cause: cause.name().into(),
            }),
            Event::CornerDied { corner } => Msg::CornerDied(CornerDied { corner }),
            Event::EnergyFrame { levels } => {
                use base64::Engine as _;
                Msg::EnergyFrame(EnergyFrame {
                    levels: base64::engine::general_purpose::STANDARD.encode(levels),
                })
            }
            Event::Detection { cell, raised } => Msg::Detection(Detection { cell, raised }),
            Event::Transmit { from, to, alarm } => Msg::Transmit(Transmit { from, to, alarm }),
            Event::Delivery {
                from,
                to,
                alarm,
                duplicate,
            } => {
                let c = Copy { from, to, alarm };
                if duplicate {
                    Msg::Duplicate(c)
                } else {
                    Msg::Delivery(c)
                }
            }
            Event::Loss { from, to, alarm } => Msg::Loss(Copy { from, to, alarm }),
            Event::CornerForward { corner, alarm } => {
                Msg::CornerForward(CornerForward { corner, alarm })
            }
            Event::ActorAlarm {
                actor,
                alarm,
                accepted,
            } => Msg::ActorAlarm(ActorAlarm {
                actor,
                alarm,
                accepted,
            }),
            Event::WorldChange { cell, blocked } => Msg::WorldChange(WorldChange { cell, blocked }),
            Event::Sensed {
                actor,
                at,
                ref cells,
            } => Msg::Sensed(Sensed {
                actor,
                at,
                cells: cells
                    .iter()
                    .map(|c| SensedCell {
                        cell: c.cell,
                        blocked: c.blocked,
                        burning: c.burning,
                    })
                    .collect(),
            }),
            Event::Plan {
                actor,
                goal,
                plan,
                reason,
            } => Msg::Plan(PlanMsg {
                actor,
                goal: goal.name().into(),
                planner: plan.planner.to_string(),
                from: plan.from,
                to: plan.to,
                path: plan.path.clone(),
                moves: plan.moves() as u64,
                length: (plan.length() * 1e6).round() / 1e6,
                reached: plan.reached,
                failure: plan.failure.as_ref().map(|f| f.name().to_string()),
                detail: plan.failure.as_ref().map(|f| f.to_string()),
                reason: reason.name().into(),
                expanded: plan.expanded,
            }),
            Event::Move { actor, from, to } => Msg::Move(Move { actor, from, to }),
            Event::ExtinguishStart { actor, cell } => {
                Msg::ExtinguishStart(ActorCell { actor, cell })
            }
            Event::Extinguished { actor, cell } => Msg::Extinguished(ActorCell { actor, cell }),
            Event::Returned { actor, cell } => Msg::Returned(ActorCell { actor, cell }),
            Event::Assign {
                actor,
                cell,
                cost,
                policy,
                reassigned,
            } => Msg::Assign(Assign {
                actor,
                cell,
                policy: policy.name().into(),
                cost: cells(cost),
                reassigned,
            }),
            Event::Bid {
                from,
                to,
                cell,
                cost,
                busy,
                lost,
            } => Msg::Bid(Bid {
                from,
                to,
                cell,
                cost: cells(cost),
                busy,
                lost,
            }),
            Event::Refill { actor, cell, done } => Msg::Refill(Refill { actor, cell, done }),
            Event::BrokeDown { actor, cell } => Msg::BrokeDown(ActorCell { actor, cell }),
            Event::Finished {
                ref isolated_corners,
                cut_short,
                stopped_by,
                ref energy,
                ref fleet,
            } => Msg::Finished(Finished {
                isolated_corners: isolated_corners.to_vec(),
                cut_short,
                stopped_by: stopped_by.map(|s| s.name().to_string()),
                energy: energy.clone(),
                busy_ns: fleet.busy_ns.clone(),
                unheard_cells: fleet.unheard,
                unserved: fleet
                    .unserved
                    .iter()
                    .map(|&(cell, why)| crate::UnservedFire {
                        cell,
                        reason: why.name().to_string(),
                    })
                    .collect(),
            }),
        }
    }

    /// Its topic.
    pub fn topic(&self) -> Topic {
        match self {
            Msg::Start(_) => Topic::Start,
            Msg::Ignition(_) => Topic::Ignition,
            Msg::BurnOut(_) => Topic::BurnOut,
            Msg::SensorDied(_) => Topic::SensorDied,
            Msg::CornerDied(_) => Topic::CornerDied,
            Msg::EnergyFrame(_) => Topic::EnergyFrame,
            Msg::Detection(_) => Topic::Detection,
            Msg::Transmit(_) => Topic::Transmit,
            Msg::Delivery(_) => Topic::Delivery,
            Msg::Duplicate(_) => Topic::Duplicate,
            Msg::Loss(_) => Topic::Loss,
            Msg::CornerForward(_) => Topic::CornerForward,
            Msg::ActorAlarm(_) => Topic::ActorAlarm,
            Msg::Plan(_) => Topic::Plan,
            Msg::Move(_) => Topic::Move,
            Msg::ExtinguishStart(_) => Topic::ExtinguishStart,
            Msg::Extinguished(_) => Topic::Extinguished,
            Msg::Returned(_) => Topic::Returned,
            Msg::Assign(_) => Topic::Assign,
            Msg::Bid(_) => Topic::Bid,
            Msg::Refill(_) => Topic::Refill,
            Msg::BrokeDown(_) => Topic::BrokeDown,
            Msg::WorldChange(_) => Topic::WorldChange,
            Msg::Sensed(_) => Topic::Sensed,
            Msg::Coverage(_) => Topic::Coverage,
            Msg::Finished(_) => Topic::Finished,
            Msg::Summary(_) => Topic::Summary,
        }
    }

    /// Writes its JSON into `buf` (cleared first).
    ///
    /// The hot radio messages are written by hand, byte for byte what `serde_json` writes
    /// for their types (the round-trip test holds them equal); the rest go through
    /// `serde_json`.
    pub fn write(&self, buf: &mut Vec<u8>) {
        buf.clear();
        // Serialising these plain structs into memory cannot fail.
        fn json(buf: &mut Vec<u8>, v: &impl Serialize) {
            let _ = serde_json::to_writer(&mut *buf, v);
        }
        match self {
            Msg::Delivery(c) | Msg::Duplicate(c) | Msg::Loss(c) => {
                copy_json(buf, c.from, Some(c.to), c.alarm)
            }
            Msg::Transmit(t) => copy_json(buf, t.from, t.to, t.alarm),
            Msg::Start(m) => json(buf, m),
            Msg::Ignition(m) | Msg::BurnOut(m) => json(buf, m),
            Msg::SensorDied(m) => json(buf, m),
            Msg::CornerDied(m) => json(buf, m),
            Msg::EnergyFrame(m) => json(buf, m),
            Msg::Detection(m) => json(buf, m),
            Msg::CornerForward(m) => json(buf, m),
            Msg::ActorAlarm(m) => json(buf, m),
            Msg::Plan(m) => json(buf, m),
            Msg::Move(m) => json(buf, m),
            Msg::ExtinguishStart(m)
            | Msg::Extinguished(m)
            | Msg::Returned(m)
            | Msg::BrokeDown(m) => json(buf, m),
            Msg::Assign(m) => json(buf, m),
            Msg::Bid(m) => json(buf, m),
            Msg::Refill(m) => json(buf, m),
            Msg::WorldChange(m) => json(buf, m),
            Msg::Sensed(m) => json(buf, m),
            Msg::Coverage(m) => json(buf, m),
            Msg::Finished(m) => json(buf, m),
            Msg::Summary(m) => json(buf, m.as_ref()),
        }
    }

    /// Reads a message back as its topic's type; `None` for the view topics (pictures, see
    /// `wsan_trace::view`). A message that does not fit its topic is an error naming both.
    pub fn parse(m: &TraceMessage) -> Result<Option<Msg>, MessageError> {
        Msg::parse_parts(m.topic, m.time_ns, &m.data)
    }

    /// [`Msg::parse`] of a message given as its topic, time and bytes.
    pub fn parse_parts(
        topic: Topic,
        time_ns: u64,
        data: &[u8],
    ) -> Result<Option<Msg>, MessageError> {
        struct Parts<'a> {
            topic: Topic,
            time_ns: u64,
            data: &'a [u8],
        }
        fn p<T: DeserializeOwned>(m: &Parts<'_>) -> Result<T, MessageError> {
            serde_json::from_slice(m.data).map_err(|e| MessageError {
                topic: m.topic.name(),
                time_ns: m.time_ns,
                reason: e.to_string(),
            })
        }
        let m = &Parts {
            topic,
            time_ns,
            data,
        };
        Ok(Some(match m.topic {
            Topic::Start => Msg::Start(p(m)?),
            Topic::Ignition => Msg::Ignition(p(m)?),
            Topic::BurnOut => Msg::BurnOut(p(m)?),
            Topic::SensorDied => {
                let d: SensorDied = p(m)?;
                if Cause::from_name(&d.cause).is_none() {
                    return Err(MessageError {
                        topic: m.topic.name(),
                        time_ns: m.time_ns,
                        reason: format!("cause {:?} is neither \"fire\" nor \"battery\"", d.cause),
                    });
                }
                Msg::SensorDied(d)
            }
            Topic::CornerDied => Msg::CornerDied(p(m)?),
            Topic::EnergyFrame => Msg::EnergyFrame(p(m)?),
            Topic::Detection => Msg::Detection(p(m)?),
            Topic::Transmit => Msg::Transmit(p(m)?),
            Topic::Delivery => Msg::Delivery(p(m)?),
            Topic::Duplicate => Msg::Duplicate(p(m)?),
            Topic::Loss => Msg::Loss(p(m)?),
            Topic::CornerForward => Msg::CornerForward(p(m)?),
            Topic::ActorAlarm => Msg::ActorAlarm(p(m)?),
            Topic::Plan => {
                let plan: PlanMsg = p(m)?;
                if crate::Reason::from_name(&plan.reason).is_none() {
                    return Err(MessageError {
                        topic: m.topic.name(),
                        time_ns: m.time_ns,
                        reason: format!(
                            "reason {:?} is not \"task\", \"blocked\" or \"shorter\"",
                            plan.reason
                        ),
                    });
                }
                Msg::Plan(plan)
            }
            Topic::Move => Msg::Move(p(m)?),
            Topic::ExtinguishStart => Msg::ExtinguishStart(p(m)?),
            Topic::Extinguished => Msg::Extinguished(p(m)?),
            Topic::Returned => Msg::Returned(p(m)?),
            Topic::Assign => {
                let a: Assign = p(m)?;
                if wsan_model::DispatchPolicy::ALL
                    .iter()
                    .all(|d| d.name() != a.policy)
                {
                    return Err(MessageError {
                        topic: m.topic.name(),
                        time_ns: m.time_ns,
                        reason: format!("policy {:?} is not a dispatch policy", a.policy),
                    });
                }
                Msg::Assign(a)
            }
            Topic::Bid => Msg::Bid(p(m)?),
            Topic::Refill => Msg::Refill(p(m)?),
            Topic::BrokeDown => Msg::BrokeDown(p(m)?),
            Topic::WorldChange => Msg::WorldChange(p(m)?),
            Topic::Sensed => Msg::Sensed(p(m)?),
            Topic::Coverage => {
                let c: CoverageMsg = p(m)?;
                if !(0.0..=1.0).contains(&c.covered) {
                    return Err(MessageError {
                        topic: m.topic.name(),
                        time_ns: m.time_ns,
                        reason: format!("covered {} is not a share from 0 to 1", c.covered),
                    });
                }
                Msg::Coverage(c)
            }
            Topic::Finished => Msg::Finished(p(m)?),
            Topic::Summary => Msg::Summary(Box::new(p(m)?)),
            Topic::ViewGrid | Topic::ViewScene | Topic::ViewEnergy => return Ok(None),
        }))
    }
}

/// A message's JSON as type `T`, or an error naming its topic and time.
pub fn parse<T: DeserializeOwned>(m: &TraceMessage) -> Result<T, MessageError> {
    serde_json::from_slice(&m.data).map_err(|e| MessageError {
        topic: m.topic.name(),
        time_ns: m.time_ns,
        reason: e.to_string(),
    })
}

fn int(buf: &mut Vec<u8>, n: u32) {
    buf.extend_from_slice(itoa::Buffer::new().format(n).as_bytes());
}

fn cell_json(buf: &mut Vec<u8>, c: Cell) {
    buf.push(b'[');
    int(buf, c.row);
    buf.push(b',');
    int(buf, c.col);
    buf.push(b']');
}

/// `{"from":F,"to":T,"alarm":[R,C]}` (`to` null when absent).
fn copy_json(buf: &mut Vec<u8>, from: u32, to: Option<u32>, alarm: Cell) {
    buf.extend_from_slice(b"{\"from\":");
    int(buf, from);
    buf.extend_from_slice(b",\"to\":");
    match to {
        Some(t) => int(buf, t),
        None => buf.extend_from_slice(b"null"),
    }
    buf.extend_from_slice(b",\"alarm\":");
    cell_json(buf, alarm);
    buf.push(b'}');
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Goal;
    use proptest::prelude::*;
    use wsan_plan::{Failure, Plan};

    fn cell() -> impl Strategy<Value = Cell> {
        (1u32..=u32::MAX, 1u32..=u32::MAX).prop_map(|(r, c)| Cell::new(r, c))
    }

    /// Every event kind, with arbitrary values (plans built from arbitrary paths).
    fn event() -> impl Strategy<Value = (u8, u32, u32, Cell, Cell, bool, Vec<Cell>, u8)> {
        (
            0u8..25,
            any::<u32>(),
            any::<u32>(),
            cell(),
            cell(),
            any::<bool>(),
            proptest::collection::vec(cell(), 0..6),
            0u8..4,
        )
    }

    fn with_event<R>(
        (kind, a, b, c, d, flag, path, k): (u8, u32, u32, Cell, Cell, bool, Vec<Cell>, u8),
        f: impl FnOnce(&Event<'_>) -> R,
    ) -> R {
        let levels: Vec<u8> = path.iter().map(|c| c.row as u8).collect();
        let failure = match k {
            0 => None,
            1 => Some(Failure::Livelock { cycle: vec![c, d] }),
            2 => Some(Failure::NoFreeNeighbour { at: d }),
            _ => Some(Failure::Unreachable),
        };
        let plan = Plan {
            planner: if flag { "paper" } else { "astar" },
            from: c,
            to: d,
            path,
            reached: failure.is_none(),
            failure,
            expanded: u64::from(b),
        };
        let sensed: Vec<crate::SensedCell> = plan
            .path
            .iter()
            .map(|&cell| crate::SensedCell {
                cell,
                blocked: cell.row % 2 == 0,
                burning: flag,
            })
            .collect();
        let corners: Vec<u8> = (0..k).collect();
        let energy = (k % 2 == 1).then(|| {
            Box::new(EnergySummary {
                model: "first-order".into(),
                spent_j: crate::summary::SpentJ {
                    transmit: f64::from(a) * 1e-9,
                    receive: 0.1,
                    sample: 0.0,
                    idle: 1.0 / 3.0,
                    total: 1.5,
                },
                remaining_j: flag.then_some(crate::summary::MinMeanMax {
                    min: 0.0,
                    mean: 1.25,
                    max: 2.0,
                }),
                first_death_ns: Some(u64::from(b)),
                first_dead: vec![c],
                half_dead_ns: None,
                partitioned_ns: Some(7),
                dead: crate::summary::DeadBy {
                    fire: 1,
                    battery: u64::from(a),
                },
                corners_dead: u64::from(k),
                reports: crate::summary::Reports {
                    sent: 9,
                    delivered: 5,
                    lost: 1,
                    unreachable: 2,
                    in_flight: 1,
                },
            })
        });
        let ev = match kind {
            0 => Event::Ignition { cell: c },
            1 => Event::BurnOut { cell: c },
            2 => Event::SensorDied {
                cell: c,
                cause: if flag {
                    crate::Cause::Battery
                } else {
                    crate::Cause::Fire
                },
            },
            3 => Event::Detection {
                cell: c,
                raised: flag,
            },
            4 => Event::Transmit {
                from: a,
                to: flag.then_some(b),
                alarm: c,
            },
            5 => Event::Delivery {
                from: a,
                to: b,
                alarm: c,
                duplicate: flag,
            },
            6 => Event::Loss {
                from: a,
                to: b,
                alarm: c,
            },
            7 => Event::CornerForward {
                corner: k,
                alarm: c,
            },
            8 => Event::ActorAlarm {
                actor: a,
                alarm: c,
                accepted: flag,
            },
            9 => Event::Plan {
                actor: a,
                goal: if flag { Goal::Fire } else { Goal::Home },
                plan: &plan,
                reason: [
                    crate::Reason::Task,
                    crate::Reason::Blocked,
                    crate::Reason::Shorter,
                ][usize::from(k % 3)],
            },
            10 => Event::Move {
                actor: a,
                from: c,
                to: d,
            },
            11 => Event::ExtinguishStart { actor: a, cell: c },
            12 => Event::Extinguished { actor: a, cell: c },
            13 => Event::Returned { actor: a, cell: c },
            14 => Event::CornerDied { corner: k },
            15 => Event::EnergyFrame { levels: &levels },
            16 => Event::Assign {
                actor: a,
                cell: c,
                cost: u64::from(b) * 1_000_000_007,
                policy: wsan_model::DispatchPolicy::ALL[usize::from(k)],
                reassigned: flag,
            },
            17 => Event::Bid {
                from: a,
                to: b,
                cell: c,
                cost: u64::from(a) * 1_414_213_562,
                busy: flag,
                lost: !flag,
            },
            18 => Event::Refill {
                actor: a,
                cell: c,
                done: flag,
            },
            19 => Event::BrokeDown { actor: a, cell: d },
            20 => Event::WorldChange {
                cell: c,
                blocked: flag,
            },
            21 => Event::Sensed {
                actor: a,
                at: d,
                cells: Box::new(sensed),
            },
            _ => Event::Finished {
                isolated_corners: Box::new(corners),
                cut_short: flag,
                stopped_by: [
                    None,
                    Some(wsan_model::StopWhen::FirstDeath),
                    Some(wsan_model::StopWhen::HalfDead),
                    Some(wsan_model::StopWhen::Partitioned),
                ][usize::from(k)],
                energy,
                fleet: Box::new(crate::FleetEnd {
                    busy_ns: vec![u64::from(a); usize::from(k)],
                    unserved: if flag {
                        vec![(c, crate::Unserved::Unreachable)]
                    } else {
                        Vec::new()
                    },
                    unheard: u64::from(k),
                }),
            },
        };
        f(&ev)
    }

    proptest! {
        /// Every event kind becomes a message of its topic that reads back as itself, in
        /// the bytes `serde_json` writes for its type (the hand-written ones included).
        #[test]
        fn every_event_round_trips_through_its_message(e in event()) {
            with_event(e, |ev| {
                let msg = Msg::of(ev);
                let mut buf = Vec::new();
                msg.write(&mut buf);
                let m = TraceMessage { topic: msg.topic(), time_ns: 5, data: buf.clone() };
                let back = Msg::parse(&m).expect("parses").expect("a run message");
                prop_assert_eq!(&back, &msg);
                let mut again = Vec::new();
                back.write(&mut again);
                prop_assert_eq!(&again, &buf);
                let by_serde = match &msg {
                    Msg::Delivery(c) | Msg::Duplicate(c) | Msg::Loss(c) => serde_json::to_vec(c),
                    Msg::Transmit(t) => serde_json::to_vec(t),
                    _ => Ok(buf.clone()),
                }.expect("json");
                prop_assert_eq!(by_serde, buf);
                Ok(())
            })?;
        }
    }

    #[test]
    fn every_event_kind_has_its_own_topic() {
        let mut seen = std::collections::BTreeSet::new();
        for kind in 0..23u8 {
            for flag in [false, true] {
                let e = (
                    kind,
                    1,
                    2,
                    Cell::new(1, 1),
                    Cell::new(2, 2),
                    flag,
                    vec![],
                    1,
                );
                seen.insert(with_event(e, |ev| Msg::of(ev).topic()));
            }
        }
        // Not start, summary, the three views and coverage (the recorder's measure, not an
        // event).
        let run_topics = Topic::ALL.len() - 6;
        assert_eq!(seen.len(), run_topics, "{seen:?}");
    }

    #[test]
    fn a_message_that_does_not_fit_its_topic_names_it() {
        let m = TraceMessage {
            topic: Topic::Move,
            time_ns: 7,
            data: br#"{"actor":0,"from":[1,1]}"#.to_vec(),
        };
        let e = Msg::parse(&m).expect_err("missing field");
        assert!(e.to_string().contains("/actors/move at 7 ns"), "{e}");
        let view = TraceMessage {
            topic: Topic::ViewGrid,
            time_ns: 0,
            data: b"{}".to_vec(),
        };
        assert_eq!(Msg::parse(&view).expect("view"), None);
    }

    #[test]
    fn topic_names_round_trip_and_are_unique() {
        let mut names: Vec<&str> = Topic::ALL.iter().map(|t| t.name()).collect();
        for t in Topic::ALL {
            assert_eq!(Topic::from_name(t.name()), Some(t));
            assert!(!t.schema().is_empty());
        }
        names.sort_unstable();
        names.dedup();
        assert_eq!(names.len(), Topic::ALL.len());
    }
}
