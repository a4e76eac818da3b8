//! Recording a run to MCAP: an [`Observer`] that writes every event as a JSON message.

use std::collections::BTreeMap;
use std::io::{Seek, Write};
use std::sync::mpsc::{channel, sync_channel, Receiver, SyncSender};
use std::thread::JoinHandle;

use base64::Engine as _;
use wsan_event::{Event, Layout, Observer, Summary};
use wsan_model::{Cell, Scenario, SimTime, TraceDetail};
use wsan_world::coverage::Decay;

use crate::format::{RunMeta, Topic, CHUNK_SIZE, LOG_TIME_OFFSET_NS, PROFILE, RUN_METADATA};
use crate::topics::{ActorStart, CoverageMsg, Msg, RunStart};
use crate::view::{grid_message, scene_message, ViewState};
use crate::TraceError;

/// Opens an MCAP writer with the pinned options (library string, chunk size, zstd level 1
/// without zstd's own worker threads: byte-identical output), writes the `wsan.run`
/// metadata, and adds every channel.
fn open<W: Write + Seek>(
    out: W,
    meta: &RunMeta,
) -> Result<(mcap::Writer<W>, Vec<u16>), TraceError> {
    let opts = mcap::WriteOptions::new()
        .compression(Some(mcap::Compression::Zstd))
        .compression_level(1)
        .compression_threads(0)
        .chunk_size(Some(CHUNK_SIZE))
        .library(format!("wsan {}", meta.wsan_version))
        .profile(PROFILE);
    let mut w = opts.create(out)?;
    w.write_metadata(&mcap::records::Metadata {
        name: RUN_METADATA.into(),
        metadata: meta.to_map(),
    })?;
    let mut ids = Vec::with_capacity(Topic::ALL.len());
    for t in Topic::ALL {
        let schema = w.add_schema(t.schema_name(), "jsonschema", &t.schema())?;
        ids.push(w.add_channel(schema, t.name(), "json", &BTreeMap::new())?);
    }
    Ok((w, ids))
}

/// Messages on their way to the writer thread: their bytes end to end, and per message its
/// channel, sequence number, log time and where its bytes end.
#[derive(Default)]
struct Batch {
    data: Vec<u8>,
    msgs: Vec<(u16, u32, u64, u32)>,
}

/// A batch is handed over when it holds this many messages or bytes.
pub const BATCH_MESSAGES: usize = 8192;
const BATCH_BYTES: usize = 1 << 20;
/// Batches in flight before the simulation waits for the writer.
const BATCHES_IN_FLIGHT: usize = 4;

/// The MCAP writer (and its compressor) on a thread of its own, fed in batches, so the run
/// and the compression overlap. The bytes written are the same as writing inline: one
/// thread calls the writer, in message order.
struct Pipe<W: Write + Seek + Send + 'static> {
    tx: Option<SyncSender<Batch>>,
    back: Receiver<Batch>,
    thread: Option<JoinHandle<Result<mcap::Writer<W>, TraceError>>>,
    batch: Batch,
}

