//! The work and memory a run will need, estimated from its scenario before anything is
//! allocated, and a [`Budget`] to hold them to: a run that would not fit is refused in one
//! line that gives the estimate, the budget and what to change.
//!
//! The estimate counts what dominates a run: one task and inbox per node; the radio
//! neighbourhood (how many sensors each broadcast reaches, exactly, from the range); the
//! deliveries of one alarm flood over the grid; how many floods the alarm policy allows
//! for the cells the fire can reach; the alarms every node must remember (first-message
//! deduplication); and the mail one instant can hold. It is an upper bound where one is
//! cheap to have, and otherwise errs high.

use std::fmt;

use crate::scenario::{AlarmPolicy, Reach, Scenario};

/// What a run may use.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Budget {
    /// Bytes of memory one run may take.
    pub memory_bytes: u64,
    /// Alarm deliveries one run may make (about 30 million a second on one core).
    pub deliveries: u64,
    /// Steps the dispatcher may take in one run (search nodes for path costs, and the
    /// minimum-cost assignment's steps), estimated for the worst case.
    pub dispatch_steps: u64,
}

/// The default dispatch budget: 10¹² steps of the worst case (a fleet of 300 actors and
/// 1 500 fires under `hungarian`, estimated at 4.9·10¹¹, runs in some seconds).
pub const DEFAULT_DISPATCH_STEPS: u64 = 1_000_000_000_000;

/// The default work budget: 10¹⁰ deliveries, some minutes on one core.
pub const DEFAULT_DELIVERIES: u64 = 10_000_000_000;

impl Default for Budget {
    /// 8 GiB, [`DEFAULT_DELIVERIES`] and [`DEFAULT_DISPATCH_STEPS`]; the command line sets the
    /// memory to what the process may use.
    fn default() -> Self {
        Budget {
            memory_bytes: 8 << 30,
            deliveries: DEFAULT_DELIVERIES,
            dispatch_steps: DEFAULT_DISPATCH_STEPS,
        }
    }
}

/// The estimate of one run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Estimate {
    /// Sensors, corners and actors.
    pub nodes: u64,
    /// Sensors one broadcast reaches (inside a large grid).
    pub neighbours: u64,
    /// Sensor-to-sensor deliveries of one alarm flood over the whole grid.
    pub flood_deliveries: u64,
    /// Alarm floods the alarm policy allows for the cells the fire can reach.
    pub floods: u64,
    /// Deliveries of the status reports (every hop of every report), at most.
    pub report_deliveries: u64,
    /// Deliveries of the whole run, alarms and reports.
    pub deliveries: u64,
    /// The dispatcher's steps, at most: see [`dispatch_work`].
    pub dispatch_steps: u64,
    /// Peak memory, bytes.
    pub memory_bytes: u64,
}

/// A run that does not fit its budget.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum BudgetError {
    /// More memory than the budget.
    #[error("the run would need about {} of memory ({}), more than the budget of {}; {advice}, or raise the budget with --max-memory", bytes(*need), why, bytes(*budget))]
    Memory {
        /// The estimate, bytes.
        need: u64,
        /// The budget, bytes.
        budget: u64,
        /// Where it goes.
        why: String,
        /// What to change in the scenario.
        advice: String,
    },
    /// More report hops than the budget.
    #[error("the run would make about {} status report deliveries ({} sensors reporting up to {} times, each report up to {} hops), more than the budget of {}; set run.until_s, raise sensors.report_period_s, or raise the budget with --max-deliveries", sci(*need), sci(*sensors), sci(*periods), *hops, sci(*budget))]
    Reports {
        /// The estimate.
        need: u64,
        /// Sensors.
        sensors: u64,
        /// Reports per sensor.
        periods: u64,
        /// Hops per report.
        hops: u64,
        /// The budget.
        budget: u64,
    },
    /// More deliveries than the budget.
    #[error("the run would make about {} alarm deliveries ({} floods of {} each), more than the budget of {}; {advice}, or raise the budget with --max-deliveries", sci(*need), sci(*floods), sci(*per_flood), sci(*budget))]
    Work {
        /// The estimate.
        need: u64,
        /// Floods.
        floods: u64,
        /// Deliveries per flood.
        per_flood: u64,
        /// The budget.
        budget: u64,
        /// What to change in the scenario.
        advice: String,
    },
    /// More dispatch steps than the budget.
    #[error("the dispatcher would take about {} steps ({} dispatch rounds, each finding the costs of {} actors over {} cells{}), more than the budget of {}; choose another dispatch.policy, fewer actors or fires, or raise the budget with --max-dispatch-steps", sci(*need), sci(work.rounds), work.actors, sci(work.cells), if work.assign > 0 { format!(" and assigning them to up to {} fires", sci(work.fires)) } else { String::new() }, sci(*budget))]
    Dispatch {
        /// The estimate.
        need: u64,
        /// Where it comes from.
        work: DispatchWork,
        /// The budget.
        budget: u64,
    },
    /// Reading a file would take more memory than the budget (its text holds too many
    /// values: a parsed TOML value costs some hundred bytes).
    #[error("reading it would need about {} of memory ({} values in {} of text), more than the budget of {}; shorten the file, or raise the budget with --max-memory", bytes(*need), sci(*values), bytes(*text), bytes(*budget))]
    Text {
        /// The estimate, bytes.
        need: u64,
        /// Values the text holds, about.
        values: u64,
        /// The text's length, bytes.
        text: u64,
        /// The budget, bytes.
        budget: u64,
    },
}

