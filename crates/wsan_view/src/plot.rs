//! Plots of a batch's `runs.csv`: a metric's mean against an axis with 95% confidence
//! intervals (Student's t, as in `summary.json`; Wilson's score interval for a success rate),
//! one series per value of another axis.

use plotters::prelude::*;

use wsan_model::stats::{proportion, stat, Stat};
use wsan_model::text::oneline;

use crate::{font, Setting, ViewError};

/// Default plot size, pixels.
pub const DEFAULT_SIZE: (u32, u32) = (900, 560);

/// Series colours: the Okabe–Ito palette, distinguishable with any colour vision.
const PALETTE: [RGBColor; 7] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
    RGBColor(0, 0, 0),
];

/// What to plot.
#[derive(Clone, Debug)]
pub struct PlotSpec {
    /// Column along x (an axis or a metric).
    pub x: String,
    /// Column along y (a metric, or `success` for the success rate).
    pub y: String,
    /// Column whose values make separate series.
    pub by: Option<String>,
    /// Title (`None`: "Y against X").
    pub title: Option<String>,
    /// Width and height, pixels.
    pub size: (u32, u32),
}

/// A parsed `runs.csv`.
#[derive(Clone, Debug)]
pub struct Table {
    /// Its name in messages.
    pub name: String,
    /// Column names.
    pub header: Vec<String>,
    /// Rows, each with its line number in the file.
    pub rows: Vec<(u64, Vec<String>)>,
}

impl Table {
    /// Parses CSV text; every row must have as many fields as the header.
    pub fn parse(name: &str, bytes: &[u8]) -> Result<Table, ViewError> {
        let bad = |line: u64, what: String| ViewError::Table(format!("{what} at {name}:{line}"));
        if bytes.starts_with(b"\x89MCAP") {
            return Err(ViewError::Table(format!(
                "{name} is not a runs.csv but an MCAP trace (plot reads the runs.csv of a wsan batch; render draws a trace)"
            )));
        }
        if std::str::from_utf8(bytes).is_err() {
            return Err(ViewError::Table(format!(
                "{name} is not a runs.csv: it is not UTF-8 text (plot reads the runs.csv of a wsan batch)"
            )));
        }
        let mut r = csv::ReaderBuilder::new()
            .has_headers(true)
            .flexible(false)
            .from_reader(bytes);
        let header: Vec<String> = r
            .headers()
            .map_err(|e| bad(1, format!("unreadable header ({e})")))?
            .iter()
            .map(str::to_string)
            .collect();
        if header.iter().all(String::is_empty) {
            return Err(bad(
                1,
                "no header row (expected the columns of a wsan runs.csv)".into(),
            ));
        }
        if header.first().map(String::as_str) != Some("run") || !header.iter().any(|h| h == "seed")
        {
            return Err(ViewError::Table(format!(
                "{name} is not a runs.csv: its first line is not a header starting 'run,' with a 'seed' column (plot reads the runs.csv of a wsan batch)"
            )));
        }
        let mut rows = Vec::new();
        for rec in r.records() {
            let rec = rec.map_err(|e| {
                let line = e.position().map_or(0, |p| p.line());
                let reason = match e.kind() {
                    csv::ErrorKind::UnequalLengths {
                        expected_len, len, ..
                    } => {
                        format!("a row of {len} fields (expected {expected_len}, as in the header)")
                    }
                    csv::ErrorKind::Utf8 { .. } => "text that is not UTF-8".into(),
                    _ => e.to_string(),
                };
                bad(line, reason)
            })?;
            let line = rec.position().map_or(0, |p| p.line());
            rows.push((line, rec.iter().map(str::to_string).collect()));
        }
        if rows.is_empty() {
            return Err(ViewError::Table(format!(
                "no runs in {name} (expected a header and at least one row)"
            )));
        }
        Ok(Table {
            name: name.to_string(),
            header,
            rows,
        })
    }

