//! How long an actor takes to move: a grid step with its turn, and a straight segment of an
//! any-angle path (its length over the speed, its turn pro rata, and the time it enters each
//! cell on the way). Angles are computed from `+ − × ÷` and `√` alone, so every machine gives
//! the same nanosecond.

use wsan_model::time::seconds_to_clock;
use wsan_model::{ActorConfig, Cell, SimTime};

use crate::Direction;

/// The time of one step and its heading; `None` when the step with its turn takes longer
/// than the clock holds (it never ends).
pub fn step_time(
    cfg: &ActorConfig,
    heading: Option<Direction>,
    from: Cell,
    to: Cell,
) -> (Option<SimTime>, Direction) {
    let dir = Direction::of_step(from, to).unwrap_or(Direction::ALL[0]);
    let base = if dir.is_diagonal() {
        cfg.diagonal_ns
    } else {
        cfg.straight_ns
    };
    let turns = heading.map_or(0, |h| h.turns_to(dir));
    let dt = SimTime::from(turns)
        .checked_mul(cfg.rotation_ns_per_45deg)
        .and_then(|turn| base.checked_add(turn));
    (dt, dir)
}

/// One straight segment of an any-angle path: its time, direction and turning time.
pub struct Segment {
    /// Its time: its length over the speed plus the turn; `None` when longer than the
    /// clock holds.
    pub total: Option<SimTime>,
    /// Its direction, `to − from` in rows and columns.
    pub vector: (i64, i64),
    /// The turn from the last segment's direction at `rotation_s_per_45deg` per 45°, pro
    /// rata.
    pub turn_ns: Option<SimTime>,
}

/// The segment from `from` to `to` after one in direction `last`.
pub fn segment_time(
    cfg: &ActorConfig,
    cell_size_m: f64,
    last: Option<(i64, i64)>,
    from: Cell,
    to: Cell,
) -> Segment {
    let v = (
        i64::from(to.row) - i64::from(from.row),
        i64::from(to.col) - i64::from(from.col),
    );
    let travel = travel_ns(cfg, cell_size_m, from, to, 1.0);
    let eighths = last.map_or(0.0, |u| turn_in_eighths(u, v));
    let turn = seconds_to_clock(cfg.rotation_ns_per_45deg as f64 * 1e-9 * eighths);
    Segment {
        total: travel.zip(turn).and_then(|(x, y)| x.checked_add(y)),
        vector: v,
        turn_ns: turn,
    }
}

/// The time to walk the fraction `f` of the segment from `from` to `to`.
pub fn travel_ns(
    cfg: &ActorConfig,
    cell_size_m: f64,
    from: Cell,
    to: Cell,
    f: f64,
) -> Option<SimTime> {
    let d = crate::theta::euclid(from, to);
    seconds_to_clock(f * d * cell_size_m / cfg.speed_mps)
}

/// The cells a segment enters, each with its time from the segment's start (`turn` first).
pub fn legs(
    cfg: &ActorConfig,
    cell_size_m: f64,
    turn: SimTime,
    from: Cell,
    to: Cell,
) -> Vec<(Cell, SimTime)> {
    crate::theta::crossings(from, to)
        .into_iter()
        .map(|(cell, (n, d))| {
            let f = if n == d { 1.0 } else { n as f64 / d as f64 };
            let t = travel_ns(cfg, cell_size_m, from, to, f).unwrap_or(SimTime::MAX);
            (cell, t.saturating_add(turn))
        })
        .collect()
}

/// The angle between two directions in units of 45° (0 to 4), from `+ − × ÷` and `√` alone,
/// so the same on every machine (libm's `atan2` need not be).
fn turn_in_eighths(u: (i64, i64), v: (i64, i64)) -> f64 {
    let cross = (u.0 * v.1 - u.1 * v.0).unsigned_abs() as f64;
    let dot = (u.0 * v.0 + u.1 * v.1) as f64;
    angle(cross, dot) / std::f64::consts::FRAC_PI_4
}

