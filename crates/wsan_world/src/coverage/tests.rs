//! Coverage against closed forms: the paper's (4 − π) r² a cell, the triangular lattice,
//! Poisson and uniform deployments, and the radio graph against brute force.

use super::*;
use std::f64::consts::PI;
use std::sync::Arc;
use wsan_model::stats::stat;

fn scenario(rows: u32, cols: u32, l: f64, sensors: &str, seed: u64) -> Scenario {
    let text = format!(
        "seed = {seed}\nactors = []\n[grid]\nrows = {rows}\ncols = {cols}\ncell_size_m = {l}\n[sensors]\n{sensors}"
    );
    Scenario::from_toml_str(&text, "t.toml").expect("valid")
}

#[test]
fn a_disc_s_area_comes_out_exact_and_the_scan_s_within_its_bound() {
    for r in [1.0, 5.0, 7.3] {
        for at in [(50.0, 50.0), (50.3, 49.91), (0.7, 50.0), (50.0, 99.0)] {
            let c = covered_in(&[at], r, (0.0, 0.0, 100.0, 100.0));
            // Cut by the window's side where it crosses one: a segment off.
            let cut = |d: f64| {
                if d >= r {
                    0.0
                } else {
                    r * r * (d / r).acos() - d * (r * r - d * d).sqrt()
                }
            };
            let want = (PI * r * r - cut(at.0) - cut(100.0 - at.1)) / 1e4;
            assert!(
                (c[0] - want).abs() < 1e-12,
                "{r} at {at:?}: {} against {want}",
                c[0]
            );
            assert_eq!(c[1], 0.0);
            let s = scan(&[at], r, (0.0, 0.0, 100.0, 100.0));
            assert!(
                (s.covered[0] / s.area - want).abs() < 1e-3 * want,
                "the scan: {r} at {at:?}"
            );
        }
    }
}

/// The paper's claim (§3.1): sensors at the cell centres sensing r = L/2 leave
/// (4 − π) r² = 0.8584 r² of each cell uncovered; the holes are the regions around the
/// grid's corner points, one a point, the largest (4 − π) r².
#[test]
fn grid_centre_leaves_4_minus_pi_r2_a_cell() {
    let scn = scenario(20, 30, 10.0, "", 0);
    let pts = positions(&scn);
    assert_eq!(pts.len(), 600);
    let c = coverage(&scn, &pts);
    let want = 4.0 - PI;
    assert!(
        (c.uncovered_per_cell_r2 - want).abs() < 1e-12,
        "{}",
        c.uncovered_per_cell_r2
    );
    assert!((c.uncovered_per_cell_m2 - want * 25.0).abs() < 1e-10);
    assert_eq!(c.holes, 21 * 31, "one around each corner point");
    assert!(
        (c.largest_hole_m2 - want * 25.0).abs() < 2e-3 * want * 25.0,
        "{}",
        c.largest_hole_m2
    );
    assert_eq!(c.covered_k[1], 0.0, "the discs only touch");
    assert_eq!(c.disconnected_sensors, 0);
}

/// The lens two discs of radius r, d apart, share.
fn lens(r: f64, d: f64) -> f64 {
    if d >= 2.0 * r {
        0.0
    } else {
        2.0 * r * r * (d / (2.0 * r)).acos() - d / 2.0 * (4.0 * r * r - d * d).sqrt()
    }
}

/// A triangular lattice at spacing √3 · r covers everything; wider, each triangle of side s
/// keeps three sixths of a disc less half of each lens two neighbours share, so the
/// covered share is (π r²/2 − 3/2 · lens(s)) / (√3/4 · s²).
#[test]
fn a_triangular_lattice_covers_as_its_closed_form_says() {
    let r = 5.0;
    for s in [3f64.sqrt() * r * 0.999, 1.9 * r, 2.5 * r] {
        let scn = scenario(
            40,
            40,
            10.0,
            &format!("deployment = \"triangular\"\nspacing_m = {s}\nsensing_range_m = {r}\n"),
            0,
        );
        let pts = positions(&scn);
        // Away from the edges, where the lattice is whole, over whole periods (s across,
        // two rows down).
        let period = 3f64.sqrt() * s;
        let (x1, y1) = (
            50.0 + (300.0 / s).floor() * s,
            50.0 + (300.0 / period).floor() * period,
        );
        let c = covered_in(&pts, r, (50.0, 50.0, x1, y1));
        let want = if s <= 3f64.sqrt() * r {
            1.0
        } else {
            (PI * r * r / 2.0 - 1.5 * lens(r, s)) / (3f64.sqrt() / 4.0 * s * s)
        };
        assert!(
            (c[0] - want).abs() < 1e-12,
            "spacing {s}: {} against {want}",
            c[0]
        );
    }
}

