//! The flood benchmark, three ways: the lean reference (a plain single-threaded loop over a
//! `BinaryHeap` with a seen-bitset, no async, no tasks), the task-free floor (the same loop
//! over a bucket queue), and wsan's kernel (a tokio task per node). All three must give the
//! same counts; then each is timed, median of several runs.
//!
//! `cargo bench -p wsan_kernel --bench flood [-- SIZES…]` (default sizes 100 300 1000);
//! `-- placed` times only the 10⁶ uniform deployment against the grid; `-- lists` times
//! building those sensors' radio lists.

use std::cmp::Reverse;
use std::collections::BinaryHeap;
use std::sync::Arc;
use std::time::{Duration, Instant};

use wsan_kernel::SummaryObserver;

#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;
use wsan_model::Scenario;
use wsan_world::RadioGraph;

/// What a flood counts: sent, delivered, duplicates, first alarm at the actor (ns).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Counts {
    sent: u64,
    delivered: u64,
    duplicates: u64,
    alarm_at_actor_ns: u64,
}

struct Flood {
    n: u32,
    src: (u32, u32),
    hop_ns: u64,
    link_ns: u64,
}

impl Flood {
    fn corner_cells(&self) -> [u32; 4] {
        let n = self.n;
        [0, n - 1, (n - 1) * n, n * n - 1]
    }
}

const ACTOR: u32 = u32::MAX;

/// The lean reference: events `(time, seq, receiver, kind)` in a binary heap.
fn heap_reference(f: &Flood) -> Counts {
    let n = f.n as usize;
    let cells = n * n;
    let corners = f.corner_cells();
    let mut seen = vec![0u64; cells.div_ceil(64)];
    let mut corner_seen = [false; 4];
    let mut heap: BinaryHeap<Reverse<(u64, u64, u32)>> = BinaryHeap::new();
    let mut seq = 0u64;
    let mut c = Counts {
        sent: 0,
        delivered: 0,
        duplicates: 0,
        alarm_at_actor_ns: u64::MAX,
    };
    let mut actor_seen = false;
    let broadcast = |s: usize,
                     t: u64,
                     heap: &mut BinaryHeap<Reverse<(u64, u64, u32)>>,
                     seq: &mut u64,
                     c: &mut Counts| {
        c.sent += 1;
        let (r, col) = (s / n, s % n);
        for dr in -1i64..=1 {
            for dc in -1i64..=1 {
                if (dr, dc) == (0, 0) {
                    continue;
                }
                let (rr, cc) = (r as i64 + dr, col as i64 + dc);
                if rr >= 0 && cc >= 0 && (rr as usize) < n && (cc as usize) < n {
                    *seq += 1;
                    heap.push(Reverse((
                        t + f.hop_ns,
                        *seq,
                        (rr as usize * n + cc as usize) as u32,
                    )));
                }
            }
        }
        for (k, &cell) in corners.iter().enumerate() {
            if cell as usize == s {
                *seq += 1;
                heap.push(Reverse((t + f.hop_ns, *seq, cells as u32 + k as u32)));
            }
        }
    };
    let src = ((f.src.0 - 1) * f.n + (f.src.1 - 1)) as usize;
    seen[src / 64] |= 1 << (src % 64);
    broadcast(src, 0, &mut heap, &mut seq, &mut c);
    while let Some(Reverse((t, _, dst))) = heap.pop() {
        c.delivered += 1;
        if dst == ACTOR {
            if actor_seen {
                c.duplicates += 1;
            } else {
                actor_seen = true;
                c.alarm_at_actor_ns = t;
            }
        } else if dst as usize >= cells {
            let k = dst as usize - cells;
            if corner_seen[k] {
                c.duplicates += 1;
            } else {
                corner_seen[k] = true;
                c.sent += 1;
                seq += 1;
                heap.push(Reverse((t + f.link_ns, seq, ACTOR)));
            }
        } else {
            let d = dst as usize;
            if seen[d / 64] & (1 << (d % 64)) != 0 {
                c.duplicates += 1;
            } else {
                seen[d / 64] |= 1 << (d % 64);
                broadcast(d, t, &mut heap, &mut seq, &mut c);
            }
        }
    }
    c
}

