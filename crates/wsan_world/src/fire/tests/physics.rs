//! The fires from published physics on rasters: Rothermel over fuel and elevation maps,
//! and Alexandridis' automaton against a reference written here.

use super::*;
use wsan_model::scenario::alexandridis_constants::{C1, C2, P_H};
use wsan_model::stats::stat;

/// An ESRI ASCII grid of `rows × cols` cells of `size` m, `value(row, col)` (0-based).
fn asc(rows: u32, cols: u32, size: f64, value: impl Fn(u32, u32) -> f64) -> String {
    let mut s = format!(
        "ncols {cols}\nnrows {rows}\nxllcorner 500000\nyllcorner 4100000\ncellsize {size}\nNODATA_value -9999\n"
    );
    for r in 0..rows {
        let row: Vec<String> = (0..cols).map(|c| value(r, c).to_string()).collect();
        s.push_str(&row.join(" "));
        s.push('\n');
    }
    s
}

const MOIST: &str =
    "moisture = { d1h = 0.06, d10h = 0.07, d100h = 0.08, live_herb = 0.6, live_woody = 0.9 }\n";

fn rothermel(extra: &str) -> String {
    format!(
        "actors = []\n[grid]\nrows = 21\ncols = 21\ncell_size_m = 10.0\n[fire]\nmodel = \"rothermel\"\n{MOIST}ignitions = [{{ cell = [11, 11] }}]\n{extra}"
    )
}

/// A fuel raster of one model burns as that model named once; the grass half of a raster
/// half grass (GR2), half timber litter (TL1) carries the fire faster than the litter half;
/// NODATA and NB cells never catch.
#[test]
fn a_fuel_raster_gives_each_cell_its_model() {
    let gr2 = asc(21, 21, 10.0, |_, _| 102.0);
    let (_, named) = run(&rothermel("fuel_model = \"GR2\"\n"), u64::MAX);
    let (_, mapped) = run_with(
        &rothermel("fuel_map = \"f.asc\"\n"),
        &[("f.asc", gr2)],
        u64::MAX,
    );
    assert_eq!(named.happened, mapped.happened);

    let split = asc(21, 21, 10.0, |_, c| match c {
        0 => -9999.0,
        1..=10 => 181.0,
        11..=19 => 102.0,
        _ => 91.0,
    });
    let (w, log) = run_with(
        &rothermel("fuel_map = \"f.asc\"\n"),
        &[("f.asc", split)],
        u64::MAX,
    );
    let at = arrivals(&log, 21 * 21);
    let east = at[10 * 21 + 19].expect("the grass burned");
    let west = at[10 * 21 + 1].expect("the litter burned");
    assert!(3 * east < west, "grass {east} ns, litter {west} ns");
    for r in 0..21 {
        assert!(
            at[r * 21].is_none() && !w.cells()[r * 21].has_fuel(),
            "NODATA"
        );
        assert!(at[r * 21 + 20].is_none(), "NB1 does not burn");
    }
}

/// An elevation raster of a plane tilted `slope` toward row 1 gives the fire of
/// `slope_deg = slope, upslope_to_deg = 0` (Horn's slope of a plane is the plane's), away
/// from the raster's edges, where the slope is a cell's own elevation standing in.
#[test]
fn an_elevation_raster_of_a_plane_is_that_slope() {
    let rise = 20f64.to_radians().tan() * 10.0;
    let plane = asc(21, 21, 10.0, |r, _| 1000.0 - rise * f64::from(r));
    let (_, tilted) = run_with(
        &rothermel("fuel_model = \"GR2\"\nelevation_map = \"e.asc\"\n"),
        &[("e.asc", plane)],
        u64::MAX,
    );
    let (_, sloped) = run(
        &rothermel("fuel_model = \"GR2\"\nslope_deg = 20.0\nupslope_to_deg = 0.0\n"),
        u64::MAX,
    );
    let (a, b) = (arrivals(&tilted, 441), arrivals(&sloped, 441));
    for r in 1..20 {
        for c in 1..20 {
            let (x, y) = (a[r * 21 + c], b[r * 21 + c]);
            // The same to the nanosecond where the paths cross only inner cells.
            if (3..18).contains(&r) && (3..18).contains(&c) {
                let (x, y) = (x.expect("caught") as f64, y.expect("caught") as f64);
                assert!(
                    (x - y).abs() <= 1e-9 * y + 1.0,
                    "[{r}, {c}]: {x} against {y}"
                );
            }
        }
    }
    // Uphill (row 1) first.
    assert!(a[21 + 10] < a[19 * 21 + 10]);
}