    /// Keeps only the rows whose column `name` holds `value` (compared as numbers when
    /// both are numbers, so `10` matches `10.0`); none left is an error naming both.
    pub fn keep(&mut self, name: &str, value: &str) -> Result<(), ViewError> {
        let k = self.column(Setting::Where, name)?;
        let want = value.trim().parse::<f64>().ok();
        self.rows
            .retain(|(_, row)| match (want, row[k].trim().parse::<f64>()) {
                (Some(w), Ok(v)) => v == w,
                _ => row[k] == value,
            });
        if self.rows.is_empty() {
            return Err(ViewError::Table(format!(
                "no runs in {} with {name} = {} (expected a value the column holds)",
                self.name,
                wsan_model::text::excerpt(value, 40)
            )));
        }
        Ok(())
    }

    fn column(&self, setting: Setting, name: &str) -> Result<usize, ViewError> {
        self.header.iter().position(|h| h == name).ok_or_else(|| {
            let near = self
                .header
                .iter()
                .min_by_key(|h| strsim::levenshtein(h, name))
                .filter(|h| strsim::levenshtein(h, name) <= name.len().max(3) / 3 + 1);
            ViewError::NoColumn {
                setting,
                name: name.to_string(),
                table: self.name.clone(),
                near: near.cloned(),
                columns: self.header.clone(),
            }
        })
    }
}

/// A point's error bar: its 95% interval, or just its mean when one run has no interval.
fn interval(st: &Stat) -> [f64; 2] {
    st.ci95.unwrap_or([st.mean, st.mean])
}

/// One series: a value of the `by` column (or everything) and its points.
#[derive(Clone, Debug)]
pub struct Series {
    /// The `by` value, if any.
    pub name: Option<String>,
    /// (x position, statistics of y there), by x.
    pub points: Vec<(f64, Stat)>,
}

/// The data of a plot, before drawing.
#[derive(Clone, Debug)]
pub struct PlotData {
    /// Series in order of first appearance.
    pub series: Vec<Series>,
    /// Category names when x is not numeric (x positions are their indices).
    pub categories: Option<Vec<String>>,
    /// Rows whose y was empty (the metric was undefined for that run).
    pub skipped: usize,
    /// y is true or false (a success rate): its intervals are Wilson's score intervals.
    pub proportion: bool,
}

fn number(table: &Table, line: u64, column: &str, s: &str) -> Result<f64, ViewError> {
    match s {
        "true" => Ok(1.0),
        "false" => Ok(0.0),
        _ => s
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| {
                ViewError::Table(format!(
                    "column '{column}' holds '{s}' (expected a number) at {}:{line}",
                    table.name
                ))
            }),
    }
}

/// Groups the rows by series and x and takes the statistics of y at each point.
pub fn data(table: &Table, spec: &PlotSpec) -> Result<PlotData, ViewError> {
    let xi = table.column(Setting::X, &spec.x)?;
    let yi = table.column(Setting::Y, &spec.y)?;
    let bi = spec
        .by
        .as_deref()
        .map(|b| table.column(Setting::By, b))
        .transpose()?;
    let numeric_x = table
        .rows
        .iter()
        .all(|(_, r)| r[xi].is_empty() || r[xi].parse::<f64>().is_ok_and(f64::is_finite));
    let mut categories: Vec<String> = Vec::new();
    // (series name, x) → y values, in order of first appearance.
    let mut names: Vec<Option<String>> = Vec::new();
    let mut groups: Vec<Vec<(f64, Vec<f64>)>> = Vec::new();
    let mut skipped = 0;
    for (line, row) in &table.rows {
        let (xs, ys) = (&row[xi], &row[yi]);
        if ys.is_empty() || xs.is_empty() {
            skipped += 1;
            continue;
        }
        let y = number(table, *line, &spec.y, ys)?;
        let x = if numeric_x {
            number(table, *line, &spec.x, xs)?
        } else {
            match categories.iter().position(|c| c == xs) {
                Some(i) => i as f64,
                None => {
                    categories.push(xs.clone());
                    (categories.len() - 1) as f64
                }
            }
        };
        let name = bi.map(|b| row[b].clone());
        let s = match names.iter().position(|n| *n == name) {
            Some(s) => s,
            None => {
                names.push(name);
                groups.push(Vec::new());
                names.len() - 1
            }
        };
        match groups[s].iter_mut().find(|(gx, _)| *gx == x) {
            Some((_, ys)) => ys.push(y),
            None => groups[s].push((x, vec![y])),
        }
    }
    if groups.is_empty() {
        return Err(ViewError::Table(format!(
            "no run in {} has a value for '{}' (all {} rows are empty there)",
            table.name,
            spec.y,
            table.rows.len()
        )));
    }
    // A column of true and false (success) is a proportion: its interval is Wilson's.
    let boolean = table
        .rows
        .iter()
        .all(|(_, r)| matches!(r[yi].as_str(), "true" | "false" | ""));
    let summarise = |ys: &[f64]| if boolean { proportion(ys) } else { stat(ys) };
    let series = names
        .into_iter()
        .zip(groups)
        .map(|(name, mut pts)| {
            pts.sort_by(|a, b| a.0.total_cmp(&b.0));
            Series {
                name,
                points: pts
                    .into_iter()
                    .filter_map(|(x, ys)| summarise(&ys).map(|s| (x, s)))
                    .collect(),
            }
        })
        .collect();
    Ok(PlotData {
        series,
        categories: (!numeric_x).then_some(categories),
        skipped,
        proportion: boolean,
    })
}

