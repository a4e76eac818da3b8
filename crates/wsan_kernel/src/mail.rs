//! Mail: what the kernel delivers to a node in a round. The bottom of the kernel: it names
//! nothing else.

/// A node: sensors `0..cells` (row-major), then the four corners, then the actors.
pub type NodeId = u32;

/// What a piece of mail carries.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub(crate) enum MailKind {
    /// An alarm copy; the payload is the row-major index of the cell it reports.
    Alarm(u32),
    /// The node's own sensor detected fire in its cell.
    Detected,
    /// A timer the node set has expired (for a sensor: its next status report is due).
    Timer,
    /// A status report on its way to a corner node.
    Report {
        /// The sensor that made it (row-major index).
        origin: u32,
        /// Which of its reports (wrapping): with the holder and the origin it names the
        /// report's random draws on each hop.
        seq: u16,
    },
    /// An actor's own timer, numbered: only its latest counts (an actor that changes course
    /// leaves its earlier timer to expire unheeded).
    Tick(u32),
    /// The dispatcher gives an actor a fire (row-major cell index), or, [`NO_CELL`], nothing.
    Assign(u32),
    /// Another actor's auction bid: an index into the run's table of bids.
    Bid(u32),
    /// A broken-down actor hands on its task for this cell (auction).
    Handed(u32),
    /// The auction for this cell closes at this actor.
    Deadline(u32),
    /// The actor breaks down.
    BreakDown,
    /// The cell the actor began to put out is being put out by another actor already.
    Taken(u32),
}

/// [`MailKind::Assign`] of nothing: the dispatcher has no fire for the actor.
pub(crate) const NO_CELL: u32 = u32::MAX;

/// One piece of mail for one node.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Mail {
    /// Receiver.
    pub dst: NodeId,
    /// Sender (the node itself for `Detected` and `Timer`).
    pub from: NodeId,
    /// Content.
    pub kind: MailKind,
}
