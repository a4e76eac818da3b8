//! What `verify` does with the scenario a trace stores: any text is validated and held to
//! the budget before anything runs, and only a scenario within it is run. Never a panic,
//! never an unbounded run.
#![no_main]

use libfuzzer_sys::fuzz_target;
use wsan_model::budget::Budget;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let meta = wsan_trace::RunMeta {
        scenario: text.to_string(),
        scenario_path: "fuzz.toml".into(),
        seed: 1,
        files: Default::default(),
        wsan_version: "0".into(),
        format_version: wsan_trace::FORMAT_VERSION,
    };
    let Ok(scn) = meta.scenario() else { return };
    let budget = Budget {
        memory_bytes: 64 << 20,
        deliveries: 200_000,
        dispatch_steps: 10_000_000,
    };
    if budget.check(&scn).is_ok() {
        let (summary, out, _) =
            wsan_record::record_run(&scn, &meta, std::io::Cursor::new(Vec::new())).expect("records");
        let trace = wsan_trace::read(&out.into_inner()).expect("its own trace reads back");
        assert_eq!(wsan_trace::replay::summary(&trace).expect("summary"), summary);
    }
});