#[test]
fn rasters_are_held_to_the_grid() {
    let cases = [
        (asc(20, 21, 10.0, |_, _| 102.0), "is 20 x 21 cells"),
        (asc(21, 21, 30.0, |_, _| 102.0), "has cellsize 30"),
        (
            asc(21, 21, 10.0, |_, _| 777.0),
            "holds 777 at [1, 1], not a fuel model",
        ),
        (
            "ncols 21\nnrows 21\n".to_string(),
            "malformed fuel map f.asc:2",
        ),
    ];
    for (text, want) in cases {
        let mut load = |_: &str| Ok(text.clone());
        let e =
            Scenario::from_toml_str_with(&rothermel("fuel_map = \"f.asc\"\n"), "t.toml", &mut load)
                .expect_err("bad raster");
        assert!(e.to_string().contains(want), "{e}");
        assert!(e.to_string().contains("t.toml:10:12"), "{e}");
    }
}

fn alexandridis(rows: u32, extra: &str, seed: u64) -> String {
    let c = rows / 2 + 1;
    format!(
        "actors = []\nseed = {seed}\n[grid]\nrows = {rows}\ncols = {rows}\ncell_size_m = 10.0\n[fire]\nmodel = \"alexandridis\"\nignitions = [{{ cell = [{c}, {c}] }}]\n{extra}"
    )
}

/// The wind factor toward the wind over the factor against it is exp(2·c2·V) exactly, and
/// toward the wind it is exp(c1·V).
#[test]
fn alexandridis_wind_factor_head_to_back_is_exp_2_c2_v() {
    for v in [0.0, 2.5, 8.0] {
        let scn = Scenario::from_toml_str(
            &alexandridis(
                5,
                &format!("wind = {{ speed_mps = {v}, to_deg = 90 }}\n"),
                0,
            ),
            "t.toml",
        )
        .expect("valid");
        let FireModel::Alexandridis(a) = &scn.fire.model else {
            panic!("alexandridis")
        };
        let (head, back) = (a.wind_factor((0, 1)), a.wind_factor((0, -1)));
        let want = (2.0 * C2 * v).exp();
        assert!(
            (head / back - want).abs() <= 1e-12 * want,
            "{v}: {}",
            head / back
        );
        assert!((head - (C1 * v).exp()).abs() <= 1e-12, "{v}: {head}");
        assert_eq!(a.p_burn(0, 1, (0, 1), 10.0), (P_H * head).min(1.0));
    }
}

