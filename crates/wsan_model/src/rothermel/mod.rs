//! Rothermel's (1972) surface fire spread with Albini's (1976) revisions, as BehavePlus
//! computes it (Andrews 2018, RMRS-GTR-371): the fuel bed's characteristic values from the
//! fuel model and moistures, the reaction intensity, the no-wind no-slope rate of spread,
//! the wind and slope factors combined as vectors, the effective wind speed, the fire's
//! elliptical shape (length-to-breadth ratio after Anderson 1983), and the fireline
//! intensity (Byram 1959) and flame length.
//!
//! The arithmetic is in the model's own units (lb, ft, min, Btu); [`SurfaceFire`] gives SI.
//! The wind limit is not applied (Andrews, Cruz and Rothermel 2013 found it too low), as
//! BehavePlus 6 does by default.

pub mod fuels;

pub use fuels::{FuelModel, MODELS};

/// Feet per metre.
const FT_PER_M: f64 = 3.280_839_895;
/// Btu/ft/s in kW/m.
const KW_PER_M_PER_BTU_FT_S: f64 = 3.461_469_46;

/// Fuel moistures, as fractions of dry weight.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Moisture {
    /// 1 h dead fuel.
    pub d1h: f64,
    /// 10 h dead fuel.
    pub d10h: f64,
    /// 100 h dead fuel.
    pub d100h: f64,
    /// Live herbaceous fuel.
    pub live_herb: f64,
    /// Live woody fuel.
    pub live_woody: f64,
}

/// What drives the fire besides its fuel: the midflame wind, the slope and their angle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Drivers {
    /// Midflame wind speed (m/s).
    pub midflame_wind_mps: f64,
    /// The direction the wind blows toward, in degrees clockwise from upslope.
    pub wind_from_upslope_deg: f64,
    /// Slope steepness (degrees).
    pub slope_deg: f64,
}

/// The fire one fuel bed carries under [`Drivers`], in SI units.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SurfaceFire {
    /// Rate of spread with neither wind nor slope (m/min).
    pub no_wind_no_slope_ros_m_per_min: f64,
    /// Rate of spread at the head, in the direction of maximum spread (m/min).
    pub head_ros_m_per_min: f64,
    /// At the back (m/min).
    pub backing_ros_m_per_min: f64,
    /// At the flanks (m/min).
    pub flanking_ros_m_per_min: f64,
    /// The direction of maximum spread, degrees clockwise from upslope.
    pub max_spread_from_upslope_deg: f64,
    /// The fire ellipse's length-to-breadth ratio.
    pub lb_ratio: f64,
    /// Its eccentricity.
    pub eccentricity: f64,
    /// The effective wind speed: the wind alone that would give the head's rate (m/s).
    pub effective_wind_mps: f64,
    /// Reaction intensity (kW/m²).
    pub reaction_intensity_kw_per_m2: f64,
    /// Flame residence time (s).
    pub residence_time_s: f64,
    /// Heat per unit area (kJ/m²).
    pub heat_per_unit_area_kj_per_m2: f64,
    /// Byram's fireline intensity at the head (kW/m).
    pub fireline_intensity_kw_per_m: f64,
    /// Flame length at the head (m).
    pub flame_length_m: f64,
    /// The fuel bed's packing ratio β (the slope factor is `5.275 · β^−0.3 · tan² slope`).
    pub packing_ratio: f64,
}

impl SurfaceFire {
    /// The rate at which the front moves along a ray from the ignition point `angle_deg`
    /// from the direction of maximum spread (m/min): the ellipse with the ignition at its
    /// rear focus, `head · (1 − e) / (1 − e · cos θ)`.
    pub fn ros_from_ignition_m_per_min(&self, angle_deg: f64) -> f64 {
        let e = self.eccentricity;
        self.head_ros_m_per_min * (1.0 - e) / (1.0 - e * angle_deg.to_radians().cos())
    }

    /// The rate normal to the front at the point of the ellipse `angle_deg` from the head
    /// (m/min; Catchpole et al. 1982), as BehavePlus reports a direction of interest.
    pub fn ros_normal_m_per_min(&self, angle_deg: f64) -> f64 {
        let (r, b, h) = (
            self.head_ros_m_per_min,
            self.backing_ros_m_per_min,
            self.flanking_ros_m_per_min,
        );
        let f = (r + b) / 2.0;
        let g = r - f;
        let (s, c) = angle_deg.to_radians().sin_cos();
        g * c + (f * f * c * c + h * h * s * s).sqrt()
    }
}

