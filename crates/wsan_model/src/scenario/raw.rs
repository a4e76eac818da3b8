//! The scenario file as written: every key optional, so defaults and messages are ours.
//! serde reads these (unknown keys refused); the doc comments are the keys' descriptions in
//! the generated JSON Schema (`wsan schema scenario`).

use schemars::JsonSchema;
use serde::Deserialize;

use super::{DispatchPolicy, KnownMap, Neighbourhood, PlannerKind, TraceDetail};

/// A cell as written, `[row, col]`: exactly two whole numbers (serde's fixed-size arrays
/// would quietly drop a third).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct RawCell(pub [i64; 2]);

impl<'de> Deserialize<'de> for RawCell {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> serde::de::Visitor<'de> for V {
            type Value = RawCell;
            fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str("a cell [row, col]")
            }
            fn visit_seq<A: serde::de::SeqAccess<'de>>(
                self,
                mut a: A,
            ) -> Result<RawCell, A::Error> {
                use serde::de::Error;
                let mut v = [0i64; 2];
                for (i, slot) in v.iter_mut().enumerate() {
                    *slot = a
                        .next_element()?
                        .ok_or_else(|| A::Error::invalid_length(i, &self))?;
                }
                if a.next_element::<serde::de::IgnoredAny>()?.is_some() {
                    return Err(A::Error::invalid_length(3, &self));
                }
                Ok(RawCell(v))
            }
        }
        d.deserialize_seq(V)
    }
}

impl JsonSchema for RawCell {
    fn schema_name() -> std::borrow::Cow<'static, str> {
        "Cell".into()
    }

    fn json_schema(_: &mut schemars::SchemaGenerator) -> schemars::Schema {
        schemars::json_schema!({
            "description": "a cell [row, col], 1-based",
            "type": "array",
            "items": {"type": "integer", "minimum": 1},
            "minItems": 2,
            "maxItems": 2
        })
    }

    fn inline_schema() -> bool {
        true
    }
}

/// A wsan scenario: the forest, the fire, the sensor network and the actors.
#[derive(Deserialize, Default, JsonSchema)]
#[serde(deny_unknown_fields)]
#[schemars(title = "wsan scenario")]
pub(crate) struct RawScenario {
    /// Seed of every random stream (`--seed` overrides it). Default 0.
    pub seed: Option<i64>,
    /// The forest: its size, cell size and obstacles.
    pub grid: Option<RawGrid>,
    /// The fire model and its ignitions.
    pub fire: Option<RawFire>,
    /// Sensing and the alarm policy.
    pub sensors: Option<RawSensors>,
    /// The sensors' radio.
    pub radio: Option<RawRadio>,
    /// The corner nodes' long links to the actors.
    pub corners: Option<RawCorners>,
    /// The actors; `actors = []` for none. Default: one actor at the centre.
    pub actors: Option<Vec<RawActor>>,
    /// What a trace records.
    pub trace: Option<RawTrace>,
    /// When the run stops.
    pub run: Option<RawRun>,
    /// The sensors' batteries and what the radio costs them.
    pub energy: Option<RawEnergy>,
    /// How alarms are shared out among the actors.
    pub dispatch: Option<RawDispatch>,
}

/// How alarms are shared out among the actors.
#[derive(Deserialize, Default, JsonSchema)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawDispatch {
    /// `nearest-start` (default), `nearest`, `hungarian` or `auction`.
    pub policy: Option<DispatchPolicy>,
    /// Auction: latency of one actor → actor message, milliseconds (default 10).
    pub link_latency_ms: Option<f64>,
    /// Auction: probability that one actor → actor message is lost (default 0).
    pub link_loss: Option<f64>,
}