/// Bytes a parsed TOML value takes while a file is read and checked (the parser's item, its
/// place in the document and the typed copy), measured at about 350 and rounded up.
const PER_TOML_VALUE: u64 = 400;

/// How many values TOML `text` holds, about, and never fewer: every separator that can
/// start one (`=`, `,`, `[`, `{`) and every string, outside strings and comments.
pub fn toml_values(text: &str) -> u64 {
    let b = text.as_bytes();
    let mut n = 0u64;
    let mut i = 0;
    while i < b.len() {
        match b[i] {
            b'#' => {
                while i < b.len() && b[i] != b'\n' {
                    i += 1;
                }
            }
            q @ (b'"' | b'\'') => {
                n += 1;
                let triple = b[i..].starts_with(&[q, q, q]);
                i += if triple { 3 } else { 1 };
                while i < b.len() {
                    if q == b'"' && b[i] == b'\\' {
                        i += 2;
                        continue;
                    }
                    if triple && b[i..].starts_with(&[q, q, q]) {
                        i += 2;
                        break;
                    }
                    if !triple && (b[i] == q || b[i] == b'\n') {
                        break;
                    }
                    i += 1;
                }
            }
            b'=' | b',' | b'[' | b'{' => n += 1,
            _ => {}
        }
        i += 1;
    }
    n
}

/// The memory that reading TOML `text` takes, about: its values, and copies of the text.
pub fn toml_bytes(text: &str) -> u64 {
    toml_values(text)
        .saturating_mul(PER_TOML_VALUE)
        .saturating_add(4 * text.len() as u64)
}

/// A byte count for people: `1.5 GiB`.
pub fn bytes(n: u64) -> String {
    const UNITS: [&str; 5] = ["B", "KiB", "MiB", "GiB", "TiB"];
    let mut x = n as f64;
    let mut u = 0;
    while x >= 1024.0 && u + 1 < UNITS.len() {
        x /= 1024.0;
        u += 1;
    }
    if u == 0 {
        format!("{n} B")
    } else {
        format!("{x:.1} {}", UNITS[u])
    }
}

/// A large count for people: `4.0e10`, or the number itself below a million.
pub fn sci(n: u64) -> String {
    if n < 1_000_000 {
        n.to_string()
    } else {
        format!("{:.1e}", n as f64)
    }
}

/// Bytes per sensor that every run pays: its task (tokio's 128-byte cell), its inbox slot,
/// and its share of the fire, liveness and bookkeeping tables.
const PER_SENSOR: u64 = 180;
/// Bytes per actor: its task, plans and summary.
const PER_ACTOR: u64 = 2048;
/// Bytes per piece of mail in flight: the instant's bucket, the round's copy and the sort's
/// scratch (12 bytes each), the first-copy flags and inbox indices, and vectors growing by
/// doubling.
const PER_MAIL: u64 = 64;
/// Bytes per alarm a node remembers beyond its first (a sorted list of 4-byte ids that
/// grows by doubling), and the list's own header.
const PER_SEEN: u64 = 8;
const SEEN_LIST: u64 = 24;
/// Bytes of scheduled fire events per cell that can burn.
const PER_BURNING: u64 = 120;
/// Bytes per sensor of the energy state when a model is on: its battery, what it spent, its
/// drain's death time, its report counters.
const PER_SENSOR_ENERGY: u64 = 64;

