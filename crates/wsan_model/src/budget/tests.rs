//! What the estimates count (a flood, the dispatchers' work, a file's values) and what the budget refuses.

use super::*;

fn scn(text: &str) -> Scenario {
    Scenario::from_toml_str(text, "t.toml").expect("valid")
}

#[test]
fn one_flood_is_counted_exactly() {
    // The flood check: 2·(2N(N−1) + 2(N−1)²) sensor-to-sensor deliveries on N × N.
    for n in [1u64, 2, 5, 20, 301] {
        let s = scn(&format!(
            "[grid]\nrows = {n}\ncols = {n}\n[fire]\nignitions = [{{ cell = [1, 1] }}]\n"
        ));
        let e = Estimate::of(&s);
        assert_eq!(
            e.flood_deliveries,
            2 * (2 * n * (n - 1) + 2 * (n - 1).pow(2)),
            "N = {n}"
        );
        assert_eq!(e.neighbours, 8.min(n * n - 1));
        assert_eq!(e.floods, 1);
    }
    // Range one cell: the four orthogonal neighbours.
    let s = scn("[grid]\nrows = 7\ncols = 9\n[radio]\nrange_m = 10.0\n[fire]\nignitions = [{ cell = [1, 1] }]\n");
    let e = Estimate::of(&s);
    assert_eq!(e.neighbours, 4);
    assert_eq!(e.flood_deliveries, 2 * (7 * 8 + 9 * 6));
}

#[test]
fn dispatch_by_cost_counts_its_memo_and_an_auction_its_bids() {
    let base = "[grid]\nrows = 50\ncols = 50\n[fire]\nmodel = \"automaton\"\nignitions = [{ cell = [5, 5] }]\n[sensors]\nalarm = \"every-cell\"\n[[actors]]\n[[actors]]\nstart = [1, 1]\n[[actors]]\nstart = [50, 50]\n";
    let of =
        |policy: &str| Estimate::of(&scn(&format!("{base}[dispatch]\npolicy = \"{policy}\"\n")));
    let fixed = of("nearest-start");
    let memo = COST_MEMO_ENTRIES * PER_COST_ENTRY;
    assert_eq!(of("nearest").memory_bytes, fixed.memory_bytes + memo);
    assert_eq!(of("hungarian").memory_bytes, fixed.memory_bytes + memo);
    // One bid per actor per alarm: every cell can burn and raise one.
    assert_eq!(
        of("auction").memory_bytes,
        fixed.memory_bytes + memo + fixed.floods * 3 * PER_BID
    );
    assert_eq!(fixed.floods, 2500);
}

#[test]
fn the_reproducers_are_refused_and_the_shipped_kind_of_run_is_not() {
    let b = Budget {
        memory_bytes: 12 << 30,
        deliveries: DEFAULT_DELIVERIES,
        dispatch_steps: DEFAULT_DISPATCH_STEPS,
    };
    // Every sensor hears every other: 10⁸ pieces of mail in the flood's second instant.
    let everyone_hears_everyone = scn("[grid]\nrows = 100\ncols = 100\n[radio]\nrange_m = 1500.0\n[fire]\nignitions = [{ cell = [5, 5] }]\n");
    let e = Estimate::of(&everyone_hears_everyone);
    assert_eq!(e.neighbours, 9999);
    assert!(e.memory_bytes > 6_000_000_000, "{}", bytes(e.memory_bytes));
    let small = Budget {
        memory_bytes: 4 << 30,
        ..b
    };
    let err = small
        .check(&everyone_hears_everyone)
        .expect_err("too much mail");
    assert!(err.to_string().contains("lower radio.range_m"), "{err}");
    let wide = scn("[grid]\nrows = 1000\ncols = 1000\n[radio]\nrange_m = 1500.0\n[fire]\nignitions = [{ cell = [5, 5] }]\n");
    assert!(matches!(b.check(&wide), Err(BudgetError::Memory { .. })));
    let many_fires: String = (1..=5000)
        .map(|i| format!("{{ cell = [{}, {}] }}", 1 + i / 100, 1 + (i % 100) * 7))
        .collect::<Vec<_>>()
        .join(", ");
    let every_cell = scn(&format!(
        "[grid]\nrows = 1000\ncols = 1000\n[sensors]\nalarm = \"every-cell\"\n[fire]\nignitions = [{many_fires}]\n"
    ));
    // 5000 floods of 8·10⁶ deliveries, and every sensor remembering 5000 alarms.
    let e = b.check(&every_cell).expect_err("too much");
    assert!(e.to_string().contains("alarm"), "{e}");
    let lean = Budget {
        memory_bytes: u64::MAX,
        ..b
    };
    assert!(matches!(
        lean.check(&every_cell),
        Err(BudgetError::Work { .. })
    ));
    let automaton = scn("[grid]\nrows = 1000\ncols = 1000\n[sensors]\nalarm = \"every-cell\"\n[fire]\nmodel = \"automaton\"\nignitions = [{ cell = [5, 5] }]\n");
    assert!(b.check(&automaton).is_err());
    let flood =
        scn("[grid]\nrows = 1000\ncols = 1000\n[fire]\nignitions = [{ cell = [251, 251] }]\n");
    let e = b.check(&flood).expect("the million-node flood fits");
    assert!(e.memory_bytes < 400 << 20, "{}", bytes(e.memory_bytes));
}