/// The dead classes (1 h, 10 h, 100 h, cured herbaceous) and the live ones (herbaceous,
/// woody), each with its load (lb/ft²), surface-area-to-volume ratio (1/ft) and moisture.
struct Bed {
    load: [[f64; 4]; 2],
    savr: [[f64; 4]; 2],
    moisture: [[f64; 4]; 2],
    heat: [f64; 2],
}

const DEAD: usize = 0;
const LIVE: usize = 1;
/// Oven-dry particle density (lb/ft³), total and effective silica (Albini 1976).
const DENSITY: f64 = 32.0;
const SILICA_TOTAL: f64 = 0.0555;
const SILICA_EFFECTIVE: f64 = 0.01;

impl Bed {
    fn new(fm: &FuelModel, m: &Moisture) -> Bed {
        let mut load = [
            [fm.load[0], fm.load[1], fm.load[2], 0.0],
            [fm.load[3], fm.load[4], 0.0, 0.0],
        ];
        let savr = [
            [fm.savr_1h, 109.0, 30.0, fm.savr_herb],
            [fm.savr_herb, fm.savr_woody, 0.0, 0.0],
        ];
        let moisture = [
            [m.d1h, m.d10h, m.d100h, m.d1h],
            [m.live_herb, m.live_woody, 0.0, 0.0],
        ];
        if fm.dynamic {
            // Herbaceous fuel cures with its moisture: all of it below 30%, none above 120%,
            // linearly between (BehavePlus's rounding of 1.2 − M over 0.9).
            let cured = if m.live_herb < 0.30 {
                load[LIVE][0]
            } else if m.live_herb <= 1.20 {
                load[LIVE][0] * (1.333 - 1.11 * m.live_herb)
            } else {
                0.0
            };
            load[DEAD][3] = cured;
            load[LIVE][0] -= cured;
        }
        Bed {
            load,
            savr,
            moisture,
            heat: [fm.heat_dead, fm.heat_live],
        }
    }
}

/// The fuel bed's characteristic values that the spread needs.
struct Characteristics {
    sigma: f64,
    /// Characteristic (weighted) moisture of the dead and the live fuel (checked against
    /// BehavePlus's by the tests; the spread needs only the reaction intensity they give).
    #[cfg_attr(not(test), allow(dead_code))]
    moisture: [f64; 2],
    /// The live fuel's moisture of extinction (likewise).
    #[cfg_attr(not(test), allow(dead_code))]
    mx_live: f64,
    packing: f64,
    relative_packing: f64,
    reaction_intensity: f64,
    heat_sink: f64,
    propagating_flux: f64,
}