/// Poisson deployments of intensity λ: away from the edges a point is covered by at least
/// k sensors with the Poisson tail of m = λπr², within 3 standard errors over seeds.
#[test]
fn poisson_coverage_follows_the_poisson_tail() {
    let r = 6.0;
    let density = 4000.0; // per km²: m = 0.45
    let m = density / 1e6 * PI * r * r;
    let want = [
        1.0 - (-m).exp(),
        1.0 - (-m).exp() * (1.0 + m),
        1.0 - (-m).exp() * (1.0 + m + m * m / 2.0),
    ];
    let mut got: [Vec<f64>; 3] = Default::default();
    let mut counts = Vec::new();
    for seed in 0..40 {
        let scn = scenario(
            30,
            30,
            10.0,
            &format!(
                "deployment = \"poisson\"\ndensity_per_km2 = {density}\nsensing_range_m = {r}\n"
            ),
            seed,
        );
        let pts = positions(&scn);
        counts.push(pts.len() as f64);
        assert!(pts
            .iter()
            .all(|p| (0.0..=300.0).contains(&p.0) && (0.0..=300.0).contains(&p.1)));
        let c = covered_in(
            &pts,
            r,
            (2.0 * r, 2.0 * r, 300.0 - 2.0 * r, 300.0 - 2.0 * r),
        );
        for k in 0..3 {
            got[k].push(c[k]);
        }
    }
    for k in 0..3 {
        let s = stat(&got[k]).expect("seeds");
        let se = s.sd.expect("several") / (s.count as f64).sqrt();
        assert!(
            (s.mean - want[k]).abs() <= 3.0 * se,
            "k >= {}: {} against {} (se {se})",
            k + 1,
            s.mean,
            want[k]
        );
    }
    // The count itself is Poisson with mean λ · A = 360.
    let n = stat(&counts).expect("seeds");
    assert!(
        (n.mean - 360.0).abs() <= 3.0 * (360.0f64 / 40.0).sqrt(),
        "{}",
        n.mean
    );
    let scn = scenario(
        30,
        30,
        10.0,
        &format!("deployment = \"poisson\"\ndensity_per_km2 = {density}\n"),
        7,
    );
    assert_eq!(
        positions(&scn),
        positions(&scn),
        "a seed draws the same sensors"
    );
}

/// Uniform deployments: exactly `count` sensors; a point away from the edges is covered
/// with probability 1 − (1 − πr²/A)ⁿ.
#[test]
fn uniform_coverage_follows_the_binomial() {
    let r = 6.0;
    let n = 300;
    let want = 1.0 - (1.0 - PI * r * r / 90_000.0).powi(n);
    let got: Vec<f64> = (0..40)
        .map(|seed| {
            let scn = scenario(
                30,
                30,
                10.0,
                &format!("deployment = \"uniform\"\ncount = {n}\nsensing_range_m = {r}\n"),
                seed,
            );
            let pts = positions(&scn);
            assert_eq!(pts.len(), n as usize);
            covered_in(
                &pts,
                r,
                (2.0 * r, 2.0 * r, 300.0 - 2.0 * r, 300.0 - 2.0 * r),
            )[0]
        })
        .collect();
    let s = stat(&got).expect("seeds");
    let se = s.sd.expect("several") / (s.count as f64).sqrt();
    assert!(
        (s.mean - want).abs() <= 3.0 * se,
        "{} against {want}",
        s.mean
    );
}

