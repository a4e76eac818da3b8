//! A sensor's sensing range in a run: a disc reaching past its cell senses the cells it
//! meets (their alarms name the burning cell), a disc within its cell senses as the default
//! does, and a cell no live sensor samples while it burns is counted undetected.

mod common;

use common::{root, stderr, stdout, wsan};

/// The paper's scenario with `sensing_range_m = r` (None: the key left out).
fn paper_with_range(r: Option<f64>) -> String {
    let text = std::fs::read_to_string(root().join("configs/paper-20x20.toml")).expect("config");
    match r {
        Some(r) => {
            assert!(text.contains("[sensors]\n"));
            text.replacen(
                "[sensors]\n",
                &format!("[sensors]\nsensing_range_m = {r}\n"),
                1,
            )
        }
        None => text,
    }
}

/// The summary of a run of `text` (written to `name` in `dir`), with `--trace` to `trace`.
fn run(dir: &std::path::Path, name: &str, text: &str, trace: Option<&str>) -> serde_json::Value {
    let p = dir.join(name);
    std::fs::write(&p, text).expect("write");
    let mut args = vec!["run", p.to_str().expect("utf-8"), "--json"];
    let t;
    if let Some(trace) = trace {
        t = dir.join(trace);
        args.extend(["--trace", t.to_str().expect("utf-8")]);
    }
    let o = wsan(&args);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    serde_json::from_str(stdout(&o).trim()).expect("one JSON object")
}

