//! MCAP traces of wsan runs: record every event, read a trace back with every check, replay
//! its timeline and verify it against a fresh run.
//!
//! It knows nothing of the kernel: it reads and writes the event vocabulary of `wsan_event`
//! (`wsan_record` runs the kernel into it, and verifies a trace against a fresh run).
//!
//! - [`mod@format`]: the bottom of the crate — the format version, the `wsan.run` metadata
//!   ([`RunMeta`]); the topics and [`TraceMessage`] come from `wsan_event`.
//! - [`topics`]: one JSON message type per topic (`wsan_event::message`), and [`Msg`], the
//!   one place where an event becomes a message and a message is read back.
//! - [`recorder`]: [`Recorder`] (an observer writing to a [`Sink`]), [`McapSink`].
//! - [`view`]: the Foxglove `foxglove.Grid` and `foxglove.SceneUpdate` view topics.
//! - [`reader`]: [`read`] validates CRCs, footer and the `wsan.run` record.
//! - [`replay`]: a readable timeline; [`mod@verify`]: compare with a re-run message by message;
//!   [`digest`]: canonical one-line-per-message text for golden tests.
//!
//! ```
//! use wsan_trace::{read_file, Msg, Topic};
//! // A golden trace of the paper's run (traces/paper-20x20__seed42.mcap).
//! let trace = read_file("../../traces/paper-20x20__seed42.mcap".as_ref())?;
//! assert_eq!(trace.meta.seed, 42);
//! assert_eq!(trace.messages[0].topic, Topic::Start);
//! let first_move = trace.messages.iter().find(|m| m.topic == Topic::Move).expect("a move");
//! assert!(matches!(Msg::parse(first_move)?, Some(Msg::Move(_))));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
#![warn(missing_docs)]

mod check;
pub mod digest;
pub mod format;
pub mod reader;
pub mod recorder;
pub mod replay;
/// One message type per topic, and [`Msg`]: the event vocabulary's message form.
pub use wsan_event::message as topics;
pub mod verify;
pub mod view;

pub use format::{RunMeta, Topic, TraceMessage, FORMAT_VERSION, LOG_TIME_OFFSET_NS};
pub use reader::{
    read, read_file, read_file_topics, read_file_topics_parallel, read_topics, Trace, TraceFile,
    Window,
};
pub use recorder::{write_messages, McapSink, Progress, Recorder, Sink};
pub use topics::Msg;
pub use verify::{first_difference, Compare, Mismatch};

/// Why a trace could not be written or read.
#[derive(Debug, thiserror::Error)]
pub enum TraceError {
    /// The file does not start with the MCAP magic.
    #[error("not an MCAP file (no MCAP magic at byte 0)")]
    NotMcap,
    /// The file ends before its footer.
    #[error("truncated: the file ends at byte {len}, before its footer and end magic")]
    Truncated {
        /// File length.
        len: usize,
    },
    /// A CRC, a record or the layout is wrong.
    #[error("corrupt at byte {offset}: {reason}")]
    Corrupt {
        /// Byte offset at or just after the fault.
        offset: usize,
        /// What is wrong.
        reason: String,
    },
    /// A valid trace whose messages on the topics a tool keeps would not fit the memory it
    /// may hold them in.
    #[error("the messages this command keeps take more than {limit_mib} MiB, more than it holds in memory")]
    TooMuchToKeep {
        /// The limit, MiB.
        limit_mib: usize,
    },
    /// A valid MCAP file that is not a wsan trace.
    #[error("not a wsan trace: an MCAP file without the 'wsan.run' metadata record")]
    NotWsan,
    /// Written by a newer wsan.
    #[error("trace format version {found} is newer than this wsan reads (up to {supported})")]
    NewerFormat {
        /// The file's version.
        found: u32,
        /// Ours.
        supported: u32,
    },
    /// A `wsan.run` field is missing or wrong.
    #[error("bad '{key}' in the 'wsan.run' metadata: {reason}")]
    BadMeta {
        /// The field.
        key: String,
        /// What is wrong.
        reason: String,
    },
    /// A message's JSON does not fit its topic.
    #[error("bad message on {topic} at {time_ns} ns: {reason}")]
    BadMessage {
        /// The topic.
        topic: &'static str,
        /// Its time.
        time_ns: u64,
        /// What is wrong.
        reason: String,
    },
    /// The stored scenario no longer parses.
    #[error("the trace's stored scenario is invalid: {0}")]
    Scenario(#[from] wsan_model::ConfigError),
    /// Writing failed.
    #[error("cannot write the trace: {0}")]
    Write(String),
    /// The file system failed.
    #[error("cannot write the trace {}: {}", wsan_model::text::oneline(&path.display().to_string()), wsan_model::text::io_reason(source))]
    Io {
        /// The file.
        path: std::path::PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// The file cannot be read as a trace: missing, not a regular file, a `.partial` left
    /// by an interrupted run, or unreadable.
    #[error("{reason}")]
    File {
        /// What is wrong with it.
        reason: String,
    },
}

impl From<wsan_event::MessageError> for TraceError {
    fn from(e: wsan_event::MessageError) -> Self {
        TraceError::BadMessage {
            topic: e.topic,
            time_ns: e.time_ns,
            reason: e.reason,
        }
    }
}

impl From<mcap::McapError> for TraceError {
    fn from(e: mcap::McapError) -> Self {
        // The writer's messages name the stage; the cause (a full disk, say) is its source.
        let mut msg = e.to_string();
        let mut source = std::error::Error::source(&e);
        while let Some(s) = source {
            msg.push_str(&format!(": {s}"));
            source = s.source();
        }
        TraceError::Write(msg)
    }
}