/// The sensors no radio path joins to a corner, against a brute-force search.
#[test]
fn disconnected_sensors_match_a_brute_force_search() {
    for (seed, count, range) in [(1, 150, 25.0), (2, 60, 30.0), (3, 400, 12.0)] {
        let text = format!("deployment = \"uniform\"\ncount = {count}\n");
        let mut scn = scenario(30, 30, 10.0, &text, seed);
        scn.radio.range_m = range;
        let pts = positions(&scn);
        let c = coverage(&scn, &pts);
        let close = |a: (f64, f64), b: (f64, f64)| {
            (a.0 - b.0).powi(2) + (a.1 - b.1).powi(2) <= range * range
        };
        let mut reached: Vec<bool> = pts
            .iter()
            .map(|&p| {
                [(0.0, 0.0), (300.0, 0.0), (0.0, 300.0), (300.0, 300.0)]
                    .iter()
                    .any(|&q| close(p, q))
            })
            .collect();
        loop {
            let before = reached.iter().filter(|r| **r).count();
            for i in 0..pts.len() {
                if !reached[i] && (0..pts.len()).any(|j| reached[j] && close(pts[i], pts[j])) {
                    reached[i] = true;
                }
            }
            if reached.iter().filter(|r| **r).count() == before {
                break;
            }
        }
        let want = reached.iter().filter(|r| !**r).count() as u64;
        assert_eq!(c.disconnected_sensors, want, "seed {seed}");
    }
}

/// The bands of scan lines are put together in order: one thread or several give the same
/// bits; and holes are joined across the bands' seams as within a band.
#[test]
fn threads_and_bands_change_nothing() {
    let scn = scenario(30, 40, 10.0, "deployment = \"uniform\"\ncount = 900\n", 7);
    let pts = positions(&scn);
    let window = (0.0, 0.0, 400.0, 300.0);
    let one = scan_on(&pts, 5.0, window, 1, BANDS);
    for threads in [2, 3, 16] {
        let more = scan_on(&pts, 5.0, window, threads, BANDS);
        assert_eq!(
            one.covered.map(f64::to_bits),
            more.covered.map(f64::to_bits)
        );
        assert_eq!(one.holes.parent, more.holes.parent, "{threads} threads");
        let bits = |s: &Scan| s.holes.area.iter().map(|a| a.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&one), bits(&more));
    }
    let holes = |s: &Scan| {
        let mut a: Vec<f64> = (0..s.holes.parent.len())
            .filter(|&i| s.holes.parent[i] == i)
            .map(|i| s.holes.area[i])
            .collect();
        a.sort_by(f64::total_cmp);
        a
    };
    let whole = scan_on(&pts, 5.0, window, 1, 1);
    assert!(holes(&whole).len() > 20, "{} holes", holes(&whole).len());
    for bands in [2, 16, 999] {
        let banded = scan_on(&pts, 5.0, window, 2, bands);
        let (a, b) = (holes(&whole), holes(&banded));
        assert_eq!(a.len(), b.len(), "{bands} bands");
        for (x, y) in a.iter().zip(&b) {
            assert!(
                (x - y).abs() <= 1e-9 * x.max(1.0),
                "{bands} bands: {x} against {y}"
            );
        }
        for k in 0..3 {
            assert!((whole.covered[k] - banded.covered[k]).abs() <= 1e-9 * whole.area);
        }
    }
}

