//! Rates, intensities and shapes against BehavePlus's engine: the expected values are the
//! outputs the U.S. Forest Service's `behave` library (the engine of BehavePlus 6) checks
//! itself against in its own test suite, for fuel models GS4 (124) and FM4 at the
//! moistures 6, 7, 8, 60 and 90%. Held to 0.1% (the bar is 1%).

use super::*;

/// Chains per hour in m/min.
const CH_PER_H: f64 = 20.1168 / 60.0;
/// Miles per hour in m/s.
const MPH: f64 = 0.44704;

fn low_moisture() -> Moisture {
    Moisture {
        d1h: 0.06,
        d10h: 0.07,
        d100h: 0.08,
        live_herb: 0.60,
        live_woody: 0.90,
    }
}

fn model(code: &str) -> &'static FuelModel {
    fuels::lookup(code).expect("a standard model")
}

/// 5 mph at 20 ft under the canopy of the test suite (cover, 30 ft tall, crown ratio 0.5).
fn under_canopy(fm: &FuelModel, twenty_ft_mph: f64, cover: f64) -> f64 {
    twenty_ft_mph * MPH * wind_adjustment_factor(fm, cover, 30.0, 0.5)
}

fn slope_pct(pct: f64) -> f64 {
    (pct / 100.0).atan().to_degrees()
}

fn close(what: &str, got: f64, want: f64) {
    let rel = (got - want).abs() / want.abs().max(1e-12);
    assert!(
        rel < 1e-3,
        "{what}: {got} against BehavePlus's {want} ({:.4}% off)",
        rel * 100.0
    );
}

fn fire(code: &str, wind_mps: f64, wind_deg: f64, slope_deg: f64) -> SurfaceFire {
    let d = Drivers {
        midflame_wind_mps: wind_mps,
        wind_from_upslope_deg: wind_deg,
        slope_deg,
    };
    surface_fire(model(code), &low_moisture(), &d).expect("it burns")
}

#[test]
fn head_rates_of_gs4_and_fm4_are_behaveplus_s() {
    let gs4 = model("GS4");
    let wind = under_canopy(gs4, 5.0, 0.5);
    // (wind toward, relative to upslope; slope; expected ch/h), the suite's cases: in its
    // north-oriented ones the relative angle is the wind's bearing less the aspect.
    let cases = [
        ("upslope wind, 30% slope", 0.0, slope_pct(30.0), 8.876216),
        (
            "cross-slope wind, 30% slope",
            90.0,
            slope_pct(30.0),
            7.091665,
        ),
        (
            "wind 45 on aspect 215, 30% slope",
            45.0 - 215.0,
            slope_pct(30.0),
            4.113265,
        ),
        (
            "wind 45 on aspect 5, 30% slope",
            45.0 - 5.0,
            slope_pct(30.0),
            8.503960,
        ),
        (
            "wind 45 on aspect 95, 30 degree slope",
            45.0 - 95.0,
            30.0,
            19.677584,
        ),
    ];
    for (what, deg, slope, want) in cases {
        let f = fire("GS4", wind, deg, slope);
        close(what, f.head_ros_m_per_min, want * CH_PER_H);
    }
    let fm4 = model("4");
    let f = fire("FM4", under_canopy(fm4, 5.0, 0.4), 90.0, 30.0);
    close(
        "FM4, wind 90 on aspect 0, 30 degree slope",
        f.head_ros_m_per_min,
        46.631688 * CH_PER_H,
    );
}

#[test]
fn fireline_intensity_and_the_ellipse_are_behaveplus_s() {
    let gs4 = model("GS4");
    let f = fire("GS4", under_canopy(gs4, 5.0, 0.5), 0.0, slope_pct(30.0));
    // 598.339039 Btu/ft/s; the back and flanks 2.91614659 and 5.08766627 ch/h.
    close(
        "fireline intensity",
        f.fireline_intensity_kw_per_m,
        598.339039 * 3.461_469_46,
    );
    close(
        "flame length",
        f.flame_length_m,
        0.45 * 598.339039_f64.powf(0.46) * 0.3048,
    );
    close("back", f.backing_ros_m_per_min, 2.91614659 * CH_PER_H);
    close("flank", f.flanking_ros_m_per_min, 5.08766627 * CH_PER_H);
    // Normal to the front 90 degrees from the head: 5.596433 ft/min.
    close(
        "normal rate at 90 degrees",
        f.ros_normal_m_per_min(90.0),
        5.596433 * 0.3048,
    );
    // And the flame length there, 6.598148 ft: Byram's from the heat per unit area times
    // that rate, which holds the heat per unit area to BehavePlus's too.
    let btu_per_ft2 = f.heat_per_unit_area_kj_per_m2 / 11.356_538_5;
    let fli_btu_per_ft_s = btu_per_ft2 * 5.596433 / 60.0;
    close(
        "flame length at 90 degrees",
        0.45 * fli_btu_per_ft_s.powf(0.46),
        6.598148,
    );
    // 5 mph at midflame on flat ground: after 3.5869124 min the ellipse's semi-axes are
    // a = 0.628905 and b = 1 chain, its centre c = 0.777482 chains ahead of the ignition,
    // so the head runs b + c, the back b − c and the flanks a.
    let t = 3.5869124;
    let f = fire("GS4", 5.0 * MPH, 0.0, 0.0);
    close("head", f.head_ros_m_per_min, (1.0 + 0.777482) * 20.1168 / t);
    close(
        "back",
        f.backing_ros_m_per_min,
        (1.0 - 0.777482) * 20.1168 / t,
    );
    close("flank", f.flanking_ros_m_per_min, 0.628905 * 20.1168 / t);
    close("length-to-breadth, 5 mph midflame", f.lb_ratio, 1.590064);
    close(
        "head to back",
        f.head_ros_m_per_min / f.backing_ros_m_per_min,
        7.988029,
    );
    for (mph, want) in [(5.0, 1.375624), (15.0, 1.519936)] {
        let f = fire("GS4", under_canopy(gs4, mph, 0.5), 45.0 - 95.0, 30.0);
        close("length-to-breadth, wind 45 on aspect 95", f.lb_ratio, want);
    }
}

