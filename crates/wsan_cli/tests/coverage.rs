//! `wsan coverage` end to end: the paper's (4 − π) r² a cell in both outputs, the positions
//! it writes and reads back, one line with exit code 2 for each bad input, and runs refusing
//! a deployment they do not model yet.

mod common;

use common::{root, stderr, stdout, wsan};

/// The shipped deployments, `configs/deployment/NAME.toml`, each drawn in the README.
const DEPLOYMENTS: [&str; 5] = [
    "paper-grid",
    "triangular",
    "triangular-cover",
    "uniform",
    "poisson",
];

#[test]
fn the_paper_s_grid_leaves_4_minus_pi_r2_a_cell_and_every_key_is_there() {
    let config = root().join("configs/deployment/paper-grid.toml");
    let o = wsan(&["coverage", config.to_str().expect("utf-8"), "--json"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(stdout(&o).trim()).expect("one JSON object");
    for key in [
        "covered",
        "covered_k",
        "uncovered_per_cell_m2",
        "uncovered_per_cell_r2",
        "holes",
        "largest_hole_m2",
        "disconnected_sensors",
    ] {
        assert!(v.get(key).is_some(), "{key} in {v}");
    }
    let per_r2 = v["uncovered_per_cell_r2"].as_f64().expect("a number");
    let want = 4.0 - std::f64::consts::PI;
    assert!((per_r2 - want).abs() < 1e-12, "{per_r2}: exact");
    assert_eq!(v["holes"], 21 * 21);
    assert_eq!(v["disconnected_sensors"], 0);
    assert_eq!(v["covered_k"][1], 0.0);
    let o = wsan(&["coverage", config.to_str().expect("utf-8")]);
    assert!(stdout(&o).contains("(0.8584 r²)"), "{}", stdout(&o));
}

/// The positions written are the deployment's; a `file` deployment of them measures the
/// same coverage.
#[test]
fn positions_written_read_back_to_the_same_coverage() {
    let dir = tempfile::tempdir().expect("tmp");
    let csv = dir.path().join("sensors.csv");
    let config = root().join("configs/deployment/uniform.toml");
    let o = wsan(&[
        "coverage",
        config.to_str().expect("utf-8"),
        "--json",
        "--positions",
        csv.to_str().expect("utf-8"),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let text = std::fs::read_to_string(&csv).expect("positions");
    assert_eq!(text.lines().count(), 401, "a header and 400 sensors");
    let scn = dir.path().join("file.toml");
    std::fs::write(
        &scn,
        "actors = []\n[grid]\nrows = 20\ncols = 20\ncell_size_m = 10.0\n[sensors]\ndeployment = \"file\"\npositions = \"sensors.csv\"\nsensing_range_m = 5.0\n",
    )
    .expect("write");
    let again = wsan(&["coverage", scn.to_str().expect("utf-8"), "--json"]);
    assert_eq!(again.status.code(), Some(0), "{}", stderr(&again));
    let (a, b): (serde_json::Value, serde_json::Value) = (
        serde_json::from_str(stdout(&o).trim()).expect("json"),
        serde_json::from_str(stdout(&again).trim()).expect("json"),
    );
    for key in [
        "covered_k",
        "holes",
        "disconnected_sensors",
        "largest_hole_m2",
    ] {
        assert_eq!(a[key], b[key], "{key}");
    }
}

/// `--seed` draws the deployment a run with that seed stands on: the coverage at a run's
/// start is `wsan coverage --seed`'s, and another seed is another draw.
#[test]
fn a_seed_draws_the_deployment_a_run_of_it_stands_on() {
    let config = root().join("configs/deployment/uniform.toml");
    let config = config.to_str().expect("utf-8");
    let covered = |seed: &str| {
        let o = wsan(&["coverage", config, "--json", "--seed", seed]);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        let v: serde_json::Value = serde_json::from_str(stdout(&o).trim()).expect("json");
        v["covered"].as_f64().expect("a share")
    };
    for seed in ["3", "9"] {
        let o = wsan(&["run", config, "--json", "--seed", seed]);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        let run: serde_json::Value = serde_json::from_str(stdout(&o).trim()).expect("json");
        let start = run["coverage"]["start"]
            .as_f64()
            .expect("the run's coverage");
        assert_eq!(start, covered(seed), "seed {seed}");
    }
    assert_ne!(covered("3"), covered("9"), "another seed, another draw");
    let o = wsan(&["coverage", config, "--seed", "many"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("--seed"), "{}", stderr(&o));
}

#[test]
fn bad_deployments_are_exit_2_in_one_line_and_runs_refuse_what_they_do_not_model() {
    let dir = tempfile::tempdir().expect("tmp");
    std::fs::write(dir.path().join("bad.csv"), "x_m,y_m\n1,2\n3,oops\n").expect("write");
    std::fs::write(dir.path().join("out.csv"), "500,5\n").expect("write");
    let base = "actors = []\n[grid]\nrows = 10\ncols = 10\ncell_size_m = 10.0\n[sensors]\n";
    let cases = [
        (
            "deployment = \"triangular\"\n",
            "missing key 'sensors.spacing_m'",
        ),
        ("deployment = \"uniform\"\ncount = 0\n", "sensors.count"),
        (
            "deployment = \"poisson\"\ndensity_per_km2 = -1\n",
            "sensors.density_per_km2",
        ),
        (
            "deployment = \"grid-centre\"\ncount = 5\n",
            "'sensors.count' does not apply to deployment = \"grid-centre\"",
        ),
        (
            "deployment = \"file\"\npositions = \"bad.csv\"\n",
            "malformed positions bad.csv:3: '3,oops'",
        ),
        (
            "deployment = \"file\"\npositions = \"out.csv\"\n",
            "malformed positions out.csv:1",
        ),
        (
            "deployment = \"file\"\npositions = \"none.csv\"\n",
            "cannot read positions 'none.csv'",
        ),
        ("deployment = \"hexagonal\"\n", "sensors.deployment"),
        ("sensing_range_m = 0\n", "sensors.sensing_range_m"),
        (
            "sensing_range_m = 1e-300\n",
            "invalid value 1e-300 for 'sensors.sensing_range_m' at ",
        ),
    ];
    for (i, (keys, want)) in cases.iter().enumerate() {
        let p = dir.path().join(format!("bad{i}.toml"));
        std::fs::write(&p, format!("{base}{keys}")).expect("write");
        let o = wsan(&["coverage", p.to_str().expect("utf-8")]);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{keys}: {err}");
        assert_eq!(err.lines().count(), 1, "{keys}: {err}");
        assert!(err.contains(want), "{keys}: {err} lacks {want}");
    }
    // A range a run does not model: refused by runs, read by `wsan coverage`.
    let (keys, want) = (
        "sensing_range_m = 330.0\n",
        "sensors.sensing_range_m = 330: runs sense at most 32 cell sides (320 m)",
    );
    let p = dir.path().join("run.toml");
    std::fs::write(&p, format!("{base}{keys}")).expect("write");
    let o = wsan(&["run", p.to_str().expect("utf-8")]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{keys}: {err}");
    assert_eq!(err.lines().count(), 1, "{keys}: {err}");
    assert!(err.contains(want), "{keys}: {err} lacks {want}");
    let o = wsan(&["coverage", p.to_str().expect("utf-8")]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "coverage reads it: {}",
        stderr(&o)
    );
    // A cell side below a millimetre is refused; a range beyond the domain (its square
    // overflowing) covers it all, and so does the shortest a scenario may give to nothing.
    let p = dir.path().join("tiny.toml");
    std::fs::write(&p, base.replace("cell_size_m = 10.0", "cell_size_m = 1e-4")).expect("write");
    let o = wsan(&["coverage", p.to_str().expect("utf-8")]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("grid.cell_size_m") && err.contains("from 1e-3 to 1e12"),
        "{err}"
    );
    for (range, want) in [("1e300", 1.0), ("1e-6", 0.0)] {
        let p = dir.path().join("extreme.toml");
        std::fs::write(&p, format!("{base}sensing_range_m = {range}\n")).expect("write");
        let o = wsan(&["coverage", p.to_str().expect("utf-8"), "--json"]);
        assert_eq!(o.status.code(), Some(0), "{range}: {}", stderr(&o));
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).expect("json");
        for k in 0..3 {
            let got = v["covered_k"][k].as_f64().expect("a number, not null");
            assert!((got - want).abs() < 1e-9, "{range}: {v}");
        }
        assert!(
            v["uncovered_per_cell_r2"].as_f64().is_some(),
            "{range}: {v}"
        );
    }
}

/// A run that names its deployment reports coverage as its sensors burn: on the paper's
/// grid every death takes a whole disc, so the share at the end is the start's times the
/// sensors left, and the times it fell below 90% and 50% agree with it. The same scenario
/// without the key gives the same summary without `coverage`.
#[test]
fn a_named_deployment_s_run_reports_coverage_as_sensors_die() {
    let dir = tempfile::tempdir().expect("tmp");
    let base = "seed = 3\nactors = []\n[grid]\nrows = 24\ncols = 24\ncell_size_m = 10.0\n\
                [fire]\nmodel = \"automaton\"\nfuel_density = 1.0\nspread_s = 60.0\n\
                spread_probability = 0.6\nburn_s = 600.0\n\
                ignitions = [{ cell = [12, 12], at_s = 0.0 }]\n\
                [sensors]\nsurvive_burning_s = 30.0\n[run]\nuntil_s = 7200.0\n";
    let named = base.replace("[sensors]\n", "[sensors]\ndeployment = \"grid-centre\"\n");
    let trace = dir.path().join("named.mcap");
    let run = |text: &str, name: &str, extra: &[&str]| {
        let path = dir.path().join(name);
        std::fs::write(&path, text).expect("write");
        let mut args = vec!["run", path.to_str().expect("utf-8"), "--json"];
        args.extend_from_slice(extra);
        let o = wsan(&args);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        serde_json::from_str::<serde_json::Value>(stdout(&o).trim()).expect("JSON")
    };
    let mut with = run(
        &named,
        "named.toml",
        &["--trace", trace.to_str().expect("utf-8")],
    );
    let without = run(base, "plain.toml", &[]);
    // The trace alone gives the same coverage back (replay rebuilds the summary from it).
    let o = wsan(&["replay", trace.to_str().expect("utf-8"), "--json"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let replayed: serde_json::Value = serde_json::from_str(stdout(&o).trim()).expect("JSON");
    assert_eq!(replayed["coverage"], with["coverage"]);
    let c = with["coverage"].clone();
    assert_eq!(c["deployment"], "grid-centre");
    assert_eq!(c["sensing_range_m"], 5.0);
    let (start, end) = (
        c["start"].as_f64().expect("start"),
        c["end"].as_f64().expect("end"),
    );
    assert!((start - std::f64::consts::PI / 4.0).abs() < 3e-4, "{start}");
    let dead = with["sensors_dead"].as_u64().expect("dead");
    assert!(dead > 288, "more than half the sensors burn: {dead}");
    let left = (576 - dead) as f64 / 576.0;
    assert!(
        (end - start * left).abs() < 1e-9,
        "{end} against {}",
        start * left
    );
    assert_eq!(c["below_90_ns"], 0, "the paper's grid starts at 78.5%");
    let below_50 = c["below_50_ns"].as_u64().expect("it fell below 50%");
    assert!(below_50 > 0 && below_50 <= with["end_ns"].as_u64().expect("end"));
    // `/sensors/coverage`: the share at the start, then after every death, each time one
    // sensor fewer, never more covered, ending at the summary's end.
    let tr = wsan_trace::read(&std::fs::read(&trace).expect("trace")).expect("valid");
    let mut shares = Vec::new();
    let mut deaths = Vec::new();
    for m in &tr.messages {
        match m.topic {
            wsan_trace::Topic::Coverage => {
                let c: wsan_trace::topics::CoverageMsg =
                    wsan_trace::topics::parse(m).expect("coverage");
                shares.push((m.time_ns, c.covered, c.sensors_alive));
            }
            wsan_trace::Topic::SensorDied => deaths.push(m.time_ns),
            _ => {}
        }
    }
    assert_eq!(shares.len() as u64, dead + 1);
    assert_eq!(shares[0], (0, start, 576));
    assert_eq!(shares.last().map(|s| s.1), Some(end));
    for (k, w) in shares.windows(2).enumerate() {
        assert_eq!(w[1].0, deaths[k], "each follows its death");
        assert!(w[1].1 <= w[0].1 && w[1].2 + 1 == w[0].2, "{w:?}");
    }
    // The scene shows the live sensors where they stand: all at the start, the survivors at
    // the end (the scene's y runs up from the bottom row).
    let sensors: Vec<(u64, Vec<serde_json::Value>)> = tr
        .messages
        .iter()
        .filter(|m| m.topic == wsan_trace::Topic::ViewScene)
        .filter_map(|m| {
            let v: serde_json::Value = serde_json::from_slice(&m.data).expect("json");
            let e = v["entities"]
                .as_array()?
                .iter()
                .find(|e| e["id"] == "sensors")?;
            Some((m.time_ns, e["spheres"].as_array()?.clone()))
        })
        .collect();
    assert_eq!(sensors[0].0, 0);
    assert_eq!(sensors[0].1.len(), 576);
    let p = &sensors[0].1[0]["pose"]["position"];
    assert_eq!(
        (p["x"].as_f64(), p["y"].as_f64()),
        (Some(5.0), Some(235.0)),
        "(1, 1)'s centre"
    );
    assert_eq!(sensors.last().map(|s| s.1.len() as u64), Some(576 - dead));
    assert!(sensors.windows(2).all(|w| w[1].1.len() < w[0].1.len()));
    let o = wsan(&["verify", trace.to_str().expect("utf-8")]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    with.as_object_mut().expect("object").remove("coverage");
    assert_eq!(with, without);
    assert!(without.get("coverage").is_none());
    // A run that names no deployment measures no coverage: its trace has none.
    let plain = dir.path().join("plain.mcap");
    run(
        base,
        "plain.toml",
        &["--trace", plain.to_str().expect("utf-8")],
    );
    let tr = wsan_trace::read(&std::fs::read(&plain).expect("trace")).expect("valid");
    assert!(tr
        .messages
        .iter()
        .all(|m| m.topic != wsan_trace::Topic::Coverage));
}

/// `--out` draws the deployment: in a PNG of a random deployment the share of the forest's
/// pixels shaded is the share `wsan coverage` finds uncovered; an SVG of every shipped one
/// cuts one disc a sensor out of its shading; a picture it cannot write is one line and
/// exit 2.
#[test]
fn the_deployment_picture_shades_what_the_numbers_call_uncovered() {
    use wsan_trace::view::colour;
    let dir = tempfile::tempdir().expect("tmp");
    for name in DEPLOYMENTS {
        let config = root().join(format!("configs/deployment/{name}.toml"));
        let config = config.to_str().expect("utf-8");
        let png = dir.path().join(format!("{name}.png"));
        // The random ones large enough that the discs' outlines (at most 1.5 px) take few
        // of the pixels.
        let random = matches!(name, "uniform" | "poisson");
        let size: u32 = if random { 4000 } else { 800 };
        let o = wsan(&[
            "coverage",
            config,
            "--json",
            "--out",
            png.to_str().expect("utf-8"),
            "--size",
            &size.to_string(),
        ]);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        let v: serde_json::Value = serde_json::from_str(stdout(&o).trim()).expect("JSON");
        let uncovered = 1.0 - v["covered"].as_f64().expect("covered");
        let p = resvg::tiny_skia::Pixmap::decode_png(&std::fs::read(&png).expect("png"))
            .expect("a PNG");
        assert_eq!(p.width(), size);
        let geo = wsan_view::picture::Geometry::new(20, 20, size);
        // Inside the grid, fuel is drawn plain where sensed and in one other colour where
        // not; outlines, dots and grid lines are neither and are left out.
        let fuel = [colour::FUEL[0], colour::FUEL[1], colour::FUEL[2]];
        let mut counts = std::collections::BTreeMap::new();
        let side = geo.cell * 20.0;
        for y in (geo.gy as u32 + 1)..((geo.gy + side) as u32) {
            for x in (geo.gx as u32 + 1)..((geo.gx + side) as u32) {
                let c = p.pixel(x, y).expect("inside");
                *counts.entry([c.red(), c.green(), c.blue()]).or_insert(0u64) += 1;
            }
        }
        let plain = counts.get(&fuel).copied().unwrap_or(0);
        let shaded = counts
            .iter()
            .filter(|(c, _)| **c != fuel)
            .map(|(_, n)| *n)
            .max()
            .unwrap_or(0);
        let share = shaded as f64 / (shaded + plain) as f64;
        // The grid lines run through the paper's grid's holes (and near the lattice's): a
        // pixel under a line is left out, so only the random deployments, whose holes fall
        // anywhere, compare shares.
        if !random {
            assert!(shaded > 0 && plain > 0, "{name}");
        } else {
            assert!(
                (share - uncovered).abs() < 0.02,
                "{name}: {share} shaded, {uncovered} uncovered"
            );
        }
        let svg = dir.path().join(format!("{name}.svg"));
        let o = wsan(&[
            "coverage",
            config,
            "--out",
            svg.to_str().expect("utf-8"),
            "--size",
            "300",
        ]);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        let text = std::fs::read_to_string(&svg).expect("svg");
        let mask = text
            .split("<mask id=\"uncovered\"")
            .nth(1)
            .and_then(|m| m.split("</mask>").next())
            .expect("a mask");
        assert_eq!(
            mask.matches("<circle").count() as u64,
            v["sensors"].as_u64().expect("sensors")
        );
    }
    let config = root().join("configs/deployment/uniform.toml");
    let gif = dir.path().join("x.gif");
    let o = wsan(&[
        "coverage",
        config.to_str().expect("utf-8"),
        "--out",
        gif.to_str().expect("utf-8"),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("expected .png or .svg"),
        "{}",
        stderr(&o)
    );
    assert_eq!(stderr(&o).trim().lines().count(), 1);
    assert!(!gif.exists());
    let png = dir.path().join("small.png");
    let csv = dir.path().join("small.csv");
    let o = wsan(&[
        "coverage",
        config.to_str().expect("utf-8"),
        "--positions",
        csv.to_str().expect("utf-8"),
        "--out",
        png.to_str().expect("utf-8"),
        "--size",
        "50",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("--size 50 (expected 120 to 8192 pixels)"),
        "{}",
        stderr(&o)
    );
    assert!(
        !png.exists() && !csv.exists(),
        "nothing written before the flags are checked"
    );
}

/// The README's deployment pictures are what `wsan coverage --out` draws of the shipped
/// deployments, byte for byte; `WSAN_BLESS=1` redraws them.
#[test]
fn the_readme_s_deployment_pictures_are_what_coverage_draws() {
    let dir = tempfile::tempdir().expect("tmp");
    let readme = std::fs::read_to_string(root().join("README.md")).expect("README");
    for name in DEPLOYMENTS {
        let config = root().join(format!("configs/deployment/{name}.toml"));
        let out = dir.path().join(format!("{name}.png"));
        let o = wsan(&[
            "coverage",
            config.to_str().expect("utf-8"),
            "--out",
            out.to_str().expect("utf-8"),
            "--size",
            "400",
        ]);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        let drawn = std::fs::read(&out).expect("drawn");
        let committed = root().join(format!("docs/deployment-{name}.png"));
        if std::env::var_os("WSAN_BLESS").is_some() {
            std::fs::write(&committed, &drawn).expect("bless");
        }
        assert!(
            readme.contains(&format!("docs/deployment-{name}.png")),
            "the README shows it"
        );
        assert!(
            std::fs::read(&committed).ok().as_deref() == Some(&drawn[..]),
            "docs/deployment-{name}.png is stale: rerun with WSAN_BLESS=1"
        );
    }
}

/// A deployment that puts no sensor on the domain (a lattice wider than it) is measured and
/// run: nothing covered (0, not −0), and the fire that burns unheard is put down to no
/// sensor sensing it rather than to the alarm policy.
#[test]
fn a_deployment_of_no_sensor_covers_nothing_and_says_why_the_fire_went_unheard() {
    let dir = tempfile::tempdir().expect("tmp");
    let p = dir.path().join("empty.toml");
    std::fs::write(
        &p,
        "[grid]\nrows = 20\ncols = 20\ncell_size_m = 10.0\n[fire]\nmodel = \"none\"\nignitions = [{ cell = [5, 5] }]\n[sensors]\ndeployment = \"triangular\"\nspacing_m = 500.0\n",
    )
    .expect("write");
    let p = p.to_str().expect("utf-8");
    let o = wsan(&["coverage", p, "--json"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let text = stdout(&o);
    assert!(!text.contains("-0"), "{text}");
    let v: serde_json::Value = serde_json::from_str(text.trim()).expect("json");
    assert_eq!(
        (v["sensors"].as_u64(), v["covered"].as_f64()),
        (Some(0), Some(0.0))
    );
    let o = wsan(&["run", p, "--json"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let text = stdout(&o);
    let v: serde_json::Value = serde_json::from_str(text.trim()).expect("json");
    assert_eq!(
        v["coverage"]["start"].to_string(),
        "0.0",
        "{}",
        v["coverage"]
    );
    assert_eq!(v["coverage"]["undetected_cells"], 1, "{}", v["coverage"]);
    let o = wsan(&["run", p]);
    let text = stdout(&o);
    assert!(!text.contains("-0.00%"), "{text}");
    assert!(
        text.contains("raised no alarm an actor heard (no live sensor sensed it)"),
        "{text}"
    );
}

/// Files a scenario names read the same saved with the byte-order mark some editors put
/// first (a positions file, a map), and a position written -0 stands at 0.
#[test]
fn files_saved_with_a_byte_order_mark_read_as_without() {
    let dir = tempfile::tempdir().expect("tmp");
    let d = dir.path();
    let map = std::fs::read_to_string(root().join("configs/maps/arena.map")).expect("map");
    let arena = std::fs::read_to_string(root().join("configs/arena.toml")).expect("arena");
    std::fs::create_dir(d.join("maps")).expect("mkdir");
    let mut runs = Vec::new();
    for (name, bom) in [("plain", ""), ("marked", "\u{feff}")] {
        std::fs::write(d.join(format!("maps/{name}.map")), format!("{bom}{map}")).expect("write");
        let p = d.join(format!("{name}.toml"));
        std::fs::write(
            &p,
            arena.replace("maps/arena.map", &format!("maps/{name}.map")),
        )
        .expect("write");
        let o = wsan(&["run", p.to_str().expect("utf-8"), "--json"]);
        assert_eq!(o.status.code(), Some(0), "{name}: {}", stderr(&o));
        runs.push(stdout(&o));
    }
    assert_eq!(runs[0], runs[1]);
    let base = "actors = []\n[grid]\nrows = 10\ncols = 10\ncell_size_m = 10.0\n[sensors]\ndeployment = \"file\"\npositions = \"p.csv\"\n";
    let mut read = Vec::new();
    for (bom, zero) in [("", "0"), ("\u{feff}", "-0")] {
        std::fs::write(d.join("p.csv"), format!("{bom}x_m,y_m\n1.5,2\n{zero},7\n")).expect("write");
        let p = d.join("s.toml");
        std::fs::write(&p, base).expect("write");
        let out = d.join("out.csv");
        let o = wsan(&[
            "coverage",
            p.to_str().expect("utf-8"),
            "--json",
            "--positions",
            out.to_str().expect("utf-8"),
        ]);
        assert_eq!(o.status.code(), Some(0), "{bom:?}: {}", stderr(&o));
        read.push((
            stdout(&o),
            std::fs::read_to_string(&out).expect("positions"),
        ));
    }
    assert_eq!(read[0], read[1]);
    assert_eq!(read[0].1, "x_m,y_m\n1.5,2\n0,7\n");
}

/// A range far beyond the domain covers it all and prints in a line, not in 301 digits.
#[test]
fn a_range_beyond_any_domain_covers_it_all_and_prints_short() {
    let dir = tempfile::tempdir().expect("tmp");
    let p = dir.path().join("wide.toml");
    std::fs::write(
        &p,
        "[grid]\nrows = 20\ncols = 20\ncell_size_m = 10.0\n[sensors]\ndeployment = \"triangular\"\nspacing_m = 30.0\nsensing_range_m = 1e300\n",
    )
    .expect("write");
    let o = wsan(&["coverage", p.to_str().expect("utf-8")]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let text = stdout(&o);
    let first = text.lines().next().unwrap_or_default();
    assert!(
        first.contains("sensing range 1e300 m, radio range"),
        "{first}"
    );
    assert!(first.contains("cells of 10 m"), "{first}");
    assert!(text.contains("100.000%, 100.000%, 100.000%"), "{text}");
}