/// Sensors crowding a few lines: the bands are cut where the sensors fall, so each holds
/// about as many discs (and the two cores share the work), and the scan comes out as in
/// one band.
#[test]
fn bands_hold_about_as_many_discs_where_sensors_crowd_a_few_lines() {
    let scn = scenario(20, 30, 10.0, "deployment = \"uniform\"\ncount = 100\n", 4);
    let mut pts = positions(&scn);
    for k in 0..900u32 {
        let a = f64::from(k * 7919 % 900) / 900.0;
        pts.push((300.0 * a, 150.0 + 3.0 * f64::from(k % 31) / 31.0));
    }
    let (r, window) = (5.0, (0.0, 0.0, 300.0, 200.0));
    let (lines, h) = lines_of(200.0, r, STRIPS_PER_R);
    let mut by_y = pts.clone();
    by_y.sort_by(|a, b| a.1.total_cmp(&b.1));
    let cuts = band_cuts(&by_y, (0.0, h, lines), BANDS);
    assert_eq!((cuts[0], cuts[cuts.len() - 1]), (0, lines));
    assert!(cuts.windows(2).all(|w| w[0] < w[1]), "{cuts:?}");
    // Each band's sensors (by the line their centre is on): within one line's of a share.
    let most_on_a_line = 900 / 31 + 100;
    for w in cuts.windows(2) {
        let (lo, hi) = (w[0] as f64 * h, w[1] as f64 * h);
        let held = pts.iter().filter(|p| p.1 >= lo && p.1 < hi).count();
        assert!(
            held <= 1000 / BANDS + most_on_a_line,
            "{held} in {w:?} of {cuts:?}"
        );
    }
    let one = scan_on(&pts, r, window, 1, 1);
    let banded = scan_on(&pts, r, window, 2, BANDS);
    for k in 0..3 {
        assert!((one.covered[k] - banded.covered[k]).abs() <= 1e-9 * one.area);
    }
    let holes = |s: &Scan| {
        let roots = (0..s.holes.parent.len()).filter(|&i| s.holes.parent[i] == i);
        let largest = roots.clone().map(|i| s.holes.area[i]).fold(0.0, f64::max);
        (roots.count(), largest)
    };
    let ((n1, a1), (n2, a2)) = (holes(&one), holes(&banded));
    assert!(
        n1 == n2 && (a1 - a2).abs() <= 1e-9 * a1,
        "{n1} {a1} / {n2} {a2}"
    );
    // As Shapely's exact union of these discs (each a 1024-gon) has them: four holes, the
    // largest 38 703.32 m².
    assert_eq!(n1, 4);
    assert!((a1 - 38_703.32).abs() < 1e-4 * a1, "{a1}");
}

/// Coverage as sensors die is the exact share of the survivors, death after death: on the
/// paper's grid (discs that only touch, each death taking a whole disc) and on a uniform
/// deployment (overlapping discs, clipped at the edges).
#[test]
fn decay_is_the_exact_share_of_the_survivors() {
    for sensors in [
        "deployment = \"grid-centre\"\n",
        "deployment = \"uniform\"\ncount = 250\n",
    ] {
        let scn = scenario(10, 12, 10.0, sensors, 3);
        let pts = positions(&scn);
        let r = scn.deployment.sensing_range_m;
        let mut decay = Decay::new(&scn, pts.clone());
        let whole = covered_in(&pts, r, (0.0, 0.0, 120.0, 100.0))[0];
        assert!((decay.covered() - whole).abs() < 1e-12, "{sensors}");
        // Sensors die in a scrambled order; some twice (the second changes nothing).
        let mut alive: Vec<bool> = vec![true; pts.len()];
        for step in 0..pts.len() {
            let i = (step * 37 + 11) % pts.len();
            let got = decay.die(i);
            assert_eq!(decay.die(i), got, "a second death changes nothing");
            alive[i] = false;
            if step % 7 == 0 || step + 1 == pts.len() {
                let left: Vec<(f64, f64)> = pts
                    .iter()
                    .zip(&alive)
                    .filter(|(_, a)| **a)
                    .map(|(p, _)| *p)
                    .collect();
                let want = covered_in(&left, r, (0.0, 0.0, 120.0, 100.0))[0];
                assert!(
                    (got - want).abs() < 1e-9,
                    "{sensors} step {step}: {got} against {want}"
                );
            }
        }
        assert!(decay.covered() < 1e-9, "{sensors}: nobody left");
    }
}

