//! The `wsan` binary end to end: shipped configs, plan output, and one clear line with
//! exit code 2 for every kind of bad input.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use common::{files, root, stderr, stdout, traced_paper, write_trace, wsan};

fn configs() -> Vec<PathBuf> {
    files("configs", "toml")
}

#[test]
fn run_plays_every_shipped_config() {
    for p in configs() {
        let o = wsan(&["run", p.to_str().expect("utf-8 path"), "--json"]);
        assert_eq!(o.status.code(), Some(0), "{}: {}", p.display(), stderr(&o));
        let v: serde_json::Value = serde_json::from_str(&stdout(&o)).expect("one JSON object");
        for key in [
            "seed",
            "grid",
            "fire",
            "first_detection",
            "alarm_at_actor_ns",
            "messages",
            "actors",
            "end_ns",
        ] {
            assert!(v.get(key).is_some(), "{}: missing {key}", p.display());
        }
        let text = wsan(&["run", p.to_str().expect("utf-8 path")]);
        assert_eq!(text.status.code(), Some(0));
        assert!(stdout(&text).contains("radio:"), "{}", stdout(&text));
        assert!(
            stderr(&text).is_empty(),
            "quiet by default: {}",
            stderr(&text)
        );
    }
}

#[test]
fn run_seed_overrides_the_scenario() {
    let p = root().join("configs/dense-forest.toml");
    let p = p.to_str().expect("utf-8");
    let a: serde_json::Value =
        serde_json::from_str(&stdout(&wsan(&["run", p, "--json", "--seed", "5"]))).expect("json");
    let b: serde_json::Value =
        serde_json::from_str(&stdout(&wsan(&["run", p, "--json", "--seed", "5"]))).expect("json");
    let c: serde_json::Value =
        serde_json::from_str(&stdout(&wsan(&["run", p, "--json", "--seed", "6"]))).expect("json");
    assert_eq!(a["seed"], 5);
    assert_eq!(a, b);
    assert_ne!(a, c);
}

#[test]
fn plan_json_has_the_spec_shape() {
    let p = root().join("configs/paper-20x20.toml");
    let o = wsan(&[
        "plan",
        "--map",
        p.to_str().expect("utf-8"),
        "--from",
        "10,10",
        "--to",
        "3,17",
        "--planner",
        "paper",
        "--json",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).expect("json");
    assert_eq!(v["planner"], "paper");
    assert_eq!(v["from"], serde_json::json!([10, 10]));
    assert_eq!(v["to"], serde_json::json!([3, 17]));
    assert_eq!(v["reached"], true);
    assert_eq!(v["failure"], serde_json::Value::Null);
    let path = v["path"].as_array().expect("path");
    assert_eq!(path.first(), Some(&serde_json::json!([10, 10])));
    assert_eq!(path.last(), Some(&serde_json::json!([3, 17])));
    assert_eq!(v["moves"].as_u64(), Some(path.len() as u64 - 1));
    // The open-grid example of the README.
    let open = root().join("configs/savannah.toml");
    let o = wsan(&[
        "plan",
        "--map",
        open.to_str().expect("utf-8"),
        "--from",
        "10,10",
        "--to",
        "8,12",
        "--json",
    ]);
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).expect("json");
    assert_eq!(v["path"], serde_json::json!([[10, 10], [9, 11], [8, 12]]));
    assert_eq!(v["length"], 2.828427);
}

#[test]
fn plan_takes_the_replanning_planners_and_draws_theta_segments_cell_by_cell() {
    let p = root().join("configs/paper-20x20.toml");
    let plan = |planner: &str, json: bool| {
        let mut args = vec![
            "plan",
            "--map",
            p.to_str().expect("utf-8"),
            "--from",
            "10,10",
            "--to",
            "3,17",
            "--planner",
            planner,
        ];
        if json {
            args.push("--json");
        }
        let o = wsan(&args);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        stdout(&o)
    };
    let astar: serde_json::Value = serde_json::from_str(&plan("astar", true)).expect("json");
    let dstar: serde_json::Value = serde_json::from_str(&plan("dstar-lite", true)).expect("json");
    assert_eq!(dstar["planner"], "dstar-lite");
    assert_eq!(dstar["length"], astar["length"], "D* Lite's cost is A*'s");
    let theta: serde_json::Value = serde_json::from_str(&plan("theta", true)).expect("json");
    assert!(theta["length"].as_f64() < astar["length"].as_f64());
    // Drawn: every cell a segment enters is on the path, not only its corners.
    let text = plan("theta", false);
    let stars = text.matches('*').count() - 1; // the legend's
    assert!(
        stars + 1 > theta["path"].as_array().expect("path").len(),
        "{text}"
    );
}

#[test]
fn plan_works_on_every_config_and_every_moving_ai_map() {
    for p in configs() {
        for planner in ["paper", "astar"] {
            let o = wsan(&[
                "plan",
                "--map",
                p.to_str().expect("utf-8"),
                "--from",
                "2,2",
                "--to",
                "5,5",
                "--planner",
                planner,
                "--json",
            ]);
            // [2,2] or [5,5] may be an obstacle on a map; that is exit 2, anything else exit 0.
            assert!(
                matches!(o.status.code(), Some(0) | Some(2)),
                "{}: {}",
                p.display(),
                stderr(&o)
            );
        }
        let o = wsan(&[
            "plan",
            "--map",
            p.to_str().expect("utf-8"),
            "--from",
            "10,10",
            "--to",
            "12,12",
        ]);
        assert!(
            o.status.code() == Some(0) || stderr(&o).contains("obstacle"),
            "{}: {}",
            p.display(),
            stderr(&o)
        );
    }
    let maps = root().join("configs/maps");
    for (map, from, to) in [
        ("arena.map", "4,2", "46,47"),
        ("lak507d.map", "43,11", "43,11"),
        ("rmtst01.map", "24,2", "23,4"),
        ("maze512-32-9.map", "287,223", "10,393"),
    ] {
        let m = maps.join(map);
        let o = wsan(&[
            "plan",
            "--map",
            m.to_str().expect("utf-8"),
            "--from",
            from,
            "--to",
            to,
            "--planner",
            "astar",
            "--json",
        ]);
        assert_eq!(o.status.code(), Some(0), "{map}: {}", stderr(&o));
        let v: serde_json::Value = serde_json::from_str(&stdout(&o)).expect("json");
        assert_eq!(v["reached"], true, "{map}");
        let o = wsan(&[
            "plan",
            "--map",
            m.to_str().expect("utf-8"),
            "--from",
            from,
            "--to",
            to,
        ]);
        assert!(
            stdout(&o).contains("planner paper"),
            "{map}: ascii picture and figures"
        );
    }
}

