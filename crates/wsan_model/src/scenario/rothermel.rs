//! `[fire] model = "rothermel"`: the fuel (one model, or a raster of them), its moisture,
//! the wind and the terrain (one slope, or an elevation raster), and the fire each cell
//! makes of them (computed once, when the scenario is read).

use std::sync::Arc;

use crate::cell::Grid;
use crate::path;
use crate::raster::{self, Raster};
use crate::rothermel::{self, fuels, Drivers, FuelModel, Moisture, SurfaceFire};
use crate::time::SimTime;

use super::raw::{RawFire, RawFuelModel};
use super::validate::{Validator, R};
use super::{LoadFile, MapSource};

/// Parameters of the Rothermel fire.
#[derive(Clone, Debug, PartialEq)]
pub struct RothermelConfig {
    /// The fuel: one model everywhere, or a raster of them.
    pub fuel: RothermelFuel,
    /// Its moistures.
    pub moisture: Moisture,
    /// Midflame wind speed (m/s) and the direction it blows toward (degrees clockwise from
    /// up: 0 toward row 1, 90 toward the last column).
    pub wind_mps: f64,
    /// See `wind_mps`.
    pub wind_to_deg: f64,
    /// The one slope (degrees) and the direction up it, as `wind_to_deg` (0 and 0 with an
    /// elevation raster, which gives every cell its own).
    pub slope_deg: f64,
    /// See `slope_deg`.
    pub upslope_to_deg: f64,
    /// The elevation raster, if the terrain comes from one.
    pub elevation: Option<MapSource>,
    /// How long a cell burns when `burn_s` sets it (default: the flame residence time).
    pub burn_s_ns: Option<SimTime>,
    /// The fire of one fuel on one slope: `None` when the fuel does not burn at these
    /// moistures (or is `NB`), and with a raster (see `landscape`).
    pub fire: Option<SurfaceFire>,
    /// What spreading from each cell needs of its fire.
    pub landscape: Landscape,
}

/// Where the Rothermel fire's fuel comes from.
#[derive(Clone, Debug, PartialEq)]
pub enum RothermelFuel {
    /// One standard model in every cell.
    Model(&'static FuelModel),
    /// A raster of fuel model numbers (`fuel_map`).
    Map(MapSource),
}

/// The fire of one cell, as far as spread needs it: an ellipse lit at the cell's centre.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ellipse {
    /// The head's rate of spread (m/min).
    pub head_m_per_min: f64,
    /// The ellipse's eccentricity.
    pub eccentricity: f64,
    /// The compass direction of the head (degrees clockwise from up).
    pub head_to_deg: f64,
    /// How long the cell burns (`None`: beyond the clock).
    pub burn_ns: Option<SimTime>,
}

impl Ellipse {
    fn new(f: &SurfaceFire, upslope_to_deg: f64, burn_s_ns: Option<SimTime>) -> Ellipse {
        Ellipse {
            head_m_per_min: f.head_ros_m_per_min,
            eccentricity: f.eccentricity,
            head_to_deg: (upslope_to_deg + f.max_spread_from_upslope_deg).rem_euclid(360.0),
            burn_ns: burn_s_ns.or_else(|| crate::time::seconds_to_clock(f.residence_time_s)),
        }
    }

    /// The rate (m/min) at which the ellipse grows along the ray toward compass direction
    /// `to_deg` from where it was lit.
    pub fn ros_m_per_min(&self, to_deg: f64) -> f64 {
        let e = self.eccentricity;
        self.head_m_per_min * (1.0 - e) / (1.0 - e * (to_deg - self.head_to_deg).to_radians().cos())
    }
}

/// Every cell's [`Ellipse`] (`None`: it does not burn).
#[derive(Clone, Debug, PartialEq)]
pub enum Landscape {
    /// The same fire everywhere.
    Uniform(Option<Ellipse>),
    /// A fire per fuel model: `kind[i]` indexes `of` (`u8::MAX`: no fuel).
    Kinds {
        /// Each cell's kind, row-major.
        kind: Arc<[u8]>,
        /// Each kind's fire.
        of: Vec<Option<Ellipse>>,
    },
    /// A fire per cell, row-major (fuel and slope vary).
    Cells(Arc<[Option<Ellipse>]>),
}

impl Landscape {
    /// Cell `i`'s fire.
    #[inline]
    pub fn at(&self, i: usize) -> Option<&Ellipse> {
        match self {
            Landscape::Uniform(e) => e.as_ref(),
            Landscape::Kinds { kind, of } => of.get(usize::from(kind[i]))?.as_ref(),
            Landscape::Cells(c) => c[i].as_ref(),
        }
    }

