//! The topics of a trace, each with its name, its schema's name and what `[trace] detail`
//! records, and a message as a reader hands it on. The names are part of the trace format.

use wsan_model::TraceDetail;

/// Every topic, in channel order. The names are part of the trace format.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Topic {
    /// The run's layout: grid, obstacles, fuel, actors.
    Start,
    /// A cell caught fire.
    Ignition,
    /// A cell burned out.
    BurnOut,
    /// A sensor died: of its burning cell, or of its battery.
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
    /// A battery-powered corner node died.
    CornerDied,
    /// Every sensor's remaining battery at a view frame's instant.
    EnergyFrame,
    /// Foxglove view: the remaining-energy layer as a colour grid.
    ViewEnergy,
    /// A fire was given to an actor.
    Assign,
    /// An auction bid over the actors' link.
    Bid,
    /// An actor began or finished refilling.
    Refill,
    /// An actor broke down.
    BrokeDown,
    /// A cell became blocked or free for the actors.
    WorldChange,
    /// A `sensed` actor learned cells.
    Sensed,
    /// The share of the domain live sensors cover, at the start and after each death (runs
    /// of scenarios that name their deployment).
    Coverage,
}

impl Topic {
    /// All topics in channel order.
    pub const ALL: [Topic; 30] = [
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
        Topic::CornerDied,
        Topic::EnergyFrame,
        Topic::ViewEnergy,
        Topic::Assign,
        Topic::Bid,
        Topic::Refill,
        Topic::BrokeDown,
        Topic::WorldChange,
        Topic::Sensed,
        Topic::Coverage,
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
            Topic::CornerDied => "/corners/died",
            Topic::EnergyFrame => "/sensors/energy",
            Topic::ViewEnergy => "/view/energy",
            Topic::Assign => "/dispatch/assign",
            Topic::Bid => "/dispatch/bid",
            Topic::Refill => "/actors/refill",
            Topic::BrokeDown => "/actors/breakdown",
            Topic::WorldChange => "/world/change",
            Topic::Sensed => "/actors/sensed",
            Topic::Coverage => "/sensors/coverage",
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
            Topic::Ignition | Topic::BurnOut => "wsan.CellEvent",
            Topic::SensorDied => "wsan.SensorDied",
            Topic::CornerDied => "wsan.CornerDied",
            Topic::EnergyFrame => "wsan.EnergyFrame",
            Topic::Detection => "wsan.Detection",
            Topic::Transmit => "wsan.Transmit",
            Topic::Delivery | Topic::Duplicate | Topic::Loss => "wsan.Copy",
            Topic::CornerForward => "wsan.CornerForward",
            Topic::ActorAlarm => "wsan.ActorAlarm",
            Topic::Plan => "wsan.Plan",
            Topic::Move => "wsan.Move",
            Topic::ExtinguishStart | Topic::Extinguished | Topic::Returned | Topic::BrokeDown => {
                "wsan.ActorCell"
            }
            Topic::Assign => "wsan.Assign",
            Topic::Bid => "wsan.Bid",
            Topic::Refill => "wsan.Refill",
            Topic::WorldChange => "wsan.WorldChange",
            Topic::Sensed => "wsan.Sensed",
            Topic::Coverage => "wsan.Coverage",
            Topic::Finished => "wsan.Finished",
            Topic::Summary => "wsan.Summary",
            Topic::ViewGrid => "foxglove.Grid",
            Topic::ViewScene => "foxglove.SceneUpdate",
            Topic::ViewEnergy => "foxglove.Grid",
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

/// One message of a trace, as read.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct TraceMessage {
    /// Its topic.
    pub topic: Topic,
    /// Virtual time in ns (`log_time` less the offset).
    pub time_ns: u64,
    /// The JSON message.
    pub data: Vec<u8>,
}