/// `hungarian` with `actors` actors and `fires` fires at random cells of an n × n grid.
fn fleet(actors: u64, fires: u64, n: u64, policy: &str) -> Scenario {
    let mut cells = (0..n * n).map(|i| (1 + i / n, 1 + i % n));
    let ign: Vec<String> = cells
        .by_ref()
        .take(fires as usize)
        .map(|(r, c)| format!("{{ cell = [{r}, {c}] }}"))
        .collect();
    let mut t = format!(
        "[grid]\nrows = {n}\ncols = {n}\n[fire]\nignitions = [{}]\n[dispatch]\npolicy = \"{policy}\"\n",
        ign.join(", ")
    );
    for (r, c) in cells.take(actors as usize) {
        t += &format!("[[actors]]\nstart = [{r}, {c}]\n");
    }
    scn(&t)
}

#[test]
fn the_dispatchers_work_is_bounded_before_the_run() {
    let b = Budget::default();
    // 300 actors and 1 500 fires run in seconds; 1 000 and 5 000 would take hours.
    let fits = fleet(300, 1500, 70, "hungarian");
    let e = b.check(&fits).expect("fits");
    assert!(e.dispatch_steps > 10u64.pow(11), "{}", e.dispatch_steps);
    let big = fleet(1000, 5000, 110, "hungarian");
    let err = b.check(&big).expect_err("too much dispatch");
    assert!(matches!(err, BudgetError::Dispatch { .. }), "{err}");
    let text = err.to_string();
    assert!(text.contains("--max-dispatch-steps"), "{text}");
    assert!(text.contains("1000 actors"), "{text}");
    // The fixed rule compares distances from the starts: no search, no steps.
    assert_eq!(
        Estimate::of(&fleet(1000, 5000, 110, "nearest-start")).dispatch_steps,
        0
    );
    // Costs per alarm, no assignment: far fewer steps.
    let nearest = Estimate::of(&fleet(1000, 5000, 110, "nearest")).dispatch_steps;
    assert!(nearest < Estimate::of(&big).dispatch_steps / 100);
}

#[test]
fn a_files_values_are_counted_before_it_is_parsed() {
    assert_eq!(toml_values(""), 0);
    // rows, cols: two '='; obstacles: '=', the outer '[', two inner '[' and two commas;
    // the table header one '['.
    let t =
        "[grid]\nrows = 3 # a, comment, with [brackets]\ncols = 3\nobstacles = [[1, 2], [2, 3]]\n";
    assert_eq!(toml_values(t), 1 + 2 + 1 + 1 + 2 + 3);
    // Separators inside strings are not values; each string is one.
    assert_eq!(
        toml_values("a = \"x,y=[z\\\",\"\nb = 'p,q'\nc = '''m,\nn'''\n"),
        6
    );
    let zeros = format!("x = [{}]", vec!["0"; 1000].join(","));
    assert_eq!(toml_values(&zeros), 1001);
    let b = Budget {
        memory_bytes: 1 << 20,
        ..Budget::default()
    };
    let big = format!("x = [{}]", vec!["0"; 100_000].join(","));
    let e = b.check_text(&big).expect_err("too many values");
    assert!(e.to_string().contains("100001 values"), "{e}");
    b.check_text(t).expect("a small file fits");
}

#[test]
fn people_read_the_numbers() {
    assert_eq!(bytes(512), "512 B");
    assert_eq!(bytes(3 << 30), "3.0 GiB");
    assert_eq!(sci(999_999), "999999");
    assert_eq!(sci(40_000_000_000), "4.0e10");
}
