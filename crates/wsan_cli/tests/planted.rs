//! Files an attacker plants at the names wsan writes, and writers racing for one name: a
//! seeded mix of symbolic links (to files outside the outputs), pipes, folders and regular
//! files at every name `run --trace`, `render`, `plot` and `batch --traces` write, and the
//! same trace written by several processes at once. Whatever is planted, no file outside the
//! outputs changes, no command hangs, and a command either succeeds with whole outputs or
//! says in one line why not (exit 2).

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use common::{root, stderr, wsan};
use rand::{Rng, SeedableRng};

fn s(p: &Path) -> &str {
    p.to_str().expect("utf-8 path")
}

/// Runs wsan with a deadline: a command that blocks (on a pipe, say) fails the test.
fn bounded(args: &[&str]) -> std::process::Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_wsan"))
        .args(args)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("wsan starts");
    let start = Instant::now();
    loop {
        if child.try_wait().expect("wait").is_some() {
            return child.wait_with_output().expect("output");
        }
        if start.elapsed() > Duration::from_secs(60) {
            let _ = child.kill();
            panic!("wsan {args:?} hung");
        }
        std::thread::sleep(Duration::from_millis(5));
    }
}

/// Every file under `dir`, with its bytes (links as their target's name, never followed).
fn snapshot(dir: &Path) -> Vec<(PathBuf, Vec<u8>)> {
    let mut out = Vec::new();
    let mut todo = vec![dir.to_path_buf()];
    while let Some(d) = todo.pop() {
        for e in std::fs::read_dir(&d).expect("dir") {
            let p = e.expect("entry").path();
            let m = std::fs::symlink_metadata(&p).expect("meta");
            if m.file_type().is_symlink() {
                let target = std::fs::read_link(&p).expect("link");
                out.push((p, target.to_string_lossy().into_owned().into_bytes()));
            } else if m.is_dir() {
                todo.push(p);
            } else if m.is_file() {
                out.push((p.clone(), std::fs::read(&p).expect("read")));
            } else {
                out.push((p, b"<special>".to_vec()));
            }
        }
    }
    out.sort();
    out
}

#[derive(Clone, Copy, Debug)]
enum Plant {
    Nothing,
    /// A link to a file outside the outputs.
    LinkOut,
    /// A link to a name that does not exist (outside).
    Dangling,
    Fifo,
    Folder,
    File,
}

const PLANTS: [Plant; 6] = [
    Plant::Nothing,
    Plant::LinkOut,
    Plant::Dangling,
    Plant::Fifo,
    Plant::Folder,
    Plant::File,
];

fn plant(at: &Path, what: Plant, outside: &Path, n: usize) {
    match what {
        Plant::Nothing => {}
        Plant::LinkOut => {
            let victim = outside.join(format!("victim-{n}"));
            std::os::unix::fs::symlink(&victim, at).expect("link");
        }
        Plant::Dangling => {
            std::os::unix::fs::symlink(outside.join(format!("absent-{n}")), at).expect("link")
        }
        Plant::Fifo => {
            let ok = Command::new("mkfifo")
                .arg(at)
                .status()
                .expect("mkfifo")
                .success();
            assert!(ok);
        }
        Plant::Folder => std::fs::create_dir(at).expect("mkdir"),
        Plant::File => std::fs::write(at, b"planted").expect("write"),
    }
}

/// One line and exit 2, or success.
fn sound(o: &std::process::Output, what: &str) -> bool {
    let err = stderr(o);
    match o.status.code() {
        Some(0) => true,
        Some(2) => {
            assert_eq!(err.lines().count(), 1, "{what}: one line, got {err:?}");
            assert!(!err.contains("panicked"), "{what}: {err}");
            false
        }
        other => panic!("{what}: exit {other:?}: {err}"),
    }
}