impl<W: Write + Seek + Send + 'static> Pipe<W> {
    fn new(mut writer: mcap::Writer<W>) -> Result<Self, TraceError> {
        let (tx, rx) = sync_channel::<Batch>(BATCHES_IN_FLIGHT);
        let (back_tx, back) = channel::<Batch>();
        let thread = std::thread::Builder::new()
            .name("wsan-trace-writer".into())
            .spawn(move || {
                for mut b in rx {
                    let mut start = 0;
                    for &(channel_id, sequence, time, end) in &b.msgs {
                        let header = mcap::records::MessageHeader {
                            channel_id,
                            sequence,
                            log_time: time,
                            publish_time: time,
                        };
                        writer.write_to_known_channel(&header, &b.data[start..end as usize])?;
                        start = end as usize;
                    }
                    b.data.clear();
                    b.msgs.clear();
                    // The recorder may be gone already; then the batch is simply dropped.
                    let _ = back_tx.send(b);
                }
                Ok(writer)
            })
            .map_err(|e| TraceError::Write(format!("cannot start the trace writer: {e}")))?;
        Ok(Self {
            tx: Some(tx),
            back,
            thread: Some(thread),
            batch: Batch::default(),
        })
    }

    /// Queues one message; false if the writer thread has stopped (its error comes with
    /// [`Pipe::finish`]).
    fn push(&mut self, channel: u16, seq: u32, time: u64, data: &[u8]) -> bool {
        self.batch.data.extend_from_slice(data);
        let end = self.batch.data.len() as u32;
        self.batch.msgs.push((channel, seq, time, end));
        if self.batch.msgs.len() >= BATCH_MESSAGES || self.batch.data.len() >= BATCH_BYTES {
            return self.hand_over();
        }
        true
    }

    fn hand_over(&mut self) -> bool {
        let fresh = self.back.try_recv().unwrap_or_default();
        let full = std::mem::replace(&mut self.batch, fresh);
        match &self.tx {
            Some(tx) => tx.send(full).is_ok(),
            None => false,
        }
    }

    /// Hands over what is left and takes the writer back.
    fn finish(mut self) -> Result<mcap::Writer<W>, TraceError> {
        if !self.batch.msgs.is_empty() {
            self.hand_over();
        }
        drop(self.tx.take());
        match self.thread.take().map(JoinHandle::join) {
            Some(Ok(result)) => result,
            _ => Err(TraceError::Write("the trace writer thread failed".into())),
        }
    }
}

/// Where a recorder's messages go: an MCAP file ([`McapSink`]), or a comparison with a
/// recorded trace (`verify`).
pub trait Sink {
    /// Takes one message; false if the sink can take no more (its reason comes with
    /// [`Sink`]'s own finishing).
    fn push(&mut self, topic: Topic, time_ns: SimTime, data: &[u8]) -> bool;
}

/// Writes messages into an MCAP file, with the pinned options, on a thread of its own.
pub struct McapSink<W: Write + Seek + Send + 'static> {
    pipe: Pipe<W>,
    channels: Vec<u16>,
    seqs: Vec<u32>,
    /// Messages written, and who is told every [`PROGRESS_EVERY`] of them.
    written: u64,
    progress: Option<Progress>,
}

/// Told, every [`PROGRESS_EVERY`] messages, how many a recording has written and the
/// virtual time it has reached.
pub type Progress = Box<dyn FnMut(u64, SimTime)>;

/// How often a recording tells its [`Progress`].
pub const PROGRESS_EVERY: u64 = 1 << 16;

impl<W: Write + Seek + Send + 'static> McapSink<W> {
    /// Starts a trace in `out`: header, the `wsan.run` metadata, schemas and channels.
    pub fn new(out: W, meta: &RunMeta) -> Result<Self, TraceError> {
        let (writer, channels) = open(out, meta)?;
        Ok(McapSink {
            pipe: Pipe::new(writer)?,
            channels,
            seqs: vec![0; Topic::ALL.len()],
            written: 0,
            progress: None,
        })
    }

    /// The same, telling `progress` how far it has got as it writes.
    pub fn with_progress(self, progress: Progress) -> Self {
        McapSink {
            progress: Some(progress),
            ..self
        }
    }

    /// Writes out what is left and the file's summary; returns the output.
    pub fn finish(self) -> Result<W, TraceError> {
        let mut writer = self.pipe.finish()?;
        writer.finish()?;
        Ok(writer.into_inner())
    }
}

impl<W: Write + Seek + Send + 'static> Sink for McapSink<W> {
    fn push(&mut self, topic: Topic, time_ns: SimTime, data: &[u8]) -> bool {
        let i = topic.index();
        let seq = self.seqs[i];
        self.seqs[i] = seq.wrapping_add(1);
        self.written += 1;
        if self.written.is_multiple_of(PROGRESS_EVERY) {
            if let Some(p) = self.progress.as_mut() {
                p(self.written, time_ns);
            }
        }
        self.pipe
            .push(self.channels[i], seq, time_ns + LOG_TIME_OFFSET_NS, data)
    }
}

