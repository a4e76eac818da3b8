//! The trace's topics: one per event kind, each a JSON message type whose JSON Schema is
//! generated from the Rust type (the one source of truth for writers and readers).

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};
use wsan_kernel::{Event, Goal};
use wsan_model::{Cell, TraceDetail};

/// Every topic, in channel order. The names are part of the trace format.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Topic {
    /// The run's layout: grid, obstacles, fuel, actors.
    Start,
    /// A cell caught fire.
    Ignition,
    /// A cell burned out.
    BurnOut,
    /// A sensor died in its burning cell.
    SensorDied,
    /// A sensor detected fire.
    Detection,
    /// A transmission (broadcast or corner link).
    Transmit,
    /// A first-copy arrival.
    Delivery,
    /// A duplicate arrival.
    Duplicate,
    /// A copy lost on its link.
    Loss,
    /// A corner node forwarded an alarm.
    CornerForward,
    /// An actor got the first copy of an alarm.
    ActorAlarm,
    /// An actor planned.
    Plan,
    /// An actor moved one cell.
    Move,
    /// An actor began extinguishing.
    ExtinguishStart,
    /// An actor put a cell out.
    Extinguished,
    /// An actor returned home.
    Returned,
    /// The run ended.
    Finished,
    /// The run summary (the `run --json` object).
    Summary,
    /// Foxglove view: the forest as a colour grid.
    ViewGrid,
    /// Foxglove view: actors and their planned paths.
    ViewScene,
}

impl Topic {
    /// All topics in channel order.
    pub const ALL: [Topic; 20] = [
        Topic::Start,
        Topic::Ignition,
        Topic::BurnOut,
        Topic::SensorDied,
        Topic::Detection,
        Topic::Transmit,
        Topic::Delivery,
        Topic::Duplicate,
        Topic::Loss,
        Topic::CornerForward,
        Topic::ActorAlarm,
        Topic::Plan,
        Topic::Move,
        Topic::ExtinguishStart,
        Topic::Extinguished,
        Topic::Returned,
        Topic::Finished,
        Topic::Summary,
        Topic::ViewGrid,
        Topic::ViewScene,
    ];

