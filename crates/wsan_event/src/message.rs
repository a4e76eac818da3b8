//! The trace's messages: one JSON type per topic, whose JSON Schema is generated from the
//! Rust type, and [`Msg`], the one place where an event becomes a message and a message is
//! read back.

use serde::de::DeserializeOwned;
use serde::Serialize;
use wsan_model::Cell;

pub use crate::topic::Topic;
use crate::topic::TraceMessage;
use crate::{Cause, Event, Summary};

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

mod records;
pub use records::*;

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
            Event::SensorDied {
                cell,
                sensor,
                cause,
            } => Msg::SensorDied(SensorDied {
                cell,
                sensor,
                cause: cause.name().into(),
            }),
            Event::CornerDied { corner } => Msg::CornerDied(CornerDied { corner }),
            Event::EnergyFrame { levels } => {
                use base64::Engine as _;
                Msg::EnergyFrame(EnergyFrame {
                    levels: base64::engine::general_purpose::STANDARD.encode(levels),
                })
            }
            Event::Detection {
                cell,
                sensor,
                raised,
            } => Msg::Detection(Detection {
                cell,
                sensor,
                raised,
            }),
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
mod tests;