/// The most sensors the scene draws one by one (beyond, the grid's dead sensors show them).
const SCENE_SENSORS: usize = 20_000;
/// A live sensor in the scene.
const SENSOR_COLOUR: [u8; 4] = [0x0b, 0x25, 0x45, 255];

/// Turns a run's events into its trace's messages, for a [`Sink`]. Use it as an observer,
/// then call [`Recorder::finish`].
pub struct Recorder<S: Sink> {
    sink: S,
    detail: TraceDetail,
    frame_ns: SimTime,
    buf: Vec<u8>,
    view: Option<ViewState>,
    obstacles: Vec<bool>,
    starts: Vec<Cell>,
    planners: Vec<String>,
    cell_size_m: f64,
    rows: u32,
    /// The grid changed at this time and its frame is not written yet.
    dirty_since: Option<SimTime>,
    /// The same for the scene (actors and their plans).
    scene_since: Option<SimTime>,
    /// The same for the sensors' places in the scene (a death since the last).
    sensors_since: Option<SimTime>,
    last_t: SimTime,
    stopped: bool,
    fault: Option<TraceError>,
    messages: u64,
    /// For a scenario that names its deployment: the coverage as sensors die, and the
    /// grid's width (a death names its sensor by its cell).
    coverage: Option<(Decay, u32)>,
}

impl<S: Sink> Recorder<S> {
    /// A recorder of a run of `scn` into `sink`.
    pub fn new(sink: S, scn: &Scenario) -> Self {
        let g = &scn.grid;
        Self {
            sink,
            detail: scn.trace.detail,
            frame_ns: scn.trace.frame_interval_ns,
            buf: Vec::with_capacity(256),
            view: None,
            obstacles: (0..g.len()).map(|i| g.is_blocked(g.cell(i))).collect(),
            starts: scn.actors.iter().map(|a| a.start).collect(),
            planners: scn
                .actors
                .iter()
                .map(|a| a.planner.name().to_string())
                .collect(),
            cell_size_m: scn.cell_size_m,
            rows: g.rows(),
            dirty_since: None,
            scene_since: None,
            sensors_since: None,
            last_t: 0,
            stopped: false,
            fault: None,
            messages: 0,
            coverage: scn.deployment.named.then(|| {
                let pts = wsan_world::coverage::shared_positions(scn);
                (Decay::new(scn, pts), g.cols())
            }),
        }
    }

    /// The decay of the run's sensors the trace keeps (runs that measure coverage): as
    /// found, until the run's first death, for a summary of the same run to take
    /// ([`wsan_event::SummaryObserver::with_start`]).
    pub fn coverage_decay(&self) -> Option<&Decay> {
        self.coverage.as_ref().map(|(d, _)| d)
    }

    /// The coverage message, when the run measures coverage.
    fn coverage_message(&mut self, t: SimTime) {
        if let Some((decay, _)) = &self.coverage {
            let msg = Msg::Coverage(CoverageMsg {
                covered: decay.covered(),
                sensors_alive: decay.alive() as u64,
            });
            self.message(t, &msg);
        }
    }

    fn write(&mut self, topic: Topic, t: SimTime, data: &[u8]) {
        if self.stopped {
            return;
        }
        self.messages += 1;
        if !self.sink.push(topic, t, data) {
            self.stopped = true;
        }
    }

    fn frame(&mut self, t: SimTime) {
        if let Some(v) = &self.view {
            let msg = grid_message(v, t);
            self.write(Topic::ViewGrid, t, &msg);
        }
        self.dirty_since = None;
    }

    fn scene_frame(&mut self, t: SimTime) {
        if let Some(v) = &self.view {
            let msg = scene_message(v, t);
            self.write(Topic::ViewScene, t, &msg);
        }
        self.scene_since = None;
    }

