//! The deterministic simulation kernel of wsan.
//!
//! Every sensor, each of the four corner nodes and each actor is a tokio task on one
//! current-thread runtime (`LocalSet`). Tasks only talk through mail the kernel delivers;
//! the kernel alone advances virtual time ([`SimTime`], integer ns) and reports every
//! event to an [`Observer`].
//!
//! ```text
//!   queue (time, seq) ──► world events (fire, sensing) ──► mail of the instant
//!        ▲                                                   │ sorted by (receiver, sender)
//!        │                                                   ▼
//!   radio: broadcast ◄── outputs, node by node ◄── tasks run until all idle
//!   (range, loss, jitter)      in id order          (one wake-up per node per round,
//!                                                    none for mail already seen)
//! ```
//!
//! **Simultaneous events.** At one instant the kernel first applies world events (ignition,
//! burn-out, spread, sampling, sensor death) in the order they were scheduled, then delivers
//! the instant's mail: each receiver gets all its mail at once, sorted by sender, and the
//! receivers run. Each node's inbox keeps the alarms the node has seen: a copy of one it had
//! seen before the round is a duplicate there and then, and a round that brings a node only
//! such copies does not wake it. When every woken node is idle the kernel takes what they
//! did, node by node in id order (deliveries to the node, then its outputs), and schedules
//! the results. Mail
//! scheduled for the same instant is delivered in a further round at that instant. Nothing
//! depends on the order tokio polls tasks in: see [`WakeOrder`].
//!
//! **Runs in a row.** A sensor or corner task keeps no state of its own (its seen alarms are
//! in its inbox, reset each run), so when a run ends its thread keeps those tasks parked,
//! and the next run of the same layout (rows, columns, actors) on that thread wakes them
//! instead of spawning a task per node again; actors get a fresh task every run. A run of
//! another layout tears the parked tasks down first, and so does the thread's end. Results
//! are those of a fresh thread, event for event (a test holds them equal).
//!
//! - [`kernel`]: [`run`], the main loop; [`event`]: [`Event`], [`Observer`];
//!   [`summary`]: [`Summary`] folded from events; [`queue`], [`radio`], [`rng`]: the pieces.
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

pub mod event;
pub mod kernel;
mod nodes;
pub mod queue;
pub mod radio;
pub mod runtime;
pub mod summary;

pub use event::{Deliveries, Event, Goal, Layout, Node, NodeId, NullObserver, Observer, Tee};
pub use kernel::{run, run_with, RunError, RunOptions, RunStats, WakeOrder};
pub use summary::{Summary, SummaryObserver};
pub use wsan_model::SimTime;
