//! `wsan fire-behaviour` end to end: BehavePlus's numbers in both outputs, and one line
//! with exit code 2 for each bad input.

mod common;

use common::{stderr, stdout, wsan};

/// GS4 at the moistures 6, 7, 8, 60 and 90% with 5 mph at midflame blowing upslope on a
/// 30% slope: BehavePlus's engine gives a head rate of 34.011429 ch/h (its own test suite's
/// ellipse, b + c after an hour: 17.824253 + 16.187176 chains).
#[test]
fn json_gives_behaveplus_s_head_rate_and_every_key() {
    let slope = 0.30f64.atan().to_degrees().to_string();
    let o = wsan(&[
        "fire-behaviour",
        "--fuel-model",
        "124",
        "--moisture",
        "0.06,0.07,0.08,0.60,0.90",
        "--wind-mps",
        "2.2352",
        "--slope-deg",
        &slope,
        "--json",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(stdout(&o).trim()).expect("one JSON object");
    let ch = v["head_ros_ch_per_h"].as_f64().expect("a number");
    assert!((ch - 34.011429).abs() / 34.011429 < 1e-3, "{ch}");
    let m = v["head_ros_m_per_min"].as_f64().expect("a number");
    assert!((m * 60.0 / 20.1168 - ch).abs() < 1e-9);
    for key in [
        "head_ros_m_per_min",
        "backing_ros_m_per_min",
        "flanking_ros_m_per_min",
        "lb_ratio",
        "fireline_intensity_kw_per_m",
        "flame_length_m",
    ] {
        assert!(
            v[key].as_f64().is_some_and(|x| x > 0.0),
            "{key}: {}",
            v[key]
        );
    }
    assert_eq!(v["fuel_model"], "GS4");
    assert_eq!(v["burns"], true);
}

#[test]
fn text_names_the_model_and_non_burnable_fuel_says_so() {
    let o = wsan(&[
        "fire-behaviour",
        "--fuel-model",
        "gr2",
        "--moisture",
        "0.06,0.07,0.08,0.6,0.9",
        "--wind-mps",
        "3",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let text = stdout(&o);
    assert!(
        text.starts_with("GR2 (102, Low load, dry climate grass)"),
        "{text}"
    );
    assert!(
        text.contains("head rate of spread") && text.contains("ch/h"),
        "{text}"
    );
    let o = wsan(&[
        "fire-behaviour",
        "--fuel-model",
        "NB9",
        "--moisture",
        "0.06,0.07,0.08,0.6,0.9",
        "--json",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(stdout(&o).trim()).expect("one JSON object");
    assert_eq!(v["burns"], false);
    assert_eq!(v["head_ros_m_per_min"], 0.0);
}

#[test]
fn bad_inputs_are_exit_2_with_one_line() {
    let m = "0.06,0.07,0.08,0.6,0.9";
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (
            vec!["--fuel-model", "GR10", "--moisture", m],
            "unknown fuel model 'GR10'",
        ),
        (
            vec!["--fuel-model", "GR2", "--moisture", "6,7,8,60,90"],
            "moistures are fractions",
        ),
        (
            vec!["--fuel-model", "GR2", "--moisture", "0.06,0.07"],
            "2 values",
        ),
        (
            vec!["--fuel-model", "GR2", "--moisture", "0.06,x,0.08,0.6,0.9"],
            "'x' is not a number",
        ),
        (
            vec!["--fuel-model", "GR2", "--moisture", m, "--wind-mps", "-1"],
            "invalid --wind-mps -1",
        ),
        (
            vec!["--fuel-model", "GR2", "--moisture", m, "--slope-deg", "90"],
            "invalid --slope-deg 90",
        ),
        (vec!["--fuel-model", "GR2"], "--moisture"),
    ];
    for (args, want) in cases {
        let mut all = vec!["fire-behaviour"];
        all.extend(args.iter().copied());
        let o = wsan(&all);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{all:?}: {err}");
        assert_eq!(err.lines().count(), 1, "{all:?}: {err}");
        assert!(err.contains(want), "{all:?}: {err} lacks {want}");
    }
}

/// Every Rothermel scenario shipped in configs/fire/ runs, the same twice, and its fire
/// spreads from the ignition.
#[test]
fn the_shipped_rothermel_fires_run_and_spread() {
    let fires = common::files("configs/fire", "toml");
    assert!(fires.len() >= 3, "{fires:?}");
    for f in fires {
        let p = f.to_str().expect("utf-8");
        let a = wsan(&["run", p, "--json"]);
        assert_eq!(a.status.code(), Some(0), "{p}: {}", stderr(&a));
        assert_eq!(stdout(&a), stdout(&wsan(&["run", p, "--json"])), "{p}");
        let v: serde_json::Value = serde_json::from_str(stdout(&a).trim()).expect("JSON");
        let burned = v["fire"]["burned_cells"].as_u64().expect("burned cells");
        assert!(burned > 1, "{p}: {burned} cells burned");
    }
}

/// Each scenario text, written in `dir` and run, is refused in one line with exit 2 naming
/// what its case wants.
fn runs_refuse(dir: &std::path::Path, cases: &[(String, &str)]) {
    for (i, (text, want)) in cases.iter().enumerate() {
        let p = dir.join(format!("bad{i}.toml"));
        std::fs::write(&p, text).expect("write");
        let o = wsan(&["run", p.to_str().expect("utf-8")]);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{text}: {err}");
        assert_eq!(err.lines().count(), 1, "{text}: {err}");
        assert!(err.contains(want), "{text}: {err} lacks {want}");
    }
}

#[test]
fn a_bad_rothermel_scenario_is_exit_2_naming_the_key() {
    let dir = tempfile::tempdir().expect("temp dir");
    let base = "[grid]\nrows = 10\ncols = 10\n[fire]\nmodel = \"rothermel\"\nignitions = [{ cell = [5, 5] }]\n";
    let m =
        "moisture = { d1h = 0.06, d10h = 0.07, d100h = 0.08, live_herb = 0.6, live_woody = 0.9 }\n";
    let cases = [
        (format!("{base}{m}"), "missing key 'fire.fuel_model'"),
        (format!("{base}fuel_model = \"GR2\"\n"), "missing key 'fire.moisture'"),
        (format!("{base}{m}fuel_model = \"XX9\"\n"), "unknown fuel model \"XX9\""),
        (format!("{base}{m}fuel_model = 100\n"), "unknown fuel model 100"),
        (
            format!("{base}fuel_model = 102\nmoisture = {{ d1h = 6.0, d10h = 0.07, d100h = 0.08, live_herb = 0.6, live_woody = 0.9 }}\n"),
            "fire.moisture.d1h",
        ),
        (format!("{base}{m}fuel_model = \"GR2\"\nwind = {{ to_deg = 0.0, strength = 0.5 }}\n"), "'fire.wind.strength' does not apply"),
        (format!("{base}{m}fuel_model = \"GR2\"\nwind = {{ to_deg = 0.0 }}\n"), "missing key 'fire.wind.speed_mps'"),
        (format!("{base}{m}fuel_model = \"GR2\"\nslope_deg = 90.0\n"), "fire.slope_deg"),
        (format!("{base}{m}fuel_model = \"GR2\"\nspread_s = 10.0\n"), "'fire.spread_s' does not apply to model = \"rothermel\""),
    ];
    runs_refuse(dir.path(), &cases);
}

/// Raster and Alexandridis mistakes are one line, exit 2, naming the file, line or key.
#[test]
fn a_bad_raster_or_alexandridis_scenario_is_exit_2_in_one_line() {
    let dir = tempfile::tempdir().expect("temp dir");
    let header = "ncols 10\nnrows 10\nxllcorner 0\nyllcorner 0\ncellsize 10\n";
    let row = |v: &str| format!("{}\n", [v; 10].join(" "));
    let good: String = format!("{header}{}", row("100").repeat(10));
    let files = [
        ("short.asc", format!("{header}{}", row("100").repeat(9))),
        (
            "word.asc",
            format!("{header}{}1 2 x\n", row("100").repeat(9)),
        ),
        ("classes.asc", format!("{header}{}", row("7").repeat(10))),
        ("good.asc", good),
    ];
    for (name, text) in &files {
        std::fs::write(dir.path().join(name), text).expect("write");
    }
    let r = "[grid]\nrows = 10\ncols = 10\n[fire]\nmodel = \"rothermel\"\nmoisture = { d1h = 0.06, d10h = 0.07, d100h = 0.08, live_herb = 0.6, live_woody = 0.9 }\nignitions = [{ cell = [5, 5] }]\n";
    let a = "[grid]\nrows = 10\ncols = 10\n[fire]\nmodel = \"alexandridis\"\nignitions = [{ cell = [5, 5] }]\n";
    let cases = [
        (
            format!("{r}fuel_map = \"short.asc\"\n"),
            "malformed fuel map short.asc:14: 90 values, fewer than the 100",
        ),
        (
            format!("{r}fuel_map = \"missing.asc\"\n"),
            "cannot read fuel map 'missing.asc'",
        ),
        (
            format!("{r}fuel_model = \"GR2\"\nelevation_map = \"word.asc\"\n"),
            "malformed elevation map word.asc:15: expected a number, found 'x'",
        ),
        (
            format!("{r}fuel_map = \"good.asc\"\nfuel_model = \"GR2\"\n"),
            "'fire.fuel_model' cannot be combined with 'fire.fuel_map'",
        ),
        (
            format!("{r}fuel_map = \"good.asc\"\n"),
            "fuel map 'good.asc' holds 100 at [1, 1], not a fuel model number",
        ),
        (
            format!("{r}fuel_model = \"GR2\"\nelevation_map = \"good.asc\"\nslope_deg = 5.0\n"),
            "'fire.slope_deg' cannot be combined with 'fire.elevation_map'",
        ),
        (
            format!("{a}vegetation_map = \"classes.asc\"\n"),
            "vegetation map 'classes.asc' holds 7 at [1, 1]",
        ),
        (
            format!("{a}density = \"dense\"\ndensity_map = \"good.asc\"\n"),
            "'fire.density' cannot be combined with 'fire.density_map'",
        ),
        (format!("{a}vegetation = \"oak\"\n"), "fire.vegetation"),
        (format!("{a}step_s = 0\n"), "fire.step_s"),
        (
            format!("{a}wind = {{ to_deg = 0.0, strength = 0.5 }}\n"),
            "'fire.wind.strength' does not apply to model = \"alexandridis\"",
        ),
        (
            format!("{a}fuel_model = \"GR2\"\n"),
            "'fire.fuel_model' does not apply to model = \"alexandridis\"",
        ),
        (
            format!("{r}fuel_model = \"GR2\"\nstep_s = 30\n"),
            "'fire.step_s' does not apply to model = \"rothermel\"",
        ),
    ];
    runs_refuse(dir.path(), &cases);
}

/// A trace of a run on rasters holds them: it verifies from the trace alone, moved away
/// from the scenario and its rasters.
#[test]
fn a_raster_run_verifies_from_its_trace_alone() {
    let dir = tempfile::tempdir().expect("temp dir");
    let trace = dir.path().join("alex.mcap");
    let config = common::root().join("configs/fire/alexandridis-hill.toml");
    let o = wsan(&[
        "run",
        config.to_str().expect("utf-8"),
        "--trace",
        trace.to_str().expect("utf-8"),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(stdout(&o).contains("cells burned"), "{}", stdout(&o));
    let o = wsan(&["verify", trace.to_str().expect("utf-8")]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(stdout(&o).contains("match a fresh run"), "{}", stdout(&o));
}