/// The forest.
#[derive(Deserialize, Default, JsonSchema)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawGrid {
    /// Rows (default 20; taken from `map` when one is given).
    pub rows: Option<i64>,
    /// Columns (default 20; taken from `map` when one is given).
    pub cols: Option<i64>,
    /// Cell side L in metres (default 10).
    pub cell_size_m: Option<f64>,
    /// Obstacle cells as `[row, col]`, 1-based.
    pub obstacles: Option<Vec<RawCell>>,
    /// A Moving AI `.map` file, relative to the scenario file; its blocked terrain are the
    /// obstacles.
    pub map: Option<String>,
    /// Cells that change during the run: `{ cell = [row, col], at_s = T, becomes = "blocked" | "free" }`.
    pub changes: Option<Vec<RawChange>>,
}

/// A cell that becomes blocked (a falling tree) or free at a time.
#[derive(Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawChange {
    /// The cell, `[row, col]`.
    pub cell: RawCell,
    /// When, seconds.
    pub at_s: f64,
    /// `blocked` or `free`.
    pub becomes: Becomes,
}

/// What a changing cell becomes.
#[derive(Deserialize, Clone, Copy, PartialEq, Eq, JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub(crate) enum Becomes {
    /// An obstacle.
    Blocked,
    /// Free.
    Free,
}

/// What an actor knows of the map.
#[derive(Deserialize, Clone, Copy, PartialEq, Eq, JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub(crate) enum RawKnowledge {
    /// The true map, changes included as they happen.
    Full,
    /// What it has sensed around the cells it arrived in.
    Sensed,
}

#[derive(Deserialize, Clone, Copy, PartialEq, Eq, JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub(crate) enum RawModel {
    None,
    Radial,
    Automaton,
    Rothermel,
    Alexandridis,
}

/// The fire.
#[derive(Deserialize, Default, JsonSchema)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawFire {
    /// `none` (cells burn until put out), `radial` (a front at `speed_mps`), `automaton`,
    /// `rothermel` (Rothermel's surface fire on `fuel_model` or `fuel_map`) or `alexandridis`
    /// (the automaton of Alexandridis et al. 2008).
    pub model: Option<RawModel>,
    /// The ignitions: `{ cell = [row, col], at_s = seconds }`.
    pub ignitions: Option<Vec<RawIgnition>>,
    /// Radial: front speed, metres per second.
    pub speed_mps: Option<f64>,
    /// Radial, automaton, rothermel: seconds a cell burns before it burns out (rothermel's
    /// default: the fuel's flame residence time).
    pub burn_s: Option<f64>,
    /// Automaton: probability that a cell holds fuel (default 1).
    pub fuel_density: Option<f64>,
    /// Automaton: a Moving AI `.map` whose `.` `G` `T` cells hold fuel; rothermel: an ESRI
    /// ASCII raster (`.asc`) of fuel model numbers (NODATA: no fuel).
    pub fuel_map: Option<String>,
    /// Automaton: `von-neumann` (4 neighbours, default) or `moore` (8).
    pub neighbourhood: Option<Neighbourhood>,
    /// Automaton: seconds from a cell's ignition to its attempt on each neighbour (default 60).
    pub spread_s: Option<f64>,
    /// Automaton: probability that one attempt ignites a fuelled neighbour (default 1).
    pub spread_probability: Option<f64>,
    /// Automaton: wind `{ to_deg, strength }`; rothermel: `{ to_deg, speed_mps }` at midflame
    /// height (or at 20 ft with `wind_adjustment`); alexandridis: `{ to_deg, speed_mps }`.
    pub wind: Option<RawWind>,
    /// Rothermel: a standard fuel model by code (`"GR2"`) or number (`102`).
    pub fuel_model: Option<RawFuelModel>,
    /// Rothermel: fuel moistures `{ d1h, d10h, d100h, live_herb, live_woody }`, fractions of
    /// dry weight.
    pub moisture: Option<RawMoisture>,
    /// Rothermel: the share of the 20 ft wind at midflame height; given, `wind.speed_mps` is
    /// the 20 ft wind (default: `wind.speed_mps` is the midflame wind).
    pub wind_adjustment: Option<f64>,
    /// Rothermel: slope, degrees (default 0).
    pub slope_deg: Option<f64>,
    /// Rothermel: the direction up the slope, degrees clockwise from up (default 0).
    pub upslope_to_deg: Option<f64>,
    /// Rothermel, alexandridis: an ESRI ASCII raster (`.asc`) of elevations in metres, for
    /// every cell's slope (NODATA cells do not burn).
    pub elevation_map: Option<String>,
    /// Alexandridis: seconds of one time step (default 60).
    pub step_s: Option<f64>,
    /// Alexandridis: `agricultural`, `thickets` (default) or `pine` everywhere.
    pub vegetation: Option<RawVegetation>,
    /// Alexandridis: `sparse`, `normal` (default) or `dense` everywhere.
    pub density: Option<RawDensity>,
    /// Alexandridis: an ESRI ASCII raster of vegetation classes: 1 agricultural, 2 thickets,
    /// 3 pine, 0 or NODATA none (does not burn).
    pub vegetation_map: Option<String>,
    /// Alexandridis: an ESRI ASCII raster of density classes: 1 sparse, 2 normal, 3 dense
    /// (NODATA does not burn).
    pub density_map: Option<String>,
}