/// A column's name as an axis label, with its unit.
pub fn label(column: &str) -> String {
    let known = match column {
        "detection_latency_s" => "detection latency (s)",
        "alarm_latency_s" => "alarm latency: detection to actor (s)",
        "sent" => "transmissions",
        "delivered" => "deliveries (duplicates included)",
        "duplicates" => "duplicate deliveries",
        "lost" => "lost copies",
        "path_moves" => "path to the fire (moves)",
        "path_length" => "path length to the fire (cells)",
        "optimal_length" => "optimal path length (cells)",
        "stretch" => "path stretch (length / optimal)",
        "extinguish_s" => "time to put the fire out (s)",
        "return_s" => "time until the actor is home (s)",
        "burned_cells" => "burned cells",
        "burned_extent_cells" => "burned extent (cells)",
        "success" => "success rate",
        "seed" => "seed",
        "actors.0.planner" => "planner",
        "obstacles.density" => "obstacle density (share of cells)",
        "obstacles.count" => "obstacles (cells)",
        "radio.loss" => "radio loss per copy",
        "fire.fuel_density" => "fuel density (share of cells)",
        "fire.spread_s" => "fire spread time per cell (s)",
        _ => "",
    };
    if !known.is_empty() {
        return known.to_string();
    }
    // A dotted key: its last part, with the unit its suffix names.
    let last = column.rsplit('.').next().unwrap_or(column);
    let units = [
        ("_s_per_cell", "s per cell"),
        ("_mps", "m/s"),
        ("_ms", "ms"),
        ("_s", "s"),
        ("_m", "m"),
        ("_deg", "degrees"),
    ];
    let who = column
        .split('.')
        .nth(1)
        .filter(|p| p.parse::<u32>().is_ok() && column.starts_with("actors."))
        .map_or(String::new(), |a| {
            // Sweeps mostly vary the first (often the only) actor: "actor speed", not
            // "actor 0 speed".
            if a == "0" {
                "actor ".to_string()
            } else {
                format!("actor {a} ")
            }
        });
    for (suffix, unit) in units {
        if let Some(stem) = last.strip_suffix(suffix) {
            return format!("{who}{} ({unit})", stem.replace('_', " "));
        }
    }
    format!("{who}{}", last.replace('_', " "))
}

fn draw_err<E: std::error::Error + Send + Sync>(
    e: plotters::drawing::DrawingAreaErrorKind<E>,
) -> ViewError {
    ViewError::Render(format!("plot: {e}"))
}

