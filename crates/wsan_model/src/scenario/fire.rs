//! `[fire]`: the model, its parameters and the ignitions.

use crate::cell::Grid;
use crate::path;

use super::raw::{RawFire, RawModel};
use super::validate::{Validator, R};
use super::{
    AutomatonConfig, FireConfig, FireModel, Fuel, Ignition, LoadFile, MapSource, Neighbourhood,
    Scenario, Wind,
};
use crate::time::SimTime;

/// What a fire model's bound on the cells it can reach starts from.
#[derive(Clone, Copy, Debug)]
pub struct Reach {
    /// Cells that are not obstacles.
    pub free: u64,
    /// The scenario's ignitions.
    pub ignitions: u64,
    /// The end of the clock (`run.until_s`), if any.
    pub until_s: Option<f64>,
    /// The grid's longer side, cells.
    side: f64,
}

impl Reach {
    /// The bound's start: `free` cells that are not obstacles, `ignitions`, the clock's end
    /// `until_s`, the grid's longer `side` in cells.
    pub fn new(free: u64, ignitions: u64, until_s: Option<f64>, side: f64) -> Reach {
        Reach {
            free,
            ignitions,
            until_s,
            side,
        }
    }

    /// Cells within `steps` (Chebyshev) of some ignition, at most (all free cells for an
    /// infinite `steps`).
    pub fn within(&self, steps: f64) -> u64 {
        if !steps.is_finite() {
            return self.free;
        }
        let side = (2.0 * steps + 1.0).min(self.side);
        let box_ = (side * side).min(self.free as f64) as u64;
        box_.saturating_mul(self.ignitions.max(1)).min(self.free)
    }

    /// A fire that takes `step_s` seconds a cell, at most `fuelled` cells of fuel: the
    /// cells within that many steps of an ignition by the end of the clock.
    pub fn stepping(&self, step_s: f64, fuelled: u64) -> u64 {
        let steps = self.until_s.map_or(f64::INFINITY, |u| (u / step_s).ceil());
        self.within(steps)
            .min(fuelled.max(self.ignitions))
            .max(self.ignitions.min(fuelled))
    }
}

/// What the rest of the model needs of a fire model's configuration, one implementation a
/// model (the world's side of a model is `wsan_world`'s `Model`).
pub trait FireSpec {
    /// Its name, as `fire.model` writes it.
    fn name(&self) -> &'static str;
    /// At most how many cells it can set alight in a run of `scn` (the memory budget's
    /// bound).
    fn reach(&self, scn: &Scenario, r: &Reach) -> u64;
    /// The files it reads (maps, rasters), for traces.
    fn sources(&self) -> Vec<&MapSource> {
        Vec::new()
    }
}

/// `none`: the ignitions burn until put out; nothing spreads.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct NoFire;

impl FireSpec for NoFire {
    fn name(&self) -> &'static str {
        "none"
    }
    fn reach(&self, _: &Scenario, r: &Reach) -> u64 {
        r.ignitions
    }
}

/// `radial`: a front at one speed from each ignition.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RadialConfig {
    /// Front speed in metres per second.
    pub speed_mps: f64,
    /// How long a cell burns before it burns out; `None`: until extinguished.
    pub burn_ns: Option<SimTime>,
}

impl FireSpec for RadialConfig {
    fn name(&self) -> &'static str {
        "radial"
    }
    fn reach(&self, scn: &Scenario, r: &Reach) -> u64 {
        r.until_s.map_or(r.free, |u| {
            r.within((self.speed_mps * u / scn.cell_size_m).ceil())
                .max(r.ignitions)
        })
    }
}

impl FireSpec for AutomatonConfig {
    fn name(&self) -> &'static str {
        "automaton"
    }
    fn reach(&self, _: &Scenario, r: &Reach) -> u64 {
        let fuelled = match &self.fuel {
            Fuel::Density(p) => (r.free as f64 * p).ceil() as u64,
            Fuel::Map { fuel, .. } => fuel.iter().filter(|f| **f).count() as u64,
        };
        r.stepping(self.spread_ns as f64 / 1e9, fuelled)
    }
    fn sources(&self) -> Vec<&MapSource> {
        match &self.fuel {
            Fuel::Map { source, .. } => vec![source],
            Fuel::Density(_) => Vec::new(),
        }
    }
}

impl FireModel {
    /// The model's configuration as a [`FireSpec`]: the one place a model is registered
    /// on this side.
    pub fn spec(&self) -> &dyn FireSpec {
        match self {
            FireModel::None => &NoFire,
            FireModel::Radial(c) => c,
            FireModel::Automaton(c) => c,
            FireModel::Rothermel(c) => &**c,
            FireModel::Alexandridis(c) => c,
        }
    }

    /// The files the model reads (maps, rasters), for traces.
    pub fn sources(&self) -> Vec<&MapSource> {
        self.spec().sources()
    }
}

impl Validator<'_> {
    pub(super) fn fire(
        &self,
        f: RawFire,
        grid: &Grid,
        cell_size_m: f64,
        load: &mut LoadFile<'_>,
    ) -> R<FireConfig> {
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
                "fuel_map",
                "elevation_map",
            ],
            RawModel::Alexandridis => &[
                "step_s",
                "wind",
                "vegetation",
                "density",
                "vegetation_map",
                "density_map",
                "elevation_map",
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
            ("elevation_map", f.elevation_map.is_some()),
            ("step_s", f.step_s.is_some()),
            ("vegetation", f.vegetation.is_some()),
            ("density", f.density.is_some()),
            ("vegetation_map", f.vegetation_map.is_some()),
            ("density_map", f.density_map.is_some()),
        ];
        let model_str = match model_name {
            RawModel::None => "none",
            RawModel::Radial => "radial",
            RawModel::Automaton => "automaton",
            RawModel::Rothermel => "rothermel",
            RawModel::Alexandridis => "alexandridis",
        };
        for (key, is) in present {
            if is && !allowed.contains(&key) {
                let wants = match key {
                    "speed_mps" => "radial",
                    "burn_s" => "radial, automaton or rothermel",
                    "wind" => "automaton, rothermel or alexandridis",
                    "fuel_map" => "automaton or rothermel",
                    "elevation_map" => "rothermel or alexandridis",
                    "fuel_model" | "moisture" | "wind_adjustment" | "slope_deg"
                    | "upslope_to_deg" => "rothermel",
                    "step_s" | "vegetation" | "density" | "vegetation_map" | "density_map" => {
                        "alexandridis"
                    }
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
                FireModel::Radial(RadialConfig {
                    speed_mps: self.positive(&path!["fire", "speed_mps"], speed)?,
                    burn_ns: f
                        .burn_s
                        .map(|v| self.seconds(&path!["fire", "burn_s"], v, false))
                        .transpose()?,
                })
            }
            RawModel::Automaton => FireModel::Automaton(self.automaton(&f, grid, load)?),
            RawModel::Rothermel => {
                FireModel::Rothermel(Box::new(self.rothermel(&f, grid, cell_size_m, load)?))
            }
            RawModel::Alexandridis => {
                FireModel::Alexandridis(self.alexandridis(&f, grid, cell_size_m, load)?)
            }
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
}