/// Alexandridis et al.'s vegetation classes.
#[derive(Deserialize, JsonSchema, Clone, Copy)]
#[serde(rename_all = "kebab-case")]
pub(crate) enum RawVegetation {
    /// Agricultural land (p_veg = -0.3).
    Agricultural,
    /// Thickets (p_veg = 0).
    Thickets,
    /// Aleppo pine (p_veg = 0.4).
    Pine,
}

/// Alexandridis et al.'s density classes.
#[derive(Deserialize, JsonSchema, Clone, Copy)]
#[serde(rename_all = "kebab-case")]
pub(crate) enum RawDensity {
    /// Sparse (p_den = -0.4).
    Sparse,
    /// Normal (p_den = 0).
    Normal,
    /// Dense (p_den = 0.3).
    Dense,
}

/// A fuel model by code or number.
#[derive(Deserialize, JsonSchema, Clone)]
#[serde(untagged)]
pub(crate) enum RawFuelModel {
    /// Its number, such as 102.
    Number(u16),
    /// Its code, such as "GR2".
    Code(String),
}

/// Fuel moistures, fractions of dry weight.
#[derive(Deserialize, JsonSchema, Clone, Copy)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawMoisture {
    /// 1 h dead fuel.
    pub d1h: f64,
    /// 10 h dead fuel.
    pub d10h: f64,
    /// 100 h dead fuel.
    pub d100h: f64,
    /// Live herbaceous fuel.
    pub live_herb: f64,
    /// Live woody fuel.
    pub live_woody: f64,
}

/// One ignition.
#[derive(Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawIgnition {
    /// The cell set alight, `[row, col]`.
    pub cell: RawCell,
    /// When, seconds (default 0).
    pub at_s: Option<f64>,
}

/// Wind over the automaton or the Rothermel fire.
#[derive(Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawWind {
    /// Direction the wind blows toward, degrees clockwise from up (90 = toward the last column).
    pub to_deg: f64,
    /// Automaton: strength from 0 to 1.
    pub strength: Option<f64>,
    /// Rothermel, alexandridis: speed, metres per second.
    pub speed_mps: Option<f64>,
}

#[derive(Deserialize, Clone, Copy, PartialEq, Eq, JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub(crate) enum RawAlarm {
    EveryCell,
    NewArea,
    FirstOnly,
}

