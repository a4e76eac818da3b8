//! Regressions, each above the test that guards it: results that were quietly wrong, limits
//! that were not decided before a run, files and traces that made wsan misbehave. Every
//! case ends in the correct result or exit 2 with one line.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

use common::{root, stderr, stdout, write_trace, wsan};

fn s(p: &Path) -> &str {
    p.to_str().expect("utf-8 path")
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).expect("write");
    p
}

/// `wsan run FILE --json` as a JSON value; the run must succeed.
fn summary(args: &[&str]) -> serde_json::Value {
    let o = wsan(args);
    assert_eq!(o.status.code(), Some(0), "{args:?}: {}", stderr(&o));
    serde_json::from_str(&stdout(&o)).expect("one JSON object")
}

/// Exit 2 with one line holding every piece of `want`.
fn refused(args: &[&str], want: &[&str]) -> String {
    let o = wsan(args);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
    assert_eq!(err.lines().count(), 1, "{args:?}: one line, got {err:?}");
    assert!(err.starts_with("wsan: error: "), "{err}");
    assert!(
        !err.contains("panicked") && !err.contains('\u{1b}'),
        "{err}"
    );
    for w in want {
        assert!(err.contains(w), "{args:?}: expected {w:?} in {err:?}");
    }
    err
}

// ---------------------------------------------------------------------------------------
// Results that were wrong.