/// splitmix64: the reference's own draws, nothing shared with the world's.
struct Mix(u64);
impl Mix {
    fn unit(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// Alexandridis et al.'s automaton as they state it, written apart from the world: states
/// 2 (can burn), 3 (burning), 4 (burned); each step every burning cell tries each of its 8
/// neighbours in state 2 with `p_burn`, then is burned. Returns the cells that burned.
fn reference(n: usize, veg: f64, wind: (f64, f64), rise_per_row: f64, seed: u64) -> Vec<usize> {
    let (v, to_deg) = wind;
    let mut rng = Mix(seed.wrapping_mul(0x2545_F491_4F6C_DD1D) ^ 0xA5A5);
    let mut state = vec![2u8; n * n];
    let c = n / 2;
    state[c * n + c] = 3;
    let elev = |r: usize| -rise_per_row * r as f64;
    loop {
        let burning: Vec<usize> = (0..n * n).filter(|&i| state[i] == 3).collect();
        if burning.is_empty() {
            break;
        }
        let mut next = Vec::new();
        for &i in &burning {
            let (r, col) = ((i / n) as i64, (i % n) as i64);
            for dr in -1..=1i64 {
                for dc in -1..=1i64 {
                    let (rr, cc) = (r + dr, col + dc);
                    if (dr, dc) == (0, 0) || rr < 0 || cc < 0 || rr >= n as i64 || cc >= n as i64 {
                        continue;
                    }
                    let j = rr as usize * n + cc as usize;
                    if state[j] != 2 {
                        continue;
                    }
                    let theta = (dc as f64).atan2(-dr as f64) - to_deg.to_radians();
                    let pw = (0.045 * v).exp() * (v * 0.131 * (theta.cos() - 1.0)).exp();
                    let l = 10.0 * ((dr * dr + dc * dc) as f64).sqrt();
                    let slope = ((elev(rr as usize) - elev(r as usize)) / l)
                        .atan()
                        .to_degrees();
                    let ps = (0.078 * slope).exp();
                    if rng.unit() < (0.58 * veg * pw * ps).min(1.0) {
                        next.push(j);
                    }
                }
            }
        }
        for &i in &burning {
            state[i] = 4;
        }
        for j in next {
            if state[j] == 2 {
                state[j] = 3;
            }
        }
    }
    (0..n * n).filter(|&i| state[i] == 4).collect()
}

/// How many cells burned, and how far they lie toward compass direction `to_deg` from the
/// centre of an `n × n` grid, summed (cells).
fn area_and_shift(burned: &[usize], n: usize, to_deg: f64) -> (f64, f64) {
    let (s, c) = to_deg.to_radians().sin_cos();
    let mid = (n / 2) as f64;
    let shift = burned
        .iter()
        .map(|&i| ((i % n) as f64 - mid) * s - ((i / n) as f64 - mid) * c)
        .sum();
    (burned.len() as f64, shift)
}

/// The mean burned area over seeds, with no wind, with wind and up a slope, matches the
/// reference's, and so does how far the burned cells lie toward the wind or up the slope:
/// each difference of means lies within 3 standard errors of it.
#[test]
fn alexandridis_burns_as_the_reference_does_on_average() {
    const N: u32 = 25;
    const SEEDS: u64 = 300;
    // Sparse agricultural land, (1 - 0.3)(1 - 0.4): p_burn 0.24 on the flat, near the
    // threshold where the burned area is most sensitive to it.
    const VEG: f64 = 0.7 * 0.6;
    let rise = 2.0; // metres per row, up toward row 1: an 11.3° slope
    let elev = asc(N, N, 10.0, |r, _| -rise * f64::from(r));
    for (name, extra, wind, rise, head) in [
        ("calm", String::new(), (0.0, 0.0), 0.0, 0.0),
        (
            "wind",
            "wind = { speed_mps = 6.0, to_deg = 45 }\n".to_string(),
            (6.0, 45.0),
            0.0,
            45.0,
        ),
        (
            "slope",
            "elevation_map = \"e.asc\"\n".to_string(),
            (0.0, 0.0),
            rise,
            0.0,
        ),
    ] {
        let ours: Vec<(f64, f64)> = (0..SEEDS)
            .map(|seed| {
                let text = alexandridis(N, &extra, seed);
                let text = format!("{text}vegetation = \"agricultural\"\ndensity = \"sparse\"\n");
                let (_, log) = run_with(&text, &[("e.asc", elev.clone())], u64::MAX);
                let burned: Vec<usize> = log
                    .happened
                    .iter()
                    .filter_map(|(_, h)| match h {
                        Happened::Ignition(i) => Some(*i as usize),
                        _ => None,
                    })
                    .collect();
                area_and_shift(&burned, N as usize, head)
            })
            .collect();
        let theirs: Vec<(f64, f64)> = (0..SEEDS)
            .map(|seed| {
                area_and_shift(
                    &reference(N as usize, VEG, wind, rise, seed),
                    N as usize,
                    head,
                )
            })
            .collect();
        for (what, pick) in [("area", 0), ("shift", 1)] {
            let get = |v: &[(f64, f64)]| -> Vec<f64> {
                v.iter()
                    .map(|p| if pick == 0 { p.0 } else { p.1 })
                    .collect()
            };
            let (a, b) = (
                stat(&get(&ours)).expect("runs"),
                stat(&get(&theirs)).expect("runs"),
            );
            let (sa, sb) = (a.sd.expect("several"), b.sd.expect("several"));
            let se = (sa.powi(2) / a.count as f64 + sb.powi(2) / b.count as f64).sqrt();
            assert!(
                (a.mean - b.mean).abs() <= 3.0 * se,
                "{name} {what}: {} ± {sa} against {} ± {sb} (se {se})",
                a.mean,
                b.mean,
            );
            if what == "shift" && name != "calm" {
                assert!(
                    a.mean > 3.0 * se,
                    "{name}: the fire leans its way ({})",
                    a.mean
                );
            }
            eprintln!(
                "{name} {what}: {:.2} against {:.2} (se {se:.2})",
                a.mean, b.mean
            );
        }
    }
}

/// A burning cell tries its neighbours one step after it caught and is out by then; an
/// actor's putting it out first stops it.
#[test]
fn alexandridis_steps_and_burns_out() {
    let text = alexandridis(
        9,
        "step_s = 30\nvegetation = \"pine\"\ndensity = \"dense\"\n",
        3,
    );
    let (w, log) = run(&text, u64::MAX);
    // p_burn = 0.58 · 1.4 · 1.3 > 1: every neighbour catches, ring by ring.
    let at = arrivals(&log, 81);
    for r in 0..9i32 {
        for c in 0..9i32 {
            let ring = (r - 4).abs().max((c - 4).abs()) as u64;
            assert_eq!(
                at[(r * 9 + c) as usize],
                Some(ring * 30_000_000_000),
                "[{r}, {c}]"
            );
        }
    }
    assert!(log
        .happened
        .contains(&(30_000_000_000, Happened::BurnOut(40))));
    assert!(w.cells().iter().all(|c| !c.is_burning()));
}
