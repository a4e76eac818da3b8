//! The alarm network: `[sensors]`, `[radio]` and `[corners]`.

use crate::path;

use super::raw::{RawAlarm, RawCorners, RawDispatch, RawRadio, RawSensors};
use super::validate::{Validator, R};
use super::{
    AlarmPolicy, CornerConfig, DispatchConfig, DispatchPolicy, RadioConfig, SensorConfig,
    DEFAULT_ALARM_RADIUS_CELLS,
};

impl Validator<'_> {
    pub(super) fn sensors(&self, s: RawSensors) -> R<SensorConfig> {
        let key = |k: &'static str| path!["sensors", k];
        let policy = s.alarm.unwrap_or(RawAlarm::NewArea);
        if s.alarm_radius_cells.is_some() && policy != RawAlarm::NewArea {
            return Err(self.err(
                &key("alarm_radius_cells"),
                "key 'sensors.alarm_radius_cells' applies only to alarm = \"new-area\"".into(),
                None,
            ));
        }
        let alarm = match policy {
            RawAlarm::EveryCell => AlarmPolicy::EveryCell,
            RawAlarm::FirstOnly => AlarmPolicy::FirstOnly,
            RawAlarm::NewArea => {
                let r = s
                    .alarm_radius_cells
                    .unwrap_or(i64::from(DEFAULT_ALARM_RADIUS_CELLS));
                AlarmPolicy::NewArea {
                    radius_cells: self.whole(
                        &key("alarm_radius_cells"),
                        r,
                        0,
                        i64::from(u32::MAX),
                    )? as u32,
                }
            }
        };
        Ok(SensorConfig {
            sample_period_ns: self.seconds(
                &key("sample_period_s"),
                s.sample_period_s.unwrap_or(1.0),
                true,
            )?,
            detection_delay_ns: self.seconds(
                &key("detection_delay_s"),
                s.detection_delay_s.unwrap_or(0.0),
                true,
            )?,
            survive_burning_ns: s
                .survive_burning_s
                .map(|v| self.seconds(&key("survive_burning_s"), v, true))
                .transpose()?,
            alarm,
            report_period_ns: s
                .report_period_s
                .map(|v| self.seconds(&key("report_period_s"), v, false))
                .transpose()?,
        })
    }

    pub(super) fn radio(&self, r: RawRadio, cell_size_m: f64) -> R<RadioConfig> {
        let key = |k: &'static str| path!["radio", k];
        Ok(RadioConfig {
            enabled: r.enabled.unwrap_or(true),
            range_m: self.positive(&key("range_m"), r.range_m.unwrap_or(1.5 * cell_size_m))?,
            hop_latency_ns: self.millis(
                &key("hop_latency_ms"),
                r.hop_latency_ms.unwrap_or(5.0),
                false,
            )?,
            jitter_ns: self.millis(&key("jitter_ms"), r.jitter_ms.unwrap_or(0.0), true)?,
            loss: self.probability(&key("loss"), r.loss.unwrap_or(0.0))?,
        })
    }

    pub(super) fn corners(&self, c: RawCorners) -> R<CornerConfig> {
        Ok(CornerConfig {
            link_latency_ns: self.millis(
                &path!["corners", "link_latency_ms"],
                c.link_latency_ms.unwrap_or(10.0),
                true,
            )?,
            link_loss: self
                .probability(&path!["corners", "link_loss"], c.link_loss.unwrap_or(0.0))?,
        })
    }

    /// `[dispatch]`: the link keys belong to `auction` alone.
    pub(super) fn dispatch(&self, d: RawDispatch) -> R<DispatchConfig> {
        let policy = d.policy.unwrap_or(DispatchPolicy::NearestStart);
        let default = DispatchConfig::default();
        for (k, given) in [
            ("link_latency_ms", d.link_latency_ms.is_some()),
            ("link_loss", d.link_loss.is_some()),
        ] {
            if given && policy != DispatchPolicy::Auction {
                return Err(self.err(
                    &path!["dispatch", k],
                    format!(
                        "key 'dispatch.{k}' applies only to policy = \"auction\" (the actors' own link), not \"{}\"",
                        policy.name()
                    ),
                    None,
                ));
            }
        }
        Ok(DispatchConfig {
            policy,
            link_latency_ns: d
                .link_latency_ms
                .map(|v| self.millis(&path!["dispatch", "link_latency_ms"], v, true))
                .transpose()?
                .unwrap_or(default.link_latency_ns),
            link_loss: d
                .link_loss
                .map(|v| self.probability(&path!["dispatch", "link_loss"], v))
                .transpose()?
                .unwrap_or(0.0),
        })
    }
}
