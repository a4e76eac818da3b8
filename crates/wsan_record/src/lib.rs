//! Where the kernel and the trace meet: a run of the kernel recorded to an MCAP trace
//! ([`record_run`], [`record_to_file`]), and a trace verified against a fresh run of the
//! scenario and seed it stores ([`verify`], [`verify_file`]). The trace crate below knows
//! nothing of the kernel; this is the one place that needs both.
//!
//! ```
//! use wsan_model::Scenario;
//! use wsan_record::{record_run, verify};
//! use wsan_trace::{read, RunMeta};
//! let text = "[grid]\nrows = 4\ncols = 4\n[fire]\nignitions = [{ cell = [1, 1] }]\n";
//! let scn = Scenario::from_toml_str(text, "demo.toml")?;
//! let meta = RunMeta::new(text, "demo.toml", &scn);
//! let (_, out, _) = record_run(&scn, &meta, std::io::Cursor::new(Vec::new()))?;
//! let trace = read(&out.into_inner())?;
//! assert_eq!(trace.meta.seed, 0);
//! assert!(verify(&trace)?.is_none());
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
#![warn(missing_docs)]

use std::io::{Seek, Write};

use wsan_event::{Summary, SummaryObserver, Tee};
use wsan_model::Scenario;
use wsan_trace::verify::{Compare, Mismatch};
use wsan_trace::{McapSink, Progress, Recorder, RunMeta, Sink, Trace, TraceError, TraceFile};

/// Runs `scn` with `seed`, recording to `out`; returns the summary, the writer and the
/// number of messages.
pub fn record_run<W: Write + Seek + Send + 'static>(
    scn: &Scenario,
    meta: &RunMeta,
    out: W,
) -> Result<(Summary, W, u64), TraceError> {
    let (summary, sink, n) = run_into(scn, McapSink::new(out, meta)?)?;
    Ok((summary, sink.finish()?, n))
}

/// Runs `scn`, its trace's messages going to `sink`; returns the summary, the sink and the
/// number of messages.
pub fn run_into<S: Sink>(scn: &Scenario, sink: S) -> Result<(Summary, S, u64), TraceError> {
    let mut rec = Recorder::new(sink, scn);
    // The trace's coverage, found as it was made, is the summary's start too.
    let mut sum = SummaryObserver::with_start(scn, rec.coverage_decay());
    wsan_kernel::run(scn, &mut Tee(&mut sum, &mut rec))
        .map_err(|e| TraceError::Write(e.to_string()))?;
    let summary = sum.finish();
    let (sink, n) = rec.finish(&summary)?;
    Ok((summary, sink, n))
}

/// Records a run into `path` safely: written to a temporary file of its own beside it
/// (`path.XXXXXX.partial`, created exclusively, so nothing planted at any name is written
/// through), flushed and synced, then renamed; on any failure the temporary file is removed.
/// A run killed midway leaves only a `.partial` file without an MCAP footer, which no reader
/// takes for a complete trace.
pub fn record_to_file(
    scn: &Scenario,
    meta: &RunMeta,
    path: &std::path::Path,
) -> Result<(Summary, u64), TraceError> {
    record_to_file_with(scn, meta, path, None)
}

/// [`record_to_file`], telling `progress` (when given) how far the recording has got.
pub fn record_to_file_with(
    scn: &Scenario,
    meta: &RunMeta,
    path: &std::path::Path,
    progress: Option<Progress>,
) -> Result<(Summary, u64), TraceError> {
    let io = |source: std::io::Error| TraceError::Io {
        path: path.to_path_buf(),
        source,
    };
    let (file, pending) = wsan_fs::create(path).map_err(io)?;
    let out = std::io::BufWriter::with_capacity(1 << 20, file);
    let mut sink = McapSink::new(out, meta)?;
    if let Some(p) = progress {
        sink = sink.with_progress(p);
    }
    let (summary, sink, n) = run_into(scn, sink)?;
    let w = sink.finish()?;
    let file = w.into_inner().map_err(|e| io(e.into_error()))?;
    pending.commit(file).map_err(io)?;
    Ok((summary, n))
}

