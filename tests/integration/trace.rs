//! MCAP traces: replay equals run, verify finds the first difference, corruption and
//! truncation never pass as good, the Foxglove topics fit their schemas, output is stable.

use std::io::Cursor;

use wsan_record::{record_run, verify};
use wsan_tests::schema::violation;
use wsan_tests::{load, root, shipped_configs};
use wsan_trace::{read, RunMeta, Topic, Trace};

fn record(text: &str, seed: u64) -> Vec<u8> {
    let scn = wsan_model::Scenario::from_toml_str(text, "t.toml").expect("valid");
    let scn = wsan_model::Scenario { seed, ..scn };
    let meta = RunMeta::new(text, "t.toml", &scn);
    record_run(&scn, &meta, Cursor::new(Vec::new()))
        .expect("records")
        .1
        .into_inner()
}

fn record_config(path: &std::path::Path) -> (wsan_kernel::Summary, Vec<u8>) {
    let text = std::fs::read_to_string(path).expect("config");
    let scn = load(path);
    let meta = RunMeta::new(&text, &path.display().to_string(), &scn);
    let (s, out, _) = record_run(&scn, &meta, Cursor::new(Vec::new())).expect("records");
    (s, out.into_inner())
}

/// Writes a trace back out with a changed scenario, keeping every message as recorded.
fn rewrite(trace: &Trace, scenario: &str) -> Vec<u8> {
    let meta = RunMeta {
        scenario: scenario.to_string(),
        ..trace.meta.clone()
    };
    wsan_trace::write_messages(&meta, &trace.messages, Cursor::new(Vec::new()))
        .expect("writes")
        .into_inner()
}

#[test]
fn replay_summary_equals_run_summary_for_every_shipped_scenario() {
    for p in shipped_configs() {
        let (summary, bytes) = record_config(&p);
        let trace = read(&bytes).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
        assert_eq!(
            trace.summary_json(),
            serde_json::to_vec(&summary).expect("json").as_slice(),
            "{}",
            p.display()
        );
        // The summary of a plain run (no recorder) is the same too.
        let plain = wsan_tests::run_summary(&load(&p), load(&p).seed);
        assert_eq!(plain, summary, "{}", p.display());
        let lines = wsan_trace::replay::timeline(&trace, &Default::default())
            .expect("every message parses");
        assert!(!lines.is_empty());
    }
}

/// A trace's coverage is its summary's start: taken where it is the fresh decay of the run's
/// sensors, found afresh where it is not (a sensor dead in it, another range's discs).
#[test]
fn a_summary_takes_a_fresh_decay_for_its_start_and_no_other() {
    // `energy-hole.toml`'s sensors dropped at random, so that some die of their batteries.
    let text = std::fs::read_to_string(root().join("configs/energy-hole.toml")).expect("config");
    let text = text.replace(
        "[sensors]\n",
        "[sensors]\ndeployment = \"uniform\"\ncount = 300\n",
    );
    let scn = wsan_model::Scenario::from_toml_str(&text, "t.toml").expect("valid");
    let pts = wsan_world::coverage::shared_positions(&scn);
    let fresh = wsan_world::coverage::Decay::new(&scn, pts.clone());
    assert!(fresh.is_fresh_for(&scn, &pts));
    let mut one_dead = fresh.clone();
    one_dead.die(0);
    assert!(!one_dead.is_fresh_for(&scn, &pts));
    let mut wider = scn.clone();
    wider.deployment.sensing_range_m *= 2.0;
    assert!(!fresh.is_fresh_for(&wider, &pts));
    // Another seed's drop: as many sensors, elsewhere.
    let other = wsan_model::Scenario {
        seed: scn.seed + 1,
        ..scn.clone()
    };
    let elsewhere = wsan_world::coverage::positions(&other);
    assert!(!fresh.is_fresh_for(&other, &elsewhere));
    assert!(fresh.is_fresh_for(&scn, &wsan_world::coverage::positions(&scn)));
    let plain = wsan_tests::run_summary(&scn, scn.seed);
    assert!(
        plain.coverage.as_ref().is_some_and(|c| c.end < c.start),
        "sensors die"
    );
    for (scn, found) in [(&scn, Some(&fresh)), (&scn, Some(&one_dead)), (&scn, None)] {
        let mut sum = wsan_kernel::SummaryObserver::with_start(scn, found);
        wsan_kernel::run(scn, &mut sum).expect("runs");
        assert_eq!(sum.finish(), plain);
    }
    // Another range's decay is not taken for this one's.
    let mut sum = wsan_kernel::SummaryObserver::with_start(&wider, Some(&fresh));
    wsan_kernel::run(&wider, &mut sum).expect("runs");
    assert_eq!(sum.finish(), wsan_tests::run_summary(&wider, wider.seed));
}