/// The floor: the same flood over a bucket queue indexed by hop count.
fn bucket_floor(f: &Flood) -> Counts {
    let n = f.n as usize;
    let cells = n * n;
    let mut seen = vec![false; cells];
    let mut c = Counts {
        sent: 0,
        delivered: 0,
        duplicates: 0,
        alarm_at_actor_ns: u64::MAX,
    };
    let corners = f.corner_cells();
    let src = ((f.src.0 - 1) * f.n + (f.src.1 - 1)) as usize;
    let mut frontier = vec![src];
    seen[src] = true;
    let mut next = Vec::new();
    let mut hop = 0u64;
    let mut first_corner_hop = u64::MAX;
    while !frontier.is_empty() {
        hop += 1;
        for &s in &frontier {
            c.sent += 1;
            let (r, col) = (s / n, s % n);
            for rr in r.saturating_sub(1)..=(r + 1).min(n - 1) {
                for cc in col.saturating_sub(1)..=(col + 1).min(n - 1) {
                    let d = rr * n + cc;
                    if d == s {
                        continue;
                    }
                    c.delivered += 1;
                    if seen[d] {
                        c.duplicates += 1;
                    } else {
                        seen[d] = true;
                        next.push(d);
                    }
                }
            }
            if corners.contains(&(s as u32)) {
                c.delivered += 1; // the corner node's one copy
                c.sent += 1; // its forward
                c.delivered += 1; // the copy at the actor
                first_corner_hop = first_corner_hop.min(hop);
            }
        }
        std::mem::swap(&mut frontier, &mut next);
        next.clear();
    }
    c.duplicates += 3; // four copies at the actor, one first
    c.alarm_at_actor_ns = first_corner_hop * f.hop_ns + f.link_ns;
    c
}

/// One fresh run: on a thread of its own, so no task parked by an earlier run of the layout
/// is reused and the tasks' teardown (when the thread ends) is part of the time.
fn kernel(scn: &Scenario) -> Counts {
    kernel_run_only(scn).0
}

fn median(mut v: Vec<Duration>) -> Duration {
    v.sort();
    v[v.len() / 2]
}

fn time<F: FnMut() -> Counts>(reps: usize, mut f: F) -> (Duration, Counts) {
    let mut times = Vec::new();
    let mut last = None;
    for _ in 0..reps {
        let t = Instant::now();
        let c = f();
        times.push(t.elapsed());
        last = Some(c);
    }
    (median(times), last.expect("at least one run"))
}

/// Runs per second of a scenario, traces off, on this one thread.
fn runs_per_second(scn: &Scenario, seconds: f64) -> f64 {
    let start = Instant::now();
    let mut runs = 0u64;
    let mut scn = scn.clone();
    let first = scn.seed;
    while start.elapsed().as_secs_f64() < seconds {
        scn.seed = first + runs;
        let mut obs = SummaryObserver::new(&scn);
        wsan_kernel::run(&scn, &mut obs).expect("runtime");
        std::hint::black_box(obs.finish());
        runs += 1;
    }
    runs as f64 / start.elapsed().as_secs_f64()
}

fn main() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs");
    if std::env::args().any(|a| a == "placed") {
        placed_against_grid(&root.join("bench"));
        return;
    }
    if std::env::args().any(|a| a == "lists") {
        lists(&root.join("bench"));
        return;
    }
    let paper = root.join("paper-20x20.toml");
    let text = std::fs::read_to_string(&paper).expect("paper scenario");
    let scn = Scenario::from_toml_str(&text, "paper-20x20.toml").expect("valid");
    println!(
        "paper-20x20: {:.0} runs per second on one core (traces off)",
        runs_per_second(&scn, 3.0)
    );
    let args: Vec<u32> = std::env::args()
        .skip(1)
        .filter_map(|a| a.parse().ok())
        .collect();
    let sizes = if args.is_empty() {
        vec![100, 300, 1000]
    } else {
        args
    };
    let root = root.join("bench");
    println!(
        "{:>6} {:>12} {:>12} {:>12} {:>12} {:>10}",
        "N", "deliveries", "heap ref", "bucket floor", "wsan kernel", "kernel/heap"
    );
    for n in sizes {
        let path = root.join(format!("flood-{n}.toml"));
        let text =
            std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let scn = Scenario::from_toml_str(&text, &path.display().to_string())
            .expect("valid bench scenario");
        let f = Flood {
            n,
            src: (n / 4 + 1, n / 4 + 1),
            hop_ns: scn.radio.hop_latency_ns,
            link_ns: scn.corners.link_latency_ns,
        };
        let reps = if n >= 2000 { 3 } else { 5 };
        let (th, ch) = time(reps, || heap_reference(&f));
        let (tb, cb) = time(reps, || bucket_floor(&f));
        let (tk, ck) = time(reps, || kernel(&scn));
        assert_eq!(ch, cb, "the floor counts what the reference counts");
        assert_eq!(ch, ck, "the kernel counts what the reference counts");
        println!(
            "{n:>6} {:>12} {:>10.3} s {:>10.3} s {:>10.3} s {:>10.2}",
            ch.delivered,
            th.as_secs_f64(),
            tb.as_secs_f64(),
            tk.as_secs_f64(),
            tk.as_secs_f64() / th.as_secs_f64()
        );
    }
    placed_against_grid(&root);
}