// The classes' loads, ratios, moistures and shares are parallel arrays, indexed together.
#[allow(clippy::needless_range_loop)]
fn characterise(fm: &FuelModel, m: &Moisture) -> Option<Characteristics> {
    if !fm.burnable() || fm.depth_ft <= 0.0 {
        return None;
    }
    let bed = Bed::new(fm, m);
    // Surface area by class and life state, and each one's share.
    let mut area = [[0.0; 4]; 2];
    let mut total = [0.0; 2];
    for life in [DEAD, LIVE] {
        for i in 0..4 {
            area[life][i] = bed.load[life][i] * bed.savr[life][i] / DENSITY;
            total[life] += area[life][i];
        }
    }
    if total[DEAD] + total[LIVE] <= 0.0 {
        return None;
    }
    let mut f = [[0.0; 4]; 2];
    for life in [DEAD, LIVE] {
        if total[life] > 1e-7 {
            for i in 0..4 {
                f[life][i] = area[life][i] / total[life];
            }
        }
    }
    let f_life = [
        total[DEAD] / (total[DEAD] + total[LIVE]),
        total[LIVE] / (total[DEAD] + total[LIVE]),
    ];
    // Net loads are weighted by the summed share of their size class (Albini's bins).
    let bin = |s: f64| match s {
        s if s >= 1200.0 => Some(0),
        s if s >= 192.0 => Some(1),
        s if s >= 96.0 => Some(2),
        s if s >= 48.0 => Some(3),
        s if s >= 16.0 => Some(4),
        _ => None,
    };
    let mut weighted_load = [0.0; 2];
    let mut heat = [0.0; 2];
    let mut silica = [0.0; 2];
    let mut moisture = [0.0; 2];
    let mut savr = [0.0; 2];
    for life in [DEAD, LIVE] {
        let mut bins = [0.0; 5];
        for i in 0..4 {
            if let Some(b) = bin(bed.savr[life][i]) {
                bins[b] += f[life][i];
            }
        }
        for i in 0..4 {
            if bed.savr[life][i] <= 1e-7 {
                continue;
            }
            let g = bin(bed.savr[life][i]).map_or(0.0, |b| bins[b]);
            weighted_load[life] += g * bed.load[life][i] * (1.0 - SILICA_TOTAL);
            heat[life] += f[life][i] * bed.heat[life];
            silica[life] += f[life][i] * SILICA_EFFECTIVE;
            moisture[life] += f[life][i] * bed.moisture[life][i];
            savr[life] += f[life][i] * bed.savr[life][i];
        }
    }
    let sigma = f_life[DEAD] * savr[DEAD] + f_life[LIVE] * savr[LIVE];
    // Moisture of extinction: the model's for dead fuel; for live fuel Albini's, from the
    // ratio of fine dead to fine live fuel, never below the dead one.
    let mx_dead = fm.mx_dead;
    let mx_live = {
        let (mut fine_dead, mut wet_dead, mut fine_live) = (0.0, 0.0, 0.0);
        for i in 0..4 {
            if bed.savr[DEAD][i] > 1e-7 {
                let w = bed.load[DEAD][i] * (-138.0 / bed.savr[DEAD][i]).exp();
                fine_dead += w;
                wet_dead += w * bed.moisture[DEAD][i];
            }
            if bed.savr[LIVE][i] > 1e-7 {
                fine_live += bed.load[LIVE][i] * (-500.0 / bed.savr[LIVE][i]).exp();
            }
        }
        let mf_dead = if fine_dead > 1e-7 {
            wet_dead / fine_dead
        } else {
            0.0
        };
        let ratio = if fine_live > 1e-7 {
            fine_dead / fine_live
        } else {
            0.0
        };
        (2.9 * ratio * (1.0 - mf_dead / mx_dead) - 0.226).max(mx_dead)
    };
    let total_load: f64 = bed.load.iter().flatten().sum();
    let bulk_density = total_load / fm.depth_ft;
    let packing: f64 = bed
        .load
        .iter()
        .flatten()
        .map(|l| l / (fm.depth_ft * DENSITY))
        .sum();
    let optimum = 3.348 * sigma.powf(-0.8189);
    let relative_packing = packing / optimum;
    // Reaction intensity (Btu/ft²/min).
    let a = 133.0 * sigma.powf(-0.7913);
    let s15 = sigma.powf(1.5);
    let gamma_max = s15 / (495.0 + 0.0594 * s15);
    let gamma = gamma_max * relative_packing.powf(a) * (a * (1.0 - relative_packing)).exp();
    let mut reaction_intensity = 0.0;
    for (life, mx) in [(DEAD, mx_dead), (LIVE, mx_live)] {
        let r = if mx > 0.0 { moisture[life] / mx } else { 1.0 };
        let eta_m = if moisture[life] >= mx || r > 1.0 {
            0.0
        } else {
            1.0 - 2.59 * r + 5.11 * r * r - 3.52 * r * r * r
        };
        let s = silica[life].powf(0.19);
        let eta_s = if s < 1e-6 { 0.0 } else { (0.174 / s).min(1.0) };
        reaction_intensity += gamma * weighted_load[life] * heat[life] * eta_m * eta_s;
    }
    // Heat sink (Btu/ft³).
    let mut heat_sink = 0.0;
    for life in [DEAD, LIVE] {
        for i in 0..4 {
            if bed.savr[life][i] > 1e-7 {
                let q_ig = 250.0 + 1116.0 * bed.moisture[life][i];
                heat_sink += f_life[life] * f[life][i] * q_ig * (-138.0 / bed.savr[life][i]).exp();
            }
        }
    }
    heat_sink *= bulk_density;
    let propagating_flux =
        ((0.792 + 0.681 * sigma.sqrt()) * (packing + 0.1)).exp() / (192.0 + 0.2595 * sigma);
    Some(Characteristics {
        sigma,
        moisture,
        mx_live,
        packing,
        relative_packing,
        reaction_intensity,
        heat_sink,
        propagating_flux,
    })
}

