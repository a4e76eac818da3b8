//! Mail: what the kernel delivers to a node in a round, the vocabulary nodes speak to each
//! other. It names nothing else.

/// A node: sensors `0..cells` (row-major), then the four corners, then the actors.
pub type NodeId = u32;

/// What a piece of mail carries.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum MailKind {
    /// An alarm copy; the payload is the row-major index of the cell it reports.
    Alarm(u32),
    /// The sensor detected fire in the cell (row-major index) it names.
    Detected(u32),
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
    /// Mail only actors get: what it is, and its number (a cell, a bid, a timer's).
    /// (Its fields inline, so a piece of mail stays four 32-bit words.)
    Actor {
        /// What.
        what: ActorMail,
        /// Its number: see [`ActorMail`].
        arg: u32,
    },
}

/// What only an actor is sent: its timers, the dispatcher's word, the other actors' bids.
/// The number each carries is [`MailKind::Actor`]'s `arg`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum ActorMail {
    /// Its own timer, numbered `arg`: only its latest counts (an actor that changes course
    /// leaves its earlier timer to expire unheeded).
    Tick,
    /// The dispatcher gives it the fire in cell `arg` (row-major), or, [`NO_CELL`], nothing.
    Assign,
    /// Another actor's auction bid: `arg` indexes the run's table of bids.
    Bid,
    /// A broken-down actor hands on its fire in cell `arg` (auction).
    Handed,
    /// The auction for cell `arg` closes here.
    Deadline,
    /// It breaks down (`arg` unused, 0).
    BreakDown,
    /// The cell `arg` it began to put out is being put out by another actor already.
    Taken,
    /// The external dispatcher sends it home: it drops the fires it was given (`arg`
    /// unused, 0).
    Recall,
}

impl ActorMail {
    /// This mail with its number.
    pub fn with(self, arg: u32) -> MailKind {
        MailKind::Actor { what: self, arg }
    }
}

/// [`ActorMail::Assign`] of nothing: the dispatcher has no fire for the actor.
pub const NO_CELL: u32 = u32::MAX;

/// One piece of mail for one node.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Mail {
    /// Receiver.
    pub dst: NodeId,
    /// Sender (the node itself for `Detected` and `Timer`).
    pub from: NodeId,
    /// Content.
    pub kind: MailKind,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mail_stays_four_words_of_32_bits() {
        // The flood moves millions of these: actors' mail must not make every piece bigger.
        assert_eq!(std::mem::size_of::<Mail>(), 16);
    }
}
