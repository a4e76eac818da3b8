//! The Moving AI grid benchmark formats: `.map` grids and `.map.scen` scenario lists.
//!
//! A `.map` file is a header (`type octile`, `height H`, `width W`, `map`) followed by `H`
//! rows of `W` characters. `.` `G` `S` are passable; `@` `O` `T` `W` are blocked. Columns
//! are x and rows are y, both 0-based in the file; wsan's cell is `[y + 1, x + 1]`.

use std::fmt;

use crate::cell::{Cell, Grid, MAX_CELLS};
use crate::text::excerpt;

/// A `.map` or `.scen` text that could not be read, with the 1-based line (and column) at fault.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub struct MapError {
    /// 1-based line of the fault.
    pub line: usize,
    /// 1-based column of the fault, where one applies.
    pub col: Option<usize>,
    /// What was wrong, and what was expected.
    pub message: String,
}

impl fmt::Display for MapError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

fn err(line: usize, col: Option<usize>, message: impl Into<String>) -> MapError {
    MapError {
        line,
        col,
        message: message.into(),
    }
}

/// Whether a map character is passable terrain.
pub fn passable(ch: u8) -> Option<bool> {
    match ch {
        b'.' | b'G' | b'S' => Some(true),
        b'@' | b'O' | b'T' | b'W' => Some(false),
        _ => None,
    }
}

/// A parsed `.map`: the grid and the raw terrain characters, row-major.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct MovingAiMap {
    /// The grid, with blocked terrain as obstacles.
    pub grid: Grid,
    /// The terrain character of every cell, row-major.
    pub terrain: Vec<u8>,
}

/// Parses a Moving AI `.map` text.
pub fn parse_map(text: &str) -> Result<MovingAiMap, MapError> {
    let mut lines = text
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.trim_end_matches('\r')));
    let mut header = |want: &str| -> Result<(usize, String), MapError> {
        let (n, line) = lines.next().ok_or_else(|| {
            err(
                1,
                None,
                format!("bad header: file ends before the '{want}' line"),
            )
        })?;
        let mut words = line.split_whitespace();
        match words.next() {
            Some(w) if w == want => Ok((n, words.collect::<Vec<_>>().join(" "))),
            _ => Err(err(
                n,
                Some(1),
                // The line itself is not quoted: a file named by mistake may hold anything.
                format!(
                    "bad header: expected a line '{want} …', found {} characters of something else",
                    line.chars().count()
                ),
            )),
        }
    };
    let (n, kind) = header("type")?;
    if kind != "octile" {
        return Err(err(
            n,
            Some(6),
            format!(
                "bad header: expected 'type octile', found 'type {}'",
                excerpt(&kind, 12)
            ),
        ));
    }
    let dim = |(n, v): (usize, String), what: &str| -> Result<u32, MapError> {
        v.parse::<u32>().ok().filter(|x| *x >= 1).ok_or_else(|| {
            err(
                n,
                None,
                format!(
                    "bad header: {what} must be a whole number of at least 1, found '{}'",
                    excerpt(&v, 12)
                ),
            )
        })
    };
    let height = dim(header("height")?, "height")?;
    let width = dim(header("width")?, "width")?;
    let (n, rest) = header("map")?;
    if !rest.is_empty() {
        return Err(err(n, Some(5), "bad header: expected the line 'map' alone"));
    }
    if u64::from(height) * u64::from(width) > MAX_CELLS {
        return Err(err(
            n,
            None,
            format!("map of {height} x {width} cells is too large (at most {MAX_CELLS} cells)"),
        ));
    }
    let mut grid = Grid::new(height, width);
    let mut terrain = Vec::with_capacity(grid.len());
    let mut last_line = n;
    for y in 0..height {
        let Some((n, line)) = lines.next() else {
            return Err(err(
                last_line + 1,
                None,
                format!("map has {y} rows, fewer than its height {height}"),
            ));
        };
        last_line = n;
        let bytes = line.as_bytes();
        if bytes.len() < width as usize {
            return Err(err(
                n,
                Some(bytes.len() + 1),
                format!(
                    "short row: {} characters, expected width {width}",
                    bytes.len()
                ),
            ));
        }
        if bytes.len() > width as usize {
            return Err(err(
                n,
                Some(width as usize + 1),
                format!(
                    "long row: {} characters, expected width {width}",
                    bytes.len()
                ),
            ));
        }
        for (x, &ch) in bytes.iter().enumerate() {
            let free = passable(ch).ok_or_else(|| {
                err(
                    n,
                    Some(x + 1),
                    format!(
                        "unknown terrain '{}' (expected one of . G S @ O T W)",
                        excerpt(&char::from(ch).to_string(), 4)
                    ),
                )
            })?;
            if !free {
                grid.set_blocked(Cell::new(y + 1, x as u32 + 1), true);
            }
            terrain.push(ch);
        }
    }
    if let Some((n, _)) = lines.find(|(_, l)| !l.trim().is_empty()) {
        return Err(err(
            n,
            Some(1),
            format!("map has more rows than its height {height}"),
        ));
    }
    Ok(MovingAiMap { grid, terrain })
}

