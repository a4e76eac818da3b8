//! ESRI ASCII grids (`.asc`), the raster format FlamMap, FARSITE and Cell2Fire read: a
//! header of `ncols`, `nrows`, `xllcorner` (or `xllcenter`), `yllcorner` (or `yllcenter`),
//! `cellsize` and an optional `NODATA_value` (ESRI's default -9999), then `nrows × ncols`
//! numbers, the northernmost row first. The file's first row is wsan's row 1 (up), its first
//! column wsan's column 1.

use crate::cell::MAX_CELLS;
use crate::movingai::MapError;
use crate::text::excerpt;

/// A parsed ESRI ASCII grid.
#[derive(Clone, Debug, PartialEq)]
pub struct Raster {
    /// Columns.
    pub ncols: u32,
    /// Rows.
    pub nrows: u32,
    /// The side of a cell, in the raster's units (metres for wsan).
    pub cellsize: f64,
    /// The value that marks a cell without data.
    pub nodata: f64,
    /// Every cell's value, row-major from the north-west corner.
    pub values: Vec<f64>,
}

impl Raster {
    /// Cell `i`'s value (row-major), `None` where it is NODATA.
    #[inline]
    pub fn get(&self, i: usize) -> Option<f64> {
        let v = self.values[i];
        (v != self.nodata).then_some(v)
    }
}

fn err(line: usize, message: impl Into<String>) -> MapError {
    MapError {
        line,
        col: None,
        message: message.into(),
    }
}

/// Parses an ESRI ASCII grid.
pub fn parse_asc(text: &str) -> Result<Raster, MapError> {
    let mut words = text
        .lines()
        .enumerate()
        .flat_map(|(n, l)| l.split_whitespace().map(move |w| (n + 1, w)));
    let mut last = 1;
    let (mut ncols, mut nrows, mut cellsize) = (None, None, None);
    let (mut x, mut y, mut nodata) = (None, None, None);
    let mut first_value = None;
    // The header: a key and a number to a line, in any order, until the first number.
    while let Some((n, w)) = words.next() {
        last = n;
        if w.parse::<f64>().is_ok() {
            first_value = Some((n, w));
            break;
        }
        let key = w.to_ascii_lowercase();
        let Some((m, v)) = words.next() else {
            return Err(err(
                n,
                format!("bad header: '{}' has no value", excerpt(w, 20)),
            ));
        };
        last = m;
        let num = v
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| {
                err(
                    m,
                    format!(
                        "bad header: '{}' must be a number, found '{}'",
                        excerpt(w, 20),
                        excerpt(v, 12)
                    ),
                )
            })?;
        let slot = match key.as_str() {
            "ncols" => &mut ncols,
            "nrows" => &mut nrows,
            "cellsize" => &mut cellsize,
            "xllcorner" | "xllcenter" => &mut x,
            "yllcorner" | "yllcenter" => &mut y,
            "nodata_value" => &mut nodata,
            _ => {
                return Err(err(
                    n,
                    format!(
                        "bad header: unknown key '{}' (expected ncols, nrows, xllcorner, \
                         yllcorner, cellsize, NODATA_value)",
                        excerpt(w, 20)
                    ),
                ))
            }
        };
        if slot.replace(num).is_some() {
            return Err(err(
                n,
                format!("bad header: '{}' given twice", excerpt(w, 20)),
            ));
        }
    }
    let need = |v: Option<f64>, what: &str| {
        v.ok_or_else(|| err(last, format!("bad header: no '{what}' line")))
    };
    let dim = |v: f64, what: &str| -> Result<u32, MapError> {
        if v >= 1.0 && v.fract() == 0.0 && v <= f64::from(u32::MAX) {
            Ok(v as u32)
        } else {
            Err(err(
                1,
                format!("bad header: {what} must be a whole number of at least 1, found {v}"),
            ))
        }
    };
    let ncols = dim(need(ncols, "ncols")?, "ncols")?;
    let nrows = dim(need(nrows, "nrows")?, "nrows")?;
    need(x, "xllcorner")?;
    need(y, "yllcorner")?;
    let cellsize = need(cellsize, "cellsize")?;
    if cellsize <= 0.0 {
        return Err(err(
            1,
            format!("bad header: cellsize must be above 0, found {cellsize}"),
        ));
    }
    let cells = u64::from(ncols) * u64::from(nrows);
    if cells > MAX_CELLS {
        return Err(err(
            last,
            format!("raster of {nrows} x {ncols} cells is too large (at most {MAX_CELLS} cells)"),
        ));
    }
    let mut values = Vec::with_capacity(cells as usize);
    for (n, w) in first_value.into_iter().chain(words) {
        last = n;
        if values.len() as u64 == cells {
            return Err(err(
                n,
                format!("more than the {cells} values of {nrows} rows x {ncols} columns"),
            ));
        }
        let v = w
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| err(n, format!("expected a number, found '{}'", excerpt(w, 12))))?;
        values.push(v);
    }
    if (values.len() as u64) < cells {
        return Err(err(
            last,
            format!(
                "{} values, fewer than the {cells} of {nrows} rows x {ncols} columns",
                values.len()
            ),
        ));
    }
    Ok(Raster {
        ncols,
        nrows,
        cellsize,
        nodata: nodata.unwrap_or(-9999.0),
        values,
    })
}