    /// The topic name.
    pub fn name(self) -> &'static str {
        match self {
            Topic::Start => "/run/start",
            Topic::Ignition => "/fire/ignition",
            Topic::BurnOut => "/fire/burn_out",
            Topic::SensorDied => "/sensors/died",
            Topic::Detection => "/sensors/detection",
            Topic::Transmit => "/radio/transmit",
            Topic::Delivery => "/radio/delivery",
            Topic::Duplicate => "/radio/duplicate",
            Topic::Loss => "/radio/loss",
            Topic::CornerForward => "/corners/forward",
            Topic::ActorAlarm => "/actors/alarm",
            Topic::Plan => "/actors/plan",
            Topic::Move => "/actors/move",
            Topic::ExtinguishStart => "/actors/extinguish_start",
            Topic::Extinguished => "/actors/extinguished",
            Topic::Returned => "/actors/returned",
            Topic::Finished => "/run/finished",
            Topic::Summary => "/run/summary",
            Topic::ViewGrid => "/view/grid",
            Topic::ViewScene => "/view/scene",
        }
    }

    /// The topic with this name.
    pub fn from_name(name: &str) -> Option<Topic> {
        Topic::ALL.into_iter().find(|t| t.name() == name)
    }

    /// The schema name of the topic's channel.
    pub fn schema_name(self) -> &'static str {
        match self {
            Topic::Start => "wsan.RunStart",
            Topic::Ignition | Topic::BurnOut | Topic::SensorDied => "wsan.CellEvent",
            Topic::Detection => "wsan.Detection",
            Topic::Transmit => "wsan.Transmit",
            Topic::Delivery | Topic::Duplicate | Topic::Loss => "wsan.Copy",
            Topic::CornerForward => "wsan.CornerForward",
            Topic::ActorAlarm => "wsan.ActorAlarm",
            Topic::Plan => "wsan.Plan",
            Topic::Move => "wsan.Move",
            Topic::ExtinguishStart | Topic::Extinguished | Topic::Returned => "wsan.ActorCell",
            Topic::Finished => "wsan.Finished",
            Topic::Summary => "wsan.Summary",
            Topic::ViewGrid => "foxglove.Grid",
            Topic::ViewScene => "foxglove.SceneUpdate",
        }
    }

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
            Topic::Ignition | Topic::BurnOut | Topic::SensorDied => {
                gen(schemars::schema_for!(CellEvent))
            }
            Topic::Detection => gen(schemars::schema_for!(Detection)),
            Topic::Transmit => gen(schemars::schema_for!(Transmit)),
            Topic::Delivery | Topic::Duplicate | Topic::Loss => gen(schemars::schema_for!(Copy)),
            Topic::CornerForward => gen(schemars::schema_for!(CornerForward)),
            Topic::ActorAlarm => gen(schemars::schema_for!(ActorAlarm)),
            Topic::Plan => gen(schemars::schema_for!(PlanMsg)),
            Topic::Move => gen(schemars::schema_for!(Move)),
            Topic::ExtinguishStart | Topic::Extinguished | Topic::Returned => {
                gen(schemars::schema_for!(ActorCell))
            }
            Topic::Finished => gen(schemars::schema_for!(Finished)),
            Topic::Summary => gen(schemars::schema_for!(wsan_kernel::Summary)),
            Topic::ViewGrid => include_bytes!("../schemas/Grid.json").to_vec(),
            Topic::ViewScene => include_bytes!("../schemas/SceneUpdate.json").to_vec(),
        }
    }

    /// Its position in [`Topic::ALL`] (and its channel's).
    pub fn index(self) -> usize {
        self as usize
    }

    /// Whether `detail` records this topic.
    pub fn recorded(self, detail: TraceDetail) -> bool {
        match self {
            Topic::Transmit | Topic::Duplicate | Topic::Loss => detail == TraceDetail::Full,
            Topic::Delivery => detail != TraceDetail::Off,
            _ => true,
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

/// The end of the run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Finished {
    /// Corners every one of whose sensors died.
    pub isolated_corners: Vec<u8>,
    /// Whether `until_s` stopped the run.
    pub cut_short: bool,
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

/// Encodes an event as its topic and JSON message into `buf` (cleared first).
///
/// The hot radio events are written by hand, byte for byte what `serde_json` writes for
/// their types (a test holds them equal); the rest go through `serde_json`.
pub fn encode(ev: &Event<'_>, buf: &mut Vec<u8>) -> Option<Topic> {
    buf.clear();
    let json = |buf: &mut Vec<u8>, v: &dyn erased::Ser| v.write(buf);
    let topic = match ev {
        Event::Delivery {
            from,
            to,
            alarm,
            duplicate,
        } => {
            copy_json(buf, *from, Some(*to), *alarm);
            return Some(if *duplicate {
                Topic::Duplicate
            } else {
                Topic::Delivery
            });
        }
        Event::Loss { from, to, alarm } => {
            copy_json(buf, *from, Some(*to), *alarm);
            return Some(Topic::Loss);
        }
        Event::Transmit { from, to, alarm } => {
            copy_json(buf, *from, *to, *alarm);
            return Some(Topic::Transmit);
        }
        Event::Ignition { cell } => {
            json(buf, &CellEvent { cell: *cell });
            Topic::Ignition
        }
        Event::BurnOut { cell } => {
            json(buf, &CellEvent { cell: *cell });
            Topic::BurnOut
        }
        Event::SensorDied { cell } => {
            json(buf, &CellEvent { cell: *cell });
            Topic::SensorDied
        }
        Event::Detection { cell, raised } => {
            json(
                buf,
                &Detection {
                    cell: *cell,
                    raised: *raised,
                },
            );
            Topic::Detection
        }
        Event::CornerForward { corner, alarm } => {
            json(
                buf,
                &CornerForward {
                    corner: *corner,
                    alarm: *alarm,
                },
            );
            Topic::CornerForward
        }
        Event::ActorAlarm {
            actor,
            alarm,
            accepted,
        } => {
            json(
                buf,
                &ActorAlarm {
                    actor: *actor,
                    alarm: *alarm,
                    accepted: *accepted,
                },
            );
            Topic::ActorAlarm
        }
        Event::Plan { actor, goal, plan } => {
            json(
                buf,
                &PlanMsg {
                    actor: *actor,
                    goal: match goal {
                        Goal::Fire => "fire".into(),
                        Goal::Home => "home".into(),
                    },
                    planner: plan.planner.to_string(),
                    from: plan.from,
                    to: plan.to,
                    path: plan.path.clone(),
                    moves: plan.moves() as u64,
                    length: (plan.length() * 1e6).round() / 1e6,
                    reached: plan.reached,
                    failure: plan.failure.as_ref().map(|f| f.name().to_string()),
                    detail: plan.failure.as_ref().map(|f| f.to_string()),
                },
            );
            Topic::Plan
        }
        Event::Move { actor, from, to } => {
            json(
                buf,
                &Move {
                    actor: *actor,
                    from: *from,
                    to: *to,
                },
            );
            Topic::Move
        }
        Event::ExtinguishStart { actor, cell } => {
            json(
                buf,
                &ActorCell {
                    actor: *actor,
                    cell: *cell,
                },
            );
            Topic::ExtinguishStart
        }
        Event::Extinguished { actor, cell } => {
            json(
                buf,
                &ActorCell {
                    actor: *actor,
                    cell: *cell,
                },
            );
            Topic::Extinguished
        }
        Event::Returned { actor, cell } => {
            json(
                buf,
                &ActorCell {
                    actor: *actor,
                    cell: *cell,
                },
            );
            Topic::Returned
        }
        Event::Finished {
            isolated_corners,
            cut_short,
        } => {
            json(
                buf,
                &Finished {
                    isolated_corners: isolated_corners.clone(),
                    cut_short: *cut_short,
                },
            );
            Topic::Finished
        }
    };
    Some(topic)
}

mod erased {
    /// Object-safe serialisation into a buffer.
    pub trait Ser {
        fn write(&self, buf: &mut Vec<u8>);
    }

    impl<T: serde::Serialize> Ser for T {
        fn write(&self, buf: &mut Vec<u8>) {
            // Serialising these plain structs into memory cannot fail.
            let _ = serde_json::to_writer(&mut *buf, self);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hand_written_json_equals_serde() {
        let a = Cell::new(3, 17);
        let mut buf = Vec::new();
        encode(
            &Event::Delivery {
                from: 1,
                to: 22,
                alarm: a,
                duplicate: false,
            },
            &mut buf,
        );
        assert_eq!(
            buf,
            serde_json::to_vec(&Copy {
                from: 1,
                to: 22,
                alarm: a
            })
            .expect("json")
        );
        encode(
            &Event::Loss {
                from: 4_000_000,
                to: 7,
                alarm: a,
            },
            &mut buf,
        );
        assert_eq!(
            buf,
            serde_json::to_vec(&Copy {
                from: 4_000_000,
                to: 7,
                alarm: a
            })
            .expect("json")
        );
        encode(
            &Event::Transmit {
                from: 0,
                to: None,
                alarm: a,
            },
            &mut buf,
        );
        assert_eq!(
            buf,
            serde_json::to_vec(&Transmit {
                from: 0,
                to: None,
                alarm: a
            })
            .expect("json")
        );
        encode(
            &Event::Transmit {
                from: 400,
                to: Some(404),
                alarm: a,
            },
            &mut buf,
        );
        assert_eq!(
            buf,
            serde_json::to_vec(&Transmit {
                from: 400,
                to: Some(404),
                alarm: a
            })
            .expect("json")
        );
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