/// The most entries the fleet's memo of planned path costs holds before it starts afresh
/// (`wsan_kernel`'s `fleet.rs`; a pure cache, so starting afresh changes no result).
pub const COST_MEMO_ENTRIES: u64 = 1 << 20;
/// Bytes per entry of that memo (key, value and the B-tree's share).
const PER_COST_ENTRY: u64 = 64;
/// Bytes per auction bid a run keeps (its 24-byte record, and each bidder's auction entry
/// for the cell).
const PER_BID: u64 = 96;

/// The status reports of a run, at most: (reports per sensor, hops per report). A report
/// goes greedily toward the nearest corner, every hop strictly nearer, so it takes at most
/// the Manhattan distance to that corner in hops (`⌈rows/2⌉ + ⌈cols/2⌉`). Without
/// `run.until_s` the batteries bound the count: each period costs a live sensor at least
/// one packet, its idle drain and its samples.
pub fn report_bound(scn: &Scenario) -> (u64, u64) {
    let Some(p) = scn.sensors.report_period_ns else {
        return (0, 0);
    };
    let (rows, cols) = (u64::from(scn.grid.rows()), u64::from(scn.grid.cols()));
    let hops = rows.div_ceil(2) + cols.div_ceil(2) + 1;
    let by_clock = scn.run.until_ns.map(|u| u / p);
    let e = &scn.energy;
    let by_battery = e.on().then(|| {
        let samples = p
            .checked_div(scn.sensors.sample_period_ns)
            .map_or(0, u128::from);
        // Only the drain is sure: a report that finds no way costs its sensor nothing.
        let per_period = u128::from(e.idle_nw) * u128::from(p) + samples * e.sample_aj;
        let most = e
            .overrides
            .iter()
            .map(|(_, b)| *b)
            .fold(e.battery_aj, u128::max);
        match per_period {
            0 => u64::MAX,
            c => u64::try_from(most / c + 1).unwrap_or(u64::MAX),
        }
    });
    let periods = match (by_clock, by_battery) {
        (Some(a), Some(b)) => a.min(b),
        (Some(a), None) | (None, Some(a)) => a,
        (None, None) => u64::MAX,
    };
    (periods, hops)
}

/// `Σ_{|d| ≤ m} (n − |d|)⁺`: how many ordered pairs of positions on a line of `n` lie `d`
/// apart, over every offset up to `m`.
fn pairs_within(n: u64, m: u64) -> u64 {
    let m = m.min(n.saturating_sub(1));
    // d = 0 contributes n; each d in 1..=m contributes 2(n − d).
    n + 2 * (m * n - m * (m + 1) / 2)
}