#[test]
fn two_runs_write_byte_identical_traces() {
    for p in shipped_configs() {
        assert_eq!(record_config(&p).1, record_config(&p).1, "{}", p.display());
    }
}

#[test]
fn verify_passes_and_fails_at_the_first_changed_event() {
    let text = std::fs::read_to_string(root().join("configs/paper-20x20.toml")).expect("config");
    let trace = read(&record(&text, 42)).expect("reads");
    assert_eq!(verify(&trace).expect("verifies"), None);
    // Same messages, but the stored scenario now says 6 ms per hop: the re-run's first
    // delivery comes at 6 ms where the recording has one at 5 ms.
    let changed = text.replace("hop_latency_ms = 5.0", "hop_latency_ms = 6.0");
    assert_ne!(changed, text);
    let tampered = read(&rewrite(&trace, &changed)).expect("a well-formed trace");
    let m = verify(&tampered).expect("re-runs").expect("differs");
    let first_radio = trace
        .messages
        .iter()
        .position(|m| m.topic == Topic::Delivery || m.topic == Topic::Duplicate)
        .expect("radio");
    assert_eq!(m.index, first_radio, "{m}");
    assert_eq!(m.time_ns, 5_000_000, "{m}");
    assert!(m.topic.starts_with("/radio/"), "{m}");
    assert!(m.to_string().contains("differs: recorded"), "{m}");
}

#[test]
fn every_flip_and_truncation_of_a_small_trace_is_caught() {
    let text = "[grid]\nrows = 3\ncols = 3\n[fire]\nignitions = [{ cell = [1, 3] }]\n[sensors]\nsample_period_s = 0\n\
                [[actors]]\nextinguish_s_per_cell = 1.0\n[trace]\nframe_interval_s = 5.0\n";
    let bytes = record(text, 1);
    let good = read(&bytes).expect("reads");
    assert!(bytes.len() < 120_000, "small trace: {} bytes", bytes.len());
    // Two threads share the bytes: even and odd offsets.
    let accepted: usize = std::thread::scope(|s| {
        let workers: Vec<_> = (0..2)
            .map(|k| {
                let (bytes, good) = (&bytes, &good);
                s.spawn(move || {
                    let mut accepted = 0;
                    let mut b = bytes.clone();
                    for i in (k..bytes.len()).step_by(2) {
                        for mask in [0xFFu8, 0x01, 0x80] {
                            b[i] ^= mask;
                            if let Ok(t) = read(&b) {
                                // Accepted only if nothing that matters changed.
                                assert_eq!(
                                    t.messages, good.messages,
                                    "flip {mask:#x} at byte {i} changed messages"
                                );
                                assert_eq!(
                                    t.meta, good.meta,
                                    "flip {mask:#x} at byte {i} changed the run"
                                );
                                assert_eq!(verify(&t).expect("verifies"), None);
                                accepted += 1;
                            }
                            b[i] ^= mask;
                        }
                        assert!(
                            read(&bytes[..i]).is_err(),
                            "truncation to {i} bytes was accepted"
                        );
                    }
                    accepted
                })
            })
            .collect();
        workers.into_iter().map(|w| w.join().expect("worker")).sum()
    });
    assert!(accepted < 8, "{accepted} flips went unnoticed");
}

#[test]
fn foreign_and_future_files_are_refused() {
    assert!(matches!(
        read(b"hello world, not mcap"),
        Err(wsan_trace::TraceError::NotMcap)
    ));
    // A valid MCAP file that is not a wsan trace.
    let mut w = mcap::WriteOptions::new()
        .compression_threads(0)
        .create(Cursor::new(Vec::new()))
        .expect("writer");
    let s = w.add_schema("x", "jsonschema", b"{}").expect("schema");
    let c = w
        .add_channel(s, "/x", "json", &Default::default())
        .expect("channel");
    w.write_to_known_channel(
        &mcap::records::MessageHeader {
            channel_id: c,
            sequence: 0,
            log_time: 1,
            publish_time: 1,
        },
        b"{}",
    )
    .expect("message");
    w.finish().expect("finish");
    let foreign = w.into_inner().into_inner();
    assert!(
        matches!(read(&foreign), Err(wsan_trace::TraceError::NotWsan)),
        "{:?}",
        read(&foreign).err()
    );
    // A newer format version.
    let text = "[grid]\nrows = 2\ncols = 2\n";
    let trace = read(&record(text, 1)).expect("reads");
    let meta = RunMeta {
        format_version: wsan_trace::FORMAT_VERSION + 1,
        ..trace.meta.clone()
    };
    let bytes = wsan_trace::write_messages(&meta, &trace.messages, Cursor::new(Vec::new()))
        .expect("writes")
        .into_inner();
    assert!(matches!(
        read(&bytes),
        Err(wsan_trace::TraceError::NewerFormat { .. })
    ));
}