/// Sensing and alarms.
#[derive(Deserialize, Default, JsonSchema)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawSensors {
    /// Seconds between temperature samples; 0 = a sensor notices at once (default 1).
    pub sample_period_s: Option<f64>,
    /// Seconds from the sample that sees fire to the detection (default 0).
    pub detection_delay_s: Option<f64>,
    /// Seconds a sensor survives in its burning cell; absent: sensors survive fire.
    pub survive_burning_s: Option<f64>,
    /// Which detections raise a new alarm: `every-cell`, `new-area` (default), `first-only`.
    pub alarm: Option<RawAlarm>,
    /// `new-area`: suppression radius in cells, Chebyshev (default 10).
    pub alarm_radius_cells: Option<i64>,
    /// Seconds between a live sensor's status reports to its nearest corner node, routed hop
    /// by hop; absent (the default): no reports.
    pub report_period_s: Option<f64>,
    /// Where the sensors stand: `grid-centre` (default, one per cell centre), `grid-corners`,
    /// `triangular` (`spacing_m`), `uniform` (`count`), `poisson` (`density_per_km2`) or
    /// `file` (`positions`). Runs deploy `grid-centre` only so far; `wsan coverage` reads any.
    pub deployment: Option<RawDeployment>,
    /// `triangular`: the distance between neighbouring sensors, metres.
    pub spacing_m: Option<f64>,
    /// `uniform`: how many sensors, drawn uniformly over the domain from the seed.
    pub count: Option<i64>,
    /// `poisson`: the mean number of sensors per square kilometre.
    pub density_per_km2: Option<f64>,
    /// `file`: a CSV of `x_m,y_m` lines (an optional `x_m,y_m` header), metres from the
    /// domain's top-left corner.
    pub positions: Option<String>,
    /// The radius of each sensor's sensing disc, metres (default half the cell side).
    pub sensing_range_m: Option<f64>,
}

/// Where the sensors stand.
#[derive(Deserialize, Clone, Copy, PartialEq, Eq, JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub(crate) enum RawDeployment {
    GridCentre,
    GridCorners,
    Triangular,
    Uniform,
    Poisson,
    File,
}

/// The sensor radio.
#[derive(Deserialize, Default, JsonSchema)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawRadio {
    /// Whether sensors transmit at all (default true).
    pub enabled: Option<bool>,
    /// Radio range in metres (default 1.5 × cell_size_m: the 8 neighbours).
    pub range_m: Option<f64>,
    /// Fixed part of the per-hop latency, milliseconds (default 5).
    pub hop_latency_ms: Option<f64>,
    /// Upper bound of the uniform per-delivery jitter, milliseconds (default 0).
    pub jitter_ms: Option<f64>,
    /// Probability that one delivery is lost (default 0).
    pub loss: Option<f64>,
}

/// The corner nodes' long links.
#[derive(Deserialize, Default, JsonSchema)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawCorners {
    /// Latency of a corner → actor link, milliseconds (default 10).
    pub link_latency_ms: Option<f64>,
    /// Probability that one corner → actor delivery is lost (default 0).
    pub link_loss: Option<f64>,
}

/// One actor.
#[derive(Deserialize, Default, JsonSchema)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawActor {
    /// Start (and home) cell `[row, col]` (default: the centre cell).
    pub start: Option<RawCell>,
    /// Speed, metres per second (default 1).
    pub speed_mps: Option<f64>,
    /// `paper` (default), `astar`, `dstar-lite` or `theta`.
    pub planner: Option<PlannerKind>,
    /// Whether a diagonal step may cut an obstacle's corner (default false).
    pub corner_cutting: Option<bool>,
    /// Seconds to turn by 45° (default 0).
    pub rotation_s_per_45deg: Option<f64>,
    /// Seconds to put out one burning cell (default 30).
    pub extinguish_s_per_cell: Option<f64>,
    /// Whether it goes back to its start when no alarm is left (default true).
    pub return_home: Option<bool>,
    /// Cells it can put out before refilling at its start (default: unlimited).
    pub water_cells: Option<i64>,
    /// Seconds to refill at its start (default 0; needs `water_cells`).
    pub refill_s: Option<f64>,
    /// When it breaks down, seconds (default: never).
    pub breaks_down_at_s: Option<f64>,
    /// Whether burning cells other than its target are impassable for it (default false).
    pub avoid_burning: Option<bool>,
    /// `full` (default: the true map, changes as they happen) or `sensed`.
    pub knowledge: Option<RawKnowledge>,
    /// `sensed`: what it knows at the start, `initial` (default: the scenario's obstacles) or `none`.
    pub known_map: Option<KnownMap>,
    /// `sensed`: how far it sees from the cell it arrives in, cells (Chebyshev, default 1).
    pub sense_radius_cells: Option<i64>,
}

