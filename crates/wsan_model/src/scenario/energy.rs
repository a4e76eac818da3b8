//! The batteries: `[energy]`, and the keys of other sections that only make sense with it
//! (`sensors.report_period_s`, `run.stop_when`).

use crate::cell::Grid;
use crate::path;

use super::raw::{RawEnergy, RawEnergyModel, RawStopWhen};
use super::validate::{Validator, R};
use super::{to_aj, Attojoules, EnergyConfig, EnergyModel, StopWhen};

/// The largest battery a node may have, joules: far below what an attojoule count holds, and
/// beyond any battery that exists (a car battery holds about 2·10⁶ J).
pub const MAX_BATTERY_J: f64 = 1e12;
/// The largest power any key may give, milliwatts (a kilowatt radio would be a transmitter).
pub const MAX_POWER_MW: f64 = 1e9;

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