    /// Whether cells `i` and `j` burn alike.
    #[inline]
    pub fn same(&self, i: usize, j: usize) -> bool {
        match self {
            Landscape::Uniform(_) => true,
            Landscape::Kinds { kind, .. } => kind[i] == kind[j],
            Landscape::Cells(_) => i == j,
        }
    }

    /// The fastest head anywhere (m/min; 0 when nothing burns).
    pub fn fastest_m_per_min(&self) -> f64 {
        let max = |it: &mut dyn Iterator<Item = &Option<Ellipse>>| {
            it.flatten().map(|e| e.head_m_per_min).fold(0.0, f64::max)
        };
        match self {
            Landscape::Uniform(e) => max(&mut std::iter::once(e)),
            Landscape::Kinds { of, .. } => max(&mut of.iter()),
            Landscape::Cells(c) => max(&mut c.iter()),
        }
    }
}

/// The time the front takes from the centre of a cell (fire `a`) to its neighbour's by
/// `(dr, dc)` (fire `b`), `cell_size_m` apart along a side: the first half of the way at
/// the rate at which `a`'s ellipse grows along that ray, the second at `b`'s (the whole way
/// at `a`'s when `same`). `None` when either rate is not positive.
pub fn crossing_ns(
    a: &Ellipse,
    b: &Ellipse,
    same: bool,
    cell_size_m: f64,
    (dr, dc): (i32, i32),
) -> Option<SimTime> {
    let step = f64::from(dc).atan2(-f64::from(dr)).to_degrees();
    let metres = cell_size_m * f64::from(dr * dr + dc * dc).sqrt();
    let ra = a.ros_m_per_min(step);
    if ra.is_nan() || ra <= 0.0 {
        return None;
    }
    let minutes = if same {
        metres / ra
    } else {
        let rb = b.ros_m_per_min(step);
        if rb.is_nan() || rb <= 0.0 {
            return None;
        }
        metres / 2.0 / ra + metres / 2.0 / rb
    };
    crate::time::seconds_to_clock(minutes * 60.0)
}

impl super::FireSpec for RothermelConfig {
    fn name(&self) -> &'static str {
        "rothermel"
    }
    /// The cells whose fuel burns within the fastest head's reach by the end of the clock.
    fn reach(&self, scn: &super::Scenario, r: &super::Reach) -> u64 {
        let fuelled = match &self.landscape {
            Landscape::Uniform(e) => {
                if e.is_some() {
                    r.free
                } else {
                    0
                }
            }
            l => (0..scn.grid.len()).filter(|&i| l.at(i).is_some()).count() as u64,
        };
        let fastest = self.landscape.fastest_m_per_min();
        if fuelled == 0 || fastest <= 0.0 {
            return 0;
        }
        r.until_s.map_or(fuelled, |u| {
            let cells = fastest / 60.0 * u / scn.cell_size_m;
            r.within(cells.ceil())
                .min(fuelled)
                .max(r.ignitions.min(fuelled))
        })
    }
    fn sources(&self) -> Vec<&MapSource> {
        let fuel = match &self.fuel {
            RothermelFuel::Map(s) => Some(s),
            RothermelFuel::Model(_) => None,
        };
        fuel.into_iter().chain(self.elevation.as_ref()).collect()
    }
}

impl RothermelConfig {
    /// The compass direction of fastest spread of the one fire (degrees clockwise from up).
    pub fn head_to_deg(&self) -> f64 {
        self.fire.map_or(0.0, |f| {
            (self.upslope_to_deg + f.max_spread_from_upslope_deg).rem_euclid(360.0)
        })
    }
}

/// A fuel model named by code or number (`None`: no such model).
fn named_model(m: &RawFuelModel) -> Option<&'static FuelModel> {
    match m {
        RawFuelModel::Number(n) => fuels::lookup(&n.to_string()),
        RawFuelModel::Code(c) => fuels::lookup(c),
    }
}

const MODEL_CODES: &str = "a standard code or number: FM1-FM13 (1-13), NB1-NB9 (91-99), \
     GR1-GR9 (101-109), GS1-GS4 (121-124), SH1-SH9 (141-149), TU1-TU5 (161-165), TL1-TL9 \
     (181-189), SB1-SB4 (201-204)";