/// The scan's share covered at least once is within 0.1% of the domain of the exact one,
/// on lattices (where the errors at the discs' crossings line up worst: the triangular one
/// from spacing √3 r to 2r, the square one from r = L/2 to L/√2) and on random deployments
/// (where they cancel, to a few millionths).
#[test]
fn the_scan_keeps_within_its_bound_of_the_exact_share() {
    let mut worst: f64 = 0.0;
    let mut check = |pts: &[(f64, f64)], r: f64, window, bound: f64| {
        let exact = covered_in(pts, r, window)[0];
        let s = scan(pts, r, window);
        let off = (s.covered[0] / s.area - exact).abs();
        assert!(off < bound, "{} sensors, r = {r}: {off}", pts.len());
        worst = worst.max(off);
    };
    let r = 5.0;
    for i in 0..20 {
        let s = 3f64.sqrt() * r + (2.0 * r - 3f64.sqrt() * r) * (i as f64 + 0.5) / 20.0;
        let scn = scenario(
            30,
            30,
            10.0,
            &format!("deployment = \"triangular\"\nspacing_m = {s}\nsensing_range_m = {r}\n"),
            0,
        );
        check(&positions(&scn), r, (0.0, 0.0, 300.0, 300.0), 1e-3);
        let rr = 5.0 + (50f64.sqrt() - 5.0) * (i as f64 + 0.5) / 20.0;
        let scn = scenario(30, 30, 10.0, &format!("sensing_range_m = {rr}\n"), 0);
        check(&positions(&scn), rr, (0.0, 0.0, 300.0, 300.0), 1e-3);
    }
    for density in [3000.0, 10000.0, 30000.0, 100000.0] {
        for seed in 0..3 {
            let scn = scenario(
                30,
                30,
                10.0,
                &format!("deployment = \"poisson\"\ndensity_per_km2 = {density}\n"),
                seed,
            );
            check(&positions(&scn), r, (0.0, 0.0, 300.0, 300.0), 1e-4);
        }
    }
    assert!(worst > 0.0, "the scan is not the exact share");
}

/// The exact share's parts are found on several threads and added in one order: the same
/// bits on 1, 2 and 3 threads, death after death.
#[test]
fn the_exact_share_is_the_same_on_any_threads() {
    let scn = scenario(60, 60, 10.0, "deployment = \"uniform\"\ncount = 9000\n", 5);
    let pts = positions(&scn);
    let window = (0.0, 0.0, 600.0, 600.0);
    let whole = Decay::within(pts.clone().into(), 5.0, window, 1);
    for threads in [2, 3] {
        let (mut one, mut more) = (
            whole.clone(),
            Decay::within(pts.clone().into(), 5.0, window, threads),
        );
        assert_eq!(
            one.covered().to_bits(),
            more.covered().to_bits(),
            "{threads}"
        );
        for i in (0..pts.len()).step_by(97) {
            assert_eq!(one.die(i).to_bits(), more.die(i).to_bits());
        }
        assert!(one.covered() < whole.covered());
    }
}

/// Sensors that come in bucket order (dropped at random, numbered by cell, the cells 2r
/// wide) are taken as they come, others sorted into it: the same decay bit for bit when the
/// sorting gives the same order, death after death.
#[test]
fn sensors_in_bucket_order_or_sorted_into_it_decay_alike() {
    let scn = scenario(30, 30, 10.0, "deployment = \"uniform\"\ncount = 2000\n", 9);
    let pts = positions(&scn);
    let n = pts.len();
    // The first and the last swapped: two buckets apart, sorted back where they were.
    let mut swapped = pts.clone();
    swapped.swap(0, n - 1);
    let window = (0.0, 0.0, 300.0, 300.0);
    let mut taken = Decay::within(pts.clone().into(), 5.0, window, 2);
    let mut sorted = Decay::within(swapped.into(), 5.0, window, 2);
    assert!(taken.taken_as_they_came() && !sorted.taken_as_they_came());
    assert_eq!(taken.covered().to_bits(), sorted.covered().to_bits());
    for i in (0..n).step_by(13).chain([n - 1]) {
        let j = match i {
            0 => n - 1,
            i if i == n - 1 => 0,
            i => i,
        };
        assert_eq!(taken.position(i), sorted.position(j));
        assert_eq!(
            taken.die(i).to_bits(),
            sorted.die(j).to_bits(),
            "sensor {i}"
        );
    }
    assert!(taken.alive() < n);
}

