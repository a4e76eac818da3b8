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