/// One problem of a `.map.scen` file.
#[derive(Clone, Debug, PartialEq)]
pub struct ScenEntry {
    /// Bucket number.
    pub bucket: u32,
    /// Map file named by the entry.
    pub map: String,
    /// Map width and height as the entry states them.
    pub size: (u32, u32),
    /// Start cell (1-based).
    pub start: Cell,
    /// Goal cell (1-based).
    pub goal: Cell,
    /// Optimal length as printed (6 significant digits).
    pub optimal: f64,
}

/// Parses a `.map.scen` text (`version 1` header, then one tab-separated problem per line).
pub fn parse_scen(text: &str) -> Result<Vec<ScenEntry>, MapError> {
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let n = i + 1;
        let line = line.trim_end_matches('\r');
        if line.trim().is_empty() || (n == 1 && line.starts_with("version")) {
            continue;
        }
        let f: Vec<&str> = line.split_whitespace().collect();
        if f.len() != 9 {
            return Err(err(
                n,
                None,
                format!("expected 9 fields, found {}", f.len()),
            ));
        }
        let num = |k: usize| -> Result<u32, MapError> {
            f[k].parse().map_err(|_| {
                err(
                    n,
                    None,
                    format!(
                        "field {} is not a whole number: '{}'",
                        k + 1,
                        excerpt(f[k], 24)
                    ),
                )
            })
        };
        let optimal: f64 = f[8].parse().map_err(|_| {
            err(
                n,
                None,
                format!("field 9 is not a number: '{}'", excerpt(f[8], 24)),
            )
        })?;
        out.push(ScenEntry {
            bucket: num(0)?,
            map: f[1].to_string(),
            size: (num(2)?, num(3)?),
            start: Cell::new(num(5)? + 1, num(4)? + 1),
            goal: Cell::new(num(7)? + 1, num(6)? + 1),
            optimal,
        });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    const SMALL: &str = "type octile\nheight 3\nwidth 4\nmap\n....\n.@T.\nGSWO\n";

    #[test]
    fn parses_terrain_with_x_as_column() {
        let m = parse_map(SMALL).expect("valid map");
        assert_eq!((m.grid.rows(), m.grid.cols()), (3, 4));
        assert!(m.grid.is_blocked(Cell::new(2, 2)));
        assert!(m.grid.is_blocked(Cell::new(2, 3)));
        assert!(m.grid.is_free(Cell::new(3, 1)));
        assert!(m.grid.is_free(Cell::new(3, 2)));
        assert!(m.grid.is_blocked(Cell::new(3, 3)));
        assert!(m.grid.is_blocked(Cell::new(3, 4)));
        assert_eq!(m.grid.obstacle_count(), 4);
    }

    #[test]
    fn reports_each_malformation_with_its_line() {
        let cases: &[(&str, usize, &str)] = &[
            ("", 1, "bad header"),
            ("type grid\nheight 1\nwidth 1\nmap\n.\n", 1, "type octile"),
            (
                "type octile\nheight x\nwidth 1\nmap\n.\n",
                2,
                "height must be",
            ),
            (
                "type octile\nheight 1\nwidth 0\nmap\n.\n",
                3,
                "width must be",
            ),
            (
                "type octile\nheight 1\nwidth 1\nmop\n.\n",
                4,
                "expected a line 'map",
            ),
            (
                "type octile\nheight 3\nwidth 2\nmap\n..\n..\n",
                7,
                "fewer than its height",
            ),
            (
                "type octile\nheight 2\nwidth 3\nmap\n...\n..\n",
                6,
                "short row",
            ),
            (
                "type octile\nheight 1\nwidth 2\nmap\n.x\n",
                5,
                "unknown terrain",
            ),
            (
                "type octile\nheight 1\nwidth 1\nmap\n.\n.\n",
                6,
                "more rows",
            ),
        ];
        for (text, line, msg) in cases {
            let e = parse_map(text).expect_err(text);
            assert_eq!(e.line, *line, "{text:?}: {e}");
            assert!(e.message.contains(msg), "{text:?}: {e}");
        }
    }

    #[test]
    fn scen_converts_to_one_based_row_col() {
        let s = "version 1\n0\tarena.map\t49\t49\t1\t11\t1\t12\t1\n";
        let e = parse_scen(s).expect("valid scen");
        assert_eq!(e[0].start, Cell::new(12, 2));
        assert_eq!(e[0].goal, Cell::new(13, 2));
        assert_eq!(e[0].optimal, 1.0);
    }
}
