//! A run never panics: random valid scenarios of every kind run to the end.

use proptest::prelude::*;
use wsan_tests::run_summary;

fn arb_scenario() -> impl Strategy<Value = String> {
    (
        (1u32..14, 1u32..14, 0u32..3, 0.0f64..0.3),
        (0usize..3, 0.0f64..1.0, 0.0f64..1.0, any::<bool>()),
        (0.0f64..0.5, 0.0f64..4.0, 0.1f64..5.0, 0usize..3),
        (0usize..3, any::<bool>(), 0.0f64..5.0, any::<bool>()),
        any::<u64>(),
    )
        .prop_map(|((rows, cols, fires, dens), (model, fuel, p, moore), (loss, jit, hop, alarm), (actors, cut, survive, home), seed)| {
            let mut s = format!("seed = {}\n[grid]\nrows = {rows}\ncols = {cols}\n", seed % 1000);
            // Obstacles on a deterministic pattern, away from the centre.
            let centre = (rows.div_ceil(2), cols.div_ceil(2));
            let mut obs = Vec::new();
            for r in 1..=rows {
                for c in 1..=cols {
                    let h = (r * 31 + c * 17 + seed as u32) % 100;
                    if (h as f64) < dens * 100.0 && (r, c) != centre && (r + c) % 3 != 0 {
                        obs.push(format!("[{r}, {c}]"));
                    }
                }
            }
            s += &format!("obstacles = [{}]\n", obs.join(", "));
            s += "[fire]\n";
            s += match model {
                0 => "model = \"none\"\n".to_string(),
                1 => "model = \"radial\"\nspeed_mps = 0.5\nburn_s = 40.0\n".to_string(),
                _ => format!(
                    "model = \"automaton\"\nfuel_density = {fuel}\nspread_probability = {p}\nneighbourhood = \"{}\"\nspread_s = 7.0\nburn_s = 20.0\n",
                    if moore { "moore" } else { "von-neumann" }
                ),
            }
            .as_str();
            let ign: Vec<String> = (0..fires)
                .map(|k| {
                    let (r, c) = (1 + (k * 5) % rows, 1 + (k * 7 + 2) % cols);
                    (r, c)
                })
                .filter(|&(r, c)| (r + c) % 3 == 0 || (r, c) == centre)
                .map(|(r, c)| format!("{{ cell = [{r}, {c}], at_s = {}.0 }}", r))
                .collect::<std::collections::BTreeSet<_>>()
                .into_iter()
                .collect();
            s += &format!("ignitions = [{}]\n", ign.join(", "));
            s += &format!(
                "[sensors]\nsample_period_s = 0.5\nsurvive_burning_s = {survive}\nalarm = \"{}\"\n",
                ["every-cell", "new-area", "first-only"][alarm]
            );
            s += &format!("[radio]\nloss = {loss}\njitter_ms = {jit}\nhop_latency_ms = {hop}\n[corners]\nlink_loss = {}\n", loss / 2.0);
            if actors == 0 {
                s = format!("actors = []\n{s}");
            } else {
                for i in 0..actors {
                    s += &format!(
                        "[[actors]]\nstart = [{}, {}]\nplanner = \"{}\"\ncorner_cutting = {cut}\nreturn_home = {home}\nrotation_s_per_45deg = 0.3\n",
                        centre.0, centre.1, if i % 2 == 0 { "paper" } else { "astar" }
                    );
                }
            }
            s += "[run]\nuntil_s = 3000.0\n";
            s
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(150))]

    #[test]
    fn random_scenarios_run_to_the_end(text in arb_scenario()) {
        let scn = match wsan_model::Scenario::from_toml_str(&text, "random.toml") {
            Ok(s) => s,
            // The generator can put an ignition on an obstacle; that is a config error, fine.
            Err(e) => { prop_assert!(e.to_string().contains("obstacle"), "{e}\n{text}"); return Ok(()); }
        };
        let s = run_summary(&scn, scn.seed);
        prop_assert!(s.messages.duplicates <= s.messages.delivered);
        prop_assert!(s.fire.burned_cells as usize <= scn.grid.len());
        prop_assert!(s.end_ns <= 3_000_000_000_000);
        let again = run_summary(&scn, scn.seed);
        prop_assert_eq!(s, again);
    }
}
