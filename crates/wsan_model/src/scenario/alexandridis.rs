//! `[fire] model = "alexandridis"`: the cellular automaton of Alexandridis, Vakalis,
//! Siettos and Bafas (2008, "A cellular automata model for forest fire spread prediction:
//! the case of the wildfire that swept through Spetses Island in 1990", Applied Mathematics
//! and Computation 204) with the constants they fitted.
//!
//! Each time step a burning cell tries each of its 8 neighbours once and is burned out by
//! the next; a neighbour with vegetation catches with
//! `p_burn = p_h · (1 + p_veg) · (1 + p_den) · p_w · p_s` (capped at 1), where `p_veg` and
//! `p_den` are the neighbour's, `p_w = exp(c1·V) · exp(V·c2·(cos θ − 1))` for a wind of `V`
//! m/s at angle θ to the step, and `p_s = exp(a·θs)` for the slope θs (degrees) from the
//! burning cell's elevation up to the neighbour's over the distance between their centres.

use std::sync::Arc;

use crate::cell::Grid;
use crate::path;
use crate::time::SimTime;

use super::raw::{RawDensity, RawFire, RawVegetation};
use super::validate::{Validator, R};
use super::{LoadFile, MapSource};

/// `p_h`: the chance that a burning cell ignites a neighbour of normal density thickets on
/// the flat without wind.
pub const P_H: f64 = 0.58;
/// `c1` of the wind factor (s/m).
pub const C1: f64 = 0.045;
/// `c2` of the wind factor (s/m).
pub const C2: f64 = 0.131;
/// `a` of the slope factor (1/degree).
pub const A: f64 = 0.078;

/// `p_veg` of agricultural land, thickets and Aleppo (hallepo) pine: Alexandridis et al.'s
/// three classes, numbered 1, 2, 3 in a `vegetation_map`.
pub const P_VEG: [f64; 3] = [-0.3, 0.0, 0.4];
/// `p_den` of sparse, normal and dense vegetation, numbered 1, 2, 3 in a `density_map`.
pub const P_DEN: [f64; 3] = [-0.4, 0.0, 0.3];

/// `(1 + p_veg)(1 + p_den)` per cell: 0 where nothing burns.
#[derive(Clone, Debug, PartialEq)]
pub enum Vegetation {
    /// The same everywhere.
    Uniform(f64),
    /// Per cell, row-major.
    Cells(Arc<[f64]>),
}

/// Parameters of the Alexandridis automaton.
#[derive(Clone, Debug, PartialEq)]
pub struct AlexandridisConfig {
    /// The time step: a cell lit at `t` tries its neighbours and burns out at `t + step`.
    pub step_ns: SimTime,
    /// Wind speed (m/s) and the direction it blows toward (degrees clockwise from up).
    pub wind_mps: f64,
    /// See `wind_mps`.
    pub wind_to_deg: f64,
    /// Each cell's `(1 + p_veg)(1 + p_den)`.
    pub vegetation: Vegetation,
    /// Each cell's elevation (m), from `elevation_map`; `None`: flat.
    pub elevation: Option<Arc<[f64]>>,
    /// The rasters named (`vegetation_map`, `density_map`, `elevation_map`), for traces.
    pub sources: Vec<MapSource>,
}

impl AlexandridisConfig {
    /// Cell `i`'s `(1 + p_veg)(1 + p_den)` (0: it does not burn).
    #[inline]
    pub fn vegetation(&self, i: usize) -> f64 {
        match &self.vegetation {
            Vegetation::Uniform(v) => *v,
            Vegetation::Cells(c) => c[i],
        }
    }

    /// `p_w` for a step `(dr, dc)`.
    pub fn wind_factor(&self, (dr, dc): (i32, i32)) -> f64 {
        let step = f64::from(dc).atan2(-f64::from(dr));
        let theta = step - self.wind_to_deg.to_radians();
        let v = self.wind_mps;
        (C1 * v).exp() * (v * C2 * (theta.cos() - 1.0)).exp()
    }

    /// `p_s` from cell `from` to its neighbour `to` by `(dr, dc)`, `cell_size_m` along a side.
    pub fn slope_factor(
        &self,
        from: usize,
        to: usize,
        (dr, dc): (i32, i32),
        cell_size_m: f64,
    ) -> f64 {
        let Some(e) = &self.elevation else {
            return 1.0;
        };
        let run = cell_size_m * f64::from(dr * dr + dc * dc).sqrt();
        (A * ((e[to] - e[from]) / run).atan().to_degrees()).exp()
    }

    /// `p_burn` from `from` to `to` by `(dr, dc)`, capped at 1.
    pub fn p_burn(&self, from: usize, to: usize, step: (i32, i32), cell_size_m: f64) -> f64 {
        (P_H * self.vegetation(to)
            * self.wind_factor(step)
            * self.slope_factor(from, to, step, cell_size_m))
        .min(1.0)
    }
}

