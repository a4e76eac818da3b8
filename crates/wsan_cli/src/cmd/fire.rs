//! `wsan fire-behaviour`: Rothermel's surface fire for one fuel model, moisture, midflame
//! wind and slope — the numbers a fire researcher checks first against BehavePlus.

use serde_json::json;
use wsan_model::rothermel::{self, fuels, Drivers, Moisture, SurfaceFire};
use wsan_model::text::{excerpt, oneline};

use crate::input::{input, CliError};
use crate::Ctx;

/// Metres a minute in chains an hour.
const CH_PER_H: f64 = 60.0 / 20.1168;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// A standard fuel model by code or number: FM1-FM13 (1-13), GR1-GR9 (101-109),
    /// GS1-GS4 (121-124), SH1-SH9 (141-149), TU1-TU5 (161-165), TL1-TL9 (181-189),
    /// SB1-SB4 (201-204), NB1-NB9.
    #[arg(long, value_name = "CODE")]
    fuel_model: String,
    /// Fuel moistures as fractions of dry weight: 1 h, 10 h and 100 h dead, live
    /// herbaceous, live woody.
    #[arg(long, value_name = "D1H,D10H,D100H,HERB,WOODY")]
    moisture: String,
    /// Midflame wind speed (m/s), blowing upslope.
    #[arg(
        long,
        value_name = "M/S",
        default_value_t = 0.0,
        allow_negative_numbers = true
    )]
    wind_mps: f64,
    /// Slope (degrees).
    #[arg(
        long,
        value_name = "DEG",
        default_value_t = 0.0,
        allow_negative_numbers = true
    )]
    slope_deg: f64,
    /// Print one JSON object instead of lines.
    #[arg(long)]
    json: bool,
}

/// Five fractions, each a moisture that can be (live fuel reaches 300%).
fn parse_moisture(s: &str) -> Result<Moisture, CliError> {
    let bad = |why: &str| {
        input(format_args!(
            "invalid --moisture '{}': {why} (expected five fractions of dry weight \
             D1H,D10H,D100H,HERB,WOODY, such as 0.06,0.07,0.08,0.6,0.9)",
            excerpt(&oneline(s), 60)
        ))
    };
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    if parts.len() != 5 {
        return Err(bad(&format!("{} values", parts.len())));
    }
    let mut v = [0.0; 5];
    for (x, p) in v.iter_mut().zip(&parts) {
        *x = p
            .parse::<f64>()
            .map_err(|_| bad(&format!("'{}' is not a number", excerpt(p, 20))))?;
        if !x.is_finite() || *x < 0.0 {
            return Err(bad(&format!("{p} is not a moisture")));
        }
        if *x > 4.0 {
            return Err(bad(&format!(
                "{p} is above 4 (400%): moistures are fractions, 0.06 for 6%"
            )));
        }
    }
    if v[0] <= 0.0 {
        return Err(bad("the 1 h moisture must be above 0"));
    }
    Ok(Moisture {
        d1h: v[0],
        d10h: v[1],
        d100h: v[2],
        live_herb: v[3],
        live_woody: v[4],
    })
}

pub fn run(a: Args, ctx: &mut Ctx<'_>) -> Result<u8, CliError> {
    let fm = fuels::lookup(&a.fuel_model).ok_or_else(|| {
        input(format_args!(
            "unknown fuel model '{}' for --fuel-model (expected a standard code or number, \
             such as GR2 or 102: FM1-FM13, NB1-NB9, GR1-GR9, GS1-GS4, SH1-SH9, TU1-TU5, \
             TL1-TL9, SB1-SB4)",
            excerpt(&oneline(&a.fuel_model), 20)
        ))
    })?;
    let m = parse_moisture(&a.moisture)?;
    if !a.wind_mps.is_finite() || !(0.0..=100.0).contains(&a.wind_mps) {
        return Err(input(format_args!(
            "invalid --wind-mps {} (expected a midflame wind speed from 0 to 100 m/s)",
            a.wind_mps
        )));
    }
    if !a.slope_deg.is_finite() || !(0.0..85.0).contains(&a.slope_deg) {
        return Err(input(format_args!(
            "invalid --slope-deg {} (expected a slope from 0 to under 85 degrees)",
            a.slope_deg
        )));
    }
    let d = Drivers {
        midflame_wind_mps: a.wind_mps,
        wind_from_upslope_deg: 0.0,
        slope_deg: a.slope_deg,
    };
    let fire = rothermel::surface_fire(fm, &m, &d);
    let text = if a.json {
        json_of(fm, &m, &a, fire.as_ref()).to_string() + "\n"
    } else {
        text_of(fm, &a, fire.as_ref())
    };
    ctx.out
        .write_all(text.as_bytes())
        .map_err(|e| input(format_args!("cannot print the fire: {e}")))?;
    Ok(0)
}