#[test]
fn a_failed_plan_is_a_result() {
    let dir = tempfile::tempdir().expect("tmp");
    let p = dir.path().join("pocket.toml");
    std::fs::write(&p, "[grid]\nrows = 9\ncols = 9\nobstacles = [[3, 4], [3, 5], [3, 6], [4, 4], [4, 6], [5, 4], [5, 6]]\n").expect("write");
    let o = wsan(&[
        "plan",
        "--map",
        p.to_str().expect("utf-8"),
        "--from",
        "7,5",
        "--to",
        "1,5",
        "--json",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).expect("json");
    assert_eq!(v["reached"], false);
    assert_eq!(v["failure"], "livelock");
    assert!(v["cycle"].as_array().is_some_and(|c| c.len() >= 2));
    let o = wsan(&[
        "plan",
        "--map",
        p.to_str().expect("utf-8"),
        "--from",
        "7,5",
        "--to",
        "1,5",
    ]);
    assert!(
        stdout(&o).contains("not reached: livelock"),
        "{}",
        stdout(&o)
    );
}

/// `(file contents, expected message pieces)`: each must exit 2 with one line holding them all.
fn bad_scenarios() -> Vec<(&'static str, String, Vec<&'static str>)> {
    let base = "[grid]\nrows = 20\ncols = 20\n";
    vec![
        ("unknown key", "[grid]\nrows = 20\nobstacle = [[1, 1]]\n".into(), vec!["unknown key 'grid.obstacle'", ":3:1", "did you mean 'obstacles'?", "expected one of"]),
        ("unknown table", "[radoi]\nloss = 0.1\n".into(), vec!["unknown key 'radoi'", ":1:", "did you mean 'radio'?"]),
        ("wrong type", "[grid]\nrows = \"20\"\n".into(), vec!["invalid value for 'grid.rows': the string \"20\"", ":2:8", "expected a whole number"]),
        ("zero rows", "[grid]\nrows = 0\n".into(), vec!["invalid value 0 for 'grid.rows'", ":2:8", "at least 1"]),
        ("negative cols", "[grid]\ncols = -3\n".into(), vec!["invalid value -3 for 'grid.cols'", ":2:8"]),
        ("nan size", "[grid]\ncell_size_m = nan\n".into(), vec!["invalid value NaN for 'grid.cell_size_m'", ":2:15", "greater than 0"]),
        ("negative size", "[grid]\ncell_size_m = -1.0\n".into(), vec!["'grid.cell_size_m'", "greater than 0"]),
        ("zero hop latency", format!("{base}[radio]\nhop_latency_ms = 0\n"), vec!["'radio.hop_latency_ms'", ":5:18", "greater than 0"]),
        ("negative duration", format!("{base}[sensors]\nsample_period_s = -1\n"), vec!["'sensors.sample_period_s'", "from 0"]),
        ("nan duration", format!("{base}[[actors]]\nextinguish_s_per_cell = nan\n"), vec!["'actors.0.extinguish_s_per_cell'", ":5:25"]),
        ("loss above 1", format!("{base}[radio]\nloss = 1.5\n"), vec!["invalid value 1.5 for 'radio.loss'", "probability from 0 to 1"]),
        ("negative link loss", format!("{base}[corners]\nlink_loss = -0.1\n"), vec!["'corners.link_loss'", "probability"]),
        ("obstacle outside", "[grid]\nrows = 20\ncols = 20\nobstacles = [[4, 5], [21, 3]]\n".into(), vec!["cell [21, 3] of 'grid.obstacles.1' is outside the grid", ":4:22", "row in 1..=20"]),
        ("duplicate obstacle", "[grid]\nrows = 5\ncols = 5\nobstacles = [[2, 2], [3, 3], [2, 2]]\n".into(), vec!["duplicate obstacle [2, 2]", ":4:30"]),
        ("fire on obstacle", "[grid]\nrows = 5\ncols = 5\nobstacles = [[2, 2]]\n[fire]\nignitions = [{ cell = [2, 2] }]\n".into(), vec!["fire ignition [2, 2] is on an obstacle", ":6:"]),
        ("fire outside", format!("{base}[fire]\nignitions = [{{ cell = [0, 3] }}]\n"), vec!["cell [0, 3] of 'fire.ignitions.0.cell' is outside the grid"]),
        ("actor on obstacle", "[grid]\nrows = 5\ncols = 5\nobstacles = [[1, 1]]\n[[actors]]\nstart = [1, 1]\n".into(), vec!["actor 0 starts on an obstacle at [1, 1]", ":6:9"]),
        ("centre on obstacle", "[grid]\nrows = 5\ncols = 5\nobstacles = [[3, 3]]\n".into(), vec!["actor 0 would start at the centre [3, 3], which is an obstacle", "set 'start'"]),
        ("too large", "[grid]\nrows = 5000\ncols = 5000\n".into(), vec!["grid of 5000 x 5000 = 25000000 cells is too large to simulate", "at most 16777216 cells"]),
        ("unknown planner", format!("{base}[[actors]]\nplanner = \"astra\"\n"), vec!["unknown value \"astra\"", ":5:11", "one of: paper, astar", "did you mean \"astar\"?"]),
        ("model mismatch", format!("{base}[fire]\nspread_s = 5.0\n"), vec!["key 'fire.spread_s' does not apply to model = \"none\"", ":5:1"]),
        ("radial without speed", format!("{base}[fire]\nmodel = \"radial\"\n"), vec!["missing key 'fire.speed_mps'"]),
        ("wind too strong", format!("{base}[fire]\nmodel = \"automaton\"\nwind = {{ to_deg = 10.0, strength = 2.0 }}\n"), vec!["'fire.wind.strength'", "probability"]),
        ("syntax error", "[grid\nrows = 3\n".into(), vec![":1:"]),
        ("negative seed", "seed = -4\n".into(), vec!["invalid value -4 for 'seed'", ":1:8"]),
        ("missing map", "[grid]\nmap = \"nowhere.map\"\n".into(), vec!["cannot read map 'nowhere.map': no such file", ":2:7"]),
        ("bad map header", "[grid]\nmap = \"bad-header.map\"\n".into(), vec!["malformed map bad-header.map:1:6: bad header", ":2:7"]),
        ("short map", "[grid]\nmap = \"short.map\"\n".into(), vec!["malformed map short.map:7", "fewer than its height 3"]),
        ("short row", "[grid]\nmap = \"short-row.map\"\n".into(), vec!["malformed map short-row.map:6:3", "short row: 2 characters, expected width 3"]),
        ("map size mismatch", "[grid]\nrows = 4\nmap = \"ok.map\"\n".into(), vec!["invalid value 4 for 'grid.rows'", "as in the map 'ok.map'"]),
    ]
}

#[test]
fn every_bad_scenario_is_exit_2_with_one_clear_line() {
    let dir = tempfile::tempdir().expect("tmp");
    for (name, map) in [
        ("bad-header.map", "type grid\nheight 1\nwidth 1\nmap\n.\n"),
        (
            "short.map",
            "type octile\nheight 3\nwidth 3\nmap\n...\n...\n",
        ),
        (
            "short-row.map",
            "type octile\nheight 2\nwidth 3\nmap\n...\n..\n",
        ),
        ("ok.map", "type octile\nheight 2\nwidth 3\nmap\n...\n...\n"),
    ] {
        std::fs::write(dir.path().join(name), map).expect("write");
    }
    let cases = bad_scenarios();
    assert!(cases.len() >= 20);
    for (name, text, want) in cases {
        let p = dir.path().join(format!("{}.toml", name.replace(' ', "-")));
        std::fs::write(&p, &text).expect("write");
        for args in [
            vec!["run", p.to_str().expect("utf-8")],
            vec![
                "plan",
                "--map",
                p.to_str().expect("utf-8"),
                "--from",
                "1,1",
                "--to",
                "2,2",
            ],
        ] {
            let o = wsan(&args);
            let err = stderr(&o);
            assert_eq!(o.status.code(), Some(2), "{name}: {err}");
            assert!(stdout(&o).is_empty(), "{name}: nothing on stdout");
            assert_eq!(err.lines().count(), 1, "{name}: one line, got {err:?}");
            assert!(err.starts_with("wsan: error: "), "{name}: {err}");
            assert!(!err.contains("panicked"), "{name}: {err}");
            for w in &want {
                assert!(err.contains(w), "{name}: expected {w:?} in {err:?}");
            }
            if want.iter().any(|w| w.starts_with(':')) {
                assert!(
                    err.contains(&format!("{}:", p.display())),
                    "{name}: names the file: {err}"
                );
            }
        }
    }
}

#[test]
fn an_external_dispatcher_run_is_refused_on_the_command_line() {
    let dir = tempfile::tempdir().expect("tmp");
    let p = dir.path().join("external.toml");
    std::fs::write(&p, "[dispatch]\npolicy = \"external\"\n[[actors]]\n").expect("write");
    let out = dir.path().join("out.mcap");
    let scn = p.to_str().expect("utf-8");
    for args in [
        vec!["run", scn],
        vec!["run", scn, "--trace", out.to_str().expect("utf-8")],
    ] {
        let o = wsan(&args);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert_eq!(err.lines().count(), 1, "{err:?}");
        assert!(
            err.contains("policy = \"external\" waits for a caller"),
            "{err}"
        );
        assert!(err.contains("wsan.Sim"), "{err}");
    }
    assert_eq!(
        std::fs::read_dir(dir.path()).expect("dir").count(),
        1,
        "no trace, no partial file"
    );
}

#[test]
fn bad_arguments_are_exit_2_with_one_line() {
    let paper = root().join("configs/paper-20x20.toml");
    let paper = paper.to_str().expect("utf-8");
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (
            vec!["run", "--sed", "3", paper],
            "unexpected argument '--sed'",
        ),
        (
            vec!["run", "/nonexistent/x.toml"],
            "cannot read scenario '/nonexistent/x.toml': no such file",
        ),
        (
            vec!["run", paper, "--seed", "-1"],
            "invalid value '-1' for '--seed <SEED>'",
        ),
        (vec!["frobnicate"], "unrecognized subcommand 'frobnicate'"),
        (
            vec!["plan", "--map", paper, "--from", "0,5", "--to", "3,3"],
            "invalid --from '0,5'",
        ),
        (
            vec!["plan", "--map", paper, "--from", "10;10", "--to", "3,3"],
            "expected ROW,COL",
        ),
        (
            vec!["plan", "--map", paper, "--from", "10,10", "--to", "21,3"],
            "goal [21, 3] is outside the 20 x 20 grid",
        ),
        (
            vec!["plan", "--map", paper, "--from", "7,13", "--to", "3,3"],
            "start [7, 13] is an obstacle",
        ),
        (
            vec![
                "plan",
                "--map",
                paper,
                "--from",
                "10,10",
                "--to",
                "3,3",
                "--planner",
                "bfs",
            ],
            "unknown planner 'bfs'",
        ),
        (
            vec![
                "plan",
                "--map",
                "/nonexistent.map",
                "--from",
                "1,1",
                "--to",
                "2,2",
            ],
            "cannot read map '/nonexistent.map'",
        ),
    ];
    for (args, want) in cases {
        let o = wsan(&args);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert_eq!(err.lines().count(), 1, "{args:?}: {err:?}");
        assert!(err.contains(want), "{args:?}: expected {want:?} in {err:?}");
    }
    assert_eq!(wsan(&["--help"]).status.code(), Some(0));
    assert_eq!(wsan(&["--version"]).status.code(), Some(0));
}

