//! `[sensors] deployment` and `sensing_range_m`: where the sensors stand and how far each
//! senses. Coordinates are metres from the domain's top-left corner, x along the columns,
//! y along the rows (the domain is `cols · L` wide and `rows · L` high).

use crate::cell::{Grid, MAX_CELLS};
use crate::path;

use super::raw::{RawDeployment, RawSensors};
use super::validate::{Validator, R};
use super::{LoadFile, MapSource};

/// Where the sensors stand.
#[derive(Clone, Debug, PartialEq)]
pub enum Deployment {
    /// One at every cell centre (the paper's choice, and what runs deploy).
    GridCentre,
    /// One at every corner point of the cells, `(rows + 1) · (cols + 1)`.
    GridCorners,
    /// A triangular lattice of this spacing (m).
    Triangular {
        /// The distance between neighbouring sensors, metres.
        spacing_m: f64,
    },
    /// This many, uniform over the domain, drawn from the seed.
    Uniform {
        /// How many.
        count: u64,
    },
    /// A Poisson process of this intensity, drawn from the seed.
    Poisson {
        /// Mean sensors per square kilometre.
        density_per_km2: f64,
    },
    /// Read from a file.
    File {
        /// The file as named, with its text.
        source: MapSource,
        /// The positions, metres.
        positions: Vec<(f64, f64)>,
    },
}

impl Deployment {
    /// Its name, as `sensors.deployment` writes it.
    pub fn name(&self) -> &'static str {
        match self {
            Deployment::GridCentre => "grid-centre",
            Deployment::GridCorners => "grid-corners",
            Deployment::Triangular { .. } => "triangular",
            Deployment::Uniform { .. } => "uniform",
            Deployment::Poisson { .. } => "poisson",
            Deployment::File { .. } => "file",
        }
    }
}

/// The deployment and the sensing range.
#[derive(Clone, Debug, PartialEq)]
pub struct DeploymentConfig {
    /// Where the sensors stand.
    pub deployment: Deployment,
    /// The radius of each sensor's sensing disc, metres.
    pub sensing_range_m: f64,
    /// The scenario names its deployment or sensing range (`sensors.deployment` or
    /// `sensors.sensing_range_m`): its runs measure coverage over time (the summary's
    /// `coverage`); a scenario that names neither runs as it always has.
    pub named: bool,
}

