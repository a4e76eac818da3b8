//! The standard surface fuel models: Anderson's 13 (1982) and Scott and Burgan's 40 (2005,
//! RMRS-GTR-153, table 7), with the non-burnable `NB` models, by number and code as
//! BehavePlus, FARSITE and FlamMap name them.
//!
//! Loads are given as published: Anderson's in lb/ft² (the values BEHAVE has always used),
//! Scott and Burgan's in tons per acre. Dead herbaceous fuel is what a dynamic model's
//! herbaceous load transfers to as it cures.

/// One fuel model.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FuelModel {
    /// Its number (1–13, 91–99, 101–204).
    pub number: u16,
    /// Its code: `FM1`…`FM13`, `GR1`…, `NB1`….
    pub code: &'static str,
    /// What it stands for.
    pub name: &'static str,
    /// Fuel bed depth (ft).
    pub depth_ft: f64,
    /// Dead fuel moisture of extinction (fraction).
    pub mx_dead: f64,
    /// Heat content of dead and of live fuel (Btu/lb).
    pub heat_dead: f64,
    /// See `heat_dead`.
    pub heat_live: f64,
    /// Oven-dry loads (lb/ft²): 1 h, 10 h, 100 h dead, live herbaceous, live woody.
    pub load: [f64; 5],
    /// Surface-area-to-volume ratios (1/ft) of the 1 h dead, live herbaceous and live
    /// woody fuel (10 h and 100 h are 109 and 30).
    pub savr_1h: f64,
    /// See `savr_1h`.
    pub savr_herb: f64,
    /// See `savr_1h`.
    pub savr_woody: f64,
    /// Dynamic: the herbaceous load cures to dead with its moisture.
    pub dynamic: bool,
}

impl FuelModel {
    /// Whether it burns at all (the `NB` models do not).
    pub fn burnable(&self) -> bool {
        self.load.iter().any(|&l| l > 0.0)
    }
}

/// Tons per acre in lb/ft².
const T: f64 = 2000.0 / 43560.0;

#[allow(clippy::too_many_arguments)]
const fn fm(
    number: u16,
    code: &'static str,
    name: &'static str,
    depth_ft: f64,
    mx_dead: f64,
    heat: f64,
    load: [f64; 5],
    savr: [f64; 3],
    dynamic: bool,
) -> FuelModel {
    FuelModel {
        number,
        code,
        name,
        depth_ft,
        mx_dead,
        heat_dead: heat,
        heat_live: heat,
        load,
        savr_1h: savr[0],
        savr_herb: savr[1],
        savr_woody: savr[2],
        dynamic,
    }
}

/// Scott and Burgan's loads, in tons per acre.
const fn tpa(l: [f64; 5]) -> [f64; 5] {
    [l[0] * T, l[1] * T, l[2] * T, l[3] * T, l[4] * T]
}

const NB: [f64; 5] = [0.0; 5];
const NB_SAVR: [f64; 3] = [1500.0, 1500.0, 1500.0];

