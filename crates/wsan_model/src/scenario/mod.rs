//! The scenario file: TOML parsed with serde into raw types (the private `raw` module), then
//! validated section by section into [`Scenario`], whose every value — and every quantity
//! derived from one — is known to be usable ("parse, don't validate"). `docs/scenario.md` is
//! the reference of every key.

mod actors;
mod alexandridis;
mod deployment;
mod energy;
mod fire;
mod grid;
mod rothermel;
pub use alexandridis::{AlexandridisConfig, Vegetation};
pub use deployment::{Deployment, DeploymentConfig};
pub use energy::{to_aj, to_j, Attojoules, EnergyConfig, EnergyModel, AJ_PER_J};
pub use fire::{FireSpec, NoFire, RadialConfig, Reach};
pub use rothermel::{crossing_ns, Ellipse, Landscape, RothermelConfig, RothermelFuel};
/// The constants of Alexandridis et al. (2008).
pub mod alexandridis_constants {
    pub use super::alexandridis::{A, C1, C2, P_DEN, P_H, P_VEG};
}
pub use grid::MAX_CHANGES;
mod network;
pub(crate) mod raw;
mod validate;

use schemars::JsonSchema;
use serde::Deserialize;

use crate::cell::{Cell, Grid};
use crate::error::{toml_error, ConfigError};
use crate::time::SimTime;

/// A fully validated scenario.
#[derive(Clone, Debug, PartialEq)]
pub struct Scenario {
    /// Seed of every random stream (`--seed` overrides it).
    pub seed: u64,
    /// The grid with its obstacles.
    pub grid: Grid,
    /// The cells that change during the run, in time order (ties in file order).
    pub changes: Vec<GridChange>,
    /// Cell side `L` in metres.
    pub cell_size_m: f64,
    /// The Moving AI map the obstacles came from, if any.
    pub map: Option<MapSource>,
    /// Fire model and ignitions.
    pub fire: FireConfig,
    /// Sensing and the alarm policy.
    pub sensors: SensorConfig,
    /// Where the sensors stand and how far each senses.
    pub deployment: DeploymentConfig,
    /// The sensor radio.
    pub radio: RadioConfig,
    /// The corner nodes' long links to the actors.
    pub corners: CornerConfig,
    /// The actors (possibly none).
    pub actors: Vec<ActorConfig>,
    /// What a trace records.
    pub trace: TraceConfig,
    /// When the run stops.
    pub run: RunConfig,
    /// The batteries and what the radio costs them.
    pub energy: EnergyConfig,
    /// How alarms are shared out among the actors.
    pub dispatch: DispatchConfig,
}

/// A map file named by a scenario: its path as written and its full text.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct MapSource {
    /// The path as written in the scenario (relative to the scenario file).
    pub path: String,
    /// The map's text.
    pub text: String,
}

/// How fire behaves.
#[derive(Clone, Debug, PartialEq)]
pub enum FireModel {
    /// The paper's simulation: ignition cells burn until extinguished; nothing spreads.
    None,
    /// Constant front speed in all directions from each ignition (the paper's §2.1 item 9).
    Radial(RadialConfig),
    /// A stochastic cellular automaton.
    Automaton(AutomatonConfig),
    /// Rothermel's surface fire on the standard fuel models, spread cell to cell.
    Rothermel(Box<RothermelConfig>),
    /// The cellular automaton of Alexandridis et al. (2008).
    Alexandridis(AlexandridisConfig),
}

/// Parameters of the cellular automaton.
#[derive(Clone, Debug, PartialEq)]
pub struct AutomatonConfig {
    /// Where fuel lies: drawn per cell with a probability, or given by a map.
    pub fuel: Fuel,
    /// Which neighbours a burning cell can ignite.
    pub neighbourhood: Neighbourhood,
    /// Delay from a cell's ignition to its attempt to ignite each neighbour.
    pub spread_ns: SimTime,
    /// Probability that one attempt ignites a fuelled neighbour (before wind).
    pub spread_probability: f64,
    /// How long a cell burns before it burns out.
    pub burn_ns: SimTime,
    /// Optional wind.
    pub wind: Option<Wind>,
}

/// Where fuel lies.
#[derive(Clone, Debug, PartialEq)]
pub enum Fuel {
    /// Each non-obstacle cell holds fuel with this probability, drawn from the seed.
    Density(f64),
    /// Fuel per cell, row-major, from a fuel map.
    Map {
        /// The map file as named in the scenario, with its text.
        source: MapSource,
        /// Whether each cell holds fuel, row-major.
        fuel: Vec<bool>,
    },
}

