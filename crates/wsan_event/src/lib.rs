//! The event vocabulary of a run, below the kernel: what happens ([`Event`], and the
//! [`mail`] nodes send each other), how it is observed ([`Observer`]), folded into the run
//! summary ([`SummaryObserver`] → [`Summary`]) and written as a trace's messages
//! ([`message::Msg`], one JSON type per [`Topic`]). The kernel emits these; the trace, the
//! pictures and the batches read them — none of those needs the kernel.
//!
//! - [`event`]: events, the observer, the layout of node ids (decoded in one place,
//!   [`Layout::node`]).
//! - [`mail`]: a piece of mail, what the kernel delivers to a node in a round.
//! - [`summary`] and `account`: the summary, its energy account.
//! - [`topic`]: the topics of a trace; [`message`]: one message type per topic, the one
//!   place where an event becomes a message and a message is read back.
//!
//! Adding an event kind: its variant in [`Event`], its message type and its line in the
//! topic table ([`message`]), the arm of [`message::Msg::of`] that makes the one from the
//! other, and the place in the kernel that emits it.
#![warn(missing_docs)]

mod account;
pub mod event;
pub mod mail;
pub mod message;
pub mod summary;
pub mod topic;
pub mod words;

pub use account::{DeadBy, EnergySummary, MinMeanMax, Reports, SpentJ};
pub use event::{
    Cause, Corner, Deliveries, Event, FleetEnd, Goal, Kind, Layout, Node, NodeId, NullObserver,
    Observer, Reason, RoundDeliveries, SensedCell, Tee, Unserved,
};
pub use message::{MessageError, Msg};
pub use summary::{CoverageSummary, Summary, SummaryObserver, UnservedFire};
pub use topic::{Topic, TraceMessage};
pub use wsan_model::SimTime;