#[test]
fn every_message_fits_its_schema_and_foxglove_topics_fit_the_shipped_ones() {
    // Foxglove's own schemas, as shipped in the repository (see their README there).
    let shipped = root().join("crates/wsan_event/schemas");
    let foxglove = |name: &str| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(shipped.join(name)).expect("shipped schema"))
            .expect("json")
    };
    let (grid, scene) = (foxglove("Grid.json"), foxglove("SceneUpdate.json"));
    let ours: Vec<serde_json::Value> = Topic::ALL
        .iter()
        .map(|t| serde_json::from_slice(&t.schema()).expect("json"))
        .collect();
    let mut seen = std::collections::BTreeSet::new();
    for p in shipped_configs() {
        let trace = read(&record_config(&p).1).expect("reads");
        for m in &trace.messages {
            let v: serde_json::Value = serde_json::from_slice(&m.data).expect("json");
            let broken = violation(&ours[m.topic.index()], &v);
            assert!(
                broken.is_none(),
                "{} on {}: {broken:?}",
                p.display(),
                m.topic.name()
            );
            match m.topic {
                Topic::ViewGrid => {
                    assert_eq!(violation(&grid, &v), None, "{}: grid frame", p.display())
                }
                Topic::ViewScene => {
                    assert_eq!(violation(&scene, &v), None, "{}: scene update", p.display())
                }
                _ => {}
            }
            seen.insert(m.topic);
        }
    }
    for t in [
        Topic::ViewGrid,
        Topic::ViewScene,
        Topic::Plan,
        Topic::Move,
        Topic::Delivery,
        Topic::Summary,
    ] {
        assert!(seen.contains(&t), "{} never recorded", t.name());
    }
}

#[test]
fn grid_frame_pixels_show_obstacles_fire_and_actor() {
    use base64::Engine as _;
    let text = std::fs::read_to_string(root().join("configs/paper-20x20.toml")).expect("config");
    let trace = read(&record(&text, 42)).expect("reads");
    // The first frame after the ignition.
    let frame = trace
        .messages
        .iter()
        .find(|m| m.topic == Topic::ViewGrid && m.time_ns > 0)
        .expect("frame");
    let v: serde_json::Value = serde_json::from_slice(&frame.data).expect("json");
    let data = base64::engine::general_purpose::STANDARD
        .decode(v["data"].as_str().expect("data"))
        .expect("base64");
    assert_eq!(data.len(), 20 * 20 * 4);
    // Row 1 is drawn at the top: data row index = rows - row.
    let px = |r: u32, c: u32| {
        let i = (((20 - r) * 20 + (c - 1)) * 4) as usize;
        [data[i], data[i + 1], data[i + 2]]
    };
    use wsan_trace::view::colour;
    assert_eq!(px(7, 13), colour::OBSTACLE[..3]);
    assert_eq!(px(3, 17), colour::BURNING[..3]);
    assert_eq!(px(10, 10), colour::ACTOR[..3]);
}

#[test]
fn detail_levels_record_what_they_say() {
    let base = "[grid]\nrows = 6\ncols = 6\n[fire]\nignitions = [{ cell = [2, 2] }]\n[sensors]\nsample_period_s = 0\n[radio]\nloss = 0.1\n";
    let count = |detail: &str, topic: Topic| {
        let t = read(&record(
            &format!("{base}[trace]\ndetail = \"{detail}\"\n"),
            3,
        ))
        .expect("reads");
        t.messages.iter().filter(|m| m.topic == topic).count()
    };
    assert!(
        count("full", Topic::Duplicate) > 0
            && count("full", Topic::Loss) > 0
            && count("full", Topic::Transmit) > 0
    );
    assert_eq!(count("first-copies", Topic::Duplicate), 0);
    assert_eq!(count("first-copies", Topic::Loss), 0);
    assert!(count("first-copies", Topic::Delivery) > 0);
    assert_eq!(count("off", Topic::Delivery), 0);
    assert!(
        count("off", Topic::Move) > 0,
        "actor events are always recorded"
    );
}