#[test]
fn verbose_flag_and_rust_log_turn_logs_on() {
    let paper = root().join("configs/paper-20x20.toml");
    let o = wsan(&["-v", "run", paper.to_str().expect("utf-8")]);
    assert!(stderr(&o).contains("run finished"), "{}", stderr(&o));
    let o = Command::new(env!("CARGO_BIN_EXE_wsan"))
        .args(["run", paper.to_str().expect("utf-8")])
        .env("RUST_LOG", "wsan_cli=info")
        .output()
        .expect("runs");
    assert!(stderr(&o).contains("run finished"));
}

#[test]
fn trace_replay_and_verify_end_to_end() {
    let dir = tempfile::tempdir().expect("tmp");
    for p in configs() {
        let out = dir.path().join("t.mcap");
        let run = wsan(&[
            "run",
            p.to_str().expect("utf-8"),
            "--json",
            "--trace",
            out.to_str().expect("utf-8"),
        ]);
        assert_eq!(
            run.status.code(),
            Some(0),
            "{}: {}",
            p.display(),
            stderr(&run)
        );
        assert!(common::partials(dir.path()).is_empty());
        let replay = wsan(&["replay", out.to_str().expect("utf-8"), "--json"]);
        assert_eq!(replay.status.code(), Some(0), "{}", stderr(&replay));
        assert_eq!(
            stdout(&replay),
            stdout(&run),
            "{}: replay --json prints what run --json printed",
            p.display()
        );
        let v = wsan(&["verify", out.to_str().expect("utf-8")]);
        assert_eq!(v.status.code(), Some(0), "{}", stderr(&v));
        let text = wsan(&[
            "replay",
            out.to_str().expect("utf-8"),
            "--topic",
            "actors,ignition",
            "--from",
            "0",
            "--to",
            "100000",
        ]);
        assert_eq!(text.status.code(), Some(0));
        assert!(stdout(&text).contains("timeline of"), "{}", stdout(&text));
        assert!(!stdout(&text).contains("/radio/"), "filtered by topic");
    }
}