/// The surface fire of fuel model `fm` at moistures `m` under `d`; `None` when it does not
/// burn (a non-burnable model, or too wet to carry fire).
pub fn surface_fire(fm: &FuelModel, m: &Moisture, d: &Drivers) -> Option<SurfaceFire> {
    let c = characterise(fm, m)?;
    if c.heat_sink < 1e-7 || c.reaction_intensity <= 0.0 {
        return None;
    }
    let r0 = c.reaction_intensity * c.propagating_flux / c.heat_sink; // ft/min
    if r0 <= 0.0 {
        return None;
    }
    // Wind factor, with the midflame wind in ft/min.
    let wind_fpm = d.midflame_wind_mps.max(0.0) * FT_PER_M * 60.0;
    let wc = 7.47 * (-0.133 * c.sigma.powf(0.55)).exp();
    let wb = 0.02526 * c.sigma.powf(0.54);
    let we = 0.715 * (-0.000359 * c.sigma).exp();
    let phi_w = if wind_fpm < 1e-7 {
        0.0
    } else {
        wc * wind_fpm.powf(wb) * c.relative_packing.powf(-we)
    };
    let tan = d.slope_deg.to_radians().tan();
    let phi_s = 5.275 * c.packing.powf(-0.3) * tan * tan;
    // Wind and slope add as vectors, the slope's along upslope (BehavePlus).
    let (sin, cos) = d.wind_from_upslope_deg.to_radians().sin_cos();
    let x = r0 * phi_s + r0 * phi_w * cos;
    let y = r0 * phi_w * sin;
    let head = r0 + (x * x + y * y).sqrt();
    let mut azimuth = y.atan2(x).to_degrees();
    if azimuth < 0.0 {
        azimuth += 360.0;
    }
    if azimuth.abs() < 0.5 {
        azimuth = 0.0;
    }
    // The wind alone that would give the head's rate.
    let phi_e = head / r0 - 1.0;
    let effective_fpm = if phi_e > 0.0 {
        (phi_e * c.relative_packing.powf(we) / wc).powf(1.0 / wb)
    } else {
        0.0
    };
    let effective_mph = effective_fpm / 88.0;
    let lb = if effective_mph > 1e-7 {
        (0.936 * (0.1147 * effective_mph).exp() + 0.461 * (-0.0692 * effective_mph).exp() - 0.397)
            .min(8.0)
    } else {
        1.0
    };
    let eccentricity = if lb > 1.0 {
        (lb * lb - 1.0).sqrt() / lb
    } else {
        0.0
    };
    let back = head * (1.0 - eccentricity) / (1.0 + eccentricity);
    let flank = (head + back) / lb / 2.0;
    let residence_min = 384.0 / c.sigma;
    let intensity = head * c.reaction_intensity * residence_min / 60.0; // Btu/ft/s
    let flame_ft = if intensity < 1e-7 {
        0.0
    } else {
        0.45 * intensity.powf(0.46)
    };
    let per_min = |fpm: f64| fpm / FT_PER_M;
    Some(SurfaceFire {
        no_wind_no_slope_ros_m_per_min: per_min(r0),
        head_ros_m_per_min: per_min(head),
        backing_ros_m_per_min: per_min(back),
        flanking_ros_m_per_min: per_min(flank),
        max_spread_from_upslope_deg: azimuth,
        lb_ratio: lb,
        eccentricity,
        effective_wind_mps: effective_fpm / FT_PER_M / 60.0,
        // Btu/ft²/min → kW/m²: 1 Btu = 1.055056 kJ, 1 ft² = 0.09290304 m².
        reaction_intensity_kw_per_m2: c.reaction_intensity * 1.055_056 / 0.092_903_04 / 60.0,
        residence_time_s: residence_min * 60.0,
        heat_per_unit_area_kj_per_m2: c.reaction_intensity * residence_min * 1.055_056
            / 0.092_903_04,
        fireline_intensity_kw_per_m: intensity * KW_PER_M_PER_BTU_FT_S,
        flame_length_m: flame_ft / FT_PER_M,
        packing_ratio: c.packing,
    })
}

/// How much of the wind at 20 ft reaches midflame height (Albini and Baughman 1979, as
/// BehavePlus computes it): in the open, from the fuel bed's depth; under a canopy
/// (`canopy_cover` and `crown_ratio` fractions, `canopy_height_ft`) when it shelters the
/// fuel (crowns filling at least 5% of the space below the canopy top, trees 6 ft or taller).
pub fn wind_adjustment_factor(
    fm: &FuelModel,
    canopy_cover: f64,
    canopy_height_ft: f64,
    crown_ratio: f64,
) -> f64 {
    let filled = crown_ratio * canopy_cover / 3.0;
    if canopy_cover < 1e-7 || filled < 0.05 || canopy_height_ft < 6.0 {
        let depth = fm.depth_ft;
        if depth <= 1e-7 {
            return 0.0;
        }
        1.83 / ((20.0 + 0.36 * depth) / (0.13 * depth)).ln()
    } else {
        let h = canopy_height_ft;
        0.555 / ((filled * h).sqrt() * ((20.0 + 0.36 * h) / (0.13 * h)).ln())
    }
}

#[cfg(test)]
mod tests;