/// A deployment drawn once is handed again while someone holds it, and drawn afresh (the
/// same) once nobody does; another seed or grid is another deployment.
#[test]
fn the_same_deployment_is_shared_while_held() {
    let scn = scenario(20, 30, 10.0, "deployment = \"uniform\"\ncount = 700\n", 21);
    let held = shared_positions(&scn);
    assert!(Arc::ptr_eq(&held, &shared_positions(&scn)));
    assert_eq!(*held, positions(&scn));
    let other = scenario(20, 30, 10.0, "deployment = \"uniform\"\ncount = 700\n", 22);
    let theirs = shared_positions(&other);
    assert!(!Arc::ptr_eq(&held, &theirs) && *theirs != *held);
    let wider = scenario(20, 31, 10.0, "deployment = \"uniform\"\ncount = 700\n", 21);
    assert_eq!(*shared_positions(&wider), positions(&wider));
    let kept = (*held).clone();
    drop(held);
    assert_eq!(*shared_positions(&scn), kept);
}

#[test]
fn random_drops_are_the_stream_s_draws_in_cell_order() {
    // Enough sensors to be drawn and sorted in parts; grids long, tall and small.
    for (rows, cols, deployment) in [
        (7, 13, "deployment = \"uniform\"\ncount = 100003"),
        (1, 40, "deployment = \"uniform\"\ncount = 70000"),
        (300, 1, "deployment = \"uniform\"\ncount = 70000"),
        (20, 30, "deployment = \"poisson\"\ndensity_per_km2 = 2.5e7"),
    ] {
        let scn = scenario(rows, cols, 10.0, deployment, 11);
        let (w, h) = domain(&scn);
        let got = positions(&scn);
        // The plain way: every draw in turn, then a stable sort by the cell each stands in.
        let (id, n) = match scn.deployment.deployment {
            wsan_model::Deployment::Uniform { count } => (0, count as usize),
            _ => (2, got.len()),
        };
        let mut d = crate::rng::Streams::new(11).stream(DEPLOY, id, 0);
        let mut want: Vec<(f64, f64)> = (0..n).map(|_| (d.unit() * w, d.unit() * h)).collect();
        want.sort_by_key(|&p| crate::stands_in(p, 10.0, rows, cols));
        assert!(n > 1 << 16, "{deployment}: {n} sensors are drawn in parts");
        assert_eq!(got, want, "{rows} x {cols}, {deployment}");
    }
}

/// Parts found ring by ring, nearest first, are those found from every live neighbour within
/// 2r, death after death: on random drops with sensors standing two and three at a point
/// and crowding into a corner of their own, from a range short beside the spacing to one
/// wider than the window.
#[test]
fn parts_found_ring_by_ring_are_those_from_every_neighbour_within_2r() {
    for (seed, r) in [(1, 2.0), (2, 6.0), (3, 15.0), (4, 40.0), (5, 400.0)] {
        let scn = scenario(
            10,
            12,
            10.0,
            "deployment = \"uniform\"\ncount = 300\n",
            seed,
        );
        let mut pts = positions(&scn);
        // Some stand where others do (one of them three at a point), and 150 crowd into a
        // square of 6 m, so that the parts there have many neighbours.
        for k in [7, 50, 51, 120, 120] {
            pts.push(pts[k]);
        }
        for k in 0..150 {
            let (a, b) = ((k * 37 % 150) as f64 / 25.0, (k * 61 % 150) as f64 / 25.0);
            pts.push((40.0 + a, 30.0 + b));
        }
        let window = (0.0, 0.0, 120.0, 100.0);
        let pts = Arc::new(pts);
        let mut rings = Decay::found(pts.clone(), r, window, 2, Some(true));
        let mut every = Decay::found(pts.clone(), r, window, 1, Some(false));
        assert!(rings.ring_by_ring() && !every.ring_by_ring());
        let close = |a: f64, b: f64| (a - b).abs() < 1e-12;
        assert!(close(rings.covered(), every.covered()), "r {r}");
        for step in 0..pts.len() {
            // The sensors standing together die first, then the rest scrambled.
            let i = match step {
                0 => 7,
                1 => 120,
                s => (s * 37 + 11) % pts.len(),
            };
            let (a, b) = (rings.die(i), every.die(i));
            assert!((a - b).abs() < 1e-9, "r {r} step {step}: {a} against {b}");
        }
        // The two the scramble stood in for, and any it met twice.
        for i in 0..pts.len() {
            let (a, b) = (rings.die(i), every.die(i));
            assert!((a - b).abs() < 1e-9, "r {r} sensor {i}: {a} against {b}");
        }
        assert!(rings.covered() < 1e-9 && every.covered() < 1e-9, "r {r}");
    }
}

