//! `wsan coverage` end to end: the paper's (4 − π) r² a cell in both outputs, the positions
//! it writes and reads back, one line with exit code 2 for each bad input, and runs refusing
//! a deployment they do not model yet.

mod common;

use common::{root, stderr, stdout, wsan};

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
    assert!((per_r2 - want).abs() < 1e-3 * want, "{per_r2}");
    assert_eq!(v["holes"], 21 * 21);
    assert_eq!(v["disconnected_sensors"], 0);
    assert_eq!(v["covered_k"][1], 0.0);
    let o = wsan(&["coverage", config.to_str().expect("utf-8")]);
    assert!(stdout(&o).contains("(0.8577 r²)"), "{}", stdout(&o));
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
    for (keys, want) in [
        (
            "deployment = \"uniform\"\ncount = 50\n",
            "sensors.deployment = \"uniform\": runs deploy \"grid-centre\"",
        ),
        ("sensing_range_m = 7.0\n", "sensors.sensing_range_m = 7"),
    ] {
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
    }
}