/// The cells a burning cell can ignite.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum Neighbourhood {
    /// The four orthogonal neighbours.
    VonNeumann,
    /// All eight neighbours.
    Moore,
}

/// Wind that biases spread toward a compass direction.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Wind {
    /// Direction the wind blows toward, in degrees clockwise from up (0 = toward row 1,
    /// 90 = toward the last column).
    pub to_deg: f64,
    /// Strength in [0, 1]: the spread probability toward a direction at angle θ from the
    /// wind is `p · (1 + strength · cos θ)`, clamped to [0, 1].
    pub strength: f64,
}

impl Wind {
    /// The spread probability from `p` for a step `(dr, dc)`.
    pub fn bias(&self, p: f64, dr: i32, dc: i32) -> f64 {
        // Compass angle of the step: 0 = up (dr < 0), 90 = right (dc > 0).
        let step = f64::from(dc).atan2(-f64::from(dr));
        let wind = self.to_deg.to_radians();
        (p * (1.0 + self.strength * (step - wind).cos())).clamp(0.0, 1.0)
    }
}

/// One ignition.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Ignition {
    /// The cell set alight.
    pub cell: Cell,
    /// When.
    pub at_ns: SimTime,
}

/// Fire model and ignitions.
#[derive(Clone, Debug, PartialEq)]
pub struct FireConfig {
    /// The model.
    pub model: FireModel,
    /// The ignitions, in the order given.
    pub ignitions: Vec<Ignition>,
}

/// Which detections raise a new alarm (each alarm floods the whole network once).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AlarmPolicy {
    /// The paper: every detecting sensor raises its own alarm.
    EveryCell,
    /// A detecting sensor raises an alarm only if it has heard no alarm from a cell within
    /// `radius_cells` (Chebyshev) of its own.
    NewArea {
        /// The suppression radius in cells.
        radius_cells: u32,
    },
    /// A detecting sensor raises an alarm only if it has heard no alarm at all.
    FirstOnly,
}

/// Sensing and alarms.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SensorConfig {
    /// Sampling period; 0 means a sensor notices its cell igniting at that instant.
    pub sample_period_ns: SimTime,
    /// Delay from the sample that sees fire to the detection.
    pub detection_delay_ns: SimTime,
    /// How long a sensor survives in its burning cell; `None`: sensors survive fire.
    pub survive_burning_ns: Option<SimTime>,
    /// Which detections raise alarms.
    pub alarm: AlarmPolicy,
    /// Period of every live sensor's status report to its nearest corner; `None`: no reports.
    pub report_period_ns: Option<SimTime>,
}

/// The sensor radio.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RadioConfig {
    /// Whether sensors transmit at all.
    pub enabled: bool,
    /// Radio range in metres.
    pub range_m: f64,
    /// Fixed part of the per-hop latency.
    pub hop_latency_ns: SimTime,
    /// Upper bound of the uniform per-delivery jitter added to the hop latency.
    pub jitter_ns: SimTime,
    /// Probability that one delivery is lost.
    pub loss: f64,
}

/// The corner nodes' long links.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CornerConfig {
    /// Latency of a corner → actor link.
    pub link_latency_ns: SimTime,
    /// Probability that one corner → actor delivery is lost.
    pub link_loss: f64,
}

/// How the fleet shares out its fires (`[dispatch] policy`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Deserialize, JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum DispatchPolicy {
    /// Each alarm goes to the actor whose start is nearest (octile), fixed for the run.
    NearestStart,
    /// Each new alarm goes to the actor with the lowest planned path cost from where it is,
    /// idle actors before busy ones.
    Nearest,
    /// The pending fires go to the available actors by a minimum-cost assignment, made again
    /// whenever an alarm arrives or an actor finishes a task.
    Hungarian,
    /// The actors bid their path costs to each other over their own link; the lowest wins.
    Auction,
    /// The run stops at each decision `nearest` or `hungarian` would make and waits for its
    /// caller (a stepped simulation: `wsan_kernel::Sim`, Python's `wsan.Sim`) to decide.
    External,
}

impl DispatchPolicy {
    /// Every policy, in the order configs list them.
    pub const ALL: [DispatchPolicy; 5] = [
        DispatchPolicy::NearestStart,
        DispatchPolicy::Nearest,
        DispatchPolicy::Hungarian,
        DispatchPolicy::Auction,
        DispatchPolicy::External,
    ];

