//! The scenario file (SPEC §7): TOML parsed with serde into raw types, then validated into
//! [`Scenario`], whose every value is known to be usable ("parse, don't validate").

use serde::Deserialize;

use crate::cell::{Cell, Grid, MAX_CELLS};
use crate::error::{dotted, line_col, locate, ConfigError, Seg};
use crate::movingai;
use crate::time::{millis_to_ns, seconds_to_ns, SimTime};

/// A fully validated scenario.
#[derive(Clone, Debug, PartialEq)]
pub struct Scenario {
    /// Seed of every random stream (`--seed` overrides it).
    pub seed: u64,
    /// The grid with its obstacles.
    pub grid: Grid,
    /// Cell side `L` in metres.
    pub cell_size_m: f64,
    /// The Moving AI map the obstacles came from, if any.
    pub map: Option<MapSource>,
    /// Fire model and ignitions.
    pub fire: FireConfig,
    /// Sensing and the alarm policy.
    pub sensors: SensorConfig,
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
    Radial {
        /// Front speed in metres per second.
        speed_mps: f64,
        /// How long a cell burns before it burns out; `None`: until extinguished.
        burn_ns: Option<SimTime>,
    },
    /// A stochastic cellular automaton.
    Automaton(AutomatonConfig),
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
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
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

/// The planners a config can name.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum PlannerKind {
    /// The paper's incremental direction rule with anticlockwise free-space search.
    Paper,
    /// Optimal 8-connected A* with octile costs.
    Astar,
}

impl PlannerKind {
    /// The name used in configs and output.
    pub fn name(self) -> &'static str {
        match self {
            PlannerKind::Paper => "paper",
            PlannerKind::Astar => "astar",
        }
    }

    /// Parses a planner name.
    pub fn from_name(s: &str) -> Option<Self> {
        match s {
            "paper" => Some(PlannerKind::Paper),
            "astar" => Some(PlannerKind::Astar),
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
    /// Time to turn by 45°.
    pub rotation_ns_per_45deg: SimTime,
    /// Time to put out one burning cell.
    pub extinguish_ns_per_cell: SimTime,
    /// Whether it goes back to its start when no alarm is left.
    pub return_home: bool,
}

/// How much a trace records.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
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
}