/// The plot as an SVG document.
pub fn svg(d: &PlotData, spec: &PlotSpec) -> Result<String, ViewError> {
    font::register_for_plots();
    let (w, h) = spec.size;
    // Every word drawn comes from the user (a title, column names, values): control
    // characters, which XML forbids, are escaped as visible text (plotters escapes the rest).
    let xlabel = oneline(&label(&spec.x));
    let ylabel = oneline(&label(&spec.y));
    let title = oneline(
        &spec
            .title
            .clone()
            .unwrap_or_else(|| format!("{} against {}", capitalise(&ylabel), xlabel)),
    );
    let all: Vec<&(f64, Stat)> = d.series.iter().flat_map(|s| &s.points).collect();
    let (mut x0, mut x1) = all
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
            (a.min(p.0), b.max(p.0))
        });
    let (mut y0, mut y1) = all
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
            let [lo, hi] = interval(&p.1);
            (a.min(lo), b.max(hi))
        });
    if d.categories.is_some() {
        (x0, x1) = (x0 - 0.5, x1 + 0.5);
    } else {
        let pad = if x1 > x0 { (x1 - x0) * 0.05 } else { 0.5 };
        (x0, x1) = (x0 - pad, x1 + pad);
    }
    let pad = if y1 > y0 {
        (y1 - y0) * 0.08
    } else {
        y0.abs().max(1.0) * 0.1
    };
    (y0, y1) = (y0 - pad, y1 + pad);
    // Series side by side at each x, a little apart, so their bars do not hide each other.
    let n = d.series.len();
    let dodge = if n > 1 {
        if d.categories.is_some() {
            0.12
        } else {
            (x1 - x0) * 0.006
        }
    } else {
        0.0
    };
    let per_point: Vec<usize> = all.iter().map(|p| p.1.count).collect();
    let (nmin, nmax) = (
        per_point.iter().copied().min().unwrap_or(0),
        per_point.iter().copied().max().unwrap_or(0),
    );
    let mut out = String::new();
    {
        let root = SVGBackend::with_string(&mut out, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        let (body, foot) = root.split_vertically(h.saturating_sub(28));
        let mut chart = ChartBuilder::on(&body)
            .caption(&title, ("sans-serif", 22))
            .margin(18)
            .x_label_area_size(52)
            .y_label_area_size(74)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(draw_err)?;
        let cats = d.categories.clone();
        let fmt_x = move |v: &f64| match &cats {
            Some(c) => {
                let i = v.round();
                if (v - i).abs() < 1e-6 && i >= 0.0 && (i as usize) < c.len() {
                    oneline(&c[i as usize])
                } else {
                    String::new()
                }
            }
            None => trim_number(*v),
        };
        let mut mesh = chart.configure_mesh();
        mesh.x_desc(xlabel.as_str())
            .y_desc(ylabel.as_str())
            .label_style(("sans-serif", 14))
            .axis_desc_style(("sans-serif", 16))
            .light_line_style(TRANSPARENT)
            .bold_line_style(RGBColor(225, 225, 225))
            .x_label_formatter(&fmt_x)
            .y_label_formatter(&|v| trim_number(*v));
        if let Some(c) = &d.categories {
            mesh.x_labels(c.len() * 2 + 1).disable_x_mesh();
        }
        mesh.draw().map_err(draw_err)?;
        for (k, s) in d.series.iter().enumerate() {
            let colour = PALETTE[k % PALETTE.len()];
            let off = (k as f64 - (n as f64 - 1.0) / 2.0) * dodge;
            let pts: Vec<(f64, &Stat)> = s.points.iter().map(|(x, st)| (x + off, st)).collect();
            let name = s.name.as_deref().map_or_else(
                || ylabel.clone(),
                |v| oneline(&series_name(spec.by.as_deref().unwrap_or_default(), v)),
            );
            if d.categories.is_none() && pts.len() > 1 {
                chart
                    .draw_series(LineSeries::new(
                        pts.iter().map(|(x, st)| (*x, st.mean)),
                        colour.stroke_width(2),
                    ))
                    .map_err(draw_err)?;
            }
            chart
                .draw_series(pts.iter().map(|(x, st)| {
                    let [lo, hi] = interval(st);
                    ErrorBar::new_vertical(*x, lo, st.mean, hi, colour.stroke_width(1), 8)
                }))
                .map_err(draw_err)?;
            chart
                .draw_series(
                    pts.iter()
                        .map(|(x, st)| Circle::new((*x, st.mean), 4, colour.filled())),
                )
                .map_err(draw_err)?
                .label(name)
                .legend(move |(x, y)| {
                    EmptyElement::at((x, y))
                        + PathElement::new(vec![(-8, 0), (8, 0)], colour.stroke_width(2))
                        + Circle::new((0, 0), 4, colour.filled())
                });
        }
        if n > 1 || d.series[0].name.is_some() {
            chart
                .configure_series_labels()
                .position(legend_corner(&all, (x0, x1), (y0, y1)))
                .background_style(WHITE.mix(0.9))
                .border_style(RGBColor(160, 160, 160))
                .label_font(("sans-serif", 14))
                .draw()
                .map_err(draw_err)?;
        }
        let runs = if nmin == nmax {
            format!("{nmin} runs per point")
        } else {
            format!("{nmin} to {nmax} runs per point")
        };
        let mut note = if d.proportion {
            format!("points: rate over {runs}; bars: 95% Wilson score interval of the rate")
        } else {
            format!(
                "points: mean over {runs}; bars: 95% confidence interval of the mean (Student's t)"
            )
        };
        if d.skipped > 0 {
            note.push_str(&format!("; {} runs without a value left out", d.skipped));
        }
        foot.draw_text(
            &note,
            &("sans-serif", 13).into_font().color(&RGBColor(90, 90, 90)),
            (18, 4),
        )
        .map_err(draw_err)?;
        root.present().map_err(draw_err)?;
    }
    Ok(out)
}