impl Validator<'_> {
    pub(super) fn deployment(
        &self,
        s: &RawSensors,
        grid: &Grid,
        cell_size_m: f64,
        load: &mut LoadFile<'_>,
    ) -> R<DeploymentConfig> {
        let kind = s.deployment.unwrap_or(RawDeployment::GridCentre);
        let name = match kind {
            RawDeployment::GridCentre => "grid-centre",
            RawDeployment::GridCorners => "grid-corners",
            RawDeployment::Triangular => "triangular",
            RawDeployment::Uniform => "uniform",
            RawDeployment::Poisson => "poisson",
            RawDeployment::File => "file",
        };
        for (key, given, wants) in [
            (
                "spacing_m",
                s.spacing_m.is_some(),
                RawDeployment::Triangular,
            ),
            ("count", s.count.is_some(), RawDeployment::Uniform),
            (
                "density_per_km2",
                s.density_per_km2.is_some(),
                RawDeployment::Poisson,
            ),
            ("positions", s.positions.is_some(), RawDeployment::File),
        ] {
            if given && kind != wants {
                return Err(self.err(
                    &path!["sensors", key],
                    format!("key 'sensors.{key}' does not apply to deployment = \"{name}\""),
                    None,
                ));
            }
        }
        let missing = |key: &str, what: &str| {
            self.err(
                &path!["sensors"],
                format!("missing key 'sensors.{key}' for deployment = \"{name}\""),
                what.to_string(),
            )
        };
        let (w, h) = (
            f64::from(grid.cols()) * cell_size_m,
            f64::from(grid.rows()) * cell_size_m,
        );
        let area_km2 = w * h / 1e6;
        let deployment = match kind {
            RawDeployment::GridCentre => Deployment::GridCentre,
            RawDeployment::GridCorners => Deployment::GridCorners,
            RawDeployment::Triangular => {
                let v = s
                    .spacing_m
                    .ok_or_else(|| missing("spacing_m", "the lattice spacing in metres"))?;
                let spacing_m = self.positive(&path!["sensors", "spacing_m"], v)?;
                let n = (w / spacing_m + 1.0) * (h / (spacing_m * 0.75f64.sqrt()) + 1.0);
                if n > MAX_CELLS as f64 {
                    return Err(self.bad(
                        &path!["sensors", "spacing_m"],
                        v,
                        &format!("a spacing that puts at most {MAX_CELLS} sensors on the domain"),
                    ));
                }
                Deployment::Triangular { spacing_m }
            }
            RawDeployment::Uniform => {
                let v = s
                    .count
                    .ok_or_else(|| missing("count", "how many sensors"))?;
                let count = self.whole(&path!["sensors", "count"], v, 1, MAX_CELLS as i64)? as u64;
                Deployment::Uniform { count }
            }
            RawDeployment::Poisson => {
                let v = s
                    .density_per_km2
                    .ok_or_else(|| missing("density_per_km2", "sensors per square kilometre"))?;
                let d = self.positive(&path!["sensors", "density_per_km2"], v)?;
                if d * area_km2 > MAX_CELLS as f64 / 2.0 {
                    return Err(self.bad(
                        &path!["sensors", "density_per_km2"],
                        v,
                        &format!(
                            "a density that puts at most {} sensors on the domain's {area_km2} km² on average",
                            MAX_CELLS / 2
                        ),
                    ));
                }
                Deployment::Poisson { density_per_km2: d }
            }
            RawDeployment::File => {
                let p = s
                    .positions
                    .as_deref()
                    .ok_or_else(|| missing("positions", "a CSV file of x_m,y_m lines"))?;
                let at = path!["sensors", "positions"];
                let shown = crate::text::oneline(p);
                let text = load(p).map_err(|e| {
                    self.err(&at, format!("cannot read positions '{shown}': {e}"), None)
                })?;
                let mut positions = Vec::new();
                for (n, line) in text.lines().enumerate() {
                    let line = line.trim();
                    if line.is_empty() || (n == 0 && line.replace(' ', "") == "x_m,y_m") {
                        continue;
                    }
                    let bad = || {
                        self.err(
                            &at,
                            format!(
                                "malformed positions {shown}:{}: '{}'",
                                n + 1,
                                crate::text::excerpt(line, 30)
                            ),
                            format!("x_m,y_m inside the domain's {w} x {h} m"),
                        )
                    };
                    let (x, y) = line.split_once(',').ok_or_else(bad)?;
                    let (x, y) = (
                        x.trim().parse::<f64>().map_err(|_| bad())?,
                        y.trim().parse::<f64>().map_err(|_| bad())?,
                    );
                    if !(x.is_finite()
                        && y.is_finite()
                        && (0.0..=w).contains(&x)
                        && (0.0..=h).contains(&y))
                    {
                        return Err(bad());
                    }
                    if positions.len() as u64 == MAX_CELLS {
                        return Err(self.err(
                            &at,
                            format!("positions {shown} hold more than {MAX_CELLS} sensors"),
                            None,
                        ));
                    }
                    // Plus zero: a position written -0 stands at 0.
                    positions.push((x + 0.0, y + 0.0));
                }
                if positions.is_empty() {
                    return Err(self.err(&at, format!("positions {shown} hold no sensor"), None));
                }
                Deployment::File {
                    source: MapSource {
                        path: p.to_string(),
                        text,
                    },
                    positions,
                }
            }
        };
        let sensing_range_m = match s.sensing_range_m {
            Some(v) => {
                let at = path!["sensors", "sensing_range_m"];
                let v = self.positive(&at, v)?;
                if v < super::MIN_SENSING_RANGE_M {
                    let want = format!(
                        "a range in metres of at least {:e}",
                        super::MIN_SENSING_RANGE_M
                    );
                    return Err(self.bad(&at, v, &want));
                }
                v
            }
            None => cell_size_m / 2.0,
        };
        Ok(DeploymentConfig {
            deployment,
            sensing_range_m,
            named: s.deployment.is_some() || s.sensing_range_m.is_some(),
        })
    }
}

/// The widest sensing range a run models, in cell sides: a burning cell schedules a sample
/// for every sensor whose disc meets it (about 3 300 at this range).
pub const MAX_SENSING_CELLS: f64 = 32.0;

impl super::Scenario {
    /// Why a run cannot deploy its sensors as it says, if it cannot: a sensing range over
    /// 32 cell sides (`MAX_SENSING_CELLS`) (`wsan coverage` reads any deployment and range).
    pub fn deployment_blocker(&self) -> Option<String> {
        let d = &self.deployment;
        if d.sensing_range_m > MAX_SENSING_CELLS * self.cell_size_m {
            return Some(format!(
                "sensors.sensing_range_m = {}: runs sense at most {MAX_SENSING_CELLS} cell sides ({} m) round a sensor; `wsan coverage` reads this range",
                d.sensing_range_m,
                MAX_SENSING_CELLS * self.cell_size_m
            ));
        }
        None
    }
}