impl super::FireSpec for AlexandridisConfig {
    fn name(&self) -> &'static str {
        "alexandridis"
    }
    /// The cells with vegetation within one cell a step of an ignition by the end of the
    /// clock.
    fn reach(&self, scn: &super::Scenario, r: &super::Reach) -> u64 {
        let fuelled = (0..scn.grid.len())
            .filter(|&i| self.vegetation(i) > 0.0)
            .count() as u64;
        r.stepping(self.step_ns as f64 / 1e9, fuelled)
    }
    fn sources(&self) -> Vec<&MapSource> {
        self.sources.iter().collect()
    }
}

impl RawVegetation {
    fn index(self) -> usize {
        match self {
            RawVegetation::Agricultural => 0,
            RawVegetation::Thickets => 1,
            RawVegetation::Pine => 2,
        }
    }
}

impl RawDensity {
    fn index(self) -> usize {
        match self {
            RawDensity::Sparse => 0,
            RawDensity::Normal => 1,
            RawDensity::Dense => 2,
        }
    }
}

impl Validator<'_> {
    pub(super) fn alexandridis(
        &self,
        f: &RawFire,
        grid: &Grid,
        cell_size_m: f64,
        load: &mut LoadFile<'_>,
    ) -> R<AlexandridisConfig> {
        for (key, map, uniform) in [
            (
                "vegetation",
                "vegetation_map",
                f.vegetation.is_some() && f.vegetation_map.is_some(),
            ),
            (
                "density",
                "density_map",
                f.density.is_some() && f.density_map.is_some(),
            ),
        ] {
            if uniform {
                return Err(self.err(
                    &path!["fire", map],
                    format!("'fire.{key}' cannot be combined with 'fire.{map}'"),
                    "one of them".to_string(),
                ));
            }
        }
        let step_ns = self.seconds(&path!["fire", "step_s"], f.step_s.unwrap_or(60.0), false)?;
        if step_ns == 0 {
            return Err(self.bad(&path!["fire", "step_s"], 0, "a time step above 0 seconds"));
        }
        let (wind_mps, wind_to_deg) = self.wind_speed(f, "alexandridis")?;
        let mut sources = Vec::new();
        // A class raster: each value one of 1, 2, 3 (or 0 where `none_ok`), as indices 0..3;
        // NODATA (and 0) as `None`.
        let mut classes = |key: &'static str,
                           what: &str,
                           p: &str,
                           none_ok: bool,
                           sources: &mut Vec<MapSource>|
         -> R<Vec<Option<usize>>> {
            let at = path!["fire", key];
            let (r, source) = self.raster(&at, what, p, grid, cell_size_m, load)?;
            let mut out = Vec::with_capacity(r.values.len());
            for i in 0..r.values.len() {
                out.push(match r.get(i) {
                    None => None,
                    Some(v) if v == 0.0 && none_ok => None,
                    Some(v) if v == 1.0 || v == 2.0 || v == 3.0 => Some(v as usize - 1),
                    Some(v) => {
                        let want = if none_ok {
                            "1 (agricultural), 2 (thickets), 3 (pine), 0 or NODATA (none)"
                        } else {
                            "1 (sparse), 2 (normal), 3 (dense) or NODATA"
                        };
                        return Err(self.err(
                            &at,
                            format!(
                                "{what} '{}' holds {v} at {}",
                                crate::text::oneline(p),
                                grid.cell(i)
                            ),
                            want.to_string(),
                        ));
                    }
                });
            }
            sources.push(source);
            Ok(out)
        };
        let veg = match &f.vegetation_map {
            Some(p) => Some(classes(
                "vegetation_map",
                "vegetation map",
                p,
                true,
                &mut sources,
            )?),
            None => None,
        };
        let den = match &f.density_map {
            Some(p) => Some(classes(
                "density_map",
                "density map",
                p,
                false,
                &mut sources,
            )?),
            None => None,
        };
        let elevation = match &f.elevation_map {
            Some(p) => {
                let at = path!["fire", "elevation_map"];
                let (r, source) = self.raster(&at, "elevation map", p, grid, cell_size_m, load)?;
                sources.push(source);
                Some(r)
            }
            None => None,
        };
        let veg_uniform = f.vegetation.map_or(1, RawVegetation::index);
        let den_uniform = f.density.map_or(1, RawDensity::index);
        let factor = |v: usize, d: usize| (1.0 + P_VEG[v]) * (1.0 + P_DEN[d]);
        let vegetation = if veg.is_none() && den.is_none() && elevation.is_none() {
            Vegetation::Uniform(factor(veg_uniform, den_uniform))
        } else {
            let cell = |i: usize| -> f64 {
                let v = veg.as_ref().map_or(Some(veg_uniform), |m| m[i]);
                let d = den.as_ref().map_or(Some(den_uniform), |m| m[i]);
                let known = elevation.as_ref().is_none_or(|r| r.get(i).is_some());
                match (v, d) {
                    (Some(v), Some(d)) if known => factor(v, d),
                    _ => 0.0,
                }
            };
            Vegetation::Cells((0..grid.len()).map(cell).collect())
        };
        Ok(AlexandridisConfig {
            step_ns,
            wind_mps,
            wind_to_deg,
            vegetation,
            elevation: elevation.map(|r| {
                (0..r.values.len())
                    .map(|i| r.get(i).unwrap_or(0.0))
                    .collect()
            }),
            sources,
        })
    }
}