impl Estimate {
    /// The estimate of a run of `scn`.
    pub fn of(scn: &Scenario) -> Estimate {
        let (rows, cols) = (u64::from(scn.grid.rows()), u64::from(scn.grid.cols()));
        let sensors = rows * cols;
        let actors = scn.actors.len() as u64;
        let nodes = sensors + 4 + actors;
        // The radio neighbourhood, as the kernel builds it (range in cells, clamped to the
        // grid before anything becomes an integer).
        let span = rows.max(cols) as f64;
        let r = (scn.radio.range_m / scn.cell_size_m).min(2.0 * span);
        let r2 = r * r * (1.0 + 1e-12);
        let k = (r.floor() as u64).min(rows.max(cols));
        let mut neighbours = 0u64;
        let mut flood = 0u64;
        for dr in 0..=k.min(rows.saturating_sub(1)) {
            let left = r2 - (dr * dr) as f64;
            if left < 0.0 {
                break;
            }
            let m = (left.sqrt().floor() as u64).min(k);
            let width = 2 * m + 1;
            let row_pairs = if dr == 0 { rows } else { 2 * (rows - dr) };
            let offsets = if dr == 0 { width - 1 } else { 2 * width };
            neighbours += offsets;
            // Pairs at this row offset with a column offset up to m, less the sensor itself.
            let col_pairs = pairs_within(cols, m) - if dr == 0 { cols } else { 0 };
            flood = flood.saturating_add(row_pairs.saturating_mul(col_pairs));
        }
        // Inside a small grid a sensor reaches at most every other sensor.
        let neighbours = neighbours.min(sensors.saturating_sub(1));
        if !scn.radio.enabled {
            flood = 0;
        }
        let reach = burnable(scn);
        let ignitions = scn.fire.ignitions.len() as u64;
        let floods = if !scn.radio.enabled {
            0
        } else {
            match scn.sensors.alarm {
                AlarmPolicy::EveryCell => reach,
                AlarmPolicy::NewArea { radius_cells } => {
                    let block = (u64::from(radius_cells) + 1).saturating_pow(2);
                    reach.div_ceil(block).saturating_add(ignitions).min(reach)
                }
                AlarmPolicy::FirstOnly => ignitions.min(reach),
            }
        };
        let (periods, hops) = report_bound(scn);
        let report_deliveries = sensors.saturating_mul(periods).saturating_mul(hops);
        let deliveries = floods
            .saturating_mul(flood)
            .saturating_add(report_deliveries);
        // The mail of one instant: the widest ring of a flood (sensors broadcasting at
        // once) times what each reaches, for the floods that can start together.
        let ring = sensors.min(4 * (rows + cols) * (k + 1));
        let together = floods.min(ignitions + 1);
        let mail = ring
            .saturating_mul(neighbours.max(1))
            .saturating_mul(together)
            .saturating_mul(PER_MAIL);
        let seen = if floods > 1 {
            sensors.saturating_mul(SEEN_LIST + PER_SEEN.saturating_mul(floods))
        } else {
            0
        };
        let memory_bytes = (sensors * PER_SENSOR)
            .saturating_add(actors * PER_ACTOR)
            .saturating_add(mail)
            .saturating_add(seen)
            .saturating_add(reach.saturating_mul(PER_BURNING))
            .saturating_add(neighbours * 16)
            .saturating_add(
                if scn.energy.on() || scn.sensors.report_period_ns.is_some() {
                    sensors * PER_SENSOR_ENERGY
                } else {
                    0
                },
            )
            .saturating_add(fleet_bytes(scn, floods))
            .saturating_add(world_bytes(scn, reach));
        Estimate {
            nodes,
            neighbours,
            flood_deliveries: flood,
            floods,
            report_deliveries,
            deliveries,
            dispatch_steps: dispatch_work(scn, floods.max(ignitions)).steps(),
            memory_bytes,
        }
    }
}

/// Per cell, what an actor that plans on what it believes keeps: its obstacles, the fires
/// it knows of and the two together (a byte each), and a `dstar-lite` actor's search (its
/// map, g and rhs, the open list's keys and entries).
const PER_KNOWN_CELL: u64 = 3;
/// Per cell, a D* Lite search.
const PER_DSTAR_CELL: u64 = 1 + 8 + 8 + 24 + 24;
/// One item of the world's news.
const PER_NEWS: u64 = 8;

/// What a changing world keeps: the actors' track (a byte a cell), each actor's beliefs
/// when the map can change or it learns it or avoids fire, and the news of every change
/// (and of every fire's start and end, when an actor with full knowledge avoids fire).
fn world_bytes(scn: &Scenario, reach: u64) -> u64 {
    use crate::scenario::PlannerKind;
    if !scn.is_dynamic() {
        return 0;
    }
    let cells = scn.grid.len() as u64;
    let per_actor: u64 = scn
        .actors
        .iter()
        .map(|a| {
            PER_KNOWN_CELL
                + if a.planner == PlannerKind::DstarLite {
                    PER_DSTAR_CELL
                } else {
                    0
                }
        })
        .sum();
    let fire_news = scn.actors.iter().any(|a| a.avoid_burning);
    let news = scn.changes.len() as u64 + if fire_news { 2 * reach } else { 0 };
    cells
        .saturating_mul(1 + per_actor)
        .saturating_add(news.saturating_mul(PER_NEWS))
}

