//! A seeded scenario-mutation fuzz test: thousands of mutants of every shipped scenario, run
//! in-process through the whole command line under a small budget. Each must end in exit 0
//! with a summary that keeps its invariants, or exit 2 with one line — never a panic.

use std::path::PathBuf;

use rand::{Rng, SeedableRng};

/// Values that have broken simulators: zero, negative, tiny, huge, past the clock, not a
/// number, the wrong type.
const EXTREMES: &[&str] = &[
    "0",
    "-1",
    "1e-300",
    "1e300",
    "9.3e9",
    "9.1e9",
    "nan",
    "inf",
    "-inf",
    "4294967296",
    "18446744073709551615",
    "1e11",
    "0.5",
    "1",
    "\"x\"",
    "true",
    "[]",
    "{}",
    "[[1, 2, 3]]",
    "[0, 0]",
    "[[4097, 1]]",
    "\"automaton\"",
    "\"radial\"",
    "\"every-cell\"",
    "4096",
    "1500.0",
];

fn mutate(text: &str, rng: &mut rand::rngs::StdRng) -> String {
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    if lines.is_empty() {
        return String::new();
    }
    let n = lines.len();
    match rng.random_range(0..7) {
        // A value replaced by an extreme one.
        0..=2 => {
            let i = rng.random_range(0..n);
            if let Some((k, _)) = lines[i].split_once('=') {
                let v = EXTREMES[rng.random_range(0..EXTREMES.len())];
                lines[i] = format!("{}= {v}", k);
            }
        }
        // A line dropped or doubled.
        3 => {
            lines.remove(rng.random_range(0..n));
        }
        4 => {
            let i = rng.random_range(0..n);
            let l = lines[i].clone();
            lines.insert(i, l);
        }
        // A key misspelt.
        5 => {
            let i = rng.random_range(0..n);
            if let Some(p) = lines[i].find(" =") {
                lines[i].insert(p, 'x');
            }
        }
        // The file cut short anywhere.
        _ => {
            let joined = lines.join("\n");
            let mut cut = rng.random_range(0..=joined.len());
            while !joined.is_char_boundary(cut) {
                cut -= 1;
            }
            return joined[..cut].to_string();
        }
    }
    lines.join("\n") + "\n"
}

fn configs() -> Vec<PathBuf> {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../configs");
    let mut v: Vec<PathBuf> = std::fs::read_dir(&root)
        .expect("configs")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    v.sort();
    v
}

fn check_summary(v: &serde_json::Value, what: &str) {
    let end = v["end_ns"].as_u64().expect("end_ns");
    let fire = &v["fire"];
    let n = |x: &serde_json::Value| x.as_u64().expect("a count");
    assert!(
        n(&fire["burned_cells"]) >= n(&fire["extinguished_cells"]) + n(&fire["burned_out_cells"]),
        "{what}: {fire}"
    );
    assert_eq!(
        n(&fire["burned_cells"]),
        n(&fire["extinguished_cells"]) + n(&fire["burned_out_cells"]) + n(&fire["burning_at_end"]),
        "{what}: {fire}"
    );
    let m = &v["messages"];
    assert!(n(&m["duplicates"]) <= n(&m["delivered"]), "{what}: {m}");
    for ig in fire["ignitions"].as_array().expect("list") {
        assert!(n(&ig["time_ns"]) <= end, "{what}: ignition after the end");
    }
    for a in v["actors"].as_array().expect("list") {
        let path = a["path"].as_array().expect("path");
        assert_eq!(path.len() as u64, n(&a["moves"]) + 1, "{what}");
        let mut last = 0;
        for e in a["extinguished"].as_array().expect("list") {
            let t = n(&e["time_ns"]);
            assert!(t >= last && t <= end, "{what}: put out at {t}, end {end}");
            last = t;
        }
        if let Some(r) = a["returned_ns"].as_u64() {
            assert!(
                r <= end && r >= last,
                "{what}: returned {r}, last put out {last}, end {end}"
            );
        }
    }
}

#[test]
fn thousands_of_mutants_end_in_a_result_or_one_line() {
    let dir = tempfile::tempdir().expect("tmp");
    let mut rng = rand::rngs::StdRng::seed_from_u64(20261214);
    let per_config = 500;
    // Mutants sit beside a copy of the configs' maps, so `grid.map` still resolves.
    let maps = dir.path().join("maps");
    std::fs::create_dir_all(&maps).expect("maps");
    let mut mutants = Vec::new();
    for config in configs() {
        let text = std::fs::read_to_string(&config).expect("config");
        let _ = std::fs::copy(
            config.parent().expect("dir").join("maps/arena.map"),
            maps.join("arena.map"),
        );
        for i in 0..per_config {
            let mut m = mutate(&text, &mut rng);
            if rng.random_bool(0.3) {
                m = mutate(&m, &mut rng);
            }
            mutants.push((format!("{} mutant {i}", config.display()), m));
        }
    }
    // Two workers share the mutants (each run is single-threaded and on its own thread).
    let outcomes: Vec<[usize; 2]> = std::thread::scope(|s| {
        let workers: Vec<_> = (0..2)
            .map(|w| {
                let (dir, mutants) = (dir.path(), &mutants);
                s.spawn(move || {
                    let mut counts = [0usize; 2];
                    let p = dir.join(format!("mutant-{w}.toml"));
                    for (what, m) in mutants.iter().skip(w).step_by(2) {
                        std::fs::write(&p, m).expect("write");
                        let (mut out, mut err) = (Vec::new(), Vec::new());
                        let args = [
                            "wsan",
                            "--max-memory",
                            "256M",
                            "--max-deliveries",
                            "3e6",
                            "run",
                            p.to_str().expect("utf-8"),
                            "--json",
                        ];
                        let code = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                            wsan_cli::main_with(args, &mut out, &mut err)
                        }))
                        .unwrap_or_else(|_| panic!("{what} panicked:\n{m}"));
                        let err = String::from_utf8_lossy(&err);
                        match code {
                            0 => {
                                let v: serde_json::Value = serde_json::from_slice(&out)
                                    .unwrap_or_else(|e| panic!("{what}: {e}"));
                                check_summary(&v, what);
                                counts[0] += 1;
                            }
                            2 => {
                                assert_eq!(
                                    err.lines().count(),
                                    1,
                                    "{what}: one line, got {err:?}\n{m}"
                                );
                                assert!(
                                    err.starts_with("wsan: error: ") && !err.contains('\u{1b}'),
                                    "{what}: {err}"
                                );
                                counts[1] += 1;
                            }
                            c => panic!("{what}: exit {c}: {err}\n{m}"),
                        }
                    }
                    counts
                })
            })
            .collect();
        workers
            .into_iter()
            .map(|w| w.join().expect("a worker"))
            .collect()
    });
    let (ran, refused) = (
        outcomes[0][0] + outcomes[1][0],
        outcomes[0][1] + outcomes[1][1],
    );
    eprintln!("mutants: {ran} ran to a result, {refused} refused in one line");
    assert_eq!(ran + refused, mutants.len());
    assert!(ran > 200 && refused > 200, "{ran} ran, {refused} refused");
}