    /// The sensors where they stand, as the scene's `sensors` entity: a sphere for each
    /// live one (runs that measure coverage, up to [`SCENE_SENSORS`] sensors).
    fn sensors_frame(&mut self, t: SimTime) {
        self.sensors_since = None;
        let Some((decay, _)) = &self.coverage else {
            return;
        };
        if decay.len() > SCENE_SENSORS {
            return;
        }
        let l = self.cell_size_m;
        let height = l * f64::from(self.rows);
        let spheres: Vec<serde_json::Value> = (0..decay.len())
            .filter(|&i| decay.is_alive(i))
            .map(|i| {
                let (x, y) = decay.position(i);
                serde_json::json!({"pose": crate::view::pose(x, height - y, 0.05 * l),
                    "size": {"x": 0.2 * l, "y": 0.2 * l, "z": 0.1 * l},
                    "color": crate::view::rgba(SENSOR_COLOUR)})
            })
            .collect();
        let mut e = crate::view::entity(t, "sensors".into());
        e.insert("spheres".into(), serde_json::Value::Array(spheres));
        let msg = serde_json::to_vec(&serde_json::json!({"deletions": [], "entities": [e]}))
            .unwrap_or_default();
        self.write(Topic::ViewScene, t, &msg);
    }

    /// The frame boundary at or after `since`.
    fn boundary(&self, since: SimTime) -> SimTime {
        since.div_ceil(self.frame_ns).saturating_mul(self.frame_ns)
    }

    /// Writes the grid, scene and sensors frames whose boundary comes before `t`, in time
    /// order (grid, scene, sensors at one instant): each shows the state after every event
    /// up to it.
    fn frames_before(&mut self, t: SimTime) {
        let due = |since: Option<SimTime>| since.map(|s| self.boundary(s)).filter(|b| *b < t);
        let mut frames = [
            due(self.dirty_since).map(|b| (b, 0)),
            due(self.scene_since).map(|b| (b, 1)),
            due(self.sensors_since).map(|b| (b, 2)),
        ];
        frames.sort_unstable_by_key(|f| f.map_or((SimTime::MAX, 3), |f| f));
        for (b, kind) in frames.into_iter().flatten() {
            match kind {
                0 => self.frame(b),
                1 => self.scene_frame(b),
                _ => self.sensors_frame(b),
            }
        }
    }

    fn message(&mut self, t: SimTime, msg: &Msg) {
        let mut buf = std::mem::take(&mut self.buf);
        msg.write(&mut buf);
        self.write(msg.topic(), t, &buf);
        self.buf = buf;
    }

    /// The sink, as it stands: what has been recorded so far (a sink that keeps its
    /// messages can be read between the steps of a run).
    pub fn sink_mut(&mut self) -> &mut S {
        &mut self.sink
    }

    /// Ends the trace with the run summary; returns the sink (to finish it: a sink that
    /// stopped says why there) and the number of messages. An event the view could not
    /// take (which a run never reports) fails the recording rather than leave a trace
    /// that lies.
    pub fn finish(mut self, summary: &Summary) -> Result<(S, u64), TraceError> {
        if let Some(e) = self.fault.take() {
            return Err(e);
        }
        let t = self.last_t.max(summary.end_ns);
        if self.dirty_since.is_some() {
            self.frame(t);
        }
        if self.scene_since.is_some() {
            self.scene_frame(t);
        }
        if self.sensors_since.is_some() {
            self.sensors_frame(t);
        }
        self.message(t, &Msg::Summary(Box::new(summary.clone())));
        Ok((self.sink, self.messages))
    }
}

impl<S: Sink> Observer for Recorder<S> {
    fn energy_frames(&self) -> Option<SimTime> {
        Some(self.frame_ns)
    }