fn compare_with<I: Iterator<Item = Result<wsan_trace::TraceMessage, TraceError>>>(
    meta: &RunMeta,
    recorded: I,
) -> Result<Option<Mismatch>, TraceError> {
    let scn = meta.scenario()?;
    let (_, sink, _) = run_into(&scn, Compare::new(recorded))?;
    sink.finish()
}

/// Re-runs a trace file's scenario and seed and compares as both stream: `None` when every
/// message matches. A corrupt file is an error, wherever the corruption lies.
pub fn verify_file(file: &mut TraceFile) -> Result<Option<Mismatch>, TraceError> {
    let meta = file.meta().clone();
    let messages = file.messages();
    compare_with(&meta, messages)
}

/// Compares a trace held in memory with a fresh run: `None` when every message matches.
pub fn verify(trace: &Trace) -> Result<Option<Mismatch>, TraceError> {
    compare_with(&trace.meta, trace.messages.iter().cloned().map(Ok))
}

/// Re-runs the trace's scenario and seed and returns the trace it writes now.
pub fn rerun(trace: &Trace) -> Result<Trace, TraceError> {
    let scn = trace.meta.scenario()?;
    let meta = RunMeta {
        wsan_version: env!("CARGO_PKG_VERSION").to_string(),
        ..trace.meta.clone()
    };
    let (_, out, _) = record_run(&scn, &meta, std::io::Cursor::new(Vec::new()))?;
    wsan_trace::read(&out.into_inner())
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::{Cursor, Seek, SeekFrom, Write};
    use wsan_trace::recorder::BATCH_MESSAGES;
    use wsan_trace::write_messages;

    /// A file that fills up after `limit` bytes.
    struct Full {
        inner: Cursor<Vec<u8>>,
        limit: u64,
    }

    impl Write for Full {
        fn write(&mut self, b: &[u8]) -> std::io::Result<usize> {
            if self.inner.position() + b.len() as u64 > self.limit {
                return Err(std::io::Error::other("no space left on device"));
            }
            self.inner.write(b)
        }
        fn flush(&mut self) -> std::io::Result<()> {
            Ok(())
        }
    }

    impl Seek for Full {
        fn seek(&mut self, to: SeekFrom) -> std::io::Result<u64> {
            self.inner.seek(to)
        }
    }

    const FLOOD: &str = "[grid]\nrows = 60\ncols = 60\n[fire]\nignitions = [{ cell = [5, 5] }]\n[trace]\ndetail = \"full\"\n";

    #[test]
    fn a_writer_failure_midway_is_reported_not_lost() {
        let scn = Scenario::from_toml_str(FLOOD, "flood.toml").expect("valid");
        let meta = RunMeta::new(FLOOD, "flood.toml", &scn);
        let out = Full {
            inner: Cursor::new(Vec::new()),
            limit: 40_000,
        };
        let e = record_run(&scn, &meta, out)
            .err()
            .expect("the disk fills up");
        assert!(e.to_string().contains("no space left on device"), "{e}");
    }

    #[test]
    fn the_writer_thread_writes_what_inline_writing_would() {
        let scn = Scenario::from_toml_str(FLOOD, "flood.toml").expect("valid");
        let meta = RunMeta::new(FLOOD, "flood.toml", &scn);
        let (_, out, n) = record_run(&scn, &meta, Cursor::new(Vec::new())).expect("records");
        let trace = wsan_trace::read(&out.into_inner()).expect("reads");
        assert_eq!(trace.messages.len() as u64, n);
        assert!(n > 2 * BATCH_MESSAGES as u64, "several batches: {n}");
        let again =
            write_messages(&meta, &trace.messages, Cursor::new(Vec::new())).expect("writes inline");
        let (_, out2, _) = record_run(&scn, &meta, Cursor::new(Vec::new())).expect("records");
        assert_eq!(out2.into_inner(), again.into_inner());
    }
}