    /// The name used in configs and output.
    pub fn name(self) -> &'static str {
        match self {
            DispatchPolicy::NearestStart => "nearest-start",
            DispatchPolicy::Nearest => "nearest",
            DispatchPolicy::Hungarian => "hungarian",
            DispatchPolicy::Auction => "auction",
            DispatchPolicy::External => "external",
        }
    }
}

/// `[dispatch]`: the policy, and the actors' own link for `auction`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DispatchConfig {
    /// The policy.
    pub policy: DispatchPolicy,
    /// Latency of one actor → actor message (auction bids, handed-on tasks).
    pub link_latency_ns: SimTime,
    /// Probability that one actor → actor message is lost.
    pub link_loss: f64,
}

impl Default for DispatchConfig {
    fn default() -> Self {
        DispatchConfig {
            policy: DispatchPolicy::NearestStart,
            link_latency_ns: 10_000_000,
            link_loss: 0.0,
        }
    }
}

/// The planners a config can name.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Deserialize, JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum PlannerKind {
    /// The paper's incremental direction rule with anticlockwise free-space search.
    Paper,
    /// Optimal 8-connected A* with octile costs.
    Astar,
    /// D* Lite: A*'s costs, repaired as cells change rather than searched afresh.
    DstarLite,
    /// Theta*: any-angle paths between cell centres along lines of sight.
    Theta,
}

impl PlannerKind {
    /// The name used in configs and output.
    pub fn name(self) -> &'static str {
        match self {
            PlannerKind::Paper => "paper",
            PlannerKind::Astar => "astar",
            PlannerKind::DstarLite => "dstar-lite",
            PlannerKind::Theta => "theta",
        }
    }

    /// Parses a planner name.
    pub fn from_name(s: &str) -> Option<Self> {
        match s {
            "paper" => Some(PlannerKind::Paper),
            "astar" => Some(PlannerKind::Astar),
            "dstar-lite" => Some(PlannerKind::DstarLite),
            "theta" => Some(PlannerKind::Theta),
            _ => None,
        }
    }
}

/// One actor.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ActorConfig {
    /// Start (and home) cell.
    pub start: Cell,
    /// Speed in metres per second.
    pub speed_mps: f64,
    /// Its planner.
    pub planner: PlannerKind,
    /// Whether a diagonal step may cut an obstacle's corner (planners that honour it).
    pub corner_cutting: bool,
    /// Time of a straight step, `round(L / v)`, derived once (it fits the clock).
    pub straight_ns: SimTime,
    /// Time of a diagonal step, `round(√2 · L / v)`, derived once (it fits the clock).
    pub diagonal_ns: SimTime,
    /// Time to turn by 45°.
    pub rotation_ns_per_45deg: SimTime,
    /// Time to put out one burning cell.
    pub extinguish_ns_per_cell: SimTime,
    /// Whether it goes back to its start when no alarm is left.
    pub return_home: bool,
    /// Cells it can put out before it must refill at its start; `None`: unlimited.
    pub water_cells: Option<u32>,
    /// Time to refill at its start.
    pub refill_ns: SimTime,
    /// When it breaks down and stops where it is; `None`: never.
    pub breaks_down_at_ns: Option<SimTime>,
    /// Whether burning cells (other than the one it goes to put out) are impassable for it.
    pub avoid_burning: bool,
    /// What it knows of the map.
    pub knowledge: Knowledge,
}

/// What an actor knows of the map.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Knowledge {
    /// The true map, changes included the moment they happen.
    Full,
    /// What it has seen: it starts from `known` and learns the true state of every cell
    /// within `radius` (Chebyshev) of each cell it arrives in.
    Sensed {
        /// What it knows at the start.
        known: KnownMap,
        /// How far it sees, in cells.
        radius: u32,
    },
}

impl Knowledge {
    /// `full` or `sensed`, as configs spell it.
    pub fn name(self) -> &'static str {
        match self {
            Knowledge::Full => "full",
            Knowledge::Sensed { .. } => "sensed",
        }
    }
}

/// What a `sensed` actor knows of the map before it has seen anything.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum KnownMap {
    /// The obstacles of the scenario file.
    Initial,
    /// Nothing: every cell free.
    None,
}

/// A cell of the grid that changes during a run (a tree falls across a track, or one is
/// cleared). It changes where actors may go; the cell's sensor and fuel stay as they were.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct GridChange {
    /// The cell.
    pub cell: Cell,
    /// When.
    pub at_ns: SimTime,
    /// Whether it becomes blocked (else free).
    pub blocked: bool,
}

