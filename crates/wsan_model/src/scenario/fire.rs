//! `[fire]`: the model, its parameters and the ignitions.

use crate::cell::Grid;
use crate::path;

use super::raw::{RawFire, RawFuelModel, RawModel};
use super::validate::{Validator, R};
use super::{
    AutomatonConfig, FireConfig, FireModel, Fuel, Ignition, LoadFile, Neighbourhood, Wind,
};
use crate::rothermel::{self, fuels, Drivers, Moisture};
use crate::time::SimTime;

/// Parameters of the Rothermel fire: the fuel, its moisture, the wind and the slope, and
/// the surface fire they make (computed once, when the scenario is read).
#[derive(Clone, Debug, PartialEq)]
pub struct RothermelConfig {
    /// The fuel model of every cell.
    pub fuel: &'static crate::rothermel::FuelModel,
    /// Its moistures.
    pub moisture: crate::rothermel::Moisture,
    /// Midflame wind speed (m/s) and the direction it blows toward (degrees clockwise from
    /// up: 0 toward row 1, 90 toward the last column).
    pub wind_mps: f64,
    /// See `wind_mps`.
    pub wind_to_deg: f64,
    /// Slope (degrees) and the direction up it, as `wind_to_deg`.
    pub slope_deg: f64,
    /// See `slope_deg`.
    pub upslope_to_deg: f64,
    /// How long a cell burns when `burn_s` sets it (default: the flame residence time).
    pub burn_s_ns: Option<SimTime>,
    /// The fire: `None` when the fuel does not burn at these moistures (or is `NB`).
    pub fire: Option<crate::rothermel::SurfaceFire>,
}

impl RothermelConfig {
    /// The compass direction of fastest spread (degrees clockwise from up).
    pub fn head_to_deg(&self) -> f64 {
        self.fire.map_or(0.0, |f| {
            (self.upslope_to_deg + f.max_spread_from_upslope_deg).rem_euclid(360.0)
        })
    }

    /// The time the front takes from a cell's centre to its neighbour's by `(dr, dc)`,
    /// `cell_size_m` apart along a side: the distance between the centres over the rate at
    /// which the ellipse, lit at the first centre, grows along that ray. `None` when the
    /// fuel does not burn.
    pub fn crossing_ns(&self, cell_size_m: f64, dr: i32, dc: i32) -> Option<SimTime> {
        let f = self.fire?;
        let step = f64::from(dc).atan2(-f64::from(dr)).to_degrees();
        let metres = cell_size_m * f64::from(dr * dr + dc * dc).sqrt();
        let ros = f.ros_from_ignition_m_per_min(step - self.head_to_deg());
        if ros > 0.0 {
            crate::time::seconds_to_clock(metres / ros * 60.0)
        } else {
            None
        }
    }

    /// How long a cell burns: `burn_s`, or else the fuel's flame residence time (the
    /// front's flames pass in that time; a cell of many metres takes the front longer to
    /// cross than that, so it is out before its neighbours catch).
    pub fn burn_ns(&self) -> Option<SimTime> {
        let f = self.fire?;
        self.burn_s_ns
            .or_else(|| crate::time::seconds_to_clock(f.residence_time_s))
    }
}