#[test]
fn nothing_planted_at_an_output_name_changes_a_file_outside_or_hangs() {
    let mut rng = rand::rngs::StdRng::seed_from_u64(20261216);
    let paper = root().join("configs/paper-20x20.toml");
    for case in 0..16 {
        let top = tempfile::tempdir().expect("tmp");
        let outside = top.path().join("outside");
        let out = top.path().join("out");
        std::fs::create_dir_all(&outside).expect("mkdir");
        std::fs::create_dir_all(&out).expect("mkdir");
        for n in 0..40 {
            std::fs::write(outside.join(format!("victim-{n}")), format!("mine {n}"))
                .expect("victim");
        }
        // A trace to draw, written where nothing is planted.
        let good = top.path().join("good.mcap");
        let o = wsan(&["run", s(&paper), "--trace", s(&good)]);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        let sweep = top.path().join("sweep.toml");
        std::fs::write(
            &sweep,
            format!(
                "scenario = \"{}\"\nseeds = 2\n[axes]\n\"actors.0.planner\" = [\"paper\", \"astar\"]\n",
                s(&paper)
            ),
        )
        .expect("sweep");
        let batch = out.join("batch");
        std::fs::create_dir_all(&batch).expect("mkdir");
        // Every name the four commands write, each given a random plant.
        let names: Vec<PathBuf> = [
            "t.mcap",
            "t.mcap.partial",
            "p.png",
            "p.png.partial",
            "g.gif",
            "g.gif.partial",
            "plot.svg",
            "plot.svg.partial",
        ]
        .iter()
        .map(|n| out.join(n))
        .chain(
            [
                ".lock",
                "runs.jsonl",
                "runs.csv",
                "runs.csv.partial",
                "columns.json",
                "summary.json",
                "summary.csv",
                "sweep.json",
                "traces",
            ]
            .iter()
            .map(|n| batch.join(n)),
        )
        .collect();
        let mut planted = Vec::new();
        for (n, name) in names.iter().enumerate() {
            let what = PLANTS[rng.random_range(0..PLANTS.len())];
            plant(name, what, &outside, n);
            planted.push((name.clone(), what));
        }
        if let Some(&(_, Plant::Folder)) = planted.iter().find(|(n, _)| n.ends_with("traces")) {
            let t = batch.join("traces").join("00000000.mcap");
            plant(&t, PLANTS[rng.random_range(1..PLANTS.len())], &outside, 99);
        }
        let before = snapshot(&outside);
        let what = format!("case {case}: {planted:?}");
        let t = out.join("t.mcap");
        if sound(&bounded(&["run", s(&paper), "--trace", s(&t)]), &what) {
            let r = bounded(&["replay", s(&t), "--summary-only"]);
            assert_eq!(r.status.code(), Some(0), "{what}: {}", stderr(&r));
        }
        for (pic, extra) in [("p.png", None), ("g.gif", Some(["--every", "60"]))] {
            let p = out.join(pic);
            let mut args = vec!["render", s(&good), "--out", s(&p)];
            args.extend(extra.iter().flatten());
            if sound(&bounded(&args), &what) {
                assert!(
                    std::fs::symlink_metadata(&p).expect("out").is_file(),
                    "{what}"
                );
            }
        }
        if sound(
            &bounded(&[
                "batch",
                s(&sweep),
                "--out",
                s(&batch),
                "--traces",
                "--jobs",
                "2",
            ]),
            &what,
        ) {
            let csv = batch.join("runs.csv");
            let plot = out.join("plot.svg");
            let text = std::fs::read_to_string(&csv).expect("runs.csv");
            assert_eq!(text.lines().count(), 5, "{what}: a header and four runs");
            sound(
                &bounded(&[
                    "plot",
                    s(&csv),
                    "--x",
                    "actors.0.planner",
                    "--y",
                    "stretch",
                    "--out",
                    s(&plot),
                ]),
                &what,
            );
        }
        assert_eq!(snapshot(&outside), before, "{what}: a file outside changed");
    }
}

/// Two `run --trace same.mcap` at once: one exited 2 ("no such file") and the name was left
/// holding a corrupt trace.
#[test]
fn writers_of_one_trace_each_leave_it_whole() {
    let paper = root().join("configs/paper-20x20.toml");
    for round in 0..3 {
        let dir = tempfile::tempdir().expect("tmp");
        let t = dir.path().join("same.mcap");
        let children: Vec<_> = (0..4)
            .map(|_| {
                Command::new(env!("CARGO_BIN_EXE_wsan"))
                    .args(["run", s(&paper), "--trace", s(&t)])
                    .stdout(Stdio::null())
                    .stderr(Stdio::piped())
                    .spawn()
                    .expect("starts")
            })
            .collect();
        for c in children {
            let o = c.wait_with_output().expect("waits");
            assert_eq!(o.status.code(), Some(0), "round {round}: {}", stderr(&o));
        }
        let v = wsan(&["verify", s(&t)]);
        assert_eq!(v.status.code(), Some(0), "round {round}: {}", stderr(&v));
        let left: Vec<_> = std::fs::read_dir(dir.path())
            .expect("dir")
            .map(|e| e.expect("entry").file_name())
            .collect();
        assert_eq!(
            left,
            vec![std::ffi::OsString::from("same.mcap")],
            "round {round}"
        );
    }
}