/// `atan2(y, x)` for `y ≥ 0`, in radians.
fn angle(y: f64, x: f64) -> f64 {
    use std::f64::consts::{FRAC_PI_2, PI};
    if y == 0.0 {
        return if x < 0.0 { PI } else { 0.0 };
    }
    if x < 0.0 {
        return PI - angle(y, -x);
    }
    if y > x {
        FRAC_PI_2 - atan01(x / y)
    } else {
        atan01(y / x)
    }
}

/// `atan(z)` for `0 ≤ z ≤ 1`: halved twice (`atan z = 2 atan(z / (1 + √(1 + z²)))`) to
/// `z ≤ 0.2`, then its series to 10⁻¹⁷.
fn atan01(z: f64) -> f64 {
    let mut z = z;
    let mut scale = 1.0;
    for _ in 0..2 {
        z /= 1.0 + (1.0 + z * z).sqrt();
        scale *= 2.0;
    }
    let z2 = z * z;
    let mut sum = 0.0;
    for k in (0..14).rev() {
        let term = 1.0 / f64::from(2 * k + 1);
        sum = term - z2 * sum;
    }
    scale * z * sum
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn turns_are_measured_in_eighths_of_a_turn_exactly_enough() {
        let e = |u, v| turn_in_eighths(u, v);
        assert_eq!(e((0, 1), (0, 5)), 0.0);
        assert!((e((0, 1), (1, 1)) - 1.0).abs() < 1e-15);
        assert!((e((0, 1), (1, 0)) - 2.0).abs() < 1e-15);
        assert!((e((1, 1), (-1, -1)) - 4.0).abs() < 1e-15);
        assert!((e((0, 1), (-3, -3)) - 3.0).abs() < 1e-15);
        // Against the platform's atan2 where it is exact enough: every angle a grid allows.
        for (a, b) in [((1, 2), (2, -1)), ((3, 1), (1, 3)), ((5, -2), (-1, 7))] {
            let want = {
                let (ua, va) = (
                    f64::atan2(a.0 as f64, a.1 as f64),
                    f64::atan2(b.0 as f64, b.1 as f64),
                );
                let mut d = (ua - va).abs();
                if d > std::f64::consts::PI {
                    d = 2.0 * std::f64::consts::PI - d;
                }
                d / std::f64::consts::FRAC_PI_4
            };
            assert!(
                (e(a, b) - want).abs() < 1e-12,
                "{a:?} {b:?}: {} vs {want}",
                e(a, b)
            );
        }
    }

    #[test]
    fn a_segment_takes_its_length_over_the_speed_and_its_turn_pro_rata() {
        let scn = wsan_model::Scenario::from_toml_str(
            "[grid]\nrows = 9\ncols = 9\ncell_size_m = 10.0\n[[actors]]\nspeed_mps = 2.0\nplanner = \"theta\"\nrotation_s_per_45deg = 4.0\n",
            "t.toml",
        )
        .expect("valid");
        let cfg = &scn.actors[0];
        // 3-4-5: 50 m at 2 m/s, no turn from rest.
        let s = segment_time(cfg, 10.0, None, Cell::new(1, 1), Cell::new(4, 5));
        assert_eq!(s.total, Some(25_000_000_000));
        // After a segment along the row, a right angle: two eighths, 8 s.
        let s = segment_time(cfg, 10.0, Some((0, 1)), Cell::new(1, 1), Cell::new(3, 1));
        assert_eq!(s.turn_ns, Some(8_000_000_000));
        assert_eq!(s.total, Some(18_000_000_000));
        // The cells it enters add up to the segment's time.
        let l = legs(cfg, 10.0, 8_000_000_000, Cell::new(1, 1), Cell::new(3, 1));
        assert_eq!(l.last().map(|x| x.1), s.total);
        assert!(l.windows(2).all(|w| w[0].1 <= w[1].1));
    }
}