/// What a trace records.
#[derive(Deserialize, Default, JsonSchema)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawTrace {
    /// Radio detail: `full` (default), `first-copies` or `off`.
    pub detail: Option<TraceDetail>,
    /// Seconds between Foxglove view frames (default 1).
    pub frame_interval_s: Option<f64>,
}

/// When a run stops.
#[derive(Deserialize, Default, JsonSchema)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawRun {
    /// Stop at this virtual time, seconds, even if events remain.
    pub until_s: Option<f64>,
    /// End the run the moment the network reaches this state: `first-death`, `half-dead`
    /// or `partitioned`; absent (the default): run to the end.
    pub stop_when: Option<RawStopWhen>,
}

/// A state of the network that ends a run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub(crate) enum RawStopWhen {
    /// The first sensor dies (of any cause).
    FirstDeath,
    /// Half the sensors (rounded up) are dead.
    HalfDead,
    /// Some live sensor can no longer reach any corner node.
    Partitioned,
}

/// An energy model.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub(crate) enum RawEnergyModel {
    /// No energy is counted (today's behaviour).
    None,
    /// The first-order radio model of Heinzelman, Chandrakasan & Balakrishnan (2000).
    FirstOrder,
    /// Power-state costs after the CC2420 radio.
    Cc2420,
}

/// The sensors' batteries and what the radio costs them.
#[derive(Deserialize, Default, JsonSchema)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawEnergy {
    /// `none` (default), `first-order` or `cc2420`.
    pub model: Option<RawEnergyModel>,
    /// Bits in every packet, alarm or report (default 1024).
    pub packet_bits: Option<i64>,
    /// Each sensor's battery at the start, joules (default 2).
    pub battery_j: Option<f64>,
    /// Joules per temperature sample, one every `sensors.sample_period_s` from 0 (default 0).
    pub sample_j: Option<f64>,
    /// A constant drain of every battery-powered node, milliwatts (default 0).
    pub idle_mw: Option<f64>,
    /// `first-order`: electronics energy per bit sent or received, nJ/bit (default 50).
    pub e_elec_nj_per_bit: Option<f64>,
    /// `first-order`: amplifier energy per bit per square metre, pJ/bit/m² (default 100).
    pub eps_amp_pj_per_bit_m2: Option<f64>,
    /// `cc2420`: transmit power, milliwatts (default 57.42, 0 dBm).
    pub tx_mw: Option<f64>,
    /// `cc2420`: receive power, milliwatts (default 62).
    pub rx_mw: Option<f64>,
    /// `cc2420`: bit rate, kbit/s (default 250).
    pub bit_rate_kbps: Option<f64>,
    /// The corner nodes' battery, joules; absent (the default): they are mains-powered.
    pub corners_battery_j: Option<f64>,
    /// Sensors with a battery other than `battery_j`, for mixed deployments.
    pub overrides: Option<Vec<RawEnergyOverride>>,
}

/// Sensors whose battery differs from `energy.battery_j`.
#[derive(Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawEnergyOverride {
    /// The sensors' cells `[[row, col], ...]`.
    pub cells: Vec<RawCell>,
    /// Their battery at the start, joules.
    pub battery_j: f64,
}
