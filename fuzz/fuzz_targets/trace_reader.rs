//! Any bytes given to the trace reader: an error or a trace, never a panic, and whatever it
//! accepts replays.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(trace) = wsan_trace::read(data) {
        let _ = wsan_trace::replay::timeline(&trace, &Default::default());
        let _ = wsan_trace::replay::summary(&trace);
        let _ = wsan_trace::digest::digest(&trace);
        let _ = trace.meta.scenario();
    }
});