impl Validator<'_> {
    /// Reads raster `path` (named by `key`) and holds it to the grid: its rows, columns and
    /// cell size must be the grid's.
    pub(super) fn raster(
        &self,
        key: &[crate::error::Seg],
        what: &str,
        path: &str,
        grid: &Grid,
        cell_size_m: f64,
        load: &mut LoadFile<'_>,
    ) -> R<(Raster, MapSource)> {
        let shown = crate::text::oneline(path);
        let text = load(path)
            .map_err(|e| self.err(key, format!("cannot read {what} '{shown}': {e}"), None))?;
        let r = raster::parse_asc(&text).map_err(|e| {
            self.err(
                key,
                format!("malformed {what} {shown}:{}: {}", e.line, e.message),
                "an ESRI ASCII grid (ncols, nrows, xllcorner, yllcorner, cellsize, \
                 NODATA_value, then the values)"
                    .to_string(),
            )
        })?;
        if (r.nrows, r.ncols) != (grid.rows(), grid.cols()) {
            return Err(self.err(
                key,
                format!("{what} '{shown}' is {} x {} cells", r.nrows, r.ncols),
                format!(
                    "a raster of the grid's {} x {} cells",
                    grid.rows(),
                    grid.cols()
                ),
            ));
        }
        if (r.cellsize - cell_size_m).abs() > 1e-9 * cell_size_m {
            return Err(self.err(
                key,
                format!("{what} '{shown}' has cellsize {}", r.cellsize),
                format!("the grid's cell_size_m, {cell_size_m}"),
            ));
        }
        Ok((
            r,
            MapSource {
                path: path.to_string(),
                text,
            },
        ))
    }

    /// The wind `{ speed_mps, to_deg }` of a physical model (`(0, 0)` without one).
    pub(super) fn wind_speed(&self, f: &RawFire, model: &str) -> R<(f64, f64)> {
        let Some(w) = &f.wind else {
            return Ok((0.0, 0.0));
        };
        if w.strength.is_some() {
            return Err(self.err(
                &path!["fire", "wind", "strength"],
                format!("key 'fire.wind.strength' does not apply to model = \"{model}\""),
                "'speed_mps', the wind speed in m/s".to_string(),
            ));
        }
        if !w.to_deg.is_finite() {
            return Err(self.bad(
                &path!["fire", "wind", "to_deg"],
                w.to_deg,
                "a finite angle in degrees",
            ));
        }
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
        Ok((speed, w.to_deg.rem_euclid(360.0)))
    }

    pub(super) fn rothermel(
        &self,
        f: &RawFire,
        grid: &Grid,
        cell_size_m: f64,
        load: &mut LoadFile<'_>,
    ) -> R<RothermelConfig> {
        // The fuel: one model, or a raster of model numbers.
        let (fuel, models): (RothermelFuel, Option<Vec<u8>>) = match (&f.fuel_model, &f.fuel_map) {
            (Some(_), Some(_)) => {
                return Err(self.err(
                    &path!["fire", "fuel_map"],
                    "'fire.fuel_model' cannot be combined with 'fire.fuel_map'".into(),
                    "one of them".to_string(),
                ))
            }
            (None, None) => {
                return Err(self.err(
                    &path!["fire"],
                    "missing key 'fire.fuel_model' for model = \"rothermel\"".into(),
                    "a standard fuel model by code or number, such as \"GR2\" or 102, or a \
                     'fuel_map' raster of their numbers"
                        .to_string(),
                ))
            }
            (Some(m), None) => {
                let model = named_model(m).ok_or_else(|| {
                    let given = match m {
                        RawFuelModel::Number(n) => n.to_string(),
                        RawFuelModel::Code(c) => {
                            format!("\"{}\"", crate::text::excerpt(c, 20))
                        }
                    };
                    self.err(
                        &path!["fire", "fuel_model"],
                        format!("unknown fuel model {given} in 'fire.fuel_model'"),
                        MODEL_CODES.to_string(),
                    )
                })?;
                (RothermelFuel::Model(model), None)
            }
            (None, Some(p)) => {
                let at = path!["fire", "fuel_map"];
                let (r, source) = self.raster(&at, "fuel map", p, grid, cell_size_m, load)?;
                let mut kinds = Vec::with_capacity(r.values.len());
                for i in 0..r.values.len() {
                    let kind = match r.get(i) {
                        None => u8::MAX,
                        Some(v) => {
                            let n = (v.fract() == 0.0 && (0.0..=65535.0).contains(&v))
                                .then_some(v as u16);
                            let k =
                                n.and_then(|n| fuels::MODELS.iter().position(|m| m.number == n));
                            let Some(k) = k else {
                                let cell = grid.cell(i);
                                return Err(self.err(
                                    &at,
                                    format!(
                                        "fuel map '{}' holds {v} at {cell}, not a fuel model number",
                                        crate::text::oneline(p)
                                    ),
                                    format!("{MODEL_CODES}, or NODATA"),
                                ));
                            };
                            k as u8
                        }
                    };
                    kinds.push(kind);
                }
                (RothermelFuel::Map(source), Some(kinds))
            }
        };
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
        let (mut wind_mps, wind_to_deg) = self.wind_speed(f, "rothermel")?;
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
        if f.elevation_map.is_some() {
            for (key, given) in [
                ("slope_deg", f.slope_deg.is_some()),
                ("upslope_to_deg", f.upslope_to_deg.is_some()),
            ] {
                if given {
                    return Err(self.err(
                        &path!["fire", key],
                        format!("'fire.{key}' cannot be combined with 'fire.elevation_map'"),
                        "one of them: the raster gives every cell its slope".to_string(),
                    ));
                }
            }
        }
        let slope_deg = f.slope_deg.unwrap_or(0.0);
        if !slope_deg.is_finite() || !(0.0..85.0).contains(&slope_deg) {
            return Err(self.bad(
                &path!["fire", "slope_deg"],
                slope_deg,
                "a slope from 0 to under 85 degrees",
            ));
        }
        let upslope = f.upslope_to_deg.unwrap_or(0.0);
        if !upslope.is_finite() {
            return Err(self.bad(
                &path!["fire", "upslope_to_deg"],
                upslope,
                "a finite angle in degrees",
            ));
        }
        let upslope_to_deg = upslope.rem_euclid(360.0);
        let burn_s_ns = f
            .burn_s
            .map(|v| self.seconds(&path!["fire", "burn_s"], v, false))
            .transpose()?;
        let fire_on = |model: &FuelModel, slope_deg: f64, upslope_to_deg: f64| {
            rothermel::surface_fire(
                model,
                &moisture,
                &Drivers {
                    midflame_wind_mps: wind_mps,
                    wind_from_upslope_deg: wind_to_deg - upslope_to_deg,
                    slope_deg,
                },
            )
        };
        let model_of = |i: usize| -> Option<&'static FuelModel> {
            match (&fuel, &models) {
                (RothermelFuel::Model(m), _) => Some(m),
                (_, Some(k)) => fuels::MODELS.get(usize::from(k[i])),
                _ => None,
            }
        };
        let (fire, landscape, elevation) = match &f.elevation_map {
            Some(p) => {
                let at = path!["fire", "elevation_map"];
                let (r, source) = self.raster(&at, "elevation map", p, grid, cell_size_m, load)?;
                let sa = raster::slope_aspect(&r);
                let mut cells = Vec::with_capacity(sa.len());
                for (i, &(slope, up)) in sa.iter().enumerate() {
                    if slope >= 85.0 {
                        return Err(self.err(
                            &at,
                            format!(
                                "elevation map '{}' rises {slope:.1} degrees at {}",
                                crate::text::oneline(p),
                                grid.cell(i)
                            ),
                            "slopes under 85 degrees".to_string(),
                        ));
                    }
                    let e = match (r.get(i), model_of(i)) {
                        (Some(_), Some(m)) => {
                            fire_on(m, slope, up).map(|s| Ellipse::new(&s, up, burn_s_ns))
                        }
                        _ => None,
                    };
                    cells.push(e);
                }
                (None, Landscape::Cells(cells.into()), Some(source))
            }
            None => match (&fuel, models) {
                (RothermelFuel::Model(m), _) => {
                    let fire = fire_on(m, slope_deg, upslope_to_deg);
                    let e = fire.map(|s| Ellipse::new(&s, upslope_to_deg, burn_s_ns));
                    (fire, Landscape::Uniform(e), None)
                }
                (_, kinds) => {
                    let kind: Vec<u8> = kinds.unwrap_or_default();
                    let mut used = vec![false; fuels::MODELS.len()];
                    for &k in &kind {
                        if let Some(u) = used.get_mut(usize::from(k)) {
                            *u = true;
                        }
                    }
                    let of = fuels::MODELS
                        .iter()
                        .zip(used)
                        .map(|(m, used)| {
                            used.then(|| fire_on(m, slope_deg, upslope_to_deg))
                                .flatten()
                                .map(|s| Ellipse::new(&s, upslope_to_deg, burn_s_ns))
                        })
                        .collect();
                    (
                        None,
                        Landscape::Kinds {
                            kind: kind.into(),
                            of,
                        },
                        None,
                    )
                }
            },
        };
        let flat = elevation.is_some();
        Ok(RothermelConfig {
            fuel,
            moisture,
            wind_mps,
            wind_to_deg,
            slope_deg: if flat { 0.0 } else { slope_deg },
            upslope_to_deg: if flat { 0.0 } else { upslope_to_deg },
            elevation,
            burn_s_ns,
            fire,
            landscape,
        })
    }
}