/// The dispatcher's work in one run, at most.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct DispatchWork {
    /// Dispatch rounds: one per alarm heard first, per actor freed and per fire handed on.
    pub rounds: u64,
    /// Actors.
    pub actors: u64,
    /// Fires (alarms) that can be pending at once.
    pub fires: u64,
    /// Cells a path-cost search may visit.
    pub cells: u64,
    /// Steps of one round's assignment (`hungarian`: Kuhn–Munkres on actors × fires).
    pub assign: u64,
}

impl DispatchWork {
    /// Steps of the whole run: every round searching each actor's costs and assigning.
    pub fn steps(&self) -> u64 {
        self.rounds.saturating_mul(
            self.actors
                .saturating_mul(self.cells)
                .saturating_add(self.assign),
        )
    }
}

/// The dispatcher's work, at most, for a run that raises `alarms` alarms: `nearest-start`
/// compares octile distances from the starts (no search, no budget); `nearest` and
/// `auction` find each actor's path cost per alarm; `hungarian` finds every available
/// actor's costs and solves the assignment (O(n²·m) for n ≤ m) whenever an alarm comes, an
/// actor is freed or a fire is handed on.
pub fn dispatch_work(scn: &Scenario, alarms: u64) -> DispatchWork {
    use crate::scenario::DispatchPolicy;
    let actors = scn.actors.len() as u64;
    let policy = scn.dispatch.policy;
    if actors == 0 || policy == DispatchPolicy::NearestStart {
        return DispatchWork::default();
    }
    let breakdowns = scn
        .actors
        .iter()
        .filter(|a| a.breaks_down_at_ns.is_some())
        .count() as u64;
    let rounds = alarms
        .saturating_add(actors)
        .saturating_mul(2)
        .saturating_add(breakdowns);
    let assign = if policy == DispatchPolicy::Hungarian {
        let (lo, hi) = (actors.min(alarms), actors.max(alarms));
        lo.saturating_mul(lo).saturating_mul(hi)
    } else {
        0
    };
    DispatchWork {
        rounds,
        actors,
        fires: alarms,
        cells: scn.grid.len() as u64,
        assign,
    }
}

/// What dispatch keeps: the memo of planned path costs for a fleet dispatched by cost (at
/// most [`COST_MEMO_ENTRIES`]), and under `auction` a bid from every actor for every alarm
/// (and as many again for fires handed on by actors that break down).
fn fleet_bytes(scn: &Scenario, alarms: u64) -> u64 {
    use crate::scenario::DispatchPolicy;
    let actors = scn.actors.len() as u64;
    let policy = scn.dispatch.policy;
    if actors == 0 || policy == DispatchPolicy::NearestStart {
        return 0;
    }
    let memo = COST_MEMO_ENTRIES * PER_COST_ENTRY;
    if policy != DispatchPolicy::Auction {
        return memo;
    }
    let breakdowns = scn
        .actors
        .iter()
        .filter(|a| a.breaks_down_at_ns.is_some())
        .count() as u64;
    let auctions = alarms.saturating_mul(1 + breakdowns);
    memo.saturating_add(auctions.saturating_mul(actors).saturating_mul(PER_BID))
}

/// How many cells the fire can reach: its model's bound (`FireSpec::reach`).
fn burnable(scn: &Scenario) -> u64 {
    let g = &scn.grid;
    let reach = Reach::new(
        (g.len() - g.obstacle_count()) as u64,
        scn.fire.ignitions.len() as u64,
        scn.run.until_ns.map(|u| u as f64 / 1e9),
        f64::from(g.rows().max(g.cols())),
    );
    scn.fire.model.spec().reach(scn, &reach)
}

impl Budget {
    /// Whether reading TOML `text` (a scenario or a sweep) fits the memory budget: checked
    /// before it is parsed, since a short file can hold millions of values.
    pub fn check_text(&self, text: &str) -> Result<(), BudgetError> {
        let need = toml_bytes(text);
        if need > self.memory_bytes {
            return Err(BudgetError::Text {
                need,
                values: toml_values(text),
                text: text.len() as u64,
                budget: self.memory_bytes,
            });
        }
        Ok(())
    }