impl Validator<'_> {
    pub(super) fn fire(&self, f: RawFire, grid: &Grid, load: &mut LoadFile<'_>) -> R<FireConfig> {
        let model_name = f.model.unwrap_or(RawModel::None);
        let allowed: &[&str] = match model_name {
            RawModel::None => &[],
            RawModel::Radial => &["speed_mps", "burn_s"],
            RawModel::Automaton => &[
                "fuel_density",
                "fuel_map",
                "neighbourhood",
                "spread_s",
                "spread_probability",
                "burn_s",
                "wind",
            ],
            RawModel::Rothermel => &[
                "burn_s",
                "fuel_model",
                "moisture",
                "wind",
                "wind_adjustment",
                "slope_deg",
                "upslope_to_deg",
            ],
        };
        let present = [
            ("speed_mps", f.speed_mps.is_some()),
            ("burn_s", f.burn_s.is_some()),
            ("fuel_density", f.fuel_density.is_some()),
            ("fuel_map", f.fuel_map.is_some()),
            ("neighbourhood", f.neighbourhood.is_some()),
            ("spread_s", f.spread_s.is_some()),
            ("spread_probability", f.spread_probability.is_some()),
            ("wind", f.wind.is_some()),
            ("fuel_model", f.fuel_model.is_some()),
            ("moisture", f.moisture.is_some()),
            ("wind_adjustment", f.wind_adjustment.is_some()),
            ("slope_deg", f.slope_deg.is_some()),
            ("upslope_to_deg", f.upslope_to_deg.is_some()),
        ];
        let model_str = match model_name {
            RawModel::None => "none",
            RawModel::Radial => "radial",
            RawModel::Automaton => "automaton",
            RawModel::Rothermel => "rothermel",
        };
        for (key, is) in present {
            if is && !allowed.contains(&key) {
                let wants = match key {
                    "speed_mps" => "radial",
                    "burn_s" => "radial, automaton or rothermel",
                    "wind" => "automaton or rothermel",
                    "fuel_model" | "moisture" | "wind_adjustment" | "slope_deg"
                    | "upslope_to_deg" => "rothermel",
                    _ => "automaton",
                };
                return Err(self.err(
                    &path!["fire", key],
                    format!("key 'fire.{key}' does not apply to model = \"{model_str}\""),
                    format!("it only with model = \"{wants}\""),
                ));
            }
        }
        let model = match model_name {
            RawModel::None => FireModel::None,
            RawModel::Radial => {
                let speed = f.speed_mps.ok_or_else(|| {
                    self.err(
                        &path!["fire"],
                        "missing key 'fire.speed_mps' for model = \"radial\"".into(),
                        "a front speed in m/s".to_string(),
                    )
                })?;
                FireModel::Radial {
                    speed_mps: self.positive(&path!["fire", "speed_mps"], speed)?,
                    burn_ns: f
                        .burn_s
                        .map(|v| self.seconds(&path!["fire", "burn_s"], v, false))
                        .transpose()?,
                }
            }
            RawModel::Automaton => FireModel::Automaton(self.automaton(&f, grid, load)?),
            RawModel::Rothermel => FireModel::Rothermel(self.rothermel(&f)?),
        };
        let mut ignitions: Vec<Ignition> = Vec::new();
        for (i, ig) in f.ignitions.unwrap_or_default().into_iter().enumerate() {
            let at = path!["fire", "ignitions", i, "cell"];
            let cell = self.cell(&at, grid, ig.cell)?;
            if grid.is_blocked(cell) {
                return Err(self.err(
                    &at,
                    format!("fire ignition {cell} is on an obstacle"),
                    "a cell that is not an obstacle".to_string(),
                ));
            }
            if ignitions.iter().any(|o| o.cell == cell) {
                return Err(self.err(
                    &at,
                    format!("duplicate ignition of {cell} in 'fire.ignitions'"),
                    "each ignition cell listed once".to_string(),
                ));
            }
            let at_ns = self.seconds(
                &path!["fire", "ignitions", i, "at_s"],
                ig.at_s.unwrap_or(0.0),
                true,
            )?;
            ignitions.push(Ignition { cell, at_ns });
        }
        Ok(FireConfig { model, ignitions })
    }

    fn automaton(&self, f: &RawFire, grid: &Grid, load: &mut LoadFile<'_>) -> R<AutomatonConfig> {
        let fuel = match (f.fuel_density, &f.fuel_map) {
            (Some(_), Some(_)) => {
                return Err(self.err(
                    &path!["fire", "fuel_map"],
                    "'fire.fuel_density' cannot be combined with 'fire.fuel_map'".into(),
                    "one of them".to_string(),
                ))
            }
            (_, Some(p)) => {
                let at = path!["fire", "fuel_map"];
                let (parsed, source) = self.map_file(&at, "fuel map", p, load)?;
                if (parsed.grid.rows(), parsed.grid.cols()) != (grid.rows(), grid.cols()) {
                    return Err(self.err(
                        &at,
                        format!(
                            "fuel map '{}' is {} x {} cells",
                            crate::text::oneline(p),
                            parsed.grid.rows(),
                            parsed.grid.cols()
                        ),
                        format!(
                            "a map of the grid's {} x {} cells",
                            grid.rows(),
                            grid.cols()
                        ),
                    ));
                }
                let fuel = parsed
                    .terrain
                    .iter()
                    .map(|t| matches!(t, b'.' | b'G' | b'T'))
                    .collect();
                Fuel::Map { source, fuel }
            }
            (d, None) => {
                Fuel::Density(self.probability(&path!["fire", "fuel_density"], d.unwrap_or(1.0))?)
            }
        };
        let wind = match &f.wind {
            None => None,
            Some(w) => {
                if !w.to_deg.is_finite() {
                    return Err(self.bad(
                        &path!["fire", "wind", "to_deg"],
                        w.to_deg,
                        "a finite angle in degrees",
                    ));
                }
                if w.speed_mps.is_some() {
                    return Err(self.err(
                        &path!["fire", "wind", "speed_mps"],
                        "key 'fire.wind.speed_mps' does not apply to model = \"automaton\"".into(),
                        "'strength' from 0 to 1 (a speed is the rothermel model's)".to_string(),
                    ));
                }
                let strength = w.strength.ok_or_else(|| {
                    self.err(
                        &path!["fire", "wind"],
                        "missing key 'fire.wind.strength'".into(),
                        "a strength from 0 to 1".to_string(),
                    )
                })?;
                let strength = self.probability(&path!["fire", "wind", "strength"], strength)?;
                Some(Wind {
                    to_deg: w.to_deg.rem_euclid(360.0),
                    strength,
                })
            }
        };
        Ok(AutomatonConfig {
            fuel,
            neighbourhood: f.neighbourhood.unwrap_or(Neighbourhood::VonNeumann),
            spread_ns: self.seconds(
                &path!["fire", "spread_s"],
                f.spread_s.unwrap_or(60.0),
                false,
            )?,
            spread_probability: self.probability(
                &path!["fire", "spread_probability"],
                f.spread_probability.unwrap_or(1.0),
            )?,
            burn_ns: self.seconds(&path!["fire", "burn_s"], f.burn_s.unwrap_or(600.0), false)?,
            wind,
        })
    }

    fn rothermel(&self, f: &RawFire) -> R<RothermelConfig> {
        let at = path!["fire", "fuel_model"];
        let fuel = match &f.fuel_model {
            None => {
                return Err(self.err(
                    &path!["fire"],
                    "missing key 'fire.fuel_model' for model = \"rothermel\"".into(),
                    "a standard fuel model by code or number, such as \"GR2\" or 102".to_string(),
                ))
            }
            Some(RawFuelModel::Number(n)) => fuels::lookup(&n.to_string()),
            Some(RawFuelModel::Code(c)) => fuels::lookup(c),
        };
        let fuel = fuel.ok_or_else(|| {
            let given = match &f.fuel_model {
                Some(RawFuelModel::Number(n)) => n.to_string(),
                Some(RawFuelModel::Code(c)) => format!("\"{}\"", crate::text::excerpt(c, 20)),
                None => String::new(),
            };
            self.err(
                &at,
                format!("unknown fuel model {given} in 'fire.fuel_model'"),
                "a standard code or number: FM1-FM13 (1-13), NB1-NB9 (91-99), GR1-GR9 (101-109), \
                 GS1-GS4 (121-124), SH1-SH9 (141-149), TU1-TU5 (161-165), TL1-TL9 (181-189), \
                 SB1-SB4 (201-204)"
                    .to_string(),
            )
        })?;
        let m = f.moisture.ok_or_else(|| {
            self.err(
                &path!["fire"],
                "missing key 'fire.moisture' for model = \"rothermel\"".into(),
                "{ d1h, d10h, d100h, live_herb, live_woody }, fractions of dry weight".to_string(),
            )
        })?;
        let frac = |key: &'static str, v: f64, least: f64| -> R<f64> {
            if !v.is_finite() || v < least || v > 4.0 {
                return Err(self.bad(
                    &path!["fire", "moisture", key],
                    v,
                    "a fraction of dry weight from 0 to 4 (0.06 for 6%; the 1 h above 0)",
                ));
            }
            Ok(v)
        };
        let moisture = Moisture {
            d1h: frac("d1h", m.d1h, f64::MIN_POSITIVE)?,
            d10h: frac("d10h", m.d10h, 0.0)?,
            d100h: frac("d100h", m.d100h, 0.0)?,
            live_herb: frac("live_herb", m.live_herb, 0.0)?,
            live_woody: frac("live_woody", m.live_woody, 0.0)?,
        };
        let angle = |key: &[crate::error::Seg], v: f64| -> R<f64> {
            if !v.is_finite() {
                return Err(self.bad(key, v, "a finite angle in degrees"));
            }
            Ok(v.rem_euclid(360.0))
        };
        let (mut wind_mps, mut wind_to_deg) = (0.0, 0.0);
        if let Some(w) = &f.wind {
            if w.strength.is_some() {
                return Err(self.err(
                    &path!["fire", "wind", "strength"],
                    "key 'fire.wind.strength' does not apply to model = \"rothermel\"".into(),
                    "'speed_mps', the wind speed in m/s".to_string(),
                ));
            }
            wind_to_deg = angle(&path!["fire", "wind", "to_deg"], w.to_deg)?;
            let speed = w.speed_mps.ok_or_else(|| {
                self.err(
                    &path!["fire", "wind"],
                    "missing key 'fire.wind.speed_mps'".into(),
                    "the wind speed in m/s".to_string(),
                )
            })?;
            if !speed.is_finite() || !(0.0..=100.0).contains(&speed) {
                return Err(self.bad(
                    &path!["fire", "wind", "speed_mps"],
                    speed,
                    "a speed from 0 to 100 m/s",
                ));
            }
            wind_mps = speed;
        }
        if let Some(waf) = f.wind_adjustment {
            if !(waf.is_finite() && waf > 0.0 && waf <= 1.0) {
                return Err(self.bad(
                    &path!["fire", "wind_adjustment"],
                    waf,
                    "a share above 0, at most 1",
                ));
            }
            wind_mps *= waf;
        }
        let slope_deg = f.slope_deg.unwrap_or(0.0);
        if !slope_deg.is_finite() || !(0.0..85.0).contains(&slope_deg) {
            return Err(self.bad(
                &path!["fire", "slope_deg"],
                slope_deg,
                "a slope from 0 to under 85 degrees",
            ));
        }
        let upslope_to_deg = angle(
            &path!["fire", "upslope_to_deg"],
            f.upslope_to_deg.unwrap_or(0.0),
        )?;
        let drivers = Drivers {
            midflame_wind_mps: wind_mps,
            wind_from_upslope_deg: wind_to_deg - upslope_to_deg,
            slope_deg,
        };
        Ok(RothermelConfig {
            fuel,
            moisture,
            wind_mps,
            wind_to_deg,
            slope_deg,
            upslope_to_deg,
            burn_s_ns: f
                .burn_s
                .map(|v| self.seconds(&path!["fire", "burn_s"], v, false))
                .transpose()?,
            fire: rothermel::surface_fire(fuel, &moisture, &drivers),
        })
    }
}
