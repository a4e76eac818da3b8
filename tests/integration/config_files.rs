//! Every shipped scenario parses, and the example of `docs/scenario.md` parses with its documented meaning.

use wsan_model::{AlarmPolicy, Cell, FireModel, PlannerKind, Scenario};
use wsan_tests::{load, shipped_configs};

#[test]
fn every_shipped_config_parses() {
    let configs = shipped_configs();
    assert!(
        configs.len() >= 4,
        "expected at least four shipped scenarios, found {configs:?}"
    );
    for p in configs {
        let s = load(&p);
        assert!(
            !s.grid.is_empty() && !s.actors.is_empty(),
            "{}",
            p.display()
        );
    }
}

#[test]
fn paper_config_is_the_papers_setup() {
    let s = load(&wsan_tests::root().join("configs/paper-20x20.toml"));
    assert_eq!((s.grid.rows(), s.grid.cols()), (20, 20));
    assert_eq!(s.grid.obstacle_count(), 9);
    assert_eq!(s.actors.len(), 1);
    assert_eq!(s.actors[0].start, Cell::new(10, 10));
    assert_eq!(s.actors[0].planner, PlannerKind::Paper);
    assert_eq!(s.fire.ignitions.len(), 1);
    assert_eq!(s.fire.model, FireModel::None);
    assert_eq!(s.sensors.alarm, AlarmPolicy::EveryCell);
}

#[test]
fn moving_ai_config_takes_its_obstacles_from_the_map() {
    let s = load(&wsan_tests::root().join("configs/arena.toml"));
    assert_eq!((s.grid.rows(), s.grid.cols()), (49, 49));
    assert!(s.map.is_some());
    // Row 1 of arena.map is all trees.
    assert!(s.grid.is_blocked(Cell::new(1, 1)));
    assert!(s.grid.is_free(Cell::new(4, 2)));
}

#[test]
fn spec_section_7_example_parses() {
    let text = r#"
seed = 42
[grid]
rows = 20
cols = 20
cell_size_m = 10.0
obstacles = [[4, 5], [6, 12]]
[fire]
model = "none"
ignitions = [{ cell = [3, 17], at_s = 0.0 }]
[sensors]
sample_period_s = 1.0
detection_delay_s = 0.0
[radio]
enabled = true
hop_latency_ms = 5.0
jitter_ms = 0.0
loss = 0.0
[corners]
link_latency_ms = 10.0
link_loss = 0.0
[[actors]]
speed_mps = 1.0
planner = "paper"
corner_cutting = false
rotation_s_per_45deg = 0.0
extinguish_s_per_cell = 30.0
return_home = true
[trace]
detail = "full"
frame_interval_s = 1.0
"#;
    let s = Scenario::from_toml_str(text, "spec.toml").expect("the reference example is valid");
    assert_eq!(s.seed, 42);
    assert_eq!(s.radio.range_m, 15.0);
    assert_eq!(s.fire.ignitions[0].cell, Cell::new(3, 17));
    let none = Scenario::from_toml_str("actors = []\n", "x.toml").expect("valid");
    assert!(none.actors.is_empty());
}
