//! The batteries: `[energy]`, and the keys of other sections that only make sense with it
//! (`sensors.report_period_s`, `run.stop_when`).

use crate::cell::Grid;
use crate::path;

use super::raw::{RawEnergy, RawEnergyModel, RawStopWhen};
use super::validate::{Validator, R};
use super::StopWhen;

/// The largest battery a node may have, joules: far below what an attojoule count holds, and
/// beyond any battery that exists (a car battery holds about 2·10⁶ J).
pub const MAX_BATTERY_J: f64 = 1e12;
/// The largest power any key may give, milliwatts (a kilowatt radio would be a transmitter).
pub const MAX_POWER_MW: f64 = 1e9;

/// Energy in attojoules (10⁻¹⁸ J): every cost is rounded to one once, when the scenario is
/// read, and every sum after that is exact.
pub type Attojoules = u128;

/// Attojoules per joule.
pub const AJ_PER_J: f64 = 1e18;

/// How the radio spends energy (`[energy] model`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum EnergyModel {
    /// Nothing is counted.
    None,
    /// The first-order radio model: sending k bits over d metres costs `E_elec·k + ε_amp·k·d²`,
    /// receiving them `E_elec·k`.
    FirstOrder {
        /// `E_elec`, nJ per bit.
        e_elec_nj_per_bit: f64,
        /// `ε_amp`, pJ per bit per m².
        eps_amp_pj_per_bit_m2: f64,
    },
    /// Power-state costs: a packet costs power × bits / bit rate.
    Cc2420 {
        /// Transmit power, mW.
        tx_mw: f64,
        /// Receive power, mW.
        rx_mw: f64,
        /// Bit rate, bits per second.
        bit_rate_bps: f64,
    },
}

impl EnergyModel {
    /// The name configs and summaries use.
    pub fn name(self) -> &'static str {
        match self {
            EnergyModel::None => "none",
            EnergyModel::FirstOrder { .. } => "first-order",
            EnergyModel::Cc2420 { .. } => "cc2420",
        }
    }
}

/// The batteries (`[energy]`). With the model `none` nothing else here is used.
#[derive(Clone, Debug, PartialEq)]
pub struct EnergyConfig {
    /// The radio's costs.
    pub model: EnergyModel,
    /// Bits in every packet.
    pub packet_bits: u32,
    /// Every sensor's battery at the start, unless overridden.
    pub battery_aj: Attojoules,
    /// Cost of one temperature sample (one every `sensors.sample_period_s`, from 0).
    pub sample_aj: Attojoules,
    /// Constant drain of every battery-powered node, nanowatts (one nW for one ns is one aJ).
    pub idle_nw: u64,
    /// The corner nodes' battery; `None`: mains-powered.
    pub corners_battery_aj: Option<Attojoules>,
    /// Sensors with their own battery: row-major index and battery, sorted by index, each
    /// index once (the last override naming a cell wins).
    pub overrides: Vec<(u32, Attojoules)>,
}

impl EnergyConfig {
    /// Whether energy is counted at all.
    pub fn on(&self) -> bool {
        !matches!(self.model, EnergyModel::None)
    }

    /// The cost of sending one packet over `d_m` metres, rounded to the attojoule.
    pub fn tx_aj(&self, d_m: f64) -> Attojoules {
        let k = f64::from(self.packet_bits);
        let j = match self.model {
            EnergyModel::None => 0.0,
            EnergyModel::FirstOrder {
                e_elec_nj_per_bit,
                eps_amp_pj_per_bit_m2,
            } => e_elec_nj_per_bit * 1e-9 * k + eps_amp_pj_per_bit_m2 * 1e-12 * k * d_m * d_m,
            EnergyModel::Cc2420 {
                tx_mw,
                bit_rate_bps,
                ..
            } => tx_mw * 1e-3 * k / bit_rate_bps,
        };
        to_aj(j)
    }

    /// The cost of receiving one packet, rounded to the attojoule.
    pub fn rx_aj(&self) -> Attojoules {
        let k = f64::from(self.packet_bits);
        let j = match self.model {
            EnergyModel::None => 0.0,
            EnergyModel::FirstOrder {
                e_elec_nj_per_bit, ..
            } => e_elec_nj_per_bit * 1e-9 * k,
            EnergyModel::Cc2420 {
                rx_mw,
                bit_rate_bps,
                ..
            } => rx_mw * 1e-3 * k / bit_rate_bps,
        };
        to_aj(j)
    }
}

/// Joules to attojoules, rounded to the nearest (the validator keeps joules finite, ≥ 0 and
/// far below the 3.4·10²⁰ J an attojoule count can hold).
pub fn to_aj(j: f64) -> Attojoules {
    (j * AJ_PER_J).round().max(0.0) as Attojoules
}

/// Attojoules to joules, for reports.
pub fn to_j(aj: Attojoules) -> f64 {
    aj as f64 / AJ_PER_J
}

