//! Helpers shared by the integration tests: paths, scenario loading, event recording, and
//! a small JSON Schema check.

pub mod schema;

use std::path::{Path, PathBuf};

use wsan_kernel::{Event, Observer, RunOptions, Summary, SummaryObserver};
use wsan_model::{Scenario, SimTime};

/// The repository root.
pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("tests/ has a parent")
        .to_path_buf()
}

/// The Moving AI benchmark maps and scenarios shipped with the repository.
pub fn movingai() -> PathBuf {
    root().join("configs").join("maps")
}

/// Loads a scenario file, resolving the files it names relative to it.
pub fn load(path: &Path) -> Scenario {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
    let mut read = |p: &str| std::fs::read_to_string(dir.join(p)).map_err(|e| e.to_string());
    Scenario::from_toml_str_with(&text, &path.display().to_string(), &mut read)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// Every shipped scenario in `configs/` (not sweeps), sorted.
pub fn shipped_configs() -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(root().join("configs"))
        .expect("configs/ exists")
        .map(|e| e.expect("dir entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    v.sort();
    v
}

/// Parses a scenario given inline.
pub fn scenario(text: &str) -> Scenario {
    Scenario::from_toml_str(text, "inline.toml").unwrap_or_else(|e| panic!("{e}"))
}

/// Records every event as one line `time kind detail`.
#[derive(Debug, Default)]
pub struct Lines(pub Vec<(SimTime, String)>);

impl Observer for Lines {
    fn event(&mut self, t: SimTime, ev: &Event<'_>) {
        self.0.push((t, format!("{ev:?}")));
    }
}

/// Runs a scenario and returns its summary and event lines.
pub fn run_lines(scn: &Scenario, seed: u64, opts: RunOptions) -> (Summary, Vec<(SimTime, String)>) {
    let scn = &Scenario {
        seed,
        ..scn.clone()
    };
    let mut sum = SummaryObserver::new(scn);
    let mut lines = Lines::default();
    wsan_kernel::run_with(scn, &mut wsan_kernel::Tee(&mut sum, &mut lines), opts)
        .expect("runtime starts");
    (sum.finish(), lines.0)
}

/// Runs `scn` with its own seed in the normal wake order and in `orders`, and panics at the
/// first event (or the summary) that differs, naming `label`; returns the normal run.
pub fn same_under_wake_orders(
    scn: &Scenario,
    orders: &[wsan_kernel::WakeOrder],
    label: &str,
) -> (Summary, Vec<(SimTime, String)>) {
    let (base_s, base_e) = run_lines(scn, scn.seed, RunOptions::default());
    for &order in orders {
        let (s, e) = run_lines(
            scn,
            scn.seed,
            RunOptions {
                wake_order: order,
                ..RunOptions::default()
            },
        );
        assert_eq!(s, base_s, "{label} with {order:?}");
        if let Some(i) = (0..base_e.len().min(e.len())).find(|&i| base_e[i] != e[i]) {
            panic!(
                "{label} with {order:?}: first difference at event {i}:\n  {:?}\n  {:?}",
                base_e[i], e[i]
            );
        }
        assert_eq!(e.len(), base_e.len(), "{label} with {order:?}");
    }
    (base_s, base_e)
}

/// Runs a scenario and returns its summary.
pub fn run_summary(scn: &Scenario, seed: u64) -> Summary {
    let scn = &Scenario {
        seed,
        ..scn.clone()
    };
    let mut sum = SummaryObserver::new(scn);
    wsan_kernel::run(scn, &mut sum).expect("runtime starts");
    sum.finish()
}

/// Owned copies of the events of a run, for tests that inspect fields.
#[derive(Debug, Default)]
pub struct Events(pub Vec<(SimTime, Owned)>);

/// An owned event.
#[derive(Debug, Clone, PartialEq)]
pub enum Owned {
    /// Any event but a plan.
    Plain(Event<'static>),
    /// A plan event.
    Plan {
        /// Actor.
        actor: u32,
        /// The path.
        path: Vec<wsan_model::Cell>,
        /// Reached.
        reached: bool,
        /// Why it was made.
        reason: wsan_kernel::Reason,
        /// Its failure's name, if it failed.
        failure: Option<&'static str>,
        /// Nodes it expanded.
        expanded: u64,
        /// Its planner.
        planner: &'static str,
    },
    /// An energy frame's levels.
    EnergyFrame(Vec<u8>),
}

impl Observer for Events {
    fn event(&mut self, t: SimTime, ev: &Event<'_>) {
        let o = match ev {
            Event::Plan {
                actor,
                plan,
                reason,
                ..
            } => Owned::Plan {
                actor: *actor,
                path: plan.path.clone(),
                reached: plan.reached,
                reason: *reason,
                failure: plan.failure.as_ref().map(|f| f.name()),
                expanded: plan.expanded,
                planner: plan.planner,
            },
            Event::WorldChange { cell, blocked } => Owned::Plain(Event::WorldChange {
                cell: *cell,
                blocked: *blocked,
            }),
            Event::Sensed { actor, at, cells } => Owned::Plain(Event::Sensed {
                actor: *actor,
                at: *at,
                cells: cells.clone(),
            }),
            Event::Ignition { cell } => Owned::Plain(Event::Ignition { cell: *cell }),
            Event::BurnOut { cell } => Owned::Plain(Event::BurnOut { cell: *cell }),
            Event::SensorDied {
                cell,
                sensor,
                cause,
            } => Owned::Plain(Event::SensorDied {
                cell: *cell,
                sensor: *sensor,
                cause: *cause,
            }),
            Event::CornerDied { corner } => Owned::Plain(Event::CornerDied { corner: *corner }),
            Event::EnergyFrame { levels } => Owned::EnergyFrame(levels.to_vec()),
            Event::Detection {
                cell,
                sensor,
                raised,
            } => Owned::Plain(Event::Detection {
                cell: *cell,
                sensor: *sensor,
                raised: *raised,
            }),
            Event::Transmit { from, to, alarm } => Owned::Plain(Event::Transmit {
                from: *from,
                to: *to,
                alarm: *alarm,
            }),
            Event::Delivery {
                from,
                to,
                alarm,
                duplicate,
            } => Owned::Plain(Event::Delivery {
                from: *from,
                to: *to,
                alarm: *alarm,
                duplicate: *duplicate,
            }),
            Event::Loss { from, to, alarm } => Owned::Plain(Event::Loss {
                from: *from,
                to: *to,
                alarm: *alarm,
            }),
            Event::CornerForward { corner, alarm } => Owned::Plain(Event::CornerForward {
                corner: *corner,
                alarm: *alarm,
            }),
            Event::ActorAlarm {
                actor,
                alarm,
                accepted,
            } => Owned::Plain(Event::ActorAlarm {
                actor: *actor,
                alarm: *alarm,
                accepted: *accepted,
            }),
            Event::Move { actor, from, to } => Owned::Plain(Event::Move {
                actor: *actor,
                from: *from,
                to: *to,
            }),
            Event::ExtinguishStart { actor, cell } => Owned::Plain(Event::ExtinguishStart {
                actor: *actor,
                cell: *cell,
            }),
            Event::Extinguished { actor, cell } => Owned::Plain(Event::Extinguished {
                actor: *actor,
                cell: *cell,
            }),
            Event::Returned { actor, cell } => Owned::Plain(Event::Returned {
                actor: *actor,
                cell: *cell,
            }),
            Event::Assign {
                actor,
                cell,
                cost,
                policy,
                reassigned,
            } => Owned::Plain(Event::Assign {
                actor: *actor,
                cell: *cell,
                cost: *cost,
                policy: *policy,
                reassigned: *reassigned,
            }),
            Event::Bid {
                from,
                to,
                cell,
                cost,
                busy,
                lost,
            } => Owned::Plain(Event::Bid {
                from: *from,
                to: *to,
                cell: *cell,
                cost: *cost,
                busy: *busy,
                lost: *lost,
            }),
            Event::Refill { actor, cell, done } => Owned::Plain(Event::Refill {
                actor: *actor,
                cell: *cell,
                done: *done,
            }),
            Event::BrokeDown { actor, cell } => Owned::Plain(Event::BrokeDown {
                actor: *actor,
                cell: *cell,
            }),
            Event::Finished {
                isolated_corners,
                cut_short,
                stopped_by,
                energy,
                fleet,
            } => Owned::Plain(Event::Finished {
                isolated_corners: isolated_corners.clone(),
                cut_short: *cut_short,
                stopped_by: *stopped_by,
                energy: energy.clone(),
                fleet: fleet.clone(),
            }),
        };
        self.0.push((t, o));
    }
}

/// Runs a scenario and returns its summary and owned events.
pub fn run_events(scn: &Scenario, seed: u64) -> (Summary, Vec<(SimTime, Owned)>) {
    let scn = &Scenario {
        seed,
        ..scn.clone()
    };
    let mut sum = SummaryObserver::new(scn);
    let mut evs = Events::default();
    wsan_kernel::run(scn, &mut wsan_kernel::Tee(&mut sum, &mut evs)).expect("runtime starts");
    (sum.finish(), evs.0)
}