#[test]
fn a_range_past_the_cell_lets_the_sensors_round_a_fire_detect_it_and_name_its_cell() {
    let dir = tempfile::tempdir().expect("tmp");
    let alone = run(dir.path(), "alone.toml", &paper_with_range(None), None);
    // One cell side: the disc meets the eight cells round the sensor's own.
    let s = run(
        dir.path(),
        "wide.toml",
        &paper_with_range(Some(10.0)),
        Some("wide.mcap"),
    );
    assert_eq!(s["alarms"]["detections"], 9, "{}", s["alarms"]);
    // Every one in the same instant, before any has heard another's alarm.
    assert_eq!(s["alarms"]["raised"], 9);
    assert_eq!(s["first_detection"], alone["first_detection"]);
    assert_eq!(s["fire"]["burning_at_end"], 0);
    // The actor goes to the cell the alarm names (a little sooner: see below).
    let put_out = |v: &serde_json::Value| v["actors"][0]["extinguished"][0]["cell"].clone();
    assert_eq!(put_out(&s), put_out(&alone));
    assert_eq!(s["coverage"]["sensing_range_m"], 10.0);
    assert_eq!(s["coverage"]["undetected_cells"], 0);
    // Sensors nearer a corner raise it too: the alarm reaches the actor no later.
    let at = |v: &serde_json::Value| v["alarm_at_actor_ns"].as_u64().expect("heard");
    assert!(at(&s) <= at(&alone), "{} > {}", at(&s), at(&alone));

    let trace = dir.path().join("wide.mcap");
    let o = wsan(&["replay", trace.to_str().expect("utf-8")]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let words = stdout(&o);
    let fire = alone["first_detection"]["cell"].clone();
    let cell = format!("[{}, {}]", fire[0], fire[1]);
    let lines: Vec<&str> = words
        .lines()
        .filter(|l| l.contains("detects fire"))
        .collect();
    assert_eq!(lines.len(), 9, "{lines:?}");
    // The cell's own sensor, then eight that name the cell they saw burning.
    let own = format!("sensor {cell} detects fire and raises an alarm");
    assert_eq!(lines.iter().filter(|l| l.ends_with(&own)).count(), 1);
    let named = format!("detects fire in {cell} and raises an alarm");
    assert_eq!(lines.iter().filter(|l| l.ends_with(&named)).count(), 8);
    let o = wsan(&["verify", trace.to_str().expect("utf-8")]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
}

#[test]
fn a_range_within_the_cell_senses_as_the_default_does() {
    let dir = tempfile::tempdir().expect("tmp");
    let mut alone = run(dir.path(), "alone.toml", &paper_with_range(None), None);
    for r in [1.0, 3.0, 5.0] {
        let mut s = run(dir.path(), "r.toml", &paper_with_range(Some(r)), None);
        let c = s.as_object_mut().expect("object").remove("coverage");
        assert_eq!(c.expect("named")["sensing_range_m"], r);
        assert_eq!(s, alone, "r = {r}");
    }
    assert!(alone
        .as_object_mut()
        .expect("object")
        .remove("coverage")
        .is_none());
}

#[test]
fn a_cell_no_live_sensor_samples_while_it_burns_is_undetected() {
    let dir = tempfile::tempdir().expect("tmp");
    // The cell burns from 1 s to 6 s; the sensors sample at 10 s, too late.
    let text = "actors = []\n[grid]\nrows = 5\ncols = 5\n[fire]\nmodel = \"radial\"\nspeed_mps = 1e-6\nburn_s = 5\nignitions = [{ cell = [3, 3], at_s = 1 }]\n[run]\nuntil_s = 60\n[sensors]\nsample_period_s = 10\n";
    for r in [5.0, 20.0] {
        let keys = format!("{text}sensing_range_m = {r}\n");
        let s = run(dir.path(), "late.toml", &keys, None);
        assert_eq!(s["fire"]["burned_cells"], 1, "{}", s["fire"]);
        assert_eq!(s["alarms"]["detections"], 0);
        assert_eq!(s["coverage"]["undetected_cells"], 1, "r = {r}");
        // Sampled every 2 s, the cell's own sensor and (at 20 m) the 20 round it whose discs
        // meet it (not the grid's four corners: their nearest point is 2.12 cells away).
        let s = run(
            dir.path(),
            "early.toml",
            &keys.replace("sample_period_s = 10", "sample_period_s = 2"),
            None,
        );
        assert_eq!(s["coverage"]["undetected_cells"], 0, "r = {r}");
        let want = if r > 5.0 { 21 } else { 1 };
        assert_eq!(s["alarms"]["detections"], want, "r = {r}");
    }
}

#[test]
fn sensors_that_stand_anywhere_report_toward_the_nearest_corner_by_position() {
    let dir = tempfile::tempdir().expect("tmp");
    let text = paper_with_range(None).replacen(
        "[sensors]\n",
        "[run]\nuntil_s = 300\n[sensors]\ndeployment = \"uniform\"\ncount = 600\nsensing_range_m = 7.0\nreport_period_s = 30\n",
        1,
    );
    let s = run(dir.path(), "reports.toml", &text, Some("reports.mcap"));
    let r = &s["energy"]["reports"];
    let n = |k: &str| r[k].as_u64().unwrap_or_else(|| panic!("{k} in {r}"));
    // One report a live sensor a period, every one accounted for.
    assert_eq!(n("sent"), 600 * 10);
    assert_eq!(
        n("delivered") + n("lost") + n("unreachable") + n("in_flight"),
        n("sent")
    );
    assert!(n("delivered") > 0);
    let trace = dir.path().join("reports.mcap");
    let o = wsan(&["verify", trace.to_str().expect("utf-8")]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
}

#[test]
fn sensors_that_stand_anywhere_run_flat_and_coverage_decays_with_them() {
    let dir = tempfile::tempdir().expect("tmp");
    // The energy-hole scenario's batteries and reports, its 400 sensors dropped at random.
    let text = std::fs::read_to_string(root().join("configs/energy-hole.toml")).expect("config");
    assert!(text.contains("[sensors]\n"));
    let text = text.replacen(
        "[sensors]\n",
        "[sensors]\ndeployment = \"uniform\"\ncount = 400\nsensing_range_m = 7.0\n",
        1,
    );
    let s = run(dir.path(), "flat.toml", &text, Some("flat.mcap"));
    let e = &s["energy"];
    assert!(e["dead"]["battery"].as_u64().expect("deaths") > 0, "{e}");
    let c = &s["coverage"];
    let (start, end) = (
        c["start"].as_f64().expect("start"),
        c["end"].as_f64().expect("end"),
    );
    assert!(
        end < start,
        "coverage decays as batteries run flat: {start} -> {end}"
    );
    // The first dead are named by the cells they stood in.
    assert!(!e["first_dead"].as_array().expect("cells").is_empty());
    let trace = dir.path().join("flat.mcap");
    let t = trace.to_str().expect("utf-8");
    let o = wsan(&["verify", t]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let png = dir.path().join("flat.png");
    let o = wsan(&[
        "render",
        t,
        "--layer",
        "coverage",
        "--out",
        png.to_str().expect("utf-8"),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    // The energy layer draws each sensor where it stands in its battery's colour (a dot
    // for each live one) over the cells coloured by the sensors standing in them.
    let energy = dir.path().join("energy.svg");
    let o = wsan(&[
        "render",
        t,
        "--layer",
        "energy",
        "--out",
        energy.to_str().expect("utf-8"),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let svg = std::fs::read_to_string(&energy).expect("svg");
    let dead =
        e["dead"]["battery"].as_u64().expect("battery") + e["dead"]["fire"].as_u64().expect("fire");
    let group = svg
        .split("<g id=\"sensors\"")
        .nth(1)
        .expect("the sensors' group");
    let dots = group
        .split("</g>")
        .next()
        .expect("closed")
        .matches("<path ")
        .count();
    assert_eq!(dots as u64, 400 - dead, "a dot for each live sensor");
    assert!(
        svg.contains(">no sensor<"),
        "the legend names the cells no sensor stands in"
    );
    let png = dir.path().join("energy.png");
    let o = wsan(&[
        "render",
        t,
        "--layer",
        "energy",
        "--out",
        png.to_str().expect("utf-8"),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
}