/// The plot as a PNG.
pub fn png(svg: &str) -> Result<Vec<u8>, ViewError> {
    let tree = font::parse_svg(svg).map_err(|e| ViewError::Render(format!("plot SVG: {e}")))?;
    let size = tree.size().to_int_size();
    let mut pixmap = resvg::tiny_skia::Pixmap::new(size.width(), size.height())
        .ok_or_else(|| ViewError::Render("cannot allocate the plot".into()))?;
    pixmap.fill(resvg::tiny_skia::Color::WHITE);
    resvg::render(
        &tree,
        resvg::tiny_skia::Transform::identity(),
        &mut pixmap.as_mut(),
    );
    pixmap
        .encode_png()
        .map_err(|e| ViewError::Render(format!("png encoder: {e}")))
}

/// A series' legend entry: `planner = astar`, `actor speed = 2 m/s`.
fn series_name(by: &str, value: &str) -> String {
    let l = label(by);
    let v = match value.parse::<f64>() {
        Ok(x) if x.is_finite() => trim_number(x),
        _ => value.to_string(),
    };
    match l.rsplit_once(" (") {
        Some((name, unit)) if unit.ends_with(')') => {
            format!("{name} = {v} {}", unit.trim_end_matches(')'))
        }
        _ => format!("{l} = {v}"),
    }
}

/// The corner of the plot with the fewest points and bars near it, for the legend.
fn legend_corner(points: &[&(f64, Stat)], x: (f64, f64), y: (f64, f64)) -> SeriesLabelPosition {
    let fx = |v: f64| (v - x.0) / (x.1 - x.0).max(f64::MIN_POSITIVE);
    let fy = |v: f64| (v - y.0) / (y.1 - y.0).max(f64::MIN_POSITIVE);
    let corners = [
        (SeriesLabelPosition::UpperLeft, false, true),
        (SeriesLabelPosition::UpperRight, true, true),
        (SeriesLabelPosition::LowerRight, true, false),
        (SeriesLabelPosition::LowerLeft, false, false),
    ];
    let crowd = |right: bool, upper: bool| {
        points
            .iter()
            .flat_map(|(px, st)| {
                let [lo, hi] = interval(st);
                [(*px, st.mean), (*px, lo), (*px, hi)]
            })
            .filter(|(px, py)| {
                let (a, b) = (fx(*px), fy(*py));
                (if right { a > 0.55 } else { a < 0.45 }) && (if upper { b > 0.6 } else { b < 0.4 })
            })
            .count()
    };
    corners
        .into_iter()
        .min_by_key(|(_, right, upper)| crowd(*right, *upper))
        .map_or(SeriesLabelPosition::UpperLeft, |c| c.0)
}

fn capitalise(s: &str) -> String {
    let mut c = s.chars();
    c.next().map_or_else(String::new, |f| {
        f.to_uppercase().collect::<String>() + c.as_str()
    })
}

