//! Any text given to the scenario parser: a scenario or a located error, never a panic.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        match wsan_model::Scenario::from_toml_str(text, "fuzz.toml") {
            Ok(s) => assert!(!s.grid.is_empty()),
            Err(e) => assert!(!e.to_string().is_empty()),
        }
    }
});