/// A sensor died "in the fire" 300 s after its cell was put out at 7.86 s.
#[test]
fn putting_a_cell_out_cancels_its_sensors_death() {
    let dir = tempfile::tempdir().expect("tmp");
    let p = write(
        dir.path(),
        "s.toml",
        "[grid]\nrows = 10\ncols = 10\n[fire]\nignitions = [{ cell = [4, 4] }]\n[sensors]\nsample_period_s = 0\nsurvive_burning_s = 300\n[[actors]]\nspeed_mps = 5.0\nextinguish_s_per_cell = 2.0\n",
    );
    let v = summary(&["run", s(&p), "--json"]);
    assert_eq!(v["fire"]["extinguished_cells"], 1);
    assert_eq!(v["sensors_dead"], 0, "{v}");
    assert!(v["end_ns"].as_u64().expect("end") < 300_000_000_000, "{v}");
    let out = dir.path().join("t.mcap");
    let o = wsan(&["run", s(&p), "--trace", s(&out)]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let r = wsan(&["replay", s(&out), "--topic", "died"]);
    assert!(!stdout(&r).contains("dies in the fire"), "{}", stdout(&r));
    // A cell that keeps burning still kills its sensor.
    let burning = write(
        dir.path(),
        "b.toml",
        "actors = []\n[grid]\nrows = 5\ncols = 5\n[fire]\nignitions = [{ cell = [2, 2] }]\n[sensors]\nsurvive_burning_s = 30\n",
    );
    let v = summary(&["run", s(&burning), "--json"]);
    assert_eq!(v["sensors_dead"], 1);
}

/// `returned_ns` was the first return home, though the actor went out again.
#[test]
fn returned_is_the_last_arrival_home_and_null_when_away_at_the_end() {
    let dir = tempfile::tempdir().expect("tmp");
    let text = "[grid]\nrows = 30\ncols = 30\n[fire]\nignitions = [{ cell = [13, 13], at_s = 0.0 }, { cell = [2, 28], at_s = 200.0 }]\n[sensors]\nsample_period_s = 0\n[[actors]]\nstart = [15, 15]\nspeed_mps = 1.0\nextinguish_s_per_cell = 5.0\n";
    let p = write(dir.path(), "two.toml", text);
    let v = summary(&["run", s(&p), "--json"]);
    let a = &v["actors"][0];
    let last_out = a["extinguished"][1]["time_ns"]
        .as_u64()
        .expect("second fire out");
    let back = a["returned_ns"].as_u64().expect("home at the end");
    assert!(
        back > last_out,
        "back at {back}, after the last fire at {last_out}"
    );
    // Cut short while it is away for the second fire.
    let cut = write(
        dir.path(),
        "cut.toml",
        &format!("{text}[run]\nuntil_s = 300.0\n"),
    );
    let v = summary(&["run", s(&cut), "--json"]);
    assert_eq!(
        v["actors"][0]["returned_ns"],
        serde_json::Value::Null,
        "{v}"
    );
    let o = wsan(&["run", s(&cut)]);
    assert!(
        stdout(&o).contains("away from home at the end, at ["),
        "{}",
        stdout(&o)
    );
    assert!(!stdout(&o).contains("back at"), "{}", stdout(&o));
}

/// A random ignition fell on cells without fuel: no fire, and a success.
#[test]
fn a_random_ignition_only_falls_on_cells_that_can_burn() {
    let dir = tempfile::tempdir().expect("tmp");
    let base = write(
        dir.path(),
        "base.toml",
        "[grid]\nrows = 12\ncols = 12\n[fire]\nmodel = \"automaton\"\nfuel_density = 0.2\n[sensors]\nsample_period_s = 0\n[run]\nuntil_s = 600\n",
    );
    let sweep = write(
        dir.path(),
        "sweep.toml",
        &format!(
            "scenario = \"{}\"\nseeds = 40\n[axes]\n\"fire.random_ignition\" = [true]\n",
            s(&base)
        ),
    );
    let out = dir.path().join("out");
    let o = wsan(&["batch", s(&sweep), "--out", s(&out)]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let csv = std::fs::read_to_string(out.join("runs.csv")).expect("runs.csv");
    let header: Vec<&str> = csv.lines().next().expect("header").split(',').collect();
    let burned = header
        .iter()
        .position(|h| *h == "burned_cells")
        .expect("column");
    for row in csv.lines().skip(1) {
        let n: u64 = row
            .split(',')
            .nth(burned)
            .expect("cell")
            .parse()
            .expect("number");
        assert!(n >= 1, "a run without fire: {row}");
    }
    // No cell can burn at all: refused, naming the key.
    let none = write(
        dir.path(),
        "none.toml",
        &std::fs::read_to_string(&base)
            .expect("base")
            .replace("0.2", "0.0"),
    );
    let sweep = write(
        dir.path(),
        "sweep0.toml",
        &format!(
            "scenario = \"{}\"\nseeds = 3\n[axes]\n\"fire.random_ignition\" = [true]\n",
            s(&none)
        ),
    );
    refused(
        &["batch", s(&sweep), "--out", s(&dir.path().join("out0"))],
        &["fire.random_ignition", "no cell can burn", "sweep0.toml:4:"],
    );
}

/// `wsan plan` printed a window that held neither the start nor the goal.
#[test]
fn the_plan_picture_always_shows_start_goal_and_path() {
    let map = root().join("configs/maps/maze512-32-9.map");
    let o = wsan(&[
        "plan",
        "--map",
        s(&map),
        "--from",
        "49,374",
        "--to",
        "237,236",
        "--planner",
        "astar",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let out = stdout(&o);
    let picture: Vec<&str> = out
        .lines()
        .skip(1)
        .take_while(|l| !l.starts_with("A start"))
        .collect();
    assert!(
        out.lines()
            .next()
            .is_some_and(|l| l.contains("one character is")),
        "{out}"
    );
    assert!(
        picture.iter().any(|l| l.contains('A')) && picture.iter().any(|l| l.contains('F')),
        "{out}"
    );
    assert!(
        picture.iter().all(|l| l.chars().count() <= 100),
        "at most 100 characters wide"
    );
    // A short path stays one character per cell.
    let o = wsan(&[
        "plan",
        "--map",
        s(&map),
        "--from",
        "2,2",
        "--to",
        "2,9",
        "--planner",
        "astar",
    ]);
    let out = stdout(&o);
    assert!(!out.contains("one character is"), "{out}");
    assert!(out.contains('A') && out.contains('F'));
}

/// Sweep-file errors had no line and column, and a wrong type leaked "expected f64".
#[test]
fn sweep_errors_are_located_in_the_sweep_file_in_the_users_words() {
    let dir = tempfile::tempdir().expect("tmp");
    let scenario = root()
        .join("configs/paper-20x20.toml")
        .canonicalize()
        .expect("config");
    for (axis, want) in [
        (
            "\"radio.loss\" = [0.1, 1.5]",
            vec![
                "invalid value 1.5 for 'radio.loss'",
                "sweep.toml:4:22",
                "probability",
            ],
        ),
        (
            "\"radio.loss\" = [\"x\"]",
            vec![
                "'radio.loss': the string \"x\"",
                "sweep.toml:4:",
                "expected a number",
            ],
        ),
        (
            "\"actors.0.speed_mps\" = [true]",
            vec!["'actors.0.speed_mps': true", "expected a number"],
        ),
    ] {
        let sweep = write(
            dir.path(),
            "sweep.toml",
            &format!(
                "scenario = \"{}\"\nseeds = 2\n[axes]\n{axis}\n",
                scenario.display()
            ),
        );
        let err = refused(
            &["batch", s(&sweep), "--out", s(&dir.path().join("o"))],
            &want,
        );
        assert!(!err.contains("f64") && !err.contains("i64"), "{err}");
    }
}

/// `run --trace paper.png` overwrote a picture with MCAP bytes.
#[test]
fn a_trace_must_be_written_to_an_mcap_file() {
    let dir = tempfile::tempdir().expect("tmp");
    let png = write(dir.path(), "paper.png", "a picture");
    let paper = root().join("configs/paper-20x20.toml");
    refused(
        &["run", s(&paper), "--trace", s(&png)],
        &["does not end in .mcap"],
    );
    assert_eq!(
        std::fs::read_to_string(&png).expect("still there"),
        "a picture"
    );
}

/// Polish users noticed: plurals, a plan claim with no plan, what `--help` opens with,
/// `plot` fed the wrong file.
#[test]
fn words_fit_the_numbers() {
    let dir = tempfile::tempdir().expect("tmp");
    let p = write(dir.path(), "one.toml", "[grid]\nrows = 5\ncols = 5\n[fire]\nignitions = [{ cell = [1, 1] }]\n[sensors]\nsample_period_s = 0\n");
    let out = stdout(&wsan(&["run", s(&p)]));
    assert!(
        out.contains("1 cell burned")
            && out.contains("1 detection,")
            && out.contains("0 sensors died"),
        "{out}"
    );
    let idle = write(dir.path(), "idle.toml", "[grid]\nrows = 5\ncols = 5\n");
    let out = stdout(&wsan(&["run", s(&idle)]));
    assert!(
        out.contains("no plan made") && !out.contains("reached its goal"),
        "{out}"
    );
    assert!(out.contains("0 moves"), "{out}");
    let help = stdout(&wsan(&["--help"]));
    let first = help.lines().next().unwrap_or_default();
    assert!(
        first.contains("simulator of wireless sensor and actor networks"),
        "{first}"
    );
    assert!(!help.contains("wiring"), "{help}");
    let json = write(dir.path(), "summary.json", "{\"points\": []}\n");
    refused(
        &[
            "plot",
            s(&json),
            "--x",
            "a",
            "--y",
            "b",
            "--out",
            s(&dir.path().join("p.svg")),
        ],
        &["is not a runs.csv"],
    );
}

// ---------------------------------------------------------------------------------------
// Numbers that overflowed.

/// Each of these wrapped a derived time in a release build and gave a wrong result, exit 0.
#[test]
fn derived_times_never_wrap() {
    let dir = tempfile::tempdir().expect("tmp");
    let paper = std::fs::read_to_string(root().join("configs/paper-20x20.toml")).expect("paper");
    for (name, from, to) in [
        ("slow", "speed_mps = 1.0", "speed_mps = 1e-12"),
        ("slower", "speed_mps = 1.0", "speed_mps = 1e-300"),
    ] {
        let p = write(
            dir.path(),
            &format!("{name}.toml"),
            &paper.replace(from, to),
        );
        refused(&["run", s(&p)], &["actors.0.speed_mps", "the clock", "1.8"]);
    }
    let p = write(
        dir.path(),
        "huge.toml",
        &paper.replace("cell_size_m = 10.0", "cell_size_m = 1e300"),
    );
    refused(&["run", s(&p)], &["grid.cell_size_m"]);
    // A radial front too slow to reach a second cell within the clock never does.
    let p = write(dir.path(), "radial.toml", "[grid]\nrows = 20\ncols = 20\n[fire]\nmodel = \"radial\"\nspeed_mps = 1e-300\nignitions = [{ cell = [3, 3] }]\n");
    let v = summary(&["run", s(&p), "--json"]);
    assert_eq!(v["fire"]["burned_cells"], 1, "{}", v["fire"]);
    // A fire late in the clock with a slow actor: put out after it ignites, or never.
    let p = write(dir.path(), "late.toml", "[grid]\nrows = 20\ncols = 20\n[fire]\nignitions = [{ cell = [3, 17], at_s = 9e9 }]\n[[actors]]\nspeed_mps = 1e-8\n");
    let v = summary(&["run", s(&p), "--json"]);
    for e in v["actors"][0]["extinguished"].as_array().expect("list") {
        assert!(
            e["time_ns"].as_u64().expect("t") >= 9_000_000_000_000_000_000,
            "{v}"
        );
    }
    assert!(v["end_ns"].as_u64().expect("end") >= 9_000_000_000_000_000_000);
    // Steps of 4.3e9 s each: the trace stays readable.
    let p = write(
        dir.path(),
        "wide.toml",
        &paper.replace("cell_size_m = 10.0", "cell_size_m = 4294967296"),
    );
    let t = dir.path().join("wide.mcap");
    let o = wsan(&["run", s(&p), "--trace", s(&t)]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    for cmd in ["replay", "verify"] {
        let o = wsan(&[cmd, s(&t)]);
        assert_eq!(o.status.code(), Some(0), "{cmd}: {}", stderr(&o));
    }
    // A range past any grid reaches every sensor, not none.
    let p = write(
        dir.path(),
        "range.toml",
        &paper.replace(
            "loss = 0.0\n\n[corners]",
            "loss = 0.0\nrange_m = 1e11\n\n[corners]",
        ),
    );
    let v = summary(&["run", s(&p), "--json", "--max-memory", "16G"]);
    assert_eq!(
        v["alarms"]["isolated_corners"],
        serde_json::json!([]),
        "{}",
        v["alarms"]
    );
    assert!(v["actors"][0]["moves"].as_u64().expect("moves") > 0);
    // The real limit, in the message.
    let p = write(dir.path(), "until.toml", "[run]\nuntil_s = 9.3e9\n");
    refused(&["run", s(&p)], &["'run.until_s'", "9.2e9"]);
}

// ---------------------------------------------------------------------------------------
// Limits decided before the run starts.

#[test]
fn work_and_memory_beyond_the_budget_are_refused_before_the_run() {
    let dir = tempfile::tempdir().expect("tmp");
    let p = write(dir.path(), "hear.toml", "[grid]\nrows = 100\ncols = 100\n[radio]\nrange_m = 1500.0\n[fire]\nignitions = [{ cell = [5, 5] }]\n");
    refused(
        &["run", s(&p), "--max-memory", "2G"],
        &[
            "would need about",
            "memory",
            "budget of 2.0 GiB",
            "lower radio.range_m",
            "--max-memory",
        ],
    );
    let p = write(dir.path(), "big.toml", "[grid]\nrows = 1000\ncols = 1000\n[radio]\nrange_m = 1500.0\n[fire]\nignitions = [{ cell = [5, 5] }]\n");
    refused(&["run", s(&p)], &["memory", "lower radio.range_m"]);
    let p = write(dir.path(), "every.toml", "[grid]\nrows = 1000\ncols = 1000\n[sensors]\nalarm = \"every-cell\"\n[fire]\nmodel = \"automaton\"\nignitions = [{ cell = [5, 5] }]\n");
    refused(&["run", s(&p)], &["would"]);
    refused(
        &["run", s(&p), "--max-memory", "lots"],
        &["invalid --max-memory 'lots'"],
    );
    // A sweep of a million points and a thousand seeds.
    let sweep = write(
        dir.path(),
        "huge.toml",
        &format!(
            "scenario = \"{}\"\nseeds = 1000\n[axes]\n\"radio.loss\" = {{ from = 0.0, to = 0.99999, step = 0.00001 }}\n\"corners.link_loss\" = [0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9]\n",
            s(&root().join("configs/paper-20x20.toml").canonicalize().expect("paper"))
        ),
    );
    refused(
        &["batch", s(&sweep), "--out", s(&dir.path().join("o"))],
        &["points", "too many", "huge.toml"],
    );
    let small = write(
        dir.path(),
        "small.toml",
        &format!(
            "scenario = \"{}\"\nseeds = 2\n",
            s(&root()
                .join("configs/paper-20x20.toml")
                .canonicalize()
                .expect("paper"))
        ),
    );
    for jobs in ["0", "3000", "4294967296"] {
        refused(
            &[
                "batch",
                s(&small),
                "--out",
                s(&dir.path().join("j")),
                "--jobs",
                jobs,
            ],
            &["--jobs", "1 to 256"],
        );
    }
    // Many actors: every alarm's actor is found once, not once per actor.
    let mut many = String::from("[grid]\nrows = 100\ncols = 100\n[fire]\nignitions = [{ cell = [3, 3] }]\n[sensors]\nsample_period_s = 0\n");
    for i in 0..2000 {
        many += &format!(
            "[[actors]]\nstart = [{}, {}]\nreturn_home = false\n",
            10 + i / 50,
            10 + i % 50
        );
    }
    let p = write(dir.path(), "fleet.toml", &many);
    let v = summary(&["run", s(&p), "--json"]);
    assert_eq!(v["actors"].as_array().map(Vec::len), Some(2000));
    assert_eq!(v["fire"]["extinguished_cells"], 1);
}

// ---------------------------------------------------------------------------------------
// Files that scenarios name.

#[cfg(unix)]
#[test]
fn only_regular_files_of_a_sane_size_are_read_and_none_is_echoed() {
    let dir = tempfile::tempdir().expect("tmp");
    let name = |p: &str| format!("[grid]\nmap = \"{p}\"\n");
    let depth = "../".repeat(dir.path().components().count() + 2);
    let cases: Vec<(String, &str)> = vec![
        (format!("{depth}etc/passwd"), "bad header"),
        ("/proc/self/environ".into(), "bad header"),
        ("/dev/zero".into(), "not a regular file"),
        ("/dev/urandom".into(), "not a regular file"),
        ("/proc".into(), "a folder"),
    ];
    for (path, want) in cases {
        let p = write(dir.path(), "s.toml", &name(&path));
        let err = refused(&["run", s(&p)], &[want]);
        assert!(!err.contains("root:x") && !err.contains(":0:0:"), "{err}");
    }
    // A pipe is refused, never waited on.
    let fifo = dir.path().join("fifo.map");
    assert!(Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .expect("mkfifo")
        .success());
    let p = write(dir.path(), "s.toml", &name("fifo.map"));
    refused(&["run", s(&p)], &["not a regular file"]);
    // A 2 GB sparse file, and a 50 MB one-line file: refused by size, or by a short excerpt.
    let sparse = std::fs::File::create(dir.path().join("sparse.map")).expect("create");
    sparse.set_len(2 << 30).expect("sparse");
    let p = write(dir.path(), "s.toml", &name("sparse.map"));
    refused(&["run", s(&p)], &["more than the 67108864"]);
    let long = format!("type {}\n", "x".repeat(50 << 20));
    write(dir.path(), "long.map", &long);
    let p = write(dir.path(), "s.toml", &name("long.map"));
    let err = refused(&["run", s(&p)], &["bad header"]);
    assert!(err.len() < 400, "a short excerpt, not {} bytes", err.len());
    // Control characters in a path or value never break the line or reach the terminal.
    let p = write(dir.path(), "s.toml", &name("a\\nb\\u001b[31m.map"));
    refused(&["run", s(&p)], &["cannot read map 'a\\nb\\e[31m.map'"]);
}

// ---------------------------------------------------------------------------------------
// Traces.

/// A 1000 × 1000 run without radio detail: its one view frame compresses far better than
/// 64 to 1, which the reader once refused.
#[test]
fn wsan_reads_every_trace_it_writes() {
    let dir = tempfile::tempdir().expect("tmp");
    let p = write(dir.path(), "big.toml", "actors = []\n[grid]\nrows = 1000\ncols = 1000\n[fire]\nignitions = [{ cell = [5, 5] }]\n[sensors]\nalarm = \"first-only\"\n[trace]\ndetail = \"off\"\nframe_interval_s = 1000\n");
    let t = dir.path().join("big.mcap");
    let o = wsan(&["run", s(&p), "--trace", s(&t)]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    for args in [
        vec!["replay", s(&t), "--summary-only"],
        vec!["verify", s(&t)],
    ] {
        let o = wsan(&args);
        assert_eq!(o.status.code(), Some(0), "{args:?}: {}", stderr(&o));
    }
}

#[test]
fn a_partial_trace_is_refused_by_its_name() {
    let dir = tempfile::tempdir().expect("tmp");
    let t = common::traced_paper(dir.path(), "t.mcap");
    let partial = dir.path().join("t.mcap.partial");
    std::fs::copy(&t, &partial).expect("copy");
    for cmd in ["replay", "verify", "render"] {
        let mut args = vec![cmd, s(&partial)];
        if cmd == "render" {
            args.extend(["--out", "/tmp/never.png"]);
        }
        refused(&args, &["t.mcap.partial", "interrupted"]);
    }
}

/// Text from a trace is escaped when printed and in SVG; the trace keeps the file name only.
#[test]
fn strings_from_a_trace_are_escaped_and_paths_are_not_stored() {
    let dir = tempfile::tempdir().expect("tmp");
    let t = common::traced_paper(dir.path(), "t.mcap");
    let trace = wsan_trace::read(&std::fs::read(&t).expect("read")).expect("valid");
    assert_eq!(trace.meta.scenario_path, "paper-20x20.toml");
    let meta = wsan_trace::RunMeta {
        scenario_path: "evil\u{1b}[2J\nname.toml".into(),
        ..trace.meta.clone()
    };
    let evil = dir.path().join("evil.mcap");
    write_trace(&evil, &meta, &trace.messages);
    let o = wsan(&["replay", s(&evil)]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let out = stdout(&o);
    assert!(!out.contains('\u{1b}'), "no raw escape");
    assert!(
        out.contains("timeline of evil\\e[2J\\nname.toml"),
        "{}",
        out.lines().next().unwrap_or_default()
    );
    let svg = dir.path().join("evil.svg");
    let o = wsan(&["render", s(&evil), "--out", s(&svg)]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let text = std::fs::read_to_string(&svg).expect("svg");
    assert!(
        !text.chars().any(|c| c.is_control() && c != '\n'),
        "valid XML text"
    );
    resvg::usvg::Tree::from_str(&text, &resvg::usvg::Options::default()).expect("the SVG parses");
}

// ---------------------------------------------------------------------------------------
// Crashes, full disks, two batches at once.

fn paper_sweep(dir: &Path, seeds: u32) -> PathBuf {
    let scenario = root()
        .join("configs/paper-20x20.toml")
        .canonicalize()
        .expect("config");
    write(
        dir,
        "sweep.toml",
        &format!("scenario = \"{}\"\nseeds = {seeds}\n[axes]\n\"actors.0.planner\" = [\"paper\", \"astar\"]\n\"grid.obstacles\" = [[]]\n\"obstacles.count\" = [9]\n\"fire.random_ignition\" = [true]\n", scenario.display()),
    )
}

#[test]
fn a_second_batch_into_the_same_folder_is_refused() {
    let dir = tempfile::tempdir().expect("tmp");
    let sweep = paper_sweep(dir.path(), 3000);
    let out = dir.path().join("out");
    let mut first = Command::new(env!("CARGO_BIN_EXE_wsan"))
        .args([
            "batch",
            s(&sweep),
            "--out",
            s(&out),
            "--traces",
            "--jobs",
            "1",
        ])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .expect("starts");
    // Wait until the first holds the folder.
    for _ in 0..200 {
        if out.join("runs.jsonl").exists() {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    let second = wsan(&["batch", s(&sweep), "--out", s(&out), "--traces"]);
    let _ = first.kill();
    let _ = first.wait();
    let err = stderr(&second);
    assert_eq!(second.status.code(), Some(2), "{err}");
    assert!(
        err.contains("is in use by another wsan batch (process"),
        "{err}"
    );
}

#[test]
fn a_resume_redoes_runs_whose_trace_is_damaged() {
    let dir = tempfile::tempdir().expect("tmp");
    let sweep = paper_sweep(dir.path(), 3);
    let out = dir.path().join("out");
    let o = wsan(&["batch", s(&sweep), "--out", s(&out), "--traces"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let t = out.join("traces/00000001.mcap");
    let good = std::fs::read(&t).expect("trace");
    std::fs::write(&t, &good[..good.len() / 2]).expect("damage");
    let o = wsan(&["batch", s(&sweep), "--out", s(&out), "--traces"]);
    assert!(
        stdout(&o).contains("1 runs in") && stdout(&o).contains("5 already done"),
        "{}",
        stdout(&o)
    );
    assert_eq!(
        std::fs::read(&t).expect("trace"),
        good,
        "redone byte for byte"
    );
}

/// An edited journal line was trusted and changed runs.csv.
#[test]
fn an_edited_journal_line_is_refused() {
    let dir = tempfile::tempdir().expect("tmp");
    let sweep = paper_sweep(dir.path(), 2);
    let out = dir.path().join("out");
    let o = wsan(&["batch", s(&sweep), "--out", s(&out)]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let journal = out.join("runs.jsonl");
    let text = std::fs::read_to_string(&journal).expect("journal");
    let edited = text.replacen("\"burned_cells\":1", "\"burned_cells\":7", 1);
    assert_ne!(edited, text);
    std::fs::write(&journal, edited).expect("edit");
    refused(
        &["batch", s(&sweep), "--out", s(&out)],
        &["runs.jsonl: line 2:", "checksum does not match"],
    );
}

/// `ulimit -f` killed wsan with SIGXFSZ and left a `.partial`.
#[cfg(unix)]
#[test]
fn a_file_size_limit_is_an_ordinary_write_error() {
    let dir = tempfile::tempdir().expect("tmp");
    let flood = root().join("configs/bench/flood-300.toml");
    let t = dir.path().join("t.mcap");
    let o = Command::new("sh")
        .arg("-c")
        .arg(format!(
            "ulimit -f 200; exec '{}' run '{}' --trace '{}'",
            env!("CARGO_BIN_EXE_wsan"),
            s(&flood),
            s(&t)
        ))
        .output()
        .expect("sh");
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains("t.mcap"), "names the file: {err}");
    assert!(!t.exists() && common::partials(dir.path()).is_empty());
}

#[test]
fn small_ones() {
    let dir = tempfile::tempdir().expect("tmp");
    let t = common::traced_paper(dir.path(), "t.mcap");
    refused(
        &["replay", s(&t), "--from", "10", "--to", "5"],
        &["--from 10 is after --to 5"],
    );
    let scenario = root()
        .join("configs/paper-20x20.toml")
        .canonicalize()
        .expect("config");
    let sweep = write(
        dir.path(),
        "d.toml",
        &format!(
            "scenario = \"{}\"\n[axes]\n\"obstacles.density\" = [0.1, 1.5]\n",
            scenario.display()
        ),
    );
    let err = refused(
        &["batch", s(&sweep), "--out", s(&dir.path().join("o"))],
        &["obstacles.density"],
    );
    assert!(!err.contains("obstacles.count"), "{err}");
}

/// A 300 KB trace of 48 chunks that each inflate to 64 MiB (with valid CRCs) aborted
/// replay, verify and render at 4 GiB. Under a 2.4 GB address-space cap each now reads it
/// chunk by chunk, or refuses it in one line.
#[cfg(unix)]
#[test]
fn a_decompression_bomb_is_read_in_bounded_memory_or_refused() {
    let dir = tempfile::tempdir().expect("tmp");
    let good = common::traced_paper(dir.path(), "t.mcap");
    let trace = wsan_trace::read(&std::fs::read(&good).expect("read")).expect("valid");
    let bomb = dir.path().join("bomb.mcap");
    let file = std::fs::File::create(&bomb).expect("create");
    let mut sink =
        wsan_trace::McapSink::new(std::io::BufWriter::new(file), &trace.meta).expect("sink");
    use wsan_trace::Sink as _;
    let first = &trace.messages[0];
    assert!(sink.push(first.topic, 0, &first.data));
    let mut big = br#"{"cell":[3,17]}"#.to_vec();
    big.resize(64 << 20, b' ');
    for _ in 0..48 {
        assert!(sink.push(wsan_trace::Topic::Ignition, 1, &big));
    }
    let last = trace.messages.last().expect("summary");
    assert!(sink.push(last.topic, last.time_ns, &last.data));
    drop(big);
    sink.finish().expect("written");
    assert!(
        std::fs::metadata(&bomb).expect("bomb").len() < 2 << 20,
        "a small file"
    );
    for args in [
        vec!["replay", s(&bomb), "--summary-only"],
        vec!["replay", s(&bomb), "--json"],
        vec!["replay", s(&bomb), "--topic", "ignition"],
        vec!["verify", s(&bomb)],
        vec!["render", s(&bomb), "--out", "/tmp/never-written.png"],
    ] {
        let line = format!(
            "ulimit -v 2400000; exec '{}' {}",
            env!("CARGO_BIN_EXE_wsan"),
            args.iter()
                .map(|a| format!("'{a}'"))
                .collect::<Vec<_>>()
                .join(" ")
        );
        let o = Command::new("sh")
            .arg("-c")
            .arg(&line)
            .output()
            .expect("sh");
        let err = stderr(&o);
        assert!(
            matches!(o.status.code(), Some(0..=2)),
            "{args:?}: killed ({:?}): {err}",
            o.status
        );
        assert!(err.lines().count() <= 1, "{args:?}: {err}");
    }
}

/// verify re-ran whatever scenario a trace stored, however large.
#[test]
fn verify_holds_a_stored_scenario_to_the_budget() {
    let dir = tempfile::tempdir().expect("tmp");
    let good = common::traced_paper(dir.path(), "t.mcap");
    let trace = wsan_trace::read(&std::fs::read(&good).expect("read")).expect("valid");
    let meta = wsan_trace::RunMeta {
        scenario: "[grid]\nrows = 1000\ncols = 1000\n[radio]\nrange_m = 1500.0\n[fire]\nignitions = [{ cell = [5, 5] }]\n".into(),
        ..trace.meta.clone()
    };
    let t = dir.path().join("huge.mcap");
    write_trace(&t, &meta, &trace.messages);
    refused(
        &["verify", s(&t)],
        &[
            "the scenario stored in trace",
            "huge.mcap",
            "would need about",
        ],
    );
}

// ---------------------------------------------------------------------------------------
// Traces from other writers.

/// The forms `scripts/rewrite-trace.py` writes a golden trace in with the official Python
/// MCAP writer (`tests/data/foreign/`): each is a valid MCAP file the specification allows.
const FOREIGN_FORMS: [&str; 6] = [
    "zstd",
    "lz4",
    "uncompressed",
    "unchunked",
    "no-summary",
    "no-crcs",
];

fn foreign(form: &str) -> PathBuf {
    root().join(format!(
        "tests/data/foreign/paper-20x20__seed42.{form}.mcap"
    ))
}

/// A trace re-written message for message by the Python writer (zero data CRC, lz4 chunks,
/// no chunks, no summary section...) was refused with "data section has no CRC"; every such
/// form now replays exactly as the original does and verifies against a fresh run.
#[test]
fn traces_from_any_writer_replay_and_verify_like_the_original() {
    let original = root().join("traces/paper-20x20__seed42.mcap");
    let timeline = wsan(&["replay", s(&original)]);
    assert_eq!(timeline.status.code(), Some(0), "{}", stderr(&timeline));
    let summary = wsan(&["replay", "--summary-only", "--json", s(&original)]);
    for form in FOREIGN_FORMS {
        let f = foreign(form);
        let o = wsan(&["replay", s(&f)]);
        assert_eq!(o.status.code(), Some(0), "{form}: {}", stderr(&o));
        assert_eq!(
            stdout(&o),
            stdout(&timeline),
            "{form}: the timeline differs"
        );
        let o = wsan(&["replay", "--summary-only", "--json", s(&f)]);
        assert_eq!(stdout(&o), stdout(&summary), "{form}: the summary differs");
        let o = wsan(&["verify", s(&f)]);
        assert_eq!(o.status.code(), Some(0), "{form}: {}", stderr(&o));
    }
}

/// A valid file whose stored scenario was edited (its actor twice as fast) replays, but
/// does not verify: exit 1, naming the first message that differs.
#[test]
fn a_foreign_trace_with_an_edited_scenario_fails_verify() {
    let f = foreign("edited");
    let o = wsan(&["replay", "--summary-only", s(&f)]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let o = wsan(&["verify", s(&f)]);
    assert_eq!(o.status.code(), Some(1), "{}{}", stdout(&o), stderr(&o));
}

/// The offset of the middle byte of the chunk (opcode 0x06) at or after the middle of an
/// MCAP file: a chunk's records are covered by its CRC, message indexes are not.
fn middle_of_a_chunk(b: &[u8]) -> usize {
    let mut pos = 8;
    while pos + 9 <= b.len() {
        let op = b[pos];
        let len = u64::from_le_bytes(b[pos + 1..pos + 9].try_into().expect("8 bytes")) as usize;
        if op == 0x06 && pos + 9 + len > b.len() / 2 {
            return pos + 9 + len / 2;
        }
        pos += 9 + len;
    }
    panic!("no chunk in the second half")
}

/// Accepting what other writers write does not mean accepting corruption: a flipped byte
/// in a chunk whose CRC is present is refused, so is a file cut short; in a file with no
/// CRC at all, a changed message no longer verifies.
#[test]
fn foreign_traces_are_still_checked() {
    let dir = tempfile::tempdir().expect("tmp");
    for form in ["lz4", "uncompressed", "no-summary"] {
        let bytes = std::fs::read(foreign(form)).expect("read");
        let p = dir.path().join(format!("{form}-cut.mcap"));
        std::fs::write(&p, &bytes[..bytes.len() * 2 / 3]).expect("write");
        refused(&["replay", s(&p)], &[s(&p)]);
        refused(&["verify", s(&p)], &[s(&p)]);
        let mut flipped = bytes.clone();
        let p = dir.path().join(format!("{form}-flipped.mcap"));
        if form == "no-summary" {
            // A digit of a message in the middle of the file becomes another digit.
            let at = bytes.len() / 2
                + bytes[bytes.len() / 2..]
                    .windows(8)
                    .position(|w| w == b"\"cell\":[")
                    .expect("a cell in the second half");
            flipped[at + 8] = if bytes[at + 8] == b'1' { b'2' } else { b'1' };
            std::fs::write(&p, &flipped).expect("write");
            let o = wsan(&["verify", s(&p)]);
            assert_eq!(o.status.code(), Some(1), "{}{}", stdout(&o), stderr(&o));
        } else {
            // A byte inside a chunk's records (for the uncompressed form, inside a message;
            // message index records carry no CRC and name only offsets).
            let at = if form == "uncompressed" {
                bytes.len() / 2
                    - bytes[..bytes.len() / 2]
                        .windows(8)
                        .rev()
                        .position(|w| w == b"\"cell\":[")
                        .expect("a cell in the first half")
            } else {
                middle_of_a_chunk(&bytes)
            };
            flipped[at] ^= 0x55;
            std::fs::write(&p, &flipped).expect("write");
            refused(&["verify", s(&p)], &[s(&p)]);
        }
    }
}

// ---------------------------------------------------------------------------------------
// Round three: work nobody bounded, answers that went missing, words.

/// Under `ulimit -v 4G` a scenario estimated at 6 GiB ran 56 s and died of SIGABRT: the
/// default budget ignored the process's own limits.
#[cfg(unix)]
#[test]
fn the_default_budget_is_the_least_of_the_machine_and_the_processs_limits() {
    let dir = tempfile::tempdir().expect("tmp");
    // Every sensor hears every other: about 1.5 GiB of mail in one instant.
    let p = write(
        dir.path(),
        "wide.toml",
        "[grid]\nrows = 70\ncols = 70\n[radio]\nrange_m = 1000.0\n[fire]\nignitions = [{ cell = [5, 5] }]\n",
    );
    let o = Command::new("sh")
        .arg("-c")
        .arg(format!(
            "ulimit -v 1048576; exec '{}' run '{}' --json",
            env!("CARGO_BIN_EXE_wsan"),
            s(&p)
        ))
        .output()
        .expect("sh");
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("more than the budget of 1.0 GiB"), "{err}");
    // The same run fits a budget that says so.
    let o = wsan(&["run", s(&p), "--json", "--max-memory", "64G"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
}

/// A 63 MiB scenario of one array of 33 M zeros aborted on a 2.95 GB allocation under
/// `--max-memory 100M`; 10⁶ grid changes peaked at 2 GB before `--max-memory 1M` refused them.
#[test]
fn reading_a_file_is_held_to_the_budget_before_it_is_parsed() {
    let dir = tempfile::tempdir().expect("tmp");
    let zeros = format!("[grid]\nx = [{}]\n", vec!["0"; 1_000_000].join(","));
    let p = write(dir.path(), "zeros.toml", &zeros);
    refused(
        &["run", s(&p), "--max-memory", "100M"],
        &[
            "zeros.toml",
            "reading it would need about",
            "1.0e6 values",
            "--max-memory",
        ],
    );
    let changes: String = (0..100_000)
        .map(|i| format!("[[grid.changes]]\ncell = [2, 2]\nat_s = {i}\nbecomes = \"blocked\"\n"))
        .collect();
    let p = write(
        dir.path(),
        "changes.toml",
        &format!("[grid]\nrows = 10\ncols = 10\n{changes}"),
    );
    refused(
        &["run", s(&p), "--max-memory", "1M"],
        &["changes.toml", "reading it"],
    );
    // A sweep, and the scenario it names, are held to it too.
    let sweep = write(
        dir.path(),
        "sweep.toml",
        "scenario = \"zeros.toml\"\nseeds = 1\n",
    );
    refused(
        &[
            "batch",
            s(&sweep),
            "--out",
            s(&dir.path().join("o")),
            "--max-memory",
            "100M",
        ],
        &["zeros.toml", "reading it would need"],
    );
}

/// `hungarian` with 1 000 actors and 5 000 fires ran for more than ten minutes, not refused.
#[test]
fn a_dispatch_that_would_take_hours_is_refused_before_the_run() {
    let dir = tempfile::tempdir().expect("tmp");
    let n = 110u32;
    let cells: Vec<(u32, u32)> = (0..n * n).map(|i| (1 + i / n, 1 + i % n)).collect();
    let fires: Vec<String> = cells[..5000]
        .iter()
        .map(|(r, c)| format!("{{ cell = [{r}, {c}] }}"))
        .collect();
    let mut t = format!(
        "[grid]\nrows = {n}\ncols = {n}\n[fire]\nignitions = [{}]\n[dispatch]\npolicy = \"hungarian\"\n",
        fires.join(", ")
    );
    for (r, c) in &cells[5000..6000] {
        t += &format!("[[actors]]\nstart = [{r}, {c}]\n");
    }
    let p = write(dir.path(), "big.toml", &t);
    refused(
        &["run", s(&p)],
        &[
            "the dispatcher would take about",
            "1000 actors",
            "--max-dispatch-steps",
        ],
    );
    refused(
        &["run", s(&p), "--max-dispatch-steps", "lots"],
        &["--max-dispatch-steps 'lots'"],
    );
}

/// Under `nearest-start` with every actor broken down at 0 s the fire was given to actor 0;
/// a fire every actor heard but none could reach was reported nowhere.
#[test]
fn fires_no_actor_was_given_are_reported_with_why() {
    let dir = tempfile::tempdir().expect("tmp");
    let broken = write(
        dir.path(),
        "broken.toml",
        "[grid]\nrows = 10\ncols = 10\n[fire]\nignitions = [{ cell = [2, 2], at_s = 5 }]\n[[actors]]\nstart = [9, 9]\nbreaks_down_at_s = 0\n[[actors]]\nstart = [1, 9]\nbreaks_down_at_s = 0\n",
    );
    let v = summary(&["run", s(&broken), "--json"]);
    assert_eq!(v["fleet"]["dispatch"]["assignments"], 0, "{v}");
    assert!(v["actors"]
        .as_array()
        .expect("actors")
        .iter()
        .all(|a| a["tasks"] == 0));
    assert_eq!(
        v["fleet"]["unserved"],
        serde_json::json!([{"cell": [2, 2], "reason": "no-working-actor"}])
    );
    for policy in ["nearest", "hungarian", "auction"] {
        let p = write(
            dir.path(),
            &format!("{policy}.toml"),
            &format!("[grid]\nrows = 10\ncols = 10\nobstacles = [[1, 3], [2, 3], [3, 3], [3, 2], [3, 1]]\n[fire]\nignitions = [{{ cell = [1, 1] }}]\n[dispatch]\npolicy = \"{policy}\"\n[[actors]]\nstart = [9, 9]\nplanner = \"astar\"\n[[actors]]\nstart = [9, 1]\nplanner = \"astar\"\n"),
        );
        let v = summary(&["run", s(&p), "--json"]);
        assert_eq!(
            v["fleet"]["unserved"],
            serde_json::json!([{"cell": [1, 1], "reason": "unreachable"}]),
            "{policy}: {v}"
        );
        let text = stdout(&wsan(&["run", s(&p)]));
        assert!(
            text.contains(
                "unserved:  1 fire heard but never given to an actor: [1, 1] (unreachable)"
            ),
            "{policy}: {text}"
        );
        // The trace says so, and replay gives the same summary.
        let t = dir.path().join(format!("{policy}.mcap"));
        let o = wsan(&["run", s(&p), "--trace", s(&t)]);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        assert_eq!(summary(&["replay", s(&t), "--json"]), v);
        assert!(stdout(&wsan(&["replay", s(&t), "--topic", "finished"]))
            .contains("never given to an actor: [1, 1] (unreachable)"));
    }
    // runs.csv counts them.
    let sweep = write(
        dir.path(),
        "sweep.toml",
        "scenario = \"nearest.toml\"\nseeds = 1\n[axes]\n\"dispatch.policy\" = [\"nearest\", \"hungarian\"]\n",
    );
    let out = dir.path().join("out");
    let o = wsan(&["batch", s(&sweep), "--out", s(&out)]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let csv = std::fs::read_to_string(out.join("runs.csv")).expect("runs.csv");
    let header: Vec<&str> = csv.lines().next().expect("header").split(',').collect();
    let col = header
        .iter()
        .position(|h| *h == "unserved")
        .expect("an unserved column");
    for row in csv.lines().skip(1) {
        assert_eq!(row.split(',').nth(col), Some("1"), "{row}");
    }
}

/// `radio.enabled = false` with `stop_when = "partitioned"` never stopped: no sensor reaching
/// a corner is a partition at 0, as a range too short to reach one already was.
#[test]
fn a_network_without_a_radio_is_partitioned_from_the_start() {
    let dir = tempfile::tempdir().expect("tmp");
    for radio in ["enabled = false", "range_m = 1.0"] {
        let p = write(
            dir.path(),
            "p.toml",
            &format!("actors = []\n[grid]\nrows = 5\ncols = 5\n[radio]\n{radio}\n[energy]\nmodel = \"first-order\"\nidle_mw = 1.0\n[run]\nstop_when = \"partitioned\"\n"),
        );
        let v = summary(&["run", s(&p), "--json"]);
        assert_eq!(v["energy"]["partitioned_ns"], 0, "{radio}: {v}");
        assert_eq!(v["end_ns"], 0, "{radio}");
        assert_eq!(v["stopped_by"], "partitioned", "{radio}");
    }
}

/// A `fleet.size` axis that dropped an actor turned an `actors.2.*` axis into a no-op.
#[test]
fn an_axis_on_an_actor_the_fleet_size_leaves_out_is_refused() {
    let dir = tempfile::tempdir().expect("tmp");
    let fleet = root()
        .join("configs/fleet.toml")
        .canonicalize()
        .expect("config");
    let p = write(
        dir.path(),
        "s.toml",
        &format!("scenario = \"{}\"\nseeds = 1\n[axes]\n\"fleet.size\" = [2, 3]\n\"actors.2.planner\" = [\"paper\", \"astar\"]\n", fleet.display()),
    );
    refused(
        &["batch", s(&p), "--out", s(&dir.path().join("o"))],
        &[
            "'actors.2.planner'",
            "fleet.size = 2 leaves out",
            "s.toml:5:",
        ],
    );
    let p = write(
        dir.path(),
        "big.toml",
        &format!(
            "scenario = \"{}\"\n[axes]\n\"fleet.size\" = [18446744073709551615]\n",
            fleet.display()
        ),
    );
    refused(
        &["batch", s(&p), "--out", s(&dir.path().join("o"))],
        &["'axes.fleet.size' is too large", "big.toml:3:"],
    );
}

/// `render` drew a trace whose `/view/grid` messages `replay` refused.
#[test]
fn every_reader_checks_every_message_alike() {
    let dir = tempfile::tempdir().expect("tmp");
    let t = common::traced_paper(dir.path(), "t.mcap");
    let trace = wsan_trace::read_file(&t).expect("reads");
    let mut messages = trace.messages.clone();
    let i = messages
        .iter()
        .position(|m| m.topic == wsan_trace::Topic::ViewGrid)
        .expect("a frame");
    messages[i].data = br#"{"column_count": "x"}"#.to_vec();
    let bad = dir.path().join("bad.mcap");
    write_trace(&bad, &trace.meta, &messages);
    let png = dir.path().join("x.png");
    for args in [
        vec!["replay", s(&bad)],
        vec!["render", s(&bad), "--out", s(&png)],
    ] {
        refused(&args, &["bad message on /view/grid", "bad.mcap"]);
    }
    assert!(!png.exists());
}

/// Words: a key with a control character named twice; flag values echoed without their
/// escape sequences; control characters raw in an SVG title; `--every 1e-12` called
/// `--every 0`; a missing output folder named as `x.mcap.partial`.
#[test]
fn words_say_what_was_given() {
    let dir = tempfile::tempdir().expect("tmp");
    let p = write(dir.path(), "k.toml", "[grid]\n\"x\\ty\" = 1\n");
    let err = refused(&["run", s(&p)], &["unknown key 'grid.x\\ty' at"]);
    assert_eq!(err.matches("x\\ty").count(), 1, "{err}");
    let t = common::traced_paper(dir.path(), "t.mcap");
    refused(
        &[
            "render",
            s(&t),
            "--out",
            s(&dir.path().join("a.gif")),
            "--layer",
            "fi\u{1b}re",
        ],
        &["invalid value 'fi\\ere' for '--layer"],
    );
    refused(
        &["run", s(&p), "--sed", "3"],
        &["'--sed'", "did you mean '--seed'?"],
    );
    refused(
        &[
            "render",
            s(&t),
            "--out",
            s(&dir.path().join("a.gif")),
            "--every",
            "1e-12",
        ],
        &["--every 1e-12 s is shorter than the clock's nanosecond"],
    );
    refused(
        &[
            "run",
            s(&p)
                .replace("k.toml", "../configs-none/paper.toml")
                .as_str(),
        ],
        &["cannot read scenario"],
    );
    let paper = root().join("configs/paper-20x20.toml");
    refused(
        &[
            "run",
            s(&paper),
            "--trace",
            s(&dir.path().join("nope/x.mcap")),
        ],
        &["the folder", "nope' does not exist"],
    );
    // A title with ESC, BEL and XML's own characters is well-formed SVG.
    let sweep = paper_sweep(dir.path(), 2);
    let out = dir.path().join("b");
    let o = wsan(&["batch", s(&sweep), "--out", s(&out)]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let svg = dir.path().join("t.svg");
    let o = wsan(&[
        "plot",
        s(&out.join("runs.csv")),
        "--x",
        "actors.0.planner",
        "--y",
        "stretch",
        "--out",
        s(&svg),
        "--title",
        "a\u{1b}b\u{7}c<&>",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let text = std::fs::read_to_string(&svg).expect("svg");
    assert!(
        !text.chars().any(|c| c.is_control() && c != '\n'),
        "raw control characters"
    );
    assert!(
        text.contains("a\\eb\\u{7}c&lt;&amp;&gt;"),
        "escaped visibly"
    );
    roxmltree_like_check(&text);
}

/// Every tag opened is closed, in order: enough to tell a well-formed document from one a
/// raw control character or an unescaped `<` broke.
fn roxmltree_like_check(svg: &str) {
    let mut stack: Vec<String> = Vec::new();
    let mut rest = svg;
    while let Some(i) = rest.find('<') {
        rest = &rest[i + 1..];
        let end = rest.find('>').expect("a closed tag");
        let tag = &rest[..end];
        rest = &rest[end + 1..];
        if tag.starts_with('?') || tag.starts_with('!') || tag.ends_with('/') {
            continue;
        }
        let name = tag.split_whitespace().next().unwrap_or("").to_string();
        if let Some(closing) = name.strip_prefix('/') {
            assert_eq!(stack.pop().as_deref(), Some(closing), "tags nest");
        } else {
            stack.push(name);
        }
    }
    assert!(stack.is_empty(), "every tag closed: {stack:?}");
}

/// A GIF of a big fleet ran for minutes (every actor drawn in every frame): refused with a
/// hint, as too many frames are.
#[test]
fn a_gif_of_too_many_actor_drawings_is_refused_with_a_hint() {
    let dir = tempfile::tempdir().expect("tmp");
    let mut t = String::from("[grid]\nrows = 60\ncols = 60\n[fire]\nignitions = [{ cell = [60, 60] }]\n[trace]\ndetail = \"off\"\nframe_interval_s = 1000\n");
    for i in 0..2000u32 {
        t += &format!("[[actors]]\nstart = [{}, {}]\n", 1 + i / 50, 1 + i % 50);
    }
    let p = write(dir.path(), "many.toml", &t);
    let trace = dir.path().join("many.mcap");
    let o = wsan(&["run", s(&p), "--trace", s(&trace)]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    refused(
        &[
            "render",
            s(&trace),
            "--out",
            s(&dir.path().join("m.gif")),
            "--every",
            "0.05",
            "--max-frames",
            "100000",
        ],
        &["2000 actors would draw", "--max-frames 1000", "--at"],
    );
}

// ---------------------------------------------------------------------------------------
// Tried as a new user would, round three: what misled a researcher on the way in.

/// `obstacles.density = 0.1` on the paper grid gave 49 obstacles: the 40 drawn and the
/// base's 9.
#[test]
fn generated_obstacles_replace_the_scenarios_own_unless_kept() {
    let dir = tempfile::tempdir().expect("tmp");
    let paper = root()
        .join("configs/paper-20x20.toml")
        .canonicalize()
        .expect("config");
    let obstacles = |keep: &str| {
        let sweep = write(
            dir.path(),
            "s.toml",
            &format!(
                "scenario = \"{}\"\nseeds = 1\n{keep}\n[axes]\n\"obstacles.density\" = [0.1]\n",
                paper.display()
            ),
        );
        let out = dir.path().join(format!("out{}", keep.len()));
        let o = wsan(&["batch", s(&sweep), "--out", s(&out), "--traces"]);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        let r = wsan(&[
            "replay",
            s(&out.join("traces/00000000.mcap")),
            "--summary-only",
        ]);
        stdout(&r).lines().next().expect("a first line").to_string()
    };
    assert!(obstacles("").contains("40 obstacles"), "{}", obstacles(""));
    assert!(obstacles("keep = [\"obstacles\"]").contains("49 obstacles"));
    // On a map the drawn obstacles would replace the map's: said, with what to write.
    let arena = root()
        .join("configs/arena.toml")
        .canonicalize()
        .expect("config");
    let sweep = write(
        dir.path(),
        "m.toml",
        &format!(
            "scenario = \"{}\"\n[axes]\n\"obstacles.count\" = [5]\n",
            arena.display()
        ),
    );
    refused(
        &["batch", s(&sweep), "--out", s(&dir.path().join("m"))],
        &["grid.map", "keep = [\"obstacles\"]", "m.toml:3:"],
    );
    // Words: a sweep without its scenario, a mistyped generated axis, a density that does
    // not fit, an unknown keep.
    let p = write(dir.path(), "n.toml", "seeds = 3\n");
    refused(
        &["batch", s(&p), "--out", s(&dir.path().join("n"))],
        &["missing key 'scenario' in", "n.toml"],
    );
    let p = write(
        dir.path(),
        "t.toml",
        &format!(
            "scenario = \"{}\"\n[axes]\n\"obstacle.density\" = [0.1]\n",
            paper.display()
        ),
    );
    refused(
        &["batch", s(&p), "--out", s(&dir.path().join("t"))],
        &["did you mean the generated axis 'obstacles.density'?"],
    );
    let p = write(
        dir.path(),
        "d.toml",
        &format!(
            "scenario = \"{}\"\n[axes]\n\"obstacles.density\" = [1.0]\n",
            paper.display()
        ),
    );
    refused(
        &["batch", s(&p), "--out", s(&dir.path().join("d"))],
        &["density 1.0 is 400 obstacles", "398 free cells"],
    );
    let p = write(
        dir.path(),
        "k.toml",
        &format!(
            "scenario = \"{}\"\nkeep = [\"obstacle\"]\n",
            paper.display()
        ),
    );
    refused(
        &["batch", s(&p), "--out", s(&dir.path().join("k"))],
        &["unknown keep \"obstacle\"", "did you mean \"obstacles\"?"],
    );
}

/// `wsan plot --y success` drew Student-t bars above 1.0 and none at 100%.
#[test]
fn a_success_rate_has_wilsons_interval() {
    let dir = tempfile::tempdir().expect("tmp");
    let sweep = paper_sweep(dir.path(), 20);
    let out = dir.path().join("out");
    let o = wsan(&["batch", s(&sweep), "--out", s(&out)]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).expect("json"))
            .expect("json");
    for p in summary["points"].as_array().expect("points") {
        let rate = p["success_rate"].as_f64().expect("rate");
        let ci = p["success_ci95"].as_array().expect("an interval");
        let (lo, hi) = (ci[0].as_f64().expect("low"), ci[1].as_f64().expect("high"));
        assert!(
            0.0 <= lo && lo <= rate && rate <= hi && hi <= 1.0 && lo < hi,
            "{p}"
        );
    }
    let csv = std::fs::read_to_string(out.join("summary.csv")).expect("csv");
    for row in csv.lines().filter(|l| l.contains(",success,")) {
        let f: Vec<&str> = row.split(',').collect();
        let n = f.len();
        let (lo, hi): (f64, f64) = (
            f[n - 4].parse().expect("low"),
            f[n - 3].parse().expect("high"),
        );
        assert!(lo < hi && hi <= 1.0, "{row}");
    }
    let svg = dir.path().join("s.svg");
    let o = wsan(&[
        "plot",
        s(&out.join("runs.csv")),
        "--x",
        "actors.0.planner",
        "--y",
        "success",
        "--out",
        s(&svg),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(std::fs::read_to_string(&svg)
        .expect("svg")
        .contains("Wilson score interval"));
    // A trace is not a runs.csv.
    let t = common::traced_paper(dir.path(), "t.mcap");
    refused(
        &["plot", s(&t), "--x", "a", "--y", "b", "--out", s(&svg)],
        &["not a runs.csv but an MCAP trace"],
    );
}

/// The default alarm policy hid fires from a fleet, and nothing said how many.
#[test]
fn the_summary_says_how_many_burning_cells_no_actor_heard_of() {
    let dir = tempfile::tempdir().expect("tmp");
    let fleet = std::fs::read_to_string(root().join("configs/fleet.toml")).expect("fleet");
    assert!(fleet.contains("alarm = \"every-cell\""));
    let every = write(dir.path(), "every.toml", &fleet);
    let quiet = write(
        dir.path(),
        "quiet.toml",
        &fleet.replace("alarm = \"every-cell\"", "alarm = \"new-area\""),
    );
    let heard_all = summary(&["run", s(&every), "--json"]);
    assert_eq!(
        heard_all["fleet"]["unheard_cells"], 0,
        "every cell raises its alarm"
    );
    let v = summary(&["run", s(&quiet), "--json"]);
    let unheard = v["fleet"]["unheard_cells"].as_u64().expect("a count");
    assert!(
        unheard > 0,
        "new-area keeps part of a spreading fire quiet: {v}"
    );
    let text = stdout(&wsan(&["run", s(&quiet)]));
    assert!(
        text.contains(&format!("unheard:   {unheard} cell")) && text.contains("\"new-area\""),
        "{text}"
    );
    assert!(!stdout(&wsan(&["run", s(&every)])).contains("unheard:"));
    // runs.csv has it.
    let sweep = write(
        dir.path(),
        "s.toml",
        "scenario = \"quiet.toml\"\nseeds = [5]\n[axes]\n\"sensors.alarm\" = [\"new-area\", \"every-cell\"]\n",
    );
    let out = dir.path().join("o");
    let o = wsan(&["batch", s(&sweep), "--out", s(&out)]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let csv = std::fs::read_to_string(out.join("runs.csv")).expect("runs.csv");
    let header: Vec<&str> = csv.lines().next().expect("header").split(',').collect();
    let col = header
        .iter()
        .position(|h| *h == "unheard_cells")
        .expect("a column");
    let values: Vec<&str> = csv
        .lines()
        .skip(1)
        .map(|r| r.split(',').nth(col).unwrap_or(""))
        .collect();
    assert_eq!(
        values,
        vec![unheard.to_string().as_str(), "0"],
        "seed 5, as the scenario's"
    );
}

/// A 1 GB trace was written without a word.
#[test]
fn a_big_trace_is_warned_of_before_the_run() {
    let dir = tempfile::tempdir().expect("tmp");
    // Every cell could burn and flood the network: estimated at gigabytes, though nothing
    // spreads.
    let p = write(
        dir.path(),
        "big.toml",
        "[grid]\nrows = 60\ncols = 60\n[fire]\nmodel = \"automaton\"\nspread_probability = 0.0\nignitions = [{ cell = [30, 30] }]\n[sensors]\nalarm = \"every-cell\"\n[[actors]]\n",
    );
    let t = dir.path().join("big.mcap");
    let o = wsan(&["run", s(&p), "--trace", s(&t)]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(
        err.contains("wsan: warning: the trace")
            && err.contains("GiB")
            && err.contains("detail = \"first-copies\"")
            && err.contains("new-area"),
        "{err}"
    );
    // A small one is not.
    let t = dir.path().join("small.mcap");
    let o = wsan(&[
        "run",
        s(&root().join("configs/paper-20x20.toml")),
        "--trace",
        s(&t),
    ]);
    assert!(stderr(&o).is_empty(), "{}", stderr(&o));
}

/// The readable summary of a 235-cell fleet run was 235 `extinguished …` lines; the energy
/// summary said when the first sensor died, not where; `replay --topic` printed the summary.
#[test]
fn the_readable_summary_gives_totals_first_and_says_where() {
    let fleet = root().join("configs/fleet.toml");
    let short = stdout(&wsan(&["run", s(&fleet)]));
    let long = stdout(&wsan(&["run", s(&fleet), "-v"]));
    let listed = |t: &str| {
        t.lines()
            .filter(|l| l.trim_start().starts_with("extinguished ["))
            .count()
    };
    assert!(listed(&long) > 5, "-v lists every cell: {long}");
    assert!(listed(&short) <= 5 * 3, "{short}");
    assert!(short.contains("-v lists them"), "{short}");
    let hole = root().join("configs/energy-hole.toml");
    let text = stdout(&wsan(&["run", s(&hole)]));
    let line = text
        .lines()
        .find(|l| l.contains("first death at"))
        .expect("a first death");
    assert!(line.contains("([1, 1]") || line.contains("(["), "{line}");
    let dir = tempfile::tempdir().expect("tmp");
    let t = common::traced_paper(dir.path(), "t.mcap");
    let only = stdout(&wsan(&["replay", s(&t), "--topic", "actors/move"]));
    assert!(!only.contains("end:"), "{only}");
    let with = stdout(&wsan(&[
        "replay",
        s(&t),
        "--topic",
        "actors/move",
        "--summary",
    ]));
    assert!(with.contains("end:"), "{with}");
}