    /// The estimate of `scn`, if it fits; otherwise the reason it does not.
    pub fn check(&self, scn: &Scenario) -> Result<Estimate, BudgetError> {
        let e = Estimate::of(scn);
        if e.memory_bytes > self.memory_bytes {
            let why = if e.neighbours > 64 {
                format!(
                    "every sensor hears {} others, so one instant of a flood holds {} pieces of mail",
                    sci(e.neighbours),
                    sci(e.memory_bytes / PER_MAIL)
                )
            } else if e.floods > 1 {
                format!(
                    "{} sensors each remember up to {} alarms",
                    sci(e.nodes),
                    sci(e.floods)
                )
            } else {
                format!("{} nodes", sci(e.nodes))
            };
            let advice = if e.neighbours > 64 {
                "lower radio.range_m".to_string()
            } else if e.floods > 1 {
                "choose sensors.alarm = \"new-area\" or \"first-only\", or a smaller grid"
                    .to_string()
            } else {
                "use a smaller grid".to_string()
            };
            return Err(BudgetError::Memory {
                need: e.memory_bytes,
                budget: self.memory_bytes,
                why,
                advice,
            });
        }
        if e.report_deliveries > self.deliveries {
            let (periods, hops) = report_bound(scn);
            return Err(BudgetError::Reports {
                need: e.report_deliveries,
                sensors: u64::from(scn.grid.rows()) * u64::from(scn.grid.cols()),
                periods,
                hops,
                budget: self.deliveries,
            });
        }
        if e.dispatch_steps > self.dispatch_steps {
            return Err(BudgetError::Dispatch {
                need: e.dispatch_steps,
                work: dispatch_work(scn, e.floods.max(scn.fire.ignitions.len() as u64)),
                budget: self.dispatch_steps,
            });
        }
        if e.deliveries > self.deliveries {
            let advice = if matches!(scn.sensors.alarm, AlarmPolicy::EveryCell) {
                "choose sensors.alarm = \"new-area\" or \"first-only\", set run.until_s, or use a smaller grid"
            } else {
                "set run.until_s, lower radio.range_m, or use a smaller grid"
            };
            return Err(BudgetError::Work {
                need: e.deliveries,
                floods: e.floods,
                per_flood: e.flood_deliveries,
                budget: self.deliveries,
                advice: advice.to_string(),
            });
        }
        Ok(e)
    }
}

/// Bytes a radio message takes in a trace, about: 40 bytes of JSON and 22 of MCAP header
/// in a zstd chunk (to about 4 bytes), and 16 of message index (measured: the traced flood
/// of 10⁶ sensors, 8 989 041 messages in 178.9 MB, 19.9 bytes each).
pub const TRACE_BYTES_PER_MESSAGE: u64 = 20;

/// A trace's size, about, before the run: its radio messages, which dominate any big trace.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TraceEstimate {
    /// Radio messages at the scenario's `[trace] detail`, at most.
    pub messages: u64,
    /// Bytes, about.
    pub bytes: u64,
    /// Bytes at `detail = "first-copies"`, about.
    pub first_copies_bytes: u64,
}

/// The size of a trace of `scn`, about: every transmission and every copy at `full` (one
/// broadcast per sensor per flood, each copy delivered, duplicate or lost), the first copies
/// alone at `first-copies`, none at `off`, each [`TRACE_BYTES_PER_MESSAGE`].
pub fn trace_estimate(scn: &Scenario) -> TraceEstimate {
    use crate::scenario::TraceDetail;
    let e = Estimate::of(scn);
    let sensors = u64::from(scn.grid.rows()) * u64::from(scn.grid.cols());
    let sends = e.floods.saturating_mul(sensors);
    let full = e.deliveries.saturating_add(sends);
    let first = sends.min(e.deliveries);
    let messages = match scn.trace.detail {
        TraceDetail::Full => full,
        TraceDetail::FirstCopies => first,
        TraceDetail::Off => 0,
    };
    TraceEstimate {
        messages,
        bytes: messages.saturating_mul(TRACE_BYTES_PER_MESSAGE),
        first_copies_bytes: first.saturating_mul(TRACE_BYTES_PER_MESSAGE),
    }
}

impl fmt::Display for Estimate {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} nodes, {} neighbours per sensor, {} floods of {} deliveries, about {}",
            sci(self.nodes),
            self.neighbours,
            sci(self.floods),
            sci(self.flood_deliveries),
            bytes(self.memory_bytes)
        )
    }
}

#[cfg(test)]
mod tests;
