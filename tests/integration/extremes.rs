//! Extreme but valid values never give a wrong result: for random scenarios with speeds,
//! sizes, ranges and times from the tiny to the huge, every summary keeps its invariants
//! (times ordered and within the run, ignition before extinguishing, counts consistent) and
//! every trace a run writes is read back and verifies.

use proptest::prelude::*;
use wsan_model::budget::Budget;

/// A value spread over many orders of magnitude: `10^e` for `e` in `lo..hi`.
fn magnitude(lo: f64, hi: f64) -> impl Strategy<Value = f64> {
    (lo..hi).prop_map(|e: f64| 10f64.powf(e))
}

fn arb_extreme() -> impl Strategy<Value = String> {
    (
        (1u32..12, 1u32..12, magnitude(-3.0, 13.0)),
        (magnitude(-12.0, 12.0), magnitude(-3.0, 9.9), magnitude(-9.0, 9.9)),
        (0usize..3, magnitude(-300.0, 300.0), magnitude(0.0, 6.0)),
        (magnitude(-3.0, 12.0), 0usize..3, any::<bool>()),
    )
        .prop_map(|((rows, cols, cell), (speed, at, rotation), (model, front, burn), (range, alarm, until))| {
            let mut s = format!("[grid]\nrows = {rows}\ncols = {cols}\ncell_size_m = {cell:e}\n");
            s += "[fire]\n";
            s += match model {
                0 => "model = \"none\"\n".to_string(),
                1 => format!("model = \"radial\"\nspeed_mps = {front:e}\nburn_s = {burn:e}\n"),
                _ => format!("model = \"automaton\"\nspread_s = {burn:e}\nburn_s = {burn:e}\n"),
            }
            .as_str();
            s += &format!("ignitions = [{{ cell = [1, 1], at_s = {at:e} }}]\n");
            s += &format!(
                "[sensors]\nsample_period_s = 0.5\nsurvive_burning_s = {burn:e}\nalarm = \"{}\"\n",
                ["every-cell", "new-area", "first-only"][alarm]
            );
            s += &format!("[radio]\nrange_m = {:e}\n", range * cell / 10.0);
            s += &format!(
                "[[actors]]\nspeed_mps = {speed:e}\nrotation_s_per_45deg = {rotation:e}\nextinguish_s_per_cell = {burn:e}\n"
            );
            if until {
                s += &format!("[run]\nuntil_s = {:e}\n", (at * 2.0).min(9.0e9));
            }
            s
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(120))]

    #[test]
    fn extreme_values_give_right_results_or_a_clear_refusal(text in arb_extreme()) {
        let scn = match wsan_model::Scenario::from_toml_str(&text, "extreme.toml") {
            Ok(s) => s,
            // A step longer than the clock, a cell too large: refused with the key, fine.
            Err(e) => {
                let m = e.to_string();
                prop_assert!(m.contains("actors.0.speed_mps") || m.contains("cell_size_m"), "{m}\n{text}");
                return Ok(());
            }
        };
        let budget = Budget { memory_bytes: 2 << 30, deliveries: 20_000_000, dispatch_steps: 1 << 32 };
        if budget.check(&scn).is_err() {
            return Ok(());
        }
        let meta = wsan_trace::RunMeta::new(&text, "extreme.toml", &scn);
        let (s, out, _) = wsan_record::record_run(&scn, &meta, std::io::Cursor::new(Vec::new()))
            .expect("records");
        let end = s.end_ns;
        for ig in &s.fire.ignitions {
            prop_assert!(ig.time_ns <= end, "ignition after the end\n{text}");
        }
        prop_assert_eq!(
            s.fire.burned_cells,
            s.fire.extinguished_cells + s.fire.burned_out_cells + s.fire.burning_at_end
        );
        prop_assert!(s.messages.duplicates <= s.messages.delivered);
        if let Some(d) = s.first_detection {
            let first_fire = s.fire.ignitions.iter().map(|i| i.time_ns).min();
            prop_assert!(first_fire.is_some_and(|f| f <= d.time_ns), "detected before any fire\n{text}");
            prop_assert!(d.time_ns <= end);
        }
        for a in &s.actors {
            prop_assert_eq!(a.path.len() as u64, a.moves + 1);
            let mut last = 0;
            for e in &a.extinguished {
                let lit = s.fire.ignitions.iter().map(|i| i.time_ns).min().unwrap_or(0);
                prop_assert!(e.time_ns >= lit, "put out before it ignited\n{text}");
                prop_assert!(e.time_ns >= last && e.time_ns <= end, "{text}");
                last = e.time_ns;
            }
            if let Some(r) = a.returned_ns {
                prop_assert!(r >= last && r <= end, "{text}");
            }
        }
        if s.cut_short {
            prop_assert_eq!(Some(end), scn.run.until_ns);
        }
        let trace = wsan_trace::read(&out.into_inner()).expect("every trace it writes reads back");
        prop_assert_eq!(wsan_trace::replay::summary(&trace).expect("summary"), s);
        prop_assert!(wsan_record::verify(&trace).expect("verifies").is_none());
    }
}