/// The flood over 10⁶ sensors dropped uniformly (`flood-1000-uniform.toml`: radio range
/// 16 m, mean degree 8.04) against the grid's `flood-1000.toml`, in this process, each run on
/// a fresh thread and taken in turn with the other, medians of seven: the kernel's and the
/// deployment's own work, the memory the process already holds reused from run to run
/// (a whole process pays for every page it touches afresh besides).
///
/// Each run is timed on its thread from the observer's making to the summary's: the
/// thread's teardown of its million tasks afterwards (some 60 ms, the same for both) is
/// left out — `wsan run` skips it and a batch parks the tasks for its next run — and the
/// next run starts only once it is over, so that it never shares the machine with it.
fn placed_against_grid(root: &std::path::Path) {
    let (grid, placed) = (
        load(root, "flood-1000.toml"),
        load(root, "flood-1000-uniform.toml"),
    );
    let (mut tg, mut tp) = (Vec::new(), Vec::new());
    let mut counts = None;
    for _ in 0..7 {
        tg.push(kernel_run_only(&grid).1);
        let (c, t) = kernel_run_only(&placed);
        counts = Some(c);
        tp.push(t);
    }
    let c = counts.expect("seven runs");
    let (g, p) = (median(tg).as_secs_f64(), median(tp).as_secs_f64());
    println!(
        "10^6 sensors dropped uniformly: {} deliveries in {p:.3} s against the grid's {g:.3} s: {:.2}x",
        c.delivered,
        p / g
    );
}

/// The bench scenario `name` in `root`.
fn load(root: &std::path::Path, name: &str) -> Scenario {
    let path = root.join(name);
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    Scenario::from_toml_str(&text, &path.display().to_string()).expect("valid bench scenario")
}

/// The radio lists of `flood-1000-uniform.toml`'s 10⁶ sensors, built whole at the start as
/// a run that floods many times builds them: in the cells' order they are drawn in, and
/// shuffled (as a `file` deployment may list them), medians of seven.
fn lists(root: &std::path::Path) {
    let scn = load(root, "flood-1000-uniform.toml");
    let drawn = wsan_world::coverage::shared_positions(&scn);
    // Fisher–Yates over a fixed splitmix64 stream: the same shuffle every time.
    let mut shuffled = drawn.to_vec();
    let mut z = 0x9e37_79b9_7f4a_7c15u64;
    for i in (1..shuffled.len()).rev() {
        z = z.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut x = z;
        x = (x ^ (x >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        x = (x ^ (x >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        shuffled.swap(i, ((x ^ (x >> 31)) % (i as u64 + 1)) as usize);
    }
    let l = scn.cell_size_m;
    let dom = (
        f64::from(scn.grid.cols()) * l,
        f64::from(scn.grid.rows()) * l,
    );
    for (order, pts) in [
        ("in the cells' order", drawn),
        ("shuffled", Arc::new(shuffled)),
    ] {
        let mut times = Vec::new();
        let mut links = 0;
        for _ in 0..7 {
            let start = Instant::now();
            let g = RadioGraph::shared(pts.clone(), scn.radio.range_m, dom, Some(l), None, true);
            times.push(start.elapsed());
            links = g.links();
        }
        println!(
            "radio lists of 10^6 sensors {order}: {links} links in {:.3} s",
            median(times).as_secs_f64()
        );
    }
}

/// One run of `scn` on a fresh thread, timed from the observer's making to the summary's
/// (the thread's teardown after is not timed, but is over when this returns).
fn kernel_run_only(scn: &Scenario) -> (Counts, Duration) {
    let (s, took) = std::thread::scope(|t| {
        t.spawn(|| {
            let start = Instant::now();
            let mut obs = SummaryObserver::new(scn);
            wsan_kernel::run(scn, &mut obs).expect("runtime");
            let s = obs.finish();
            (s, start.elapsed())
        })
        .join()
        .expect("the run's thread")
    });
    (
        Counts {
            sent: s.messages.sent,
            delivered: s.messages.delivered,
            duplicates: s.messages.duplicates,
            alarm_at_actor_ns: s.alarm_at_actor_ns.unwrap_or(u64::MAX),
        },
        took,
    )
}