/// How much a trace records.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum TraceDetail {
    /// Every delivery, duplicate and loss.
    Full,
    /// Only deliveries that are first copies (duplicates and losses are counted, not recorded).
    FirstCopies,
    /// No radio events (fire, alarms at actors and actor events only).
    Off,
}

/// What a trace records.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TraceConfig {
    /// Radio detail.
    pub detail: TraceDetail,
    /// Interval between Foxglove view frames.
    pub frame_interval_ns: SimTime,
}

/// When a run stops.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RunConfig {
    /// Stop at this virtual time even if events remain.
    pub until_ns: Option<SimTime>,
    /// End the run the moment the network reaches this state.
    pub stop_when: Option<StopWhen>,
}

/// A state of the network that ends a run (`[run] stop_when`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StopWhen {
    /// The first sensor dies, of any cause.
    FirstDeath,
    /// Half the sensors, rounded up, are dead.
    HalfDead,
    /// Some live sensor can no longer reach any corner node over live sensors.
    Partitioned,
}

impl StopWhen {
    /// The name configs and summaries use.
    pub fn name(self) -> &'static str {
        match self {
            StopWhen::FirstDeath => "first-death",
            StopWhen::HalfDead => "half-dead",
            StopWhen::Partitioned => "partitioned",
        }
    }
}

/// Default suppression radius of the `new-area` alarm policy, in cells.
pub const DEFAULT_ALARM_RADIUS_CELLS: u32 = 10;

/// The largest cell side a scenario may give, in metres: beyond it positions in the trace
/// would no longer be finite numbers.
pub const MAX_CELL_SIZE_M: f64 = 1e12;

/// The smallest cell side a scenario may give, in metres: a millimetre, so that areas over
/// the domain (a cell's square, the sensing discs within it) stay normal numbers.
pub const MIN_CELL_SIZE_M: f64 = 1e-3;

/// The shortest sensing range a scenario may give, in metres: a micrometre, so that the
/// uncovered ground in units of r² stays a finite number.
pub const MIN_SENSING_RANGE_M: f64 = 1e-6;

/// Reads the text of a file a scenario names (a `.map`), given the name as written.
/// The model does no I/O itself: the caller resolves the path (relative to the scenario).
pub type LoadFile<'a> = dyn FnMut(&str) -> Result<String, String> + 'a;

impl Scenario {
    /// Parses and validates a scenario that names no files.
    pub fn from_toml_str(text: &str, file: &str) -> Result<Scenario, ConfigError> {
        Self::from_toml_str_with(text, file, &mut |p: &str| {
            Err(format!(
                "cannot read '{p}': this scenario was given without a file system"
            ))
        })
    }

    /// Parses and validates a scenario; `load` reads files it names (`grid.map`, `fire.fuel_map`).
    pub fn from_toml_str_with(
        text: &str,
        file: &str,
        load: &mut LoadFile<'_>,
    ) -> Result<Scenario, ConfigError> {
        let raw: raw::RawScenario = toml::from_str(text).map_err(|e| toml_error(text, file, &e))?;
        // The files it names read without the byte-order mark some editors put first.
        let mut load = |p: &str| {
            load(p).map(|t| match t.strip_prefix('\u{feff}') {
                Some(rest) => rest.to_string(),
                None => t,
            })
        };
        validate::Validator { text, file }.scenario(raw, &mut load)
    }

    /// Whether a run of it waits for a caller to decide (`[dispatch] policy = "external"`
    /// with actors): the command line cannot run it, a stepped simulation can.
    pub fn needs_caller(&self) -> bool {
        self.dispatch.policy == DispatchPolicy::External && !self.actors.is_empty()
    }

    /// Why the command line cannot run it, if it cannot.
    pub const NEEDS_CALLER: &'static str = "[dispatch] policy = \"external\" waits for a caller to decide: step the run with wsan.Sim (Python) or wsan_kernel::Sim, or choose another policy";

    /// Whether the map can change during a run, or some actor learns it or avoids fire: then
    /// each actor plans on what it believes of the map, not on the scenario's grid.
    pub fn is_dynamic(&self) -> bool {
        !self.changes.is_empty()
            || self
                .actors
                .iter()
                .any(|a| a.avoid_burning || a.knowledge != Knowledge::Full)
    }