/// A tick label: up to four significant decimals, no trailing zeros.
fn trim_number(v: f64) -> String {
    let s = format!("{v:.4}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".into()
    } else {
        s.into()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const CSV: &str = "run,actors.0.planner,obstacles.density,seed,stretch,success,failure\n\
        0,paper,0,1,1,true,\n1,paper,0,2,1.2,true,\n2,paper,0.1,1,,false,livelock\n3,paper,0.1,2,1.5,true,\n\
        4,astar,0,1,1,true,\n5,astar,0,2,1,true,\n6,astar,0.1,1,1.1,true,\n7,astar,0.1,2,1.3,true,\n";

    fn spec(x: &str, y: &str, by: Option<&str>) -> PlotSpec {
        PlotSpec {
            x: x.into(),
            y: y.into(),
            by: by.map(Into::into),
            title: None,
            size: DEFAULT_SIZE,
        }
    }

    #[test]
    fn points_are_means_by_series_and_x() {
        let t = Table::parse("runs.csv", CSV.as_bytes()).expect("parses");
        let d = data(
            &t,
            &spec("obstacles.density", "stretch", Some("actors.0.planner")),
        )
        .expect("data");
        assert_eq!(d.series.len(), 2);
        assert_eq!(d.series[0].name.as_deref(), Some("paper"));
        assert_eq!(d.skipped, 1);
        let p = &d.series[0].points;
        assert_eq!(p.len(), 2);
        assert!((p[0].1.mean - 1.1).abs() < 1e-9 && p[0].1.count == 2);
        assert!((p[1].1.mean - 1.5).abs() < 1e-9 && p[1].1.count == 1);
        let s = data(&t, &spec("actors.0.planner", "success", None)).expect("data");
        assert_eq!(
            s.categories,
            Some(vec!["paper".to_string(), "astar".to_string()])
        );
        assert!((s.series[0].points[0].1.mean - 0.75).abs() < 1e-9);
        // A rate's bars are Wilson's: inside [0, 1], and not empty at 100%.
        assert!(s.proportion);
        for series in &s.series {
            for (_, st) in &series.points {
                let [lo, hi] = interval(st);
                assert!((0.0..=1.0).contains(&lo) && (0.0..=1.0).contains(&hi) && lo < hi);
            }
        }
        assert!(!d.proportion);
    }

    #[test]
    fn bad_tables_and_columns_name_the_place() {
        let e = Table::parse("r.csv", b"run,seed\n1,2\n3\n").expect_err("ragged");
        assert!(e.to_string().contains("r.csv:3"), "{e}");
        assert!(Table::parse("r.csv", b"run,seed\n").is_err());
        let e = Table::parse("s.json", b"{\"points\": []}\n").expect_err("not a table");
        assert!(e.to_string().contains("s.json is not a runs.csv"), "{e}");
        let t = Table::parse("r.csv", CSV.as_bytes()).expect("parses");
        let e = data(&t, &spec("obstacles.density", "strech", None)).expect_err("typo");
        assert!(e.to_string().contains("did you mean 'stretch'"), "{e}");
        let t = Table::parse("r.csv", b"run,seed,x,y\n0,1,1,2\n1,1,2,abc\n").expect("parses");
        let e = data(&t, &spec("x", "y", None)).expect_err("text");
        assert!(
            e.to_string().contains("'abc'") && e.to_string().contains("r.csv:3"),
            "{e}"
        );
    }

    #[test]
    fn legend_entries_put_units_after_values() {
        assert_eq!(
            series_name("fire.spread_s", "30.0"),
            "fire spread time per cell = 30 s"
        );
        assert_eq!(series_name("actors.0.planner", "astar"), "planner = astar");
        assert_eq!(
            series_name("radio.loss", "0.25"),
            "radio loss per copy = 0.25"
        );
    }

    #[test]
    fn labels_carry_units() {
        assert_eq!(label("actors.0.speed_mps"), "actor speed (m/s)");
        assert_eq!(label("actors.2.speed_mps"), "actor 2 speed (m/s)");
        assert_eq!(label("radio.hop_latency_ms"), "hop latency (ms)");
        assert_eq!(label("actors.0.planner"), "planner");
        assert_eq!(label("actors.1.planner"), "actor 1 planner");
        assert_eq!(label("stretch"), "path stretch (length / optimal)");
    }
}
