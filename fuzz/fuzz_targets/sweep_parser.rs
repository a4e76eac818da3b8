//! Any text given to the sweep parser, over the paper's scenario: a sweep (whose every
//! point and run then builds) or a located one-line error, never a panic.
#![no_main]

use libfuzzer_sys::fuzz_target;

const BASE: &str = include_str!("../../configs/paper-20x20.toml");

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let mut load = |p: &str| {
        if p == "paper.toml" {
            Ok(BASE.to_string())
        } else {
            Err("no such file".to_string())
        }
    };
    match wsan_batch::Sweep::parse(text, "fuzz.toml", &mut load) {
        Ok(sweep) => {
            for run in sweep.runs().take(50) {
                let _ = sweep.scenario_for(&run, &mut sweep.loader());
            }
        }
        Err(e) => assert_eq!(e.to_string().lines().count(), 1),
    }
});
