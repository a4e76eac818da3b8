//! Fire models: radial front times, automaton spread shapes, wind, and burned area that
//! never shrinks.

use wsan_kernel::Event;
use wsan_model::Cell;
use wsan_tests::{run_events, run_summary, scenario, Owned};

fn ignitions(events: &[(u64, Owned)]) -> Vec<(u64, Cell)> {
    events
        .iter()
        .filter_map(|(t, e)| match e {
            Owned::Plain(Event::Ignition { cell }) => Some((*t, *cell)),
            _ => None,
        })
        .collect()
}

#[test]
fn radial_ignition_time_is_distance_over_speed() {
    let scn = scenario(
        "actors = []\n[grid]\nrows = 15\ncols = 12\ncell_size_m = 8.0\nobstacles = [[2, 2]]\n\
         [fire]\nmodel = \"radial\"\nspeed_mps = 0.3\nignitions = [{ cell = [5, 6], at_s = 2.0 }, { cell = [12, 2], at_s = 30.0 }]\n",
    );
    let (s, ev) = run_events(&scn, 1);
    let ign = ignitions(&ev);
    assert_eq!(
        ign.len(),
        15 * 12 - 1,
        "every cell but the obstacle ignites once"
    );
    assert!(!ign.iter().any(|(_, c)| *c == Cell::new(2, 2)));
    for (t, c) in &ign {
        let expect = [(Cell::new(5, 6), 2.0), (Cell::new(12, 2), 30.0)]
            .iter()
            .map(|(o, at)| {
                let d = ((f64::from(c.row) - f64::from(o.row)).powi(2)
                    + (f64::from(c.col) - f64::from(o.col)).powi(2))
                .sqrt();
                ((at + d * 8.0 / 0.3) * 1e9).round() as u64
            })
            .min()
            .expect("two ignitions");
        assert!(t.abs_diff(expect) <= 1, "{c}: {t} vs {expect}");
    }
    assert_eq!(s.fire.burned_cells, 179);
}

fn automaton(extra: &str) -> String {
    format!(
        "actors = []\n[grid]\nrows = 21\ncols = 21\n[fire]\nmodel = \"automaton\"\nspread_s = 10.0\nburn_s = 1000.0\n{extra}\
         ignitions = [{{ cell = [11, 11] }}]\n[radio]\nenabled = false\n"
    )
}

#[test]
fn automaton_without_fuel_never_burns() {
    let s = run_summary(&scenario(&automaton("fuel_density = 0.0\n")), 3);
    assert_eq!(s.fire.burned_cells, 0);
}

#[test]
fn full_fuel_von_neumann_burns_a_diamond_one_cell_per_spread() {
    let scn = scenario(&automaton(
        "fuel_density = 1.0\nneighbourhood = \"von-neumann\"\nspread_probability = 1.0\n",
    ));
    let (_, ev) = run_events(&scn, 3);
    let ign = ignitions(&ev);
    assert_eq!(ign.len(), 21 * 21);
    for (t, c) in ign {
        let manhattan = c.row.abs_diff(11) + c.col.abs_diff(11);
        assert_eq!(t, u64::from(manhattan) * 10_000_000_000, "{c}");
    }
}

#[test]
fn moore_spread_burns_a_square() {
    let scn = scenario(&automaton(
        "fuel_density = 1.0\nneighbourhood = \"moore\"\n",
    ));
    let (_, ev) = run_events(&scn, 3);
    for (t, c) in ignitions(&ev) {
        assert_eq!(
            t,
            u64::from(c.chebyshev(Cell::new(11, 11))) * 10_000_000_000,
            "{c}"
        );
    }
}

#[test]
fn wind_pushes_the_fire_downwind_over_many_seeds() {
    // Wind blowing toward 90° (toward the last column) with p = 0.5.
    let scn = scenario(&automaton(
        "fuel_density = 1.0\nspread_probability = 0.5\nwind = { to_deg = 90.0, strength = 0.8 }\n",
    ));
    let (mut east, mut west) = (0u64, 0u64);
    for seed in 0..40 {
        let (_, ev) = run_events(&scn, seed);
        for (_, c) in ignitions(&ev) {
            if c.col > 11 {
                east += 1;
            } else if c.col < 11 {
                west += 1;
            }
        }
    }
    assert!(east > 2 * west, "downwind {east} vs upwind {west}");
}

#[test]
fn burned_area_never_shrinks_and_burn_out_follows_ignition() {
    let scn = scenario(
        &automaton("fuel_density = 0.8\nspread_probability = 0.7\n")
            .replace("burn_s = 1000.0", "burn_s = 25.0"),
    );
    for seed in 0..10 {
        let (s, ev) = run_events(&scn, seed);
        let mut burned = std::collections::BTreeMap::new();
        let mut count = 0u64;
        for (t, e) in &ev {
            match e {
                Owned::Plain(Event::Ignition { cell }) => {
                    assert!(burned.insert(*cell, *t).is_none(), "{cell} ignited twice");
                    count += 1;
                }
                Owned::Plain(Event::BurnOut { cell }) => {
                    assert_eq!(
                        burned.get(cell).map(|i| t - i),
                        Some(25_000_000_000),
                        "{cell}"
                    );
                }
                _ => {}
            }
        }
        assert_eq!(count, s.fire.burned_cells);
        assert_eq!(
            s.fire.burned_out_cells, s.fire.burned_cells,
            "every cell burns out by itself"
        );
    }
}

#[test]
fn sampling_period_and_detection_delay() {
    let scn = scenario(
        "[grid]\nrows = 5\ncols = 5\n[fire]\nignitions = [{ cell = [2, 2], at_s = 2.3 }]\n\
         [sensors]\nsample_period_s = 1.0\ndetection_delay_s = 0.25\n",
    );
    let s = run_summary(&scn, 1);
    assert_eq!(s.first_detection.map(|d| d.time_ns), Some(3_250_000_000));
    let scn = scenario(
        "[grid]\nrows = 5\ncols = 5\n[fire]\nignitions = [{ cell = [2, 2], at_s = 2.3 }]\n\
         [sensors]\nsample_period_s = 0\ndetection_delay_s = 0.25\n",
    );
    assert_eq!(
        run_summary(&scn, 1).first_detection.map(|d| d.time_ns),
        Some(2_550_000_000)
    );
}