/// Every standard model, by number.
#[rustfmt::skip]
pub const MODELS: &[FuelModel] = &[
    // Anderson (1982): static, loads in lb/ft².
    fm(1, "FM1", "Short grass", 1.0, 0.12, 8000.0, [0.034, 0.0, 0.0, 0.0, 0.0], [3500.0, 1500.0, 1500.0], false),
    fm(2, "FM2", "Timber grass and understory", 1.0, 0.15, 8000.0, [0.092, 0.046, 0.023, 0.023, 0.0], [3000.0, 1500.0, 1500.0], false),
    fm(3, "FM3", "Tall grass", 2.5, 0.25, 8000.0, [0.138, 0.0, 0.0, 0.0, 0.0], [1500.0, 1500.0, 1500.0], false),
    fm(4, "FM4", "Chaparral", 6.0, 0.20, 8000.0, [0.230, 0.184, 0.092, 0.0, 0.230], [2000.0, 1500.0, 1500.0], false),
    fm(5, "FM5", "Brush", 2.0, 0.20, 8000.0, [0.046, 0.023, 0.0, 0.0, 0.092], [2000.0, 1500.0, 1500.0], false),
    fm(6, "FM6", "Dormant brush, hardwood slash", 2.5, 0.25, 8000.0, [0.069, 0.115, 0.092, 0.0, 0.0], [1750.0, 1500.0, 1500.0], false),
    fm(7, "FM7", "Southern rough", 2.5, 0.40, 8000.0, [0.052, 0.086, 0.069, 0.0, 0.017], [1750.0, 1500.0, 1500.0], false),
    fm(8, "FM8", "Short needle litter", 0.2, 0.30, 8000.0, [0.069, 0.046, 0.115, 0.0, 0.0], [2000.0, 1500.0, 1500.0], false),
    fm(9, "FM9", "Long needle or hardwood litter", 0.2, 0.25, 8000.0, [0.134, 0.019, 0.007, 0.0, 0.0], [2500.0, 1500.0, 1500.0], false),
    fm(10, "FM10", "Timber litter and understory", 1.0, 0.25, 8000.0, [0.138, 0.092, 0.230, 0.0, 0.092], [2000.0, 1500.0, 1500.0], false),
    fm(11, "FM11", "Light logging slash", 1.0, 0.15, 8000.0, [0.069, 0.207, 0.253, 0.0, 0.0], [1500.0, 1500.0, 1500.0], false),
    fm(12, "FM12", "Medium logging slash", 2.3, 0.20, 8000.0, [0.184, 0.644, 0.759, 0.0, 0.0], [1500.0, 1500.0, 1500.0], false),
    fm(13, "FM13", "Heavy logging slash", 3.0, 0.25, 8000.0, [0.322, 1.058, 1.288, 0.0, 0.0], [1500.0, 1500.0, 1500.0], false),
    // Non-burnable.
    fm(91, "NB1", "Urban, developed", 1.0, 0.10, 8000.0, NB, NB_SAVR, false),
    fm(92, "NB2", "Snow, ice", 1.0, 0.10, 8000.0, NB, NB_SAVR, false),
    fm(93, "NB3", "Agricultural", 1.0, 0.10, 8000.0, NB, NB_SAVR, false),
    fm(98, "NB8", "Open water", 1.0, 0.10, 8000.0, NB, NB_SAVR, false),
    fm(99, "NB9", "Bare ground", 1.0, 0.10, 8000.0, NB, NB_SAVR, false),
    // Scott and Burgan (2005): grass.
    fm(101, "GR1", "Short, sparse, dry climate grass", 0.4, 0.15, 8000.0, tpa([0.10, 0.0, 0.0, 0.30, 0.0]), [2200.0, 2000.0, 1500.0], true),
    fm(102, "GR2", "Low load, dry climate grass", 1.0, 0.15, 8000.0, tpa([0.10, 0.0, 0.0, 1.00, 0.0]), [2000.0, 1800.0, 1500.0], true),
    fm(103, "GR3", "Low load, very coarse, humid climate grass", 2.0, 0.30, 8000.0, tpa([0.10, 0.40, 0.0, 1.50, 0.0]), [1500.0, 1300.0, 1500.0], true),
    fm(104, "GR4", "Moderate load, dry climate grass", 2.0, 0.15, 8000.0, tpa([0.25, 0.0, 0.0, 1.90, 0.0]), [2000.0, 1800.0, 1500.0], true),
    fm(105, "GR5", "Low load, humid climate grass", 1.5, 0.40, 8000.0, tpa([0.40, 0.0, 0.0, 2.50, 0.0]), [1800.0, 1600.0, 1500.0], true),
    fm(106, "GR6", "Moderate load, humid climate grass", 1.5, 0.40, 9000.0, tpa([0.10, 0.0, 0.0, 3.40, 0.0]), [2200.0, 2000.0, 1500.0], true),
    fm(107, "GR7", "High load, dry climate grass", 3.0, 0.15, 8000.0, tpa([1.00, 0.0, 0.0, 5.40, 0.0]), [2000.0, 1800.0, 1500.0], true),
    fm(108, "GR8", "High load, very coarse, humid climate grass", 4.0, 0.30, 8000.0, tpa([0.50, 1.00, 0.0, 7.30, 0.0]), [1500.0, 1300.0, 1500.0], true),
    fm(109, "GR9", "Very high load, humid climate grass", 5.0, 0.40, 8000.0, tpa([1.00, 1.00, 0.0, 9.00, 0.0]), [1800.0, 1600.0, 1500.0], true),
    // Grass-shrub.
    fm(121, "GS1", "Low load, dry climate grass-shrub", 0.9, 0.15, 8000.0, tpa([0.20, 0.0, 0.0, 0.50, 0.65]), [2000.0, 1800.0, 1800.0], true),
    fm(122, "GS2", "Moderate load, dry climate grass-shrub", 1.5, 0.15, 8000.0, tpa([0.50, 0.50, 0.0, 0.60, 1.00]), [2000.0, 1800.0, 1800.0], true),
    fm(123, "GS3", "Moderate load, humid climate grass-shrub", 1.8, 0.40, 8000.0, tpa([0.30, 0.25, 0.0, 1.45, 1.25]), [1800.0, 1600.0, 1600.0], true),
    fm(124, "GS4", "High load, humid climate grass-shrub", 2.1, 0.40, 8000.0, tpa([1.90, 0.30, 0.10, 3.40, 7.10]), [1800.0, 1600.0, 1600.0], true),
    // Shrub.
    fm(141, "SH1", "Low load, dry climate shrub", 1.0, 0.15, 8000.0, tpa([0.25, 0.25, 0.0, 0.15, 1.30]), [2000.0, 1800.0, 1600.0], true),
    fm(142, "SH2", "Moderate load, dry climate shrub", 1.0, 0.15, 8000.0, tpa([1.35, 2.40, 0.75, 0.0, 3.85]), [2000.0, 1800.0, 1600.0], false),
    fm(143, "SH3", "Moderate load, humid climate shrub", 2.4, 0.40, 8000.0, tpa([0.45, 3.00, 0.0, 0.0, 6.20]), [1600.0, 1800.0, 1400.0], false),
    fm(144, "SH4", "Low load, humid climate timber-shrub", 3.0, 0.30, 8000.0, tpa([0.85, 1.15, 0.20, 0.0, 2.55]), [2000.0, 1800.0, 1600.0], false),
    fm(145, "SH5", "High load, dry climate shrub", 6.0, 0.15, 8000.0, tpa([3.60, 2.10, 0.0, 0.0, 2.90]), [750.0, 1800.0, 1600.0], false),
    fm(146, "SH6", "Low load, humid climate shrub", 2.0, 0.30, 8000.0, tpa([2.90, 1.45, 0.0, 0.0, 1.40]), [750.0, 1800.0, 1600.0], false),
    fm(147, "SH7", "Very high load, dry climate shrub", 6.0, 0.15, 8000.0, tpa([3.50, 5.30, 2.20, 0.0, 3.40]), [750.0, 1800.0, 1600.0], false),
    fm(148, "SH8", "High load, humid climate shrub", 3.0, 0.40, 8000.0, tpa([2.05, 3.40, 0.85, 0.0, 4.35]), [750.0, 1800.0, 1600.0], false),
    fm(149, "SH9", "Very high load, humid climate shrub", 4.4, 0.40, 8000.0, tpa([4.50, 2.45, 0.0, 1.55, 7.00]), [750.0, 1800.0, 1500.0], true),
    // Timber-understory.
    fm(161, "TU1", "Light load, dry climate timber-grass-shrub", 0.6, 0.20, 8000.0, tpa([0.20, 0.90, 1.50, 0.20, 0.90]), [2000.0, 1800.0, 1600.0], true),
    fm(162, "TU2", "Moderate load, humid climate timber-shrub", 1.0, 0.30, 8000.0, tpa([0.95, 1.80, 1.25, 0.0, 0.20]), [2000.0, 1800.0, 1600.0], false),
    fm(163, "TU3", "Moderate load, humid climate timber-grass-shrub", 1.3, 0.30, 8000.0, tpa([1.10, 0.15, 0.25, 0.65, 1.10]), [1800.0, 1600.0, 1400.0], true),
    fm(164, "TU4", "Dwarf conifer with understory", 0.5, 0.12, 8000.0, tpa([4.50, 0.0, 0.0, 0.0, 2.00]), [2300.0, 1800.0, 2000.0], false),
    fm(165, "TU5", "Very high load, dry climate timber-shrub", 1.0, 0.25, 8000.0, tpa([4.00, 4.00, 3.00, 0.0, 3.00]), [1500.0, 1800.0, 750.0], false),
    // Timber litter.
    fm(181, "TL1", "Low load compact conifer litter", 0.2, 0.30, 8000.0, tpa([1.00, 2.20, 3.60, 0.0, 0.0]), [2000.0, 1800.0, 1600.0], false),
    fm(182, "TL2", "Low load broadleaf litter", 0.2, 0.25, 8000.0, tpa([1.40, 2.30, 2.20, 0.0, 0.0]), [2000.0, 1800.0, 1600.0], false),
    fm(183, "TL3", "Moderate load conifer litter", 0.3, 0.20, 8000.0, tpa([0.50, 2.20, 2.80, 0.0, 0.0]), [2000.0, 1800.0, 1600.0], false),
    fm(184, "TL4", "Small downed logs", 0.4, 0.25, 8000.0, tpa([0.50, 1.50, 4.20, 0.0, 0.0]), [2000.0, 1800.0, 1600.0], false),
    fm(185, "TL5", "High load conifer litter", 0.6, 0.25, 8000.0, tpa([1.15, 2.50, 4.40, 0.0, 0.0]), [2000.0, 1800.0, 1600.0], false),
    fm(186, "TL6", "Moderate load broadleaf litter", 0.3, 0.25, 8000.0, tpa([2.40, 1.20, 1.20, 0.0, 0.0]), [2000.0, 1800.0, 1600.0], false),
    fm(187, "TL7", "Large downed logs", 0.4, 0.25, 8000.0, tpa([0.30, 1.40, 8.10, 0.0, 0.0]), [2000.0, 1800.0, 1600.0], false),
    fm(188, "TL8", "Long-needle litter", 0.3, 0.35, 8000.0, tpa([5.80, 1.40, 1.10, 0.0, 0.0]), [1800.0, 1800.0, 1600.0], false),
    fm(189, "TL9", "Very high load broadleaf litter", 0.6, 0.35, 8000.0, tpa([6.65, 3.30, 4.15, 0.0, 0.0]), [1800.0, 1800.0, 1600.0], false),
    // Slash-blowdown.
    fm(201, "SB1", "Low load activity fuel", 1.0, 0.25, 8000.0, tpa([1.50, 3.00, 11.00, 0.0, 0.0]), [2000.0, 1800.0, 1600.0], false),
    fm(202, "SB2", "Moderate load activity fuel or low load blowdown", 1.0, 0.25, 8000.0, tpa([4.50, 4.25, 4.00, 0.0, 0.0]), [2000.0, 1800.0, 1600.0], false),
    fm(203, "SB3", "High load activity fuel or moderate load blowdown", 1.2, 0.25, 8000.0, tpa([5.50, 2.75, 3.00, 0.0, 0.0]), [2000.0, 1800.0, 1600.0], false),
    fm(204, "SB4", "High load blowdown", 2.7, 0.25, 8000.0, tpa([5.25, 3.50, 5.25, 0.0, 0.0]), [2000.0, 1800.0, 1600.0], false),
];

/// The model of a code (`GR2`, `FM4`, case-insensitive) or a number (`102`, `4`).
pub fn lookup(name: &str) -> Option<&'static FuelModel> {
    let name = name.trim();
    if let Ok(n) = name.parse::<u16>() {
        return MODELS.iter().find(|m| m.number == n);
    }
    MODELS.iter().find(|m| m.code.eq_ignore_ascii_case(name))
}

/// Every code, in number order (for messages).
pub fn codes() -> Vec<&'static str> {
    MODELS.iter().map(|m| m.code).collect()
}