    /// The actor planner names known to this build.
    pub fn planner_names() -> &'static [&'static str] {
        &["paper", "astar", "dstar-lite", "theta"]
    }

    /// The JSON Schema (2020-12) of scenario files, with every key's description.
    pub fn json_schema() -> serde_json::Value {
        let schema = schemars::generate::SchemaSettings::draft2020_12()
            .into_generator()
            .into_root_schema_for::<raw::RawScenario>();
        crate::schema::strict(serde_json::to_value(schema).unwrap_or_default())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_follow_the_spec() {
        let s = Scenario::from_toml_str("[grid]\nrows = 20\ncols = 20\n", "t.toml").expect("valid");
        assert_eq!(s.seed, 0);
        assert_eq!(s.cell_size_m, 10.0);
        assert_eq!(s.radio.range_m, 15.0);
        assert_eq!(s.radio.hop_latency_ns, 5_000_000);
        assert_eq!(s.corners.link_latency_ns, 10_000_000);
        assert_eq!(s.actors.len(), 1);
        assert_eq!(s.actors[0].start, Cell::new(10, 10));
        assert_eq!(s.sensors.sample_period_ns, 1_000_000_000);
        assert_eq!(s.fire.model, FireModel::None);
    }

    #[test]
    fn unknown_key_names_table_line_and_suggestion() {
        let e = Scenario::from_toml_str("[grid]\nrows = 5\nobstacle = []\n", "x.toml")
            .expect_err("bad");
        let m = e.to_string();
        assert!(
            m.starts_with("unknown key 'grid.obstacle' at x.toml:3:1"),
            "{m}"
        );
        assert!(m.contains("did you mean 'obstacles'?"), "{m}");
    }

    /// What a user reads for a file that does not fit the schema: the full dotted key, the
    /// place, and what was expected in the user's words, never a Rust type name.
    #[test]
    fn type_and_key_errors_speak_the_users_words() {
        let cases: &[(&str, &[&str])] = &[
            (
                "[fire]\nmodel = \"automaton\"\nwind = 45\n",
                &[
                    "invalid value for 'fire.wind': the whole number 45",
                    "at t.toml:3:8",
                    "expected a table like { to_deg = 90.0, strength = 0.5 }",
                ],
            ),
            (
                "[grid]\nrows = \"50\"\n",
                &[
                    "invalid value for 'grid.rows': the string \"50\"",
                    "t.toml:2:8",
                    "expected a whole number",
                ],
            ),
            (
                "[grid]\ncell_size_m = true\n",
                &["'grid.cell_size_m': true", "expected a number"],
            ),
            (
                "[fire]\nmodel = \"automaton\"\nwind = { to_deg = 10.0, strenght = 0.5 }\n",
                &[
                    "unknown key 'fire.wind.strenght'",
                    "t.toml:3:25",
                    "did you mean 'strength'?",
                ],
            ),
            (
                "[grid]\nrows = 5\n[[grid.nope]]\nx = 1\n",
                &["unknown key 'grid.nope'", "t.toml:3:"],
            ),
            (
                "[[actors]]\n[[actors]]\nsped_mps = 2.0\n",
                &[
                    "unknown key 'actors.1.sped_mps'",
                    "t.toml:3:1",
                    "did you mean 'speed_mps'?",
                ],
            ),
            (
                "[grid]\nobstacles = [[1, 2, 3]]\n",
                &["'grid.obstacles.0'", "expected a cell [row, col]"],
            ),
            (
                "[[actors]]\nplanner = \"astra\"\n",
                &[
                    "unknown value \"astra\" for 'actors.0.planner'",
                    "did you mean \"astar\"?",
                ],
            ),
        ];
        for (text, want) in cases {
            let e = Scenario::from_toml_str(text, "t.toml").expect_err(text);
            let m = e.to_string();
            for w in *want {
                assert!(m.contains(w), "{text:?}: expected {w:?} in {m:?}");
            }
            for rust in ["i64", "f64", "struct", "Raw", "sequence"] {
                assert!(!m.contains(rust), "{text:?}: {m}");
            }
        }
    }

    #[test]
    fn wind_bias_favours_downwind() {
        let w = Wind {
            to_deg: 90.0,
            strength: 0.5,
        };
        assert!((w.bias(0.5, 0, 1) - 0.75).abs() < 1e-12);
        assert!((w.bias(0.5, 0, -1) - 0.25).abs() < 1e-12);
        assert!((w.bias(0.5, -1, 0) - 0.5).abs() < 1e-12);
    }
}