impl Validator<'_> {
    pub(super) fn energy(&self, e: RawEnergy, grid: &Grid) -> R<EnergyConfig> {
        let key = |k: &'static str| path!["energy", k];
        let model = e.model.unwrap_or(RawEnergyModel::None);
        let given = |k: &'static str, v: bool| (k, v);
        let first_order_keys = [
            given("e_elec_nj_per_bit", e.e_elec_nj_per_bit.is_some()),
            given("eps_amp_pj_per_bit_m2", e.eps_amp_pj_per_bit_m2.is_some()),
        ];
        let cc2420_keys = [
            given("tx_mw", e.tx_mw.is_some()),
            given("rx_mw", e.rx_mw.is_some()),
            given("bit_rate_kbps", e.bit_rate_kbps.is_some()),
        ];
        let common_keys = [
            given("packet_bits", e.packet_bits.is_some()),
            given("battery_j", e.battery_j.is_some()),
            given("sample_j", e.sample_j.is_some()),
            given("idle_mw", e.idle_mw.is_some()),
            given("corners_battery_j", e.corners_battery_j.is_some()),
            given("overrides", e.overrides.is_some()),
        ];
        let only = |keys: &[(&'static str, bool)], which: &str| -> R<()> {
            match keys.iter().find(|(_, set)| *set) {
                Some((k, _)) => Err(self.err(
                    &key(k),
                    format!("key 'energy.{k}' applies only to model = {which}"),
                    None,
                )),
                None => Ok(()),
            }
        };
        match model {
            RawEnergyModel::None => {
                only(&first_order_keys, "\"first-order\"")?;
                only(&cc2420_keys, "\"cc2420\"")?;
                only(&common_keys, "\"first-order\" or \"cc2420\"")?;
            }
            RawEnergyModel::FirstOrder => only(&cc2420_keys, "\"cc2420\"")?,
            RawEnergyModel::Cc2420 => only(&first_order_keys, "\"first-order\"")?,
        }
        let nonneg = |k: &'static str, v: f64, max: f64, unit: &str| -> R<f64> {
            if v.is_finite() && (0.0..=max).contains(&v) {
                Ok(v)
            } else {
                Err(self.bad(&key(k), v, &format!("a number of {unit} from 0 to {max:e}")))
            }
        };
        let model = match model {
            RawEnergyModel::None => EnergyModel::None,
            RawEnergyModel::FirstOrder => EnergyModel::FirstOrder {
                e_elec_nj_per_bit: nonneg(
                    "e_elec_nj_per_bit",
                    e.e_elec_nj_per_bit.unwrap_or(50.0),
                    1e9,
                    "nJ per bit",
                )?,
                eps_amp_pj_per_bit_m2: nonneg(
                    "eps_amp_pj_per_bit_m2",
                    e.eps_amp_pj_per_bit_m2.unwrap_or(100.0),
                    1e9,
                    "pJ per bit per m²",
                )?,
            },
            RawEnergyModel::Cc2420 => {
                let kbps = e.bit_rate_kbps.unwrap_or(250.0);
                if !(1e-3..=1e9).contains(&kbps) {
                    return Err(self.bad(
                        &key("bit_rate_kbps"),
                        kbps,
                        "a bit rate in kbit/s from 0.001 to 1e9",
                    ));
                }
                EnergyModel::Cc2420 {
                    tx_mw: nonneg("tx_mw", e.tx_mw.unwrap_or(57.42), MAX_POWER_MW, "mW")?,
                    rx_mw: nonneg("rx_mw", e.rx_mw.unwrap_or(62.0), MAX_POWER_MW, "mW")?,
                    bit_rate_bps: kbps * 1e3,
                }
            }
        };
        let packet_bits = self.whole(
            &key("packet_bits"),
            e.packet_bits.unwrap_or(1024),
            1,
            1 << 30,
        )? as u32;
        let battery = |path: &[crate::error::Seg], v: f64| -> R<Attojoules> {
            if v.is_finite() && v > 0.0 && v <= MAX_BATTERY_J {
                Ok(to_aj(v))
            } else {
                Err(self.bad(
                    path,
                    v,
                    &format!("a battery in joules greater than 0, up to {MAX_BATTERY_J:e}"),
                ))
            }
        };
        let battery_aj = battery(&key("battery_j"), e.battery_j.unwrap_or(2.0))?;
        let sample_aj = to_aj(nonneg(
            "sample_j",
            e.sample_j.unwrap_or(0.0),
            MAX_BATTERY_J,
            "joules",
        )?);
        let idle_mw = nonneg("idle_mw", e.idle_mw.unwrap_or(0.0), MAX_POWER_MW, "mW")?;
        let corners_battery_aj = e
            .corners_battery_j
            .map(|v| battery(&key("corners_battery_j"), v))
            .transpose()?;
        let mut overrides = Vec::new();
        for (i, o) in e.overrides.unwrap_or_default().into_iter().enumerate() {
            let aj = battery(&path!["energy", "overrides", i, "battery_j"], o.battery_j)?;
            if o.cells.is_empty() {
                return Err(self.bad(
                    &path!["energy", "overrides", i, "cells"],
                    "[]",
                    "a list of at least one cell [row, col]",
                ));
            }
            for (j, c) in o.cells.into_iter().enumerate() {
                let c = self.cell(&path!["energy", "overrides", i, "cells", j], grid, c)?;
                overrides.push(((c.row - 1) * grid.cols() + (c.col - 1), aj));
            }
        }
        // The last override naming a cell wins: a stable sort keeps their order, then keep
        // the last of each run of equal indices.
        overrides.sort_by_key(|(i, _)| *i);
        let mut kept: Vec<(u32, Attojoules)> = Vec::with_capacity(overrides.len());
        for o in overrides {
            match kept.last_mut() {
                Some(last) if last.0 == o.0 => *last = o,
                _ => kept.push(o),
            }
        }
        Ok(EnergyConfig {
            model,
            packet_bits,
            battery_aj,
            sample_aj,
            // One milliwatt is 10⁶ nW; rounded to the nanowatt.
            idle_nw: (idle_mw * 1e6).round() as u64,
            corners_battery_aj,
            overrides: kept,
        })
    }

    pub(super) fn stop_when(&self, s: Option<RawStopWhen>) -> Option<StopWhen> {
        s.map(|s| match s {
            RawStopWhen::FirstDeath => StopWhen::FirstDeath,
            RawStopWhen::HalfDead => StopWhen::HalfDead,
            RawStopWhen::Partitioned => StopWhen::Partitioned,
        })
    }
}