// ---------------------------------------------------------------------------------------
// Raw file types. Every field is optional so defaults and messages are ours.

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct RawScenario {
    seed: Option<i64>,
    grid: Option<RawGrid>,
    fire: Option<RawFire>,
    sensors: Option<RawSensors>,
    radio: Option<RawRadio>,
    corners: Option<RawCorners>,
    actors: Option<Vec<RawActor>>,
    trace: Option<RawTrace>,
    run: Option<RawRun>,
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct RawGrid {
    rows: Option<i64>,
    cols: Option<i64>,
    cell_size_m: Option<f64>,
    obstacles: Option<Vec<[i64; 2]>>,
    map: Option<String>,
}

#[derive(Deserialize, Clone, Copy, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
enum RawModel {
    None,
    Radial,
    Automaton,
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct RawFire {
    model: Option<RawModel>,
    ignitions: Option<Vec<RawIgnition>>,
    speed_mps: Option<f64>,
    burn_s: Option<f64>,
    fuel_density: Option<f64>,
    fuel_map: Option<String>,
    neighbourhood: Option<Neighbourhood>,
    spread_s: Option<f64>,
    spread_probability: Option<f64>,
    wind: Option<RawWind>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawIgnition {
    cell: [i64; 2],
    at_s: Option<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawWind {
    to_deg: f64,
    strength: f64,
}

#[derive(Deserialize, Clone, Copy, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
enum RawAlarm {
    EveryCell,
    NewArea,
    FirstOnly,
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct RawSensors {
    sample_period_s: Option<f64>,
    detection_delay_s: Option<f64>,
    survive_burning_s: Option<f64>,
    alarm: Option<RawAlarm>,
    alarm_radius_cells: Option<i64>,
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct RawRadio {
    enabled: Option<bool>,
    range_m: Option<f64>,
    hop_latency_ms: Option<f64>,
    jitter_ms: Option<f64>,
    loss: Option<f64>,
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct RawCorners {
    link_latency_ms: Option<f64>,
    link_loss: Option<f64>,
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct RawActor {
    start: Option<[i64; 2]>,
    speed_mps: Option<f64>,
    planner: Option<PlannerKind>,
    corner_cutting: Option<bool>,
    rotation_s_per_45deg: Option<f64>,
    extinguish_s_per_cell: Option<f64>,
    return_home: Option<bool>,
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct RawTrace {
    detail: Option<TraceDetail>,
    frame_interval_s: Option<f64>,
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct RawRun {
    until_s: Option<f64>,
}

/// Default suppression radius of the `new-area` alarm policy, in cells.
pub const DEFAULT_ALARM_RADIUS_CELLS: u32 = 10;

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
        let raw: RawScenario = toml::from_str(text).map_err(|e| toml_error(text, file, &e))?;
        Validator { text, file }.scenario(raw, load)
    }

    /// The actor planner names known to this build.
    pub fn planner_names() -> &'static [&'static str] {
        &["paper", "astar"]
    }
}

/// Turns a toml/serde error into a located one-line [`ConfigError`] with a did-you-mean.
pub fn toml_error(text: &str, file: &str, e: &toml::de::Error) -> ConfigError {
    let pos = e.span().map(|s| line_col(text, s.start));
    let msg = e.message().trim().replace('\n', " ");
    let mut err = ConfigError {
        file: file.to_string(),
        pos,
        what: msg.clone(),
        expected: None,
        hint: None,
    };
    // serde: "unknown field `obstacle`, expected one of `rows`, `cols`" / "expected `rows`"
    if let Some(rest) = msg.strip_prefix("unknown field `") {
        if let Some((key, tail)) = rest.split_once('`') {
            let options = backticked(tail);
            let table = e
                .span()
                .map(|s| enclosing_table(text, s.start))
                .unwrap_or_default();
            err.what = if table.is_empty() {
                format!("unknown key '{key}'")
            } else {
                format!("unknown key '{key}' in [{table}]")
            };
            if !options.is_empty() {
                err.expected = Some(format!("one of: {}", options.join(", ")));
            }
            if let Some(best) = did_you_mean(key, &options) {
                err.hint = Some(format!("did you mean '{best}'?"));
            }
        }
    } else if let Some(rest) = msg.strip_prefix("unknown variant `") {
        if let Some((val, tail)) = rest.split_once('`') {
            let options = backticked(tail);
            err.what = format!("unknown value \"{val}\"");
            err.expected = Some(format!("one of: {}", options.join(", ")));
            if let Some(best) = did_you_mean(val, &options) {
                err.hint = Some(format!("did you mean \"{best}\"?"));
            }
        }
    } else if let Some((what, exp)) = msg.split_once(", expected ") {
        err.what = what.to_string();
        err.expected = Some(exp.to_string());
    }
    err
}

/// The words a serde message lists in backticks: "expected one of `a`, `b`" → [a, b].
fn backticked(tail: &str) -> Vec<String> {
    tail.split('`')
        .skip(1)
        .step_by(2)
        .map(str::to_string)
        .collect()
}

/// The closest option by edit distance, if it is close enough to be a likely typo.
pub fn did_you_mean(word: &str, options: &[String]) -> Option<String> {
    options
        .iter()
        .map(|o| (strsim::damerau_levenshtein(word, o), o))
        .filter(|(d, o)| *d <= (o.len().max(word.len()) / 3).max(2))
        .min_by(|a, b| a.0.cmp(&b.0).then_with(|| a.1.cmp(b.1)))
        .map(|(_, o)| o.clone())
}

/// The dotted name of the `[table]` header (or `[[array]]`) above a byte offset.
fn enclosing_table(text: &str, offset: usize) -> String {
    let before = &text[..offset.min(text.len())];
    for line in before.lines().rev() {
        let l = line.trim();
        if let Some(inner) = l.strip_prefix("[[").and_then(|s| s.split("]]").next()) {
            return inner.trim().to_string();
        }
        if let Some(inner) = l.strip_prefix('[').and_then(|s| s.split(']').next()) {
            if !l.contains('=') {
                return inner.trim().to_string();
            }
        }
    }
    String::new()
}

struct Validator<'t> {
    text: &'t str,
    file: &'t str,
}

type R<T> = Result<T, ConfigError>;

impl Validator<'_> {
    fn err(&self, path: &[Seg], what: String, expected: impl Into<Option<String>>) -> ConfigError {
        let pos = locate(self.text, path).map(|s| line_col(self.text, s.start));
        ConfigError {
            file: self.file.to_string(),
            pos,
            what,
            expected: expected.into(),
            hint: None,
        }
    }

    fn bad(&self, path: &[Seg], value: impl std::fmt::Display, expected: &str) -> ConfigError {
        self.err(
            path,
            format!("invalid value {value} for '{}'", dotted(path)),
            expected.to_string(),
        )
    }

    fn positive(&self, path: &[Seg], v: f64) -> R<f64> {
        if v.is_finite() && v > 0.0 {
            Ok(v)
        } else {
            Err(self.bad(path, v, "a finite number greater than 0"))
        }
    }

    fn probability(&self, path: &[Seg], v: f64) -> R<f64> {
        if (0.0..=1.0).contains(&v) {
            Ok(v)
        } else {
            Err(self.bad(path, v, "a probability from 0 to 1"))
        }
    }

    fn seconds(&self, path: &[Seg], v: f64, allow_zero: bool) -> R<SimTime> {
        self.duration(path, v, seconds_to_ns(v), "seconds", allow_zero)
    }

    fn millis(&self, path: &[Seg], v: f64, allow_zero: bool) -> R<SimTime> {
        self.duration(path, v, millis_to_ns(v), "milliseconds", allow_zero)
    }

    fn duration(
        &self,
        path: &[Seg],
        v: f64,
        ns: Option<SimTime>,
        unit: &str,
        allow_zero: bool,
    ) -> R<SimTime> {
        match ns {
            Some(ns) if allow_zero || ns > 0 => Ok(ns),
            _ => {
                let bound = if allow_zero {
                    "at least 0"
                } else {
                    "greater than 0"
                };
                Err(self.bad(path, v, &format!("a duration in {unit}, {bound}")))
            }
        }
    }

    fn cell(&self, path: &[Seg], grid: &Grid, [r, c]: [i64; 2]) -> R<Cell> {
        let ok = |x: i64, max: u32| x >= 1 && x <= i64::from(max);
        if ok(r, grid.rows()) && ok(c, grid.cols()) {
            Ok(Cell::new(r as u32, c as u32))
        } else {
            Err(self.err(
                path,
                format!("cell [{r}, {c}] of '{}' is outside the grid", dotted(path)),
                format!(
                    "a cell [row, col] with row in 1..={} and col in 1..={}",
                    grid.rows(),
                    grid.cols()
                ),
            ))
        }
    }

    fn scenario(&self, raw: RawScenario, load: &mut LoadFile<'_>) -> R<Scenario> {
        use Seg::{Index, Key};
        let seed = match raw.seed {
            None => 0,
            Some(s) if s >= 0 => s as u64,
            Some(s) => return Err(self.bad(&[Key("seed")], s, "a whole number of at least 0")),
        };

        // [grid]
        let g = raw.grid.unwrap_or_default();
        let cell_size_m = self.positive(
            &[Key("grid"), Key("cell_size_m")],
            g.cell_size_m.unwrap_or(10.0),
        )?;
        let dim = |key: &'static str, v: i64| -> R<u32> {
            if (1..=i64::from(u32::MAX)).contains(&v) {
                Ok(v as u32)
            } else {
                Err(self.bad(&[Key("grid"), Key(key)], v, "a whole number of at least 1"))
            }
        };
        let (grid, map) = if let Some(path) = g.map {
            let at = [Key("grid"), Key("map")];
            if g.obstacles.is_some() {
                return Err(self.err(
                    &[Key("grid"), Key("obstacles")],
                    "'grid.obstacles' cannot be combined with 'grid.map'".into(),
                    "either a list of obstacles or a map".to_string(),
                ));
            }
            let text = load(&path)
                .map_err(|e| self.err(&at, format!("cannot read map '{path}': {e}"), None))?;
            let parsed = movingai::parse_map(&text).map_err(|e| {
                let place = match e.col {
                    Some(c) => format!("{path}:{}:{c}", e.line),
                    None => format!("{path}:{}", e.line),
                };
                self.err(&at, format!("malformed map {place}: {}", e.message), None)
            })?;
            for (key, want, v) in [
                ("rows", parsed.grid.rows(), g.rows),
                ("cols", parsed.grid.cols(), g.cols),
            ] {
                if let Some(v) = v {
                    if v != i64::from(want) {
                        return Err(self.bad(
                            &[Key("grid"), Key(key)],
                            v,
                            &format!("{want}, as in the map '{path}' (or leave it out)"),
                        ));
                    }
                }
            }
            (parsed.grid, Some(MapSource { path, text }))
        } else {
            let rows = dim("rows", g.rows.unwrap_or(20))?;
            let cols = dim("cols", g.cols.unwrap_or(20))?;
            if u64::from(rows) * u64::from(cols) > MAX_CELLS {
                return Err(self.err(
                    &[Key("grid"), Key("rows")],
                    format!(
                        "grid of {rows} x {cols} = {} cells is too large to simulate",
                        u64::from(rows) * u64::from(cols)
                    ),
                    format!("at most {MAX_CELLS} cells (for example 4096 x 4096)"),
                ));
            }
            let mut grid = Grid::new(rows, cols);
            for (i, o) in g.obstacles.unwrap_or_default().into_iter().enumerate() {
                let path = [Key("grid"), Key("obstacles"), Index(i)];
                let cell = self.cell(&path, &grid, o)?;
                if grid.is_blocked(cell) {
                    return Err(self.err(
                        &path,
                        format!("duplicate obstacle {cell} in 'grid.obstacles'"),
                        "each obstacle cell listed once".to_string(),
                    ));
                }
                grid.set_blocked(cell, true);
            }
            (grid, None)
        };

        // [fire]
        let f = raw.fire.unwrap_or_default();
        let fk = |k: &'static str| [Key("fire"), Key(k)];
        let model_name = f.model.unwrap_or(RawModel::None);
        let allowed: &[&str] = match model_name {
            RawModel::None => &[],
            RawModel::Radial => &["speed_mps", "burn_s"],
            RawModel::Automaton => &[
                "fuel_density",
                "fuel_map",
                "neighbourhood",
                "spread_s",
                "spread_probability",
                "burn_s",
                "wind",
            ],
        };
        let present = [
            ("speed_mps", f.speed_mps.is_some()),
            ("burn_s", f.burn_s.is_some()),
            ("fuel_density", f.fuel_density.is_some()),
            ("fuel_map", f.fuel_map.is_some()),
            ("neighbourhood", f.neighbourhood.is_some()),
            ("spread_s", f.spread_s.is_some()),
            ("spread_probability", f.spread_probability.is_some()),
            ("wind", f.wind.is_some()),
        ];
        let model_str = match model_name {
            RawModel::None => "none",
            RawModel::Radial => "radial",
            RawModel::Automaton => "automaton",
        };
        for (key, is) in present {
            if is && !allowed.contains(&key) {
                let wants = match key {
                    "speed_mps" => "radial",
                    "burn_s" => "radial or automaton",
                    _ => "automaton",
                };
                return Err(self.err(
                    &fk(key),
                    format!("key 'fire.{key}' does not apply to model = \"{model_str}\""),
                    format!("it only with model = \"{wants}\""),
                ));
            }
        }
        let model = match model_name {
            RawModel::None => FireModel::None,
            RawModel::Radial => {
                let speed = f.speed_mps.ok_or_else(|| {
                    self.err(
                        &[Key("fire")],
                        "missing key 'fire.speed_mps' for model = \"radial\"".into(),
                        "a front speed in m/s".to_string(),
                    )
                })?;
                FireModel::Radial {
                    speed_mps: self.positive(&fk("speed_mps"), speed)?,
                    burn_ns: f
                        .burn_s
                        .map(|v| self.seconds(&fk("burn_s"), v, false))
                        .transpose()?,
                }
            }
            RawModel::Automaton => {
                let fuel = match (f.fuel_density, f.fuel_map) {
                    (Some(_), Some(_)) => {
                        return Err(self.err(
                            &fk("fuel_map"),
                            "'fire.fuel_density' cannot be combined with 'fire.fuel_map'".into(),
                            "one of them".to_string(),
                        ))
                    }
                    (_, Some(path)) => {
                        let at = fk("fuel_map");
                        let text = load(&path).map_err(|e| {
                            self.err(&at, format!("cannot read fuel map '{path}': {e}"), None)
                        })?;
                        let parsed = movingai::parse_map(&text).map_err(|e| {
                            self.err(
                                &at,
                                format!("malformed fuel map {path}:{}: {}", e.line, e.message),
                                None,
                            )
                        })?;
                        if (parsed.grid.rows(), parsed.grid.cols()) != (grid.rows(), grid.cols()) {
                            return Err(self.err(
                                &at,
                                format!(
                                    "fuel map '{path}' is {} x {} cells",
                                    parsed.grid.rows(),
                                    parsed.grid.cols()
                                ),
                                format!(
                                    "a map of the grid's {} x {} cells",
                                    grid.rows(),
                                    grid.cols()
                                ),
                            ));
                        }
                        let fuel = parsed
                            .terrain
                            .iter()
                            .map(|t| matches!(t, b'.' | b'G' | b'T'))
                            .collect();
                        Fuel::Map {
                            source: MapSource { path, text },
                            fuel,
                        }
                    }
                    (d, None) => {
                        Fuel::Density(self.probability(&fk("fuel_density"), d.unwrap_or(1.0))?)
                    }
                };
                let spread = f.spread_s.unwrap_or(60.0);
                let wind = match f.wind {
                    None => None,
                    Some(w) => {
                        let p = [Key("fire"), Key("wind"), Key("to_deg")];
                        if !w.to_deg.is_finite() {
                            return Err(self.bad(&p, w.to_deg, "a finite angle in degrees"));
                        }
                        let strength = self.probability(
                            &[Key("fire"), Key("wind"), Key("strength")],
                            w.strength,
                        )?;
                        Some(Wind {
                            to_deg: w.to_deg.rem_euclid(360.0),
                            strength,
                        })
                    }
                };
                FireModel::Automaton(AutomatonConfig {
                    fuel,
                    neighbourhood: f.neighbourhood.unwrap_or(Neighbourhood::VonNeumann),
                    spread_ns: self.seconds(&fk("spread_s"), spread, false)?,
                    spread_probability: self.probability(
                        &fk("spread_probability"),
                        f.spread_probability.unwrap_or(1.0),
                    )?,
                    burn_ns: self.seconds(&fk("burn_s"), f.burn_s.unwrap_or(600.0), false)?,
                    wind,
                })
            }
        };
        let mut ignitions: Vec<Ignition> = Vec::new();
        for (i, ig) in f.ignitions.unwrap_or_default().into_iter().enumerate() {
            let base = [Key("fire"), Key("ignitions"), Index(i)];
            let cell = self.cell(
                &[base[0].clone(), base[1].clone(), Index(i), Key("cell")],
                &grid,
                ig.cell,
            )?;
            if grid.is_blocked(cell) {
                return Err(self.err(
                    &[base[0].clone(), base[1].clone(), Index(i), Key("cell")],
                    format!("fire ignition {cell} is on an obstacle"),
                    "a cell that is not an obstacle".to_string(),
                ));
            }
            if ignitions.iter().any(|o| o.cell == cell) {
                return Err(self.err(
                    &[base[0].clone(), base[1].clone(), Index(i), Key("cell")],
                    format!("duplicate ignition of {cell} in 'fire.ignitions'"),
                    "each ignition cell listed once".to_string(),
                ));
            }
            let at_ns = self.seconds(
                &[base[0].clone(), base[1].clone(), Index(i), Key("at_s")],
                ig.at_s.unwrap_or(0.0),
                true,
            )?;
            ignitions.push(Ignition { cell, at_ns });
        }

        // [sensors]
        let s = raw.sensors.unwrap_or_default();
        let sk = |k: &'static str| [Key("sensors"), Key(k)];
        let policy = s.alarm.unwrap_or(RawAlarm::NewArea);
        if s.alarm_radius_cells.is_some() && policy != RawAlarm::NewArea {
            return Err(self.err(
                &sk("alarm_radius_cells"),
                "key 'sensors.alarm_radius_cells' applies only to alarm = \"new-area\"".into(),
                None,
            ));
        }
        let alarm = match policy {
            RawAlarm::EveryCell => AlarmPolicy::EveryCell,
            RawAlarm::FirstOnly => AlarmPolicy::FirstOnly,
            RawAlarm::NewArea => {
                let r = s
                    .alarm_radius_cells
                    .unwrap_or(i64::from(DEFAULT_ALARM_RADIUS_CELLS));
                if !(0..=i64::from(u32::MAX)).contains(&r) {
                    return Err(self.bad(
                        &sk("alarm_radius_cells"),
                        r,
                        "a whole number of cells, at least 0",
                    ));
                }
                AlarmPolicy::NewArea {
                    radius_cells: r as u32,
                }
            }
        };
        let sensors = SensorConfig {
            sample_period_ns: self.seconds(
                &sk("sample_period_s"),
                s.sample_period_s.unwrap_or(1.0),
                true,
            )?,
            detection_delay_ns: self.seconds(
                &sk("detection_delay_s"),
                s.detection_delay_s.unwrap_or(0.0),
                true,
            )?,
            survive_burning_ns: s
                .survive_burning_s
                .map(|v| self.seconds(&sk("survive_burning_s"), v, true))
                .transpose()?,
            alarm,
        };

        // [radio]
        let r = raw.radio.unwrap_or_default();
        let rk = |k: &'static str| [Key("radio"), Key(k)];
        let radio = RadioConfig {
            enabled: r.enabled.unwrap_or(true),
            range_m: self.positive(&rk("range_m"), r.range_m.unwrap_or(1.5 * cell_size_m))?,
            hop_latency_ns: self.millis(
                &rk("hop_latency_ms"),
                r.hop_latency_ms.unwrap_or(5.0),
                false,
            )?,
            jitter_ns: self.millis(&rk("jitter_ms"), r.jitter_ms.unwrap_or(0.0), true)?,
            loss: self.probability(&rk("loss"), r.loss.unwrap_or(0.0))?,
        };

        // [corners]
        let c = raw.corners.unwrap_or_default();
        let corners = CornerConfig {
            link_latency_ns: self.millis(
                &[Key("corners"), Key("link_latency_ms")],
                c.link_latency_ms.unwrap_or(10.0),
                true,
            )?,
            link_loss: self.probability(
                &[Key("corners"), Key("link_loss")],
                c.link_loss.unwrap_or(0.0),
            )?,
        };

        // [[actors]]
        let raw_actors = raw.actors.unwrap_or_else(|| vec![RawActor::default()]);
        let mut actors = Vec::with_capacity(raw_actors.len());
        for (i, a) in raw_actors.into_iter().enumerate() {
            let ak = |k: &'static str| [Key("actors"), Index(i), Key(k)];
            let start = match a.start {
                None => grid.centre(),
                Some(s) => self.cell(&ak("start"), &grid, s)?,
            };
            if grid.is_blocked(start) {
                let what = if a.start.is_some() {
                    format!("actor {i} starts on an obstacle at {start}")
                } else {
                    format!("actor {i} would start at the centre {start}, which is an obstacle")
                };
                let at = if a.start.is_some() {
                    ak("start").to_vec()
                } else {
                    vec![Key("actors"), Index(i)]
                };
                return Err(self.err(
                    &at,
                    what,
                    "a start cell that is not an obstacle (set 'start')".to_string(),
                ));
            }
            actors.push(ActorConfig {
                start,
                speed_mps: self.positive(&ak("speed_mps"), a.speed_mps.unwrap_or(1.0))?,
                planner: a.planner.unwrap_or(PlannerKind::Paper),
                corner_cutting: a.corner_cutting.unwrap_or(false),
                rotation_ns_per_45deg: self.seconds(
                    &ak("rotation_s_per_45deg"),
                    a.rotation_s_per_45deg.unwrap_or(0.0),
                    true,
                )?,
                extinguish_ns_per_cell: self.seconds(
                    &ak("extinguish_s_per_cell"),
                    a.extinguish_s_per_cell.unwrap_or(30.0),
                    true,
                )?,
                return_home: a.return_home.unwrap_or(true),
            });
        }

        // [trace], [run]
        let t = raw.trace.unwrap_or_default();
        let trace = TraceConfig {
            detail: t.detail.unwrap_or(TraceDetail::Full),
            frame_interval_ns: self.seconds(
                &[Key("trace"), Key("frame_interval_s")],
                t.frame_interval_s.unwrap_or(1.0),
                false,
            )?,
        };
        let run = RunConfig {
            until_ns: raw
                .run
                .unwrap_or_default()
                .until_s
                .map(|v| self.seconds(&[Key("run"), Key("until_s")], v, false))
                .transpose()?,
        };

        Ok(Scenario {
            seed,
            grid,
            cell_size_m,
            map,
            fire: FireConfig { model, ignitions },
            sensors,
            radio,
            corners,
            actors,
            trace,
            run,
        })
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
            m.starts_with("unknown key 'obstacle' in [grid] at x.toml:3:1"),
            "{m}"
        );
        assert!(m.contains("did you mean 'obstacles'?"), "{m}");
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