#[test]
fn the_fuel_bed_of_gs4_is_behaveplus_s() {
    // The characteristic surface-area-to-volume ratio, dead and live moisture, and the
    // live moisture of extinction BehavePlus's engine gives for GS4 at these moistures.
    let c = characterise(model("GS4"), &low_moisture()).expect("GS4 burns");
    close("characteristic SAVR", c.sigma, 1631.128734);
    close("characteristic dead moisture", c.moisture[0], 0.06005463);
    close("characteristic live moisture", c.moisture[1], 0.85874007);
    close("live moisture of extinction", c.mx_live, 1.37968551);
}

#[test]
fn without_wind_or_slope_the_fire_is_a_circle() {
    let f = fire("GR2", 0.0, 0.0, 0.0);
    assert_eq!(f.lb_ratio, 1.0);
    assert_eq!(f.eccentricity, 0.0);
    assert!((f.head_ros_m_per_min - f.backing_ros_m_per_min).abs() < 1e-12);
    assert!((f.head_ros_m_per_min - f.flanking_ros_m_per_min).abs() < 1e-12);
    for angle in [0.0, 45.0, 90.0, 180.0, 270.0] {
        assert!((f.ros_from_ignition_m_per_min(angle) - f.head_ros_m_per_min).abs() < 1e-12);
    }
}

#[test]
fn uphill_spread_is_faster_by_the_slope_factor() {
    // Rothermel's slope factor 5.275 β^−0.3 tan²θ: with no wind the head runs R0 (1 + φs).
    let flat = fire("TL3", 0.0, 0.0, 0.0);
    let hill = fire("TL3", 0.0, 0.0, 20.0);
    let ratio = hill.head_ros_m_per_min / flat.head_ros_m_per_min;
    let c = characterise(model("TL3"), &low_moisture()).expect("TL3 burns");
    let tan = 20f64.to_radians().tan();
    let phi_s = 5.275 * c.packing.powf(-0.3) * tan * tan;
    assert!(
        (ratio - (1.0 + phi_s)).abs() < 1e-12,
        "{ratio} against 1 + {phi_s}"
    );
    assert_eq!(hill.max_spread_from_upslope_deg, 0.0);
}

#[test]
fn non_burnable_and_too_wet_fuel_carry_no_fire() {
    let d = Drivers {
        midflame_wind_mps: 3.0,
        wind_from_upslope_deg: 0.0,
        slope_deg: 0.0,
    };
    for nb in ["NB1", "NB2", "NB3", "NB8", "NB9", "91"] {
        assert!(
            surface_fire(model(nb), &low_moisture(), &d).is_none(),
            "{nb}"
        );
    }
    // Above the dead moisture of extinction (15% for GR2) with the grass fully cured.
    let wet = Moisture {
        d1h: 0.20,
        d10h: 0.20,
        d100h: 0.20,
        live_herb: 0.20,
        live_woody: 0.60,
    };
    assert!(surface_fire(model("GR2"), &wet, &d).is_none());
}

#[test]
fn every_standard_model_is_there_once_by_code_and_number() {
    assert_eq!(MODELS.len(), 13 + 5 + 40);
    for m in MODELS {
        assert_eq!(fuels::lookup(m.code), Some(m));
        assert_eq!(fuels::lookup(&m.number.to_string()), Some(m));
        assert_eq!(fuels::lookup(&m.code.to_lowercase()), Some(m));
    }
    assert!(fuels::lookup("GR10").is_none());
    assert!(fuels::lookup("100").is_none());
}

#[test]
fn the_ray_rate_and_the_normal_rate_agree_at_head_back_and_flank_as_they_must() {
    let f = fire("SH5", 4.0, 30.0, 10.0);
    close(
        "ray at the head",
        f.ros_from_ignition_m_per_min(0.0),
        f.head_ros_m_per_min,
    );
    close(
        "ray at the back",
        f.ros_from_ignition_m_per_min(180.0),
        f.backing_ros_m_per_min,
    );
    close(
        "normal at the head",
        f.ros_normal_m_per_min(0.0),
        f.head_ros_m_per_min,
    );
    close(
        "normal at the back",
        f.ros_normal_m_per_min(180.0),
        f.backing_ros_m_per_min,
    );
}