fn json_of(
    fm: &rothermel::FuelModel,
    m: &Moisture,
    a: &Args,
    f: Option<&SurfaceFire>,
) -> serde_json::Value {
    let zero = |get: fn(&SurfaceFire) -> f64| f.map_or(0.0, get);
    json!({
        "fuel_model": fm.code,
        "fuel_model_number": fm.number,
        "fuel_model_name": fm.name,
        "moisture": {"d1h": m.d1h, "d10h": m.d10h, "d100h": m.d100h,
                     "live_herb": m.live_herb, "live_woody": m.live_woody},
        "midflame_wind_mps": a.wind_mps,
        "slope_deg": a.slope_deg,
        "burns": f.is_some(),
        "head_ros_m_per_min": zero(|f| f.head_ros_m_per_min),
        "head_ros_ch_per_h": zero(|f| f.head_ros_m_per_min) * CH_PER_H,
        "backing_ros_m_per_min": zero(|f| f.backing_ros_m_per_min),
        "flanking_ros_m_per_min": zero(|f| f.flanking_ros_m_per_min),
        "no_wind_no_slope_ros_m_per_min": zero(|f| f.no_wind_no_slope_ros_m_per_min),
        "lb_ratio": f.map_or(1.0, |f| f.lb_ratio),
        "effective_wind_mps": zero(|f| f.effective_wind_mps),
        "reaction_intensity_kw_per_m2": zero(|f| f.reaction_intensity_kw_per_m2),
        "residence_time_s": zero(|f| f.residence_time_s),
        "heat_per_unit_area_kj_per_m2": zero(|f| f.heat_per_unit_area_kj_per_m2),
        "fireline_intensity_kw_per_m": zero(|f| f.fireline_intensity_kw_per_m),
        "flame_length_m": zero(|f| f.flame_length_m),
    })
}

fn text_of(fm: &rothermel::FuelModel, a: &Args, f: Option<&SurfaceFire>) -> String {
    let head = format!(
        "{} ({}, {}), midflame wind {} m/s upslope, slope {} degrees\n",
        fm.code, fm.number, fm.name, a.wind_mps, a.slope_deg
    );
    let Some(f) = f else {
        return head + "does not burn (no fuel, or too wet to carry a fire)\n";
    };
    let rate = |x: f64| format!("{x:.2} m/min ({:.2} ch/h)", x * CH_PER_H);
    head + &format!(
        "head rate of spread       {}\n\
         backing rate of spread    {}\n\
         flanking rate of spread   {}\n\
         length-to-breadth ratio   {:.3}\n\
         effective wind speed      {:.2} m/s\n\
         reaction intensity        {:.1} kW/m2\n\
         residence time            {:.1} s\n\
         heat per unit area        {:.0} kJ/m2\n\
         fireline intensity        {:.0} kW/m\n\
         flame length              {:.2} m\n",
        rate(f.head_ros_m_per_min),
        rate(f.backing_ros_m_per_min),
        rate(f.flanking_ros_m_per_min),
        f.lb_ratio,
        f.effective_wind_mps,
        f.reaction_intensity_kw_per_m2,
        f.residence_time_s,
        f.heat_per_unit_area_kj_per_m2,
        f.fireline_intensity_kw_per_m,
        f.flame_length_m,
    )
}