#[test]
fn golden_traces_verify() {
    let traces: Vec<String> = files("traces", "mcap")
        .iter()
        .map(|p| p.display().to_string())
        .collect();
    assert!(traces.len() >= 4);
    let mut args = vec!["verify"];
    args.extend(traces.iter().map(String::as_str));
    let o = wsan(&args);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(stdout(&o).lines().count(), traces.len());
}

/// Records the paper scenario to `dir/name` through the binary.
#[test]
fn verify_exits_1_naming_the_first_difference() {
    let dir = tempfile::tempdir().expect("tmp");
    let out = traced_paper(dir.path(), "t.mcap");
    let trace = wsan_trace::read(&std::fs::read(&out).expect("read")).expect("valid");
    let meta = wsan_trace::RunMeta {
        scenario: trace
            .meta
            .scenario
            .replace("link_latency_ms = 10.0", "link_latency_ms = 11.0"),
        ..trace.meta.clone()
    };
    let tampered = dir.path().join("tampered.mcap");
    write_trace(&tampered, &meta, &trace.messages);
    let o = wsan(&[
        "verify",
        out.to_str().expect("utf-8"),
        tampered.to_str().expect("utf-8"),
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let err = stderr(&o);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains("tampered.mcap: message"), "{err}");
    assert!(
        err.contains("on /radio/delivery at 0.030000000 s differs: recorded 30000000 ns"),
        "{err}"
    );
}

#[test]
fn bad_trace_files_are_exit_2() {
    let dir = tempfile::tempdir().expect("tmp");
    let good = traced_paper(dir.path(), "good.mcap");
    let bytes = std::fs::read(&good).expect("read");
    let cases: Vec<(&str, Vec<u8>, &str)> = vec![
        (
            "not-mcap.mcap",
            b"PK\x03\x04 a zip file".to_vec(),
            "not an MCAP file",
        ),
        ("empty.mcap", Vec::new(), "not an MCAP file"),
        (
            "truncated.mcap",
            bytes[..bytes.len() / 2].to_vec(),
            "truncated",
        ),
        (
            "flipped.mcap",
            {
                let mut b = bytes.clone();
                let i = b.len() / 3;
                b[i] ^= 0x40;
                b
            },
            "corrupt at byte",
        ),
        (
            "no-footer.mcap",
            bytes[..bytes.len() - 20].to_vec(),
            "trace",
        ),
    ];
    for (name, content, want) in cases {
        let p = dir.path().join(name);
        std::fs::write(&p, content).expect("write");
        for cmd in ["replay", "verify"] {
            let o = wsan(&[cmd, p.to_str().expect("utf-8")]);
            let err = stderr(&o);
            assert_eq!(o.status.code(), Some(2), "{cmd} {name}: {err}");
            assert_eq!(err.lines().count(), 1, "{cmd} {name}: {err}");
            assert!(
                err.contains(want) && err.contains(name),
                "{cmd} {name}: {err}"
            );
        }
    }
    let o = wsan(&[
        "replay",
        good.to_str().expect("utf-8"),
        "--topic",
        "nonsense",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("unknown topic 'nonsense'"));
    let o = wsan(&["replay", "/nonexistent.mcap"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("cannot read trace '/nonexistent.mcap': no such file"));
}

#[test]
fn a_killed_run_leaves_no_complete_looking_trace() {
    let dir = tempfile::tempdir().expect("tmp");
    let scn = dir.path().join("big.toml");
    std::fs::write(
        &scn,
        "[grid]\nrows = 600\ncols = 600\n[fire]\nignitions = [{ cell = [151, 151] }]\n[sensors]\nsample_period_s = 0\nalarm = \"every-cell\"\n[radio]\nhop_latency_ms = 1.0\n",
    )
    .expect("write");
    let out = dir.path().join("big.mcap");
    let mut child = Command::new(env!("CARGO_BIN_EXE_wsan"))
        .args([
            "run",
            scn.to_str().expect("utf-8"),
            "--trace",
            out.to_str().expect("utf-8"),
        ])
        .spawn()
        .expect("starts");
    std::thread::sleep(std::time::Duration::from_millis(400));
    child.kill().expect("kill -9");
    let _ = child.wait();
    assert!(
        !out.exists(),
        "a killed run must not leave {}",
        out.display()
    );
    // What the killed run left: its own temporary file, `big.mcap.XXXXXX.partial`.
    for partial in common::partials(dir.path()) {
        assert!(
            partial
                .file_name()
                .is_some_and(|n| n.to_string_lossy().starts_with("big.mcap.")),
            "{}",
            partial.display()
        );
        let o = wsan(&["replay", partial.to_str().expect("utf-8")]);
        assert_eq!(
            o.status.code(),
            Some(2),
            "a partial trace is refused: {}",
            stderr(&o)
        );
    }
}

/// A small sweep over the paper scenario, written next to nothing but naming it absolutely.
fn small_sweep(dir: &Path, seeds: u32, extra: &str) -> PathBuf {
    let p = dir.join("sweep.toml");
    let scenario = root()
        .join("configs/paper-20x20.toml")
        .canonicalize()
        .expect("config");
    std::fs::write(
        &p,
        format!(
            "scenario = \"{}\"\nseeds = {seeds}\n[axes]\n\"actors.0.planner\" = [\"paper\", \"astar\"]\n\"grid.obstacles\" = [[]]\n\"obstacles.density\" = [0.1, 0.3]\n\"fire.random_ignition\" = [true]\n{extra}",
            scenario.display()
        ),
    )
    .expect("write");
    p
}

fn batch(args: &[&str]) -> Output {
    let o = wsan(args);
    assert_eq!(o.status.code(), Some(0), "{args:?}: {}", stderr(&o));
    o
}

#[test]
fn batch_results_do_not_depend_on_jobs_or_shards() {
    let dir = tempfile::tempdir().expect("tmp");
    let sweep = small_sweep(dir.path(), 15, "");
    let s = sweep.to_str().expect("utf-8");
    let out = |n: &str| dir.path().join(n).display().to_string();
    batch(&["batch", s, "--out", &out("j1"), "--jobs", "1"]);
    batch(&["batch", s, "--out", &out("j2"), "--jobs", "2"]);
    batch(&["batch", s, "--out", &out("a"), "--shard", "1/3"]);
    batch(&[
        "batch",
        s,
        "--out",
        &out("b"),
        "--shard",
        "2/3",
        "--jobs",
        "1",
    ]);
    batch(&["batch", s, "--out", &out("c"), "--shard", "3/3"]);
    batch(&["merge", "--out", &out("m"), &out("a"), &out("b"), &out("c")]);
    let read = |d: &str, f: &str| std::fs::read(dir.path().join(d).join(f)).expect("output");
    for f in ["runs.csv", "summary.json"] {
        assert_eq!(read("j1", f), read("j2", f), "{f}: --jobs 1 and 2");
        assert_eq!(read("j1", f), read("m", f), "{f}: sharded then merged");
    }
    let csv = String::from_utf8(read("j1", "runs.csv")).expect("utf-8");
    assert_eq!(csv.lines().count(), 1 + 2 * 2 * 15);
    assert!(csv.lines().next().is_some_and(|h| h.starts_with("run,actors.0.planner,fire.random_ignition,grid.obstacles,obstacles.density,seed,detection_latency_s")));
    let summary: serde_json::Value =
        serde_json::from_slice(&read("j1", "summary.json")).expect("json");
    assert_eq!(
        summary["points"].as_array().map(Vec::len),
        Some(4),
        "one entry per axis point"
    );
    assert_eq!(summary["points"][0]["runs"], 15);
    assert_eq!(summary["runs"], 60);
    // A merge that misses a shard is refused.
    let o = wsan(&["merge", "--out", &out("m2"), &out("a"), &out("b")]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("is in none of the shard folders"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn a_killed_batch_resumes_and_loses_nothing() {
    let dir = tempfile::tempdir().expect("tmp");
    let sweep = small_sweep(dir.path(), 400, "");
    let s = sweep.to_str().expect("utf-8");
    let out = dir.path().join("out");
    let mut child = Command::new(env!("CARGO_BIN_EXE_wsan"))
        .args([
            "batch",
            s,
            "--out",
            out.to_str().expect("utf-8"),
            "--jobs",
            "2",
        ])
        .stderr(std::process::Stdio::null())
        .stdout(std::process::Stdio::null())
        .spawn()
        .expect("starts");
    std::thread::sleep(std::time::Duration::from_millis(700));
    child.kill().expect("kill -9");
    let _ = child.wait();
    // Finished runs are the journal's whole lines after its header.
    let finished = std::fs::read(out.join("runs.jsonl")).map_or(0, |b| {
        b.iter().filter(|c| **c == b'\n').count().saturating_sub(1)
    });
    let o = batch(&[
        "batch",
        s,
        "--out",
        out.to_str().expect("utf-8"),
        "--jobs",
        "2",
    ]);
    assert!(
        stdout(&o).contains(&format!("{finished} already done")),
        "{}",
        stdout(&o)
    );
    let fresh = dir.path().join("fresh");
    batch(&["batch", s, "--out", fresh.to_str().expect("utf-8")]);
    for f in ["runs.csv", "summary.json"] {
        assert_eq!(
            std::fs::read(out.join(f)).expect("out"),
            std::fs::read(fresh.join(f)).expect("fresh"),
            "{f}"
        );
    }
}

#[test]
fn a_journal_cut_mid_line_is_redone_and_a_garbled_one_refused() {
    let dir = tempfile::tempdir().expect("tmp");
    let sweep = small_sweep(dir.path(), 5, "");
    let s = sweep.to_str().expect("utf-8");
    let out = dir.path().join("out");
    let o = out.to_str().expect("utf-8");
    batch(&["batch", s, "--out", o]);
    let journal = out.join("runs.jsonl");
    let whole = std::fs::read(&journal).expect("journal");
    let lines = whole.iter().filter(|c| **c == b'\n').count();
    let csv = std::fs::read(out.join("runs.csv")).expect("csv");
    // As if killed while writing its third run: the header, two whole runs and half of the
    // third.
    let cut: usize = whole
        .split_inclusive(|c| *c == b'\n')
        .take(3)
        .map(<[u8]>::len)
        .sum::<usize>()
        + 20;
    std::fs::write(&journal, &whole[..cut]).expect("cut");
    let r = batch(&["batch", s, "--out", o]);
    assert!(
        stdout(&r).contains(&format!("{} runs in", lines - 3))
            && stdout(&r).contains("2 already done"),
        "{}",
        stdout(&r)
    );
    assert_eq!(std::fs::read(out.join("runs.csv")).expect("csv"), csv);
    let again = std::fs::read(&journal).expect("journal");
    assert_eq!(again.iter().filter(|c| **c == b'\n').count(), lines);
    assert!(again.ends_with(b"\n"));
    // A line that is not a run of this sweep is refused, naming the file and line.
    let mut bad = again.clone();
    let second = bad.iter().position(|c| *c == b'\n').expect("a line") + 1;
    bad.splice(second..second, b"{\"index\":9999}\n".iter().copied());
    std::fs::write(&journal, &bad).expect("garble");
    let e = wsan(&["batch", s, "--out", o]);
    assert_eq!(e.status.code(), Some(2), "{}", stderr(&e));
    assert_eq!(stderr(&e).lines().count(), 1, "{}", stderr(&e));
    assert!(
        stderr(&e).contains("runs.jsonl: line 2: not a journal line"),
        "{}",
        stderr(&e)
    );
}

#[test]
fn bad_sweeps_are_exit_2_before_any_run() {
    let dir = tempfile::tempdir().expect("tmp");
    let cases: Vec<(&str, &str)> = vec![
        ("\"radio.los\" = [0.1]\n", "unknown key 'radio.los'"),
        (
            "\"radio.loss\" = [1.5]\n",
            "invalid value 1.5 for 'radio.loss'",
        ),
        (
            "\"radio.loss\" = { from = 0.3, to = 0.1, step = 0.1 }\n",
            "invalid range for axis 'radio.loss'",
        ),
        (
            "\"actors.3.speed_mps\" = [1.0]\n",
            "index 3 is past the 1 entries",
        ),
        (
            "\"obstacles.count\" = [1000]\n",
            "invalid axis 'obstacles.count': 1000 obstacles do not fit",
        ),
        ("\"radio.loss\" = []\n", "invalid axis 'radio.loss'"),
    ];
    for (i, (extra, want)) in cases.into_iter().enumerate() {
        let d = dir.path().join(format!("c{i}"));
        std::fs::create_dir_all(&d).expect("dir");
        let sweep = small_sweep(&d, 2, extra);
        let text = std::fs::read_to_string(&sweep).expect("read");
        // Drop the density axis where the case brings its own obstacle count.
        if extra.contains("obstacles.count") {
            std::fs::write(
                &sweep,
                text.replace("\"obstacles.density\" = [0.1, 0.3]\n", ""),
            )
            .expect("write");
        }
        let out = d.join("out");
        let o = wsan(&[
            "batch",
            sweep.to_str().expect("utf-8"),
            "--out",
            out.to_str().expect("utf-8"),
        ]);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{extra}: {err}");
        assert_eq!(err.lines().count(), 1, "{extra}: {err}");
        assert!(err.contains(want), "{extra}: expected {want:?} in {err}");
        assert!(
            !out.join("runs.jsonl").exists(),
            "{extra}: no run may start"
        );
    }
    let sweep = small_sweep(dir.path(), 2, "");
    for (args, want) in [
        (vec!["--shard", "0/2"], "invalid --shard '0/2'"),
        (vec!["--shard", "3/2"], "invalid --shard '3/2'"),
        (vec!["--jobs", "0"], "invalid --jobs 0"),
    ] {
        let mut a = vec![
            "batch",
            sweep.to_str().expect("utf-8"),
            "--out",
            "/tmp/never",
        ];
        a.extend(args);
        let o = wsan(&a);
        assert_eq!(o.status.code(), Some(2));
        assert!(stderr(&o).contains(want), "{}", stderr(&o));
    }
}

#[test]
fn batch_traces_verify_on_their_own_including_generated_obstacles_on_a_map() {
    let dir = tempfile::tempdir().expect("tmp");
    let arena = root()
        .join("configs/arena.toml")
        .canonicalize()
        .expect("config");
    let sweep = dir.path().join("s.toml");
    std::fs::write(
        &sweep,
        format!("scenario = \"{}\"\nseeds = 2\nkeep = [\"obstacles\"]\n[axes]\n\"obstacles.count\" = [25]\n\"fire.random_ignition\" = [true]\n", arena.display()),
    )
    .expect("write");
    let out = dir.path().join("out");
    batch(&[
        "batch",
        sweep.to_str().expect("utf-8"),
        "--out",
        out.to_str().expect("utf-8"),
        "--traces",
    ]);
    let traces: Vec<String> = (0..2)
        .map(|i| {
            out.join(format!("traces/{i:08}.mcap"))
                .display()
                .to_string()
        })
        .collect();
    let mut args = vec!["verify"];
    args.extend(traces.iter().map(String::as_str));
    let o = wsan(&args);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let paper = small_sweep(dir.path(), 2, "");
    let out2 = dir.path().join("out2");
    batch(&[
        "batch",
        paper.to_str().expect("utf-8"),
        "--out",
        out2.to_str().expect("utf-8"),
        "--traces",
    ]);
    let o = wsan(&[
        "verify",
        out2.join("traces/00000007.mcap").to_str().expect("utf-8"),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
}

#[test]
fn every_shipped_sweep_runs() {
    let dir = tempfile::tempdir().expect("tmp");
    let sweeps = files("configs/sweeps", "toml");
    assert!(sweeps.len() >= 3);
    for s in sweeps {
        // A slice of each (shard 1 of 40) end to end: every run is validated first anyway.
        let out = dir.path().join(s.file_stem().expect("name"));
        let o = batch(&[
            "batch",
            s.to_str().expect("utf-8"),
            "--out",
            out.to_str().expect("utf-8"),
            "--shard",
            "1/40",
        ]);
        assert!(stdout(&o).contains("runs in"), "{}", stdout(&o));
        let csv = std::fs::read_to_string(out.join("runs.csv")).expect("runs.csv");
        assert!(csv.lines().count() > 1, "{}: rows", s.display());
    }
}

/// The schemas shipped in `docs/schema/` are what `wsan schema` prints, and every shipped
/// config names its schema on its first line (`#:schema`), so TOML editors (taplo, Even
/// Better TOML) complete and check it.
#[test]
fn shipped_configs_name_the_schemas_wsan_prints() {
    for kind in ["scenario", "sweep"] {
        let o = wsan(&["schema", kind]);
        assert_eq!(o.status.code(), Some(0));
        let path = root().join(format!("docs/schema/{kind}.schema.json"));
        let shipped = std::fs::read_to_string(&path).expect("docs/schema/");
        assert!(
            shipped == stdout(&o),
            "{} is stale: regenerate it with `wsan schema {kind} > docs/schema/{kind}.schema.json`",
            path.display()
        );
    }
    let mut all = configs();
    all.extend(files("configs/bench", "toml"));
    all.extend(files("configs/fire", "toml"));
    let sweeps = files("configs/sweeps", "toml");
    all.extend(sweeps.iter().cloned());
    for config in all {
        let kind = if sweeps.contains(&config) {
            "sweep"
        } else {
            "scenario"
        };
        let text = std::fs::read_to_string(&config).expect("config");
        let first = text.lines().next().unwrap_or_default();
        let target = first.strip_prefix("#:schema ").unwrap_or_else(|| {
            panic!(
                "{}: the first line is not '#:schema PATH'",
                config.display()
            )
        });
        let named = config.parent().expect("folder").join(target);
        assert_eq!(
            std::fs::canonicalize(&named).ok(),
            std::fs::canonicalize(root().join(format!("docs/schema/{kind}.schema.json"))).ok(),
            "{}: '#:schema {target}' is not the {kind} schema",
            config.display()
        );
    }
}

/// Completions for each shell and the manual page name every command; the bash completion
/// loads in bash and completes the command names.
#[test]
fn completions_and_the_manual_page_cover_every_command() {
    let commands = [
        "run",
        "plan",
        "replay",
        "verify",
        "batch",
        "merge",
        "render",
        "plot",
        "schema",
        "fire-behaviour",
        "coverage",
        "completions",
        "man",
    ];
    for shell in ["bash", "zsh", "fish"] {
        let o = wsan(&["completions", shell]);
        assert_eq!(o.status.code(), Some(0), "{shell}: {}", stderr(&o));
        let text = stdout(&o);
        for c in commands {
            assert!(text.contains(c), "{shell} completions lack '{c}'");
        }
    }
    let o = wsan(&["man"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let page = stdout(&o);
    assert!(
        page.starts_with(".ie") || page.starts_with(".TH"),
        "roff: {}",
        &page[..40]
    );
    for c in commands {
        let heading = format!(".SH \"WSAN {}\"", c.to_uppercase());
        assert!(page.contains(&heading), "the manual page lacks {heading}");
    }
    let dir = tempfile::tempdir().expect("tmp");
    let script = dir.path().join("wsan.bash");
    std::fs::write(&script, wsan(&["completions", "bash"]).stdout).expect("write");
    let o = Command::new("bash")
        .arg("-c")
        .arg(format!(
            "source '{}'; COMP_WORDS=(wsan re); COMP_CWORD=1; _wsan wsan re wsan; printf '%s\\n' \"${{COMPREPLY[@]}}\"",
            script.display()
        ))
        .output()
        .expect("bash runs");
    let words = stdout(&o);
    assert!(
        words.lines().any(|w| w == "replay") && words.lines().any(|w| w == "render"),
        "bash completes 're' to {words:?} ({})",
        stderr(&o)
    );
}

/// A time window of `replay` prints exactly the lines of the whole timeline inside it (it
/// reads only the chunks that overlap the window), then the summary.
#[test]
fn a_replay_window_is_the_timeline_cut_to_it() {
    let trace = root().join("traces/savannah__seed7.mcap");
    let whole = stdout(&wsan(&["replay", trace.to_str().expect("utf-8")]));
    let time = |l: &str| -> Option<f64> {
        l.trim_start()
            .split(" s ")
            .next()
            .and_then(|t| t.trim().parse().ok())
    };
    for (from, to) in [("0", "5"), ("100.5", "300"), ("1199", "1200"), ("60", "60")] {
        let o = wsan(&[
            "replay",
            trace.to_str().expect("utf-8"),
            "--from",
            from,
            "--to",
            to,
        ]);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        let (lo, hi): (f64, f64) = (from.parse().expect("f"), to.parse().expect("t"));
        let want: Vec<&str> = whole
            .lines()
            .filter(|l| l.starts_with("  ") && time(l).is_some_and(|t| t >= lo && t <= hi))
            .collect();
        let text = stdout(&o);
        let got: Vec<&str> = text
            .lines()
            .filter(|l| l.starts_with("  ") && time(l).is_some())
            .collect();
        assert_eq!(got, want, "window {from}..{to}");
        assert!(
            text.contains("timeline of ")
                && text.ends_with(whole.split("\n\n").last().expect("summary"))
        );
    }
}

/// The readable summary of a run on batteries says what the JSON says: the energy spent and
/// left, who died of what, the milestones, the reports, and what stopped the run.
#[test]
fn the_readable_summary_words_the_fleet() {
    let fleet = root().join("configs/fleet.toml");
    let o = wsan(&["run", fleet.to_str().expect("utf-8")]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let text = stdout(&o);
    let json: serde_json::Value = serde_json::from_str(&stdout(&wsan(&[
        "run",
        fleet.to_str().expect("utf-8"),
        "--json",
    ])))
    .expect("json");
    let d = &json["fleet"]["dispatch"];
    let a1 = &json["actors"][1];
    for want in [
        format!(
            "fleet:     hungarian dispatch: {} assignments ({} taken from another actor); every fire out at ",
            d["assignments"], d["reassignments"]
        ),
        format!(
            "           {} fires given, {} cells put out, {} refills, ",
            a1["tasks"], a1["cells_put_out"], a1["refills"]
        ),
        "; broke down at 600.000 s".to_string(),
    ] {
        assert!(text.contains(&want), "{want:?} missing from:\n{text}");
    }
    // One actor without water or a breakdown reads as it always did.
    let paper = root().join("configs/paper-20x20.toml");
    let text = stdout(&wsan(&["run", paper.to_str().expect("utf-8")]));
    assert!(
        !text.contains("fleet:") && !text.contains("fires given"),
        "{text}"
    );
}

#[test]
fn the_readable_summary_words_the_energy_account() {
    let hole = root().join("configs/energy-hole.toml");
    let o = wsan(&["run", hole.to_str().expect("utf-8")]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let text = stdout(&o);
    for want in [
        "0 sensors died in the fire",
        "energy:    first-order: ",
        "16 sensors died of their battery",
        "first death at 7080.020 s ([1, 1], [1, 20], [20, 1], [20, 20]), half dead never, partitioned at 9720.020 s",
        "reports: 64476 sent, 64084 delivered, 304 lost, 0 unreachable, 88 in flight",
        "end:       9720.020 s (stopped by run.stop_when = \"partitioned\")",
    ] {
        assert!(text.contains(want), "{want:?} missing from:\n{text}");
    }
    // Without an energy model the summary reads as it always did.
    let paper = root().join("configs/paper-20x20.toml");
    let text = stdout(&wsan(&["run", paper.to_str().expect("utf-8")]));
    assert!(
        text.contains("0 sensors died\n") && !text.contains("energy:"),
        "{text}"
    );
}

/// The README's counts (not its times) are what the shipped commands produce: the paper
/// trace's messages, deliveries and size, the paper GIF's frames and size, the traced
/// flood's messages, chunks and size.
#[test]
fn the_readmes_counts_are_what_the_commands_produce() {
    let readme = std::fs::read_to_string(root().join("README.md")).expect("README");
    let dir = tempfile::tempdir().expect("tmp");
    // "the paper scenario's full trace (3447 messages, 2972 deliveries) is 183 KiB"
    let paper = traced_paper(dir.path(), "paper.mcap");
    let file = wsan_trace::TraceFile::open(&paper).expect("opens");
    let messages = file.message_count().expect("statistics");
    let summary: serde_json::Value = serde_json::from_str(&stdout(&wsan(&[
        "replay",
        paper.to_str().expect("utf-8"),
        "--json",
    ])))
    .expect("json");
    let kib = (std::fs::metadata(&paper).expect("size").len() as f64 / 1024.0).round();
    let said = format!(
        "the paper scenario's full trace ({messages} messages, {} deliveries) is {kib} KiB",
        summary["messages"]["delivered"]
    );
    assert!(readme.contains(&said), "the README should say: {said}");
    // "The paper's run: 121 frames, 325 KB"
    let gif = dir.path().join("paper.gif");
    let o = wsan(&[
        "render",
        paper.to_str().expect("utf-8"),
        "--out",
        gif.to_str().expect("utf-8"),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let bytes = std::fs::read(&gif).expect("gif");
    let mut decoder = gif::DecodeOptions::new()
        .read_info(std::io::Cursor::new(&bytes))
        .expect("a GIF");
    let mut frames = 0;
    while decoder.read_next_frame().expect("frame").is_some() {
        frames += 1;
    }
    let said = format!(
        "The paper's run: {frames} frames, {} KB",
        (bytes.len() as f64 / 1000.0).round()
    );
    assert!(readme.contains(&said), "the README should say: {said}");
    // "(`detail = "full"`: 178.8 MB,\n8 988 549 messages in 2 601 chunks)"
    let flood = dir.path().join("flood.mcap");
    let o = wsan(&[
        "run",
        root()
            .join("configs/bench/flood-1000.toml")
            .to_str()
            .expect("utf-8"),
        "--trace",
        flood.to_str().expect("utf-8"),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let file = wsan_trace::TraceFile::open(&flood).expect("opens");
    let spaced = |n: u64| {
        let s = n.to_string();
        let mut out = String::new();
        for (i, ch) in s.chars().enumerate() {
            if i > 0 && (s.len() - i).is_multiple_of(3) {
                out.push(' ');
            }
            out.push(ch);
        }
        out
    };
    let mb = std::fs::metadata(&flood).expect("size").len() as f64 / 1e6;
    let said = format!(
        "(`detail = \"full\"`: {mb:.1} MB,\n{} messages in {} chunks)",
        spaced(file.message_count().expect("statistics")),
        spaced(file.chunk_count() as u64)
    );
    assert!(readme.contains(&said), "the README should say: {said}");
    assert!(readme.contains(&format!(
        "{} messages in",
        spaced(file.message_count().expect("statistics"))
    )));
}

/// What a newcomer misread, said plainly in the README: generated axes replace what they
/// generate, a success rate's interval is Wilson's, what the actors do not learn under the
/// default alarm policy, what the Python package costs to build and what the example needs;
/// and the files its commands write into the checkout are ignored by git.
#[test]
fn the_readme_says_what_a_newcomer_misread_and_its_outputs_are_ignored() {
    let readme = std::fs::read_to_string(root().join("README.md")).expect("README");
    for words in [
        "which **replace** the scenario's own obstacles",
        "`keep = [\"obstacles\"]`",
        "**[docs/sweep.md](docs/sweep.md)**",
        "Wilson's score",
        "**What the actors do not learn.**",
        "`fleet.unheard_cells`",
        "compiles only the extension",
        "`pip install\n  \"./crates/wsan_py[pandas,plot]\"`",
        "a trace estimated above\n  512 MiB is warned of",
    ] {
        assert!(readme.contains(words), "the README should say {words:?}");
    }
    // Every name the README's commands write in the checkout is ignored.
    let names = [
        "paper.mcap",
        "paper.png",
        "run.gif",
        "at60.svg",
        "hole.mcap",
        "hole.png",
        "fleet.mcap",
        "trees.mcap",
        "out/paper-claim/runs.csv",
        "wsan.1",
        "paper.mcap.a1b2c3.partial",
    ];
    for n in names {
        let o = Command::new("git")
            .args(["check-ignore", "-q", n])
            .current_dir(root())
            .output()
            .expect("git runs");
        assert_eq!(o.status.code(), Some(0), "{n} is not ignored by .gitignore");
    }
    // A shipped file is not.
    let o = Command::new("git")
        .args(["check-ignore", "-q", "docs/paper-20x20.png"])
        .current_dir(root())
        .output()
        .expect("git runs");
    assert_eq!(o.status.code(), Some(1), "docs/ pictures are shipped");
}