    fn start(&mut self, layout: &Layout, fuel: &[bool]) {
        let mut bits = vec![0u8; fuel.len().div_ceil(8)];
        for (i, f) in fuel.iter().enumerate() {
            if *f {
                bits[i / 8] |= 1 << (i % 8);
            }
        }
        let obstacles: Vec<Cell> = self
            .obstacles
            .iter()
            .enumerate()
            .filter(|(_, b)| **b)
            .map(|(i, _)| layout.cell(i as u32))
            .collect();
        let start = RunStart {
            rows: layout.rows,
            cols: layout.cols,
            cell_size_m: self.cell_size_m,
            obstacles,
            fuel: base64::engine::general_purpose::STANDARD.encode(&bits),
            actors: self
                .starts
                .iter()
                .zip(&self.planners)
                .map(|(s, p)| ActorStart {
                    start: *s,
                    planner: p.clone(),
                })
                .collect(),
            detail: match self.detail {
                TraceDetail::Full => "full",
                TraceDetail::FirstCopies => "first-copies",
                TraceDetail::Off => "off",
            }
            .into(),
            frame_interval_ns: self.frame_ns,
            sensors: layout.placed,
        };
        self.message(0, &Msg::Start(start));
        let mut view = ViewState::new(
            layout,
            self.cell_size_m,
            fuel,
            &self.obstacles,
            &self.starts,
        );
        if let (Some(_), Some((decay, _))) = (layout.placed, &self.coverage) {
            // The energy grid colours each cell by the sensors standing in it.
            let at: Vec<(f64, f64)> = (0..decay.len()).map(|i| decay.position(i)).collect();
            view.place_sensors(&at);
        }
        self.view = Some(view);
        self.frame(0);
        if !self.starts.is_empty() {
            if let Some(v) = &self.view {
                let msg = scene_message(v, 0);
                self.write(Topic::ViewScene, 0, &msg);
            }
        }
        self.coverage_message(0);
        if self.coverage.is_some() {
            self.sensors_frame(0);
        }
    }

    fn event(&mut self, t: SimTime, ev: &Event<'_>) {
        // A frame shows the forest (or the scene) after every event up to its boundary:
        // emit it once the first later event arrives.
        if self.dirty_since.is_some() || self.scene_since.is_some() || self.sensors_since.is_some()
        {
            self.frames_before(t);
        }
        self.last_t = t;
        let msg = Msg::of(ev);
        if msg.topic().recorded(self.detail) {
            self.message(t, &msg);
        }
        if let (Event::SensorDied { cell, sensor, .. }, Some((decay, cols))) =
            (ev, &mut self.coverage)
        {
            let i = wsan_event::event::sensor_named(*cols, *cell, *sensor);
            let before = decay.alive();
            decay.die(i);
            if decay.alive() < before {
                self.coverage_message(t);
                self.sensors_since.get_or_insert(t);
            }
        }
        let changed = match self.view.as_mut().map(|v| v.apply(&msg)) {
            Some(Ok(c)) => c,
            Some(Err(e)) => {
                self.fault.get_or_insert(TraceError::BadMessage {
                    topic: msg.topic().name(),
                    time_ns: t,
                    reason: e.to_string(),
                });
                self.stopped = true;
                Default::default()
            }
            None => Default::default(),
        };
        let (grid, scene) = (changed.grid, changed.scene);
        if changed.energy {
            if let Some(v) = &self.view {
                let msg = crate::view::energy_message(v, t);
                self.write(Topic::ViewEnergy, t, &msg);
            }
        }
        // The scene, like the grid, is drawn at most once per frame interval: with every
        // actor's whole plan in it, a scene per step would grow with the steps times the
        // plans' lengths.
        if scene && self.scene_since.is_none() {
            self.scene_since = Some(t);
        }
        if grid && self.dirty_since.is_none() {
            self.dirty_since = Some(t);
        }
    }
}

/// Writes `messages` under `meta` as a trace, with the recorder's options: for tools that
/// filter or re-stamp a trace, and for tests that need a trace which lies about its run.
pub fn write_messages<W: Write + Seek>(
    meta: &RunMeta,
    messages: &[crate::TraceMessage],
    out: W,
) -> Result<W, TraceError> {
    let (mut w, ids) = open(out, meta)?;
    let mut seqs = vec![0u32; Topic::ALL.len()];
    for m in messages {
        let i = m.topic.index();
        let header = mcap::records::MessageHeader {
            channel_id: ids[i],
            sequence: seqs[i],
            log_time: m.time_ns + LOG_TIME_OFFSET_NS,
            publish_time: m.time_ns + LOG_TIME_OFFSET_NS,
        };
        seqs[i] = seqs[i].wrapping_add(1);
        w.write_to_known_channel(&header, &m.data)?;
    }
    w.finish()?;
    Ok(w.into_inner())
}