/// The slope (degrees) and the direction up it (degrees clockwise from up) at every cell of
/// an elevation raster, by Horn's (1981) third-order finite difference, as GIS tools and
/// FlamMap derive them: where a neighbour is outside the raster or NODATA, the cell's own
/// elevation stands in. A flat cell's upslope direction is 0.
pub fn slope_aspect(r: &Raster) -> Vec<(f64, f64)> {
    let (rows, cols) = (r.nrows as i64, r.ncols as i64);
    let mut out = Vec::with_capacity(r.values.len());
    for row in 0..rows {
        for col in 0..cols {
            let i = (row * cols + col) as usize;
            let Some(e) = r.get(i) else {
                out.push((0.0, 0.0));
                continue;
            };
            let z = |dr: i64, dc: i64| -> f64 {
                let (rr, cc) = (row + dr, col + dc);
                if rr < 0 || cc < 0 || rr >= rows || cc >= cols {
                    return e;
                }
                r.get((rr * cols + cc) as usize).unwrap_or(e)
            };
            // East and south rates of rise.
            let east = ((z(-1, 1) + 2.0 * z(0, 1) + z(1, 1))
                - (z(-1, -1) + 2.0 * z(0, -1) + z(1, -1)))
                / (8.0 * r.cellsize);
            let south = ((z(1, -1) + 2.0 * z(1, 0) + z(1, 1))
                - (z(-1, -1) + 2.0 * z(-1, 0) + z(-1, 1)))
                / (8.0 * r.cellsize);
            let rise = east.hypot(south);
            let slope = rise.atan().to_degrees();
            let up = if rise > 0.0 {
                east.atan2(-south).to_degrees().rem_euclid(360.0)
            } else {
                0.0
            };
            out.push((slope, up));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    const HEADER: &str = "ncols 3\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 10\n";

    #[test]
    fn reads_the_values_north_row_first() {
        let r = parse_asc(&format!("{HEADER}NODATA_value -1\n1 2 3\n4 -1 6\n")).expect("valid");
        assert_eq!((r.ncols, r.nrows, r.cellsize), (3, 2, 10.0));
        assert_eq!(r.get(0), Some(1.0));
        assert_eq!(r.get(4), None);
        assert_eq!(r.get(5), Some(6.0));
        // Without NODATA_value, ESRI's -9999 is the default; rows may wrap anyhow.
        let r = parse_asc(&format!("{HEADER}1 2\n3 4 -9999 6\n")).expect("valid");
        assert_eq!(r.get(4), None);
        let r = parse_asc("NCOLS 1\nNROWS 1\nXLLCENTER 5\nYLLCENTER 5\nCELLSIZE 1\n7\n")
            .expect("any case, centre keys");
        assert_eq!(r.get(0), Some(7.0));
    }

    #[test]
    fn says_what_is_wrong_and_where() {
        let e = parse_asc(&format!("{HEADER}1 2 3\n4 5\n")).expect_err("short");
        assert_eq!(e.line, 7);
        assert!(e.message.contains("5 values, fewer than the 6"), "{e}");
        let e = parse_asc(&format!("{HEADER}1 2 3\n4 5 6 7\n")).expect_err("long");
        assert!(e.message.contains("more than the 6 values"), "{e}");
        let e = parse_asc(&format!("{HEADER}1 2 x\n")).expect_err("word");
        assert_eq!(
            (e.line, e.message.as_str()),
            (6, "expected a number, found 'x'")
        );
        let e = parse_asc("ncols 3\nnrows 2\nxllcorner 0\nyllcorner 0\n1 2 3 4 5 6\n")
            .expect_err("no cellsize");
        assert!(e.message.contains("no 'cellsize'"), "{e}");
        let e = parse_asc("ncols 2.5\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 1\n1\n")
            .expect_err("fraction");
        assert!(e.message.contains("ncols must be a whole number"), "{e}");
        let e = parse_asc("colour 2\n").expect_err("key");
        assert!(e.message.contains("unknown key 'colour'"), "{e}");
        let e = parse_asc("ncols 100000\nnrows 100000\nxllcorner 0\nyllcorner 0\ncellsize 1\n")
            .expect_err("huge");
        assert!(e.message.contains("too large"), "{e}");
    }

    #[test]
    fn horn_slope_of_a_plane() {
        // Rising 1 m per 10 m toward the east (the last column): 5.71°, upslope at 90°.
        let mut text = "ncols 4\nnrows 3\nxllcorner 0\nyllcorner 0\ncellsize 10\n".to_string();
        for _ in 0..3 {
            text.push_str("0 1 2 3\n");
        }
        let sa = slope_aspect(&parse_asc(&text).expect("valid"));
        let (s, up) = sa[5];
        assert!((s - 0.1f64.atan().to_degrees()).abs() < 1e-9, "{s}");
        assert!((up - 90.0).abs() < 1e-9, "{up}");
        // Rising toward the north (row 1): upslope at 0°.
        let text = "ncols 3\nnrows 3\nxllcorner 0\nyllcorner 0\ncellsize 10\n2 2 2\n1 1 1\n0 0 0\n";
        let (s, up) = slope_aspect(&parse_asc(text).expect("valid"))[4];
        assert!((s - 0.1f64.atan().to_degrees()).abs() < 1e-9, "{s}");
        assert!(up.abs() < 1e-9, "{up}");
    }
}