/// Sensors crowded along a road in a deployment sparse on the whole: the parts in the
/// crowded buckets (found over small buckets of their own) are those every live sensor
/// within 2r cuts, found by brute force, death after death among the crowd.
#[test]
fn parts_of_sensors_crowded_where_they_stand_are_those_every_neighbour_cuts() {
    let scn = scenario(20, 30, 10.0, "deployment = \"uniform\"\ncount = 200\n", 9);
    let mut pts = positions(&scn);
    let sparse = pts.len();
    // 500 along a road 3 m wide and 60 m long, at no point twice.
    for k in 0..500u32 {
        let a = f64::from(k * 7919 % 500) / 500.0;
        let b = f64::from(k * 104_729 % 499) / 499.0;
        pts.push((120.0 + 60.0 * a, 80.0 + 3.0 * b));
    }
    let (r, window) = (5.0, (0.0, 0.0, 300.0, 200.0));
    let brute = |alive: &[bool]| -> f64 {
        let mut cut = super::clip::Clip::default();
        let mut sum = 0.0;
        for (k, &p) in pts.iter().enumerate().filter(|(k, _)| alive[*k]) {
            let near: Vec<super::clip::Near> = (0..pts.len())
                .filter(|&m| m != k && alive[m])
                .filter(|&m| (pts[m].0 - p.0).hypot(pts[m].1 - p.1) < 2.0 * r)
                .map(|m| super::clip::Near {
                    k: m as u32,
                    at: pts[m],
                })
                .collect();
            sum += cut.part(k as u32, p, &near, r, window);
        }
        sum / (300.0 * 200.0)
    };
    let mut decay = Decay::found(Arc::new(pts.clone()), r, window, 2, None);
    assert!(!decay.ring_by_ring(), "sparse on the whole");
    assert!(decay.crowded_buckets() >= 4, "{}", decay.crowded_buckets());
    let mut alive = vec![true; pts.len()];
    let want = brute(&alive);
    assert!(
        (decay.covered() - want).abs() < 1e-12,
        "{} against {want}",
        decay.covered()
    );
    for step in 0..400 {
        let i = sparse + (step * 37 + 11) % 500;
        let got = decay.die(i);
        alive[i] = false;
        if step % 50 == 0 || step == 399 {
            let want = brute(&alive);
            assert!(
                (got - want).abs() < 1e-12,
                "step {step}: {got} against {want}"
            );
        }
    }
}

/// A range beyond the window's diagonal covers it all (a range whose square overflows
/// included), whoever is left alive.
#[test]
fn a_range_wider_than_the_domain_covers_it_all() {
    for r in ["500.0", "1e200", "1e300"] {
        let scn = scenario(
            10,
            12,
            10.0,
            &format!("deployment = \"uniform\"\ncount = 40\nsensing_range_m = {r}\n"),
            9,
        );
        let pts = positions(&scn);
        let c = coverage(&scn, &pts);
        for k in c.covered_k {
            assert!((k - 1.0).abs() < 1e-12, "r {r}: {:?}", c.covered_k);
        }
        assert!(c.uncovered_per_cell_m2 < 1e-9, "r {r}");
        assert_eq!(c.holes, 0, "r {r}");
        let mut decay = Decay::new(&scn, pts.clone());
        for i in 1..pts.len() {
            let left = decay.die(i);
            assert!((left - 1.0).abs() < 1e-12, "r {r}: {left} with {i} dead");
        }
    }
}

/// The holes: the tests of what joins two stretches and what parts them.
mod holes;