#[test]
fn view_state_rebuilt_from_messages_reproduces_every_recorded_frame() {
    use wsan_trace::view::{grid_message, ViewState};
    for path in shipped_configs() {
        let (_, bytes) = record_config(&path);
        let trace = read(&bytes).expect("reads");
        let start = wsan_trace::replay::start(&trace).expect("start");
        let mut v = ViewState::from_start(&start).expect("layout");
        let mut frames = 0;
        for m in &trace.messages {
            if m.topic == Topic::ViewGrid {
                // A frame shows every event before it (events at its own instant come first).
                assert!(
                    grid_message(&v, m.time_ns) == m.data,
                    "{}: frame at {} ns differs from the state rebuilt from the messages",
                    path.display(),
                    m.time_ns
                );
                frames += 1;
            } else {
                v.apply_message(m).expect("message applies");
            }
        }
        assert!(frames > 1, "{}: only {frames} frames", path.display());
    }
}

#[test]
fn view_state_refuses_cells_outside_the_grid() {
    use wsan_trace::view::ViewState;
    let text = std::fs::read_to_string(root().join("configs/paper-20x20.toml")).expect("config");
    let trace = read(&record(&text, 42)).expect("reads");
    let start = wsan_trace::replay::start(&trace).expect("start");
    let mut v = ViewState::from_start(&start).expect("layout");
    let m = wsan_trace::TraceMessage {
        topic: Topic::Ignition,
        time_ns: 5,
        data: br#"{"cell":[21,3]}"#.to_vec(),
    };
    let e = v.apply_message(&m).expect_err("outside");
    assert!(
        e.to_string().contains("[21, 3]") || e.to_string().contains("21"),
        "{e}"
    );
    let mut bad = start.clone();
    bad.fuel = "AAAA".into();
    assert!(ViewState::from_start(&bad).is_err());
}

#[test]
fn reading_some_topics_keeps_those_and_still_checks_everything() {
    let text = std::fs::read_to_string(root().join("configs/paper-20x20.toml")).expect("config");
    let bytes = record(&text, 42);
    let all = read(&bytes).expect("reads");
    let keep = |t: Topic| t == Topic::Move;
    let some = wsan_trace::read_topics(&bytes, keep).expect("reads");
    let want: Vec<_> = all
        .messages
        .iter()
        .enumerate()
        .filter(|(i, m)| keep(m.topic) || *i == 0 || *i == all.messages.len() - 1)
        .map(|(_, m)| m.clone())
        .collect();
    assert_eq!(
        some.messages, want,
        "the moves, and the first and last message"
    );
    assert_eq!(some.meta, all.meta);
    // Nothing is taken on trust for the messages it drops.
    for at in [bytes.len() / 3, bytes.len() / 2] {
        let mut bad = bytes.clone();
        bad[at] ^= 0x20;
        assert!(wsan_trace::read_topics(&bad, keep).is_err(), "flip at {at}");
    }
    assert!(wsan_trace::read_topics(&bytes[..bytes.len() - 100], keep).is_err());
}

/// A time window of a long trace reads only the chunks that overlap it, and gives every
/// message of the window that the whole stream gives, in the same order.
#[test]
fn a_time_window_reads_only_the_chunks_that_overlap_it() {
    let path = wsan_tests::root().join("configs/bench/flood-100.toml");
    let (_, bytes) = record_config(&path);
    let all = read(&bytes).expect("reads").messages;
    // Windows by message count: the flood's radio messages crowd the first seconds.
    let at = |k: usize| all[k * (all.len() - 1) / 10].time_ns;
    let mut file = wsan_trace::TraceFile::from_bytes(bytes).expect("opens");
    let chunks = file.chunk_count();
    assert!(
        chunks >= 8,
        "a trace of {chunks} chunks is too short to test a window"
    );
    for (from, to) in [(at(3), at(5)), (0, at(1)), (at(9), at(10)), (at(5), at(5))] {
        let mut w = file.window(Some(from), Some(to));
        let got: Vec<_> = w
            .by_ref()
            .map(|m| m.expect("valid"))
            .filter(|m| (from..=to).contains(&m.time_ns))
            .collect();
        let want: Vec<_> = all
            .iter()
            .filter(|m| (from..=to).contains(&m.time_ns))
            .cloned()
            .collect();
        assert_eq!(got.len(), want.len(), "window {from}..={to}");
        assert!(got == want, "window {from}..={to}: other messages");
        assert!(
            w.chunks_read() < chunks,
            "window {from}..={to} read {} of {chunks} chunks",
            w.chunks_read()
        );
    }
    // The first message comes from the first chunk alone.
    assert_eq!(file.first_message().expect("first").topic, Topic::Start);
}
