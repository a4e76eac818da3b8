//! The deterministic simulation kernel of wsan.
//!
//! Every sensor, each of the four corner nodes and each actor is a tokio task on one
//! current-thread runtime (`LocalSet`). Tasks only talk through mail the kernel delivers;
//! the kernel alone advances virtual time ([`SimTime`], integer ns) and reports every
//! event to an [`Observer`].
//!
//! ```text
//!   queue (time, seq) ──► world events (wsan_world: fire, sensing) ──► mail of the instant
//!        ▲                                                   │ sorted by (receiver, sender)
//!        │                                                   ▼ inboxes drop what a node knows
//!   radio: broadcast ◄── outputs, node by node ◄── node tasks call their kind's handler
//!   (range, loss, jitter)      in id order          (sensor, corner, actor; one wake-up
//!                                                    per node per round)
//! ```
//!
//! The rooms: `run` (the time loop, the radio, the corners' links), `executor` (the tasks,
//! the runtime, the task pool reused between runs), `inbox` (slots and first-message
//! deduplication), `nodes` (`sensor`, `corner`, `actor`: a state type and a handler each),
//! `sort` (a round's mail), `queue`, `radio` (who hears whom); the events, the mail and the
//! summary's fold live below the kernel, in `wsan_event`.
//!
//! **Simultaneous events.** At one instant the kernel first applies world events (ignition,
//! burn-out, spread, sampling, sensor death) in the order they were scheduled, then delivers
//! the instant's mail: each receiver gets all its mail at once, sorted by sender, and the
//! receivers run. Each node's inbox keeps the alarms the node has seen: a copy of one it had
//! seen before the round is a duplicate there and then, and a round that brings a node only
//! such copies does not wake it. When every woken node is idle the kernel takes what they
//! did, node by node in id order (deliveries to the node, then its outputs), and schedules
//! the results. Mail scheduled for the same instant is delivered in a further round at that
//! instant. Nothing depends on the order tokio polls tasks in: see [`WakeOrder`].
//!
//! **Runs in a row.** When a run ends its thread keeps its node tasks parked, and the next
//! run of the same layout (rows, columns, actors) on that thread wakes them instead of
//! spawning a task per node again: a task holds nothing of its node but its id (a node's
//! state lives in its kind's table, its seen alarms in its inbox, both fresh each run).
//!
//! ```
//! use wsan_kernel::{run, SummaryObserver};
//! use wsan_model::Scenario;
//! let scn = Scenario::from_toml_str(
//!     "[grid]\nrows = 5\ncols = 5\n[fire]\nignitions = [{ cell = [1, 1] }]\n[sensors]\nsample_period_s = 0\n",
//!     "demo.toml",
//! )?;
//! let mut obs = SummaryObserver::new(&scn);
//! run(&scn, &mut obs)?;
//! let s = obs.finish();
//! assert_eq!(s.fire.extinguished_cells, 1);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
#![warn(missing_docs)]

mod dispatch;
mod executor;
mod fleet;
mod inbox;
mod kernel;
mod ledger;
mod life;
mod link;
mod nodes;
mod orders;
mod queue;
mod radio;
mod round;
mod run;
mod sim;
mod sort;
mod state;
mod tally;
mod transmit;

// The vocabulary the kernel speaks, from the crate below it, for callers that hold only the
// kernel.
pub use dispatch::external::{
    DecideError, Decision, DecisionActor, DecisionReason, Order, PendingFire,
};
pub use sim::{
    cell_code, run, run_with, ActorView, RunError, RunOptions, RunStats, Sim, StepError, WakeOrder,
};
pub use wsan_event::{
    Cause, Corner, CoverageSummary, Deliveries, EnergySummary, Event, FleetEnd, Goal, Layout, Node,
    NodeId, NullObserver, Observer, Reason, RoundDeliveries, SensedCell, Summary, SummaryObserver,
    Tee, Unserved, UnservedFire,
};
pub use wsan_model::SimTime;
