//! The picture's geometry, colours, paths and small fires, without the command line.

use super::*;

#[test]
fn geometry_fits_the_grid_in_the_width_and_grows_the_legend_downward() {
    for (rows, cols) in [(20, 20), (1, 100), (100, 1), (1000, 1000), (3, 7)] {
        for width in [MIN_SIZE, 480, DEFAULT_SIZE, 2000] {
            let g = Geometry::new(rows, cols, width);
            assert_eq!(g.width, width);
            assert!(g.gx >= 0.0 && g.gx + g.cell * f64::from(cols) <= f64::from(width) + 1e-9);
            assert!(g.gy + g.cell * f64::from(rows) < g.legend_y);
            let last = g.legend.last().expect("entries");
            assert!(last.3 < f64::from(g.height));
            assert!(g
                .legend
                .iter()
                .all(|e| e.2 + 1.4 * g.font <= f64::from(width)));
        }
    }
}

#[test]
fn a_path_of_millions_of_cells_is_drawn_with_a_bounded_number_of_points() {
    // A serpentine over every cell of 1000 x 1000 at 480 px: two million points as is.
    let n = 1000u32;
    let snap = one_fire(n, Cell::new(n, n));
    let geo = Geometry::new(n, n, 480);
    let path: Vec<Cell> = (1..=n)
        .flat_map(|r| {
            let cols: Vec<u32> = if r % 2 == 1 {
                (1..=n).collect()
            } else {
                (1..=n).rev().collect()
            };
            cols.into_iter().map(move |c| Cell::new(r, c))
        })
        .collect();
    let line = polyline(&snap, &geo, &path);
    let points = line.d.matches(['M', 'L']).count();
    assert!(points <= MAX_PATH_POINTS + 2, "{points} points");
    // The line still runs from the first cell's centre to the last one's edge.
    let (x0, y0) = geo.centre(path[0]);
    assert!(
        line.d.starts_with(&format!("M{} {}", num(x0), num(y0))),
        "{}",
        &line.d[..40]
    );
    // Dashes of a long line lengthen, so there are at most MAX_DASHES of them.
    let mut svg = String::new();
    path_line(&mut svg, &line, 1.0, true, colour::PATH);
    let dash: f64 = svg
        .split("stroke-dasharray=\"")
        .nth(1)
        .and_then(|t| t.split(' ').next())
        .and_then(|x| x.parse().ok())
        .expect("a dash pattern");
    assert!(line.length / (dash / 3.0 * 5.0) <= MAX_DASHES + 1.0);
    // Cells of the paper's size keep every point.
    let small = one_fire(20, Cell::new(20, 20));
    let geo = Geometry::new(20, 20, 800);
    let steps: Vec<Cell> = (1..=10).map(|c| Cell::new(1, c)).collect();
    assert_eq!(polyline(&small, &geo, &steps).d.matches('L').count(), 9);
}

/// A snapshot of an empty `n x n` forest (no fuel but in one cell, no actors) with that
/// cell burning.
fn one_fire(n: u32, fire: Cell) -> Snapshot {
    let bytes = (n as usize * n as usize).div_ceil(8);
    let mut fuel = "AAAA".repeat(bytes / 3);
    match bytes % 3 {
        1 => fuel.push_str("AA=="),
        2 => fuel.push_str("AAA="),
        _ => {}
    }
    let start = wsan_trace::topics::RunStart {
        rows: n,
        cols: n,
        cell_size_m: 10.0,
        obstacles: Vec::new(),
        fuel,
        actors: Vec::new(),
        detail: "full".into(),
        frame_interval_ns: 1,
    };
    let mut view = wsan_trace::view::ViewState::from_start(&start).expect("layout");
    let i = ((fire.row - 1) * n + fire.col - 1) as usize;
    view.cells[i] = wsan_trace::view::CellFire::new(true, false);
    assert!(view.cells[i].ignite());
    Snapshot {
        time_ns: 0,
        view,
        trails: Vec::new(),
        progress: Vec::new(),
        arrival_ns: vec![u64::MAX; (n * n) as usize],
    }
}

#[test]
fn a_fire_in_a_cell_under_a_pixel_stays_visible() {
    let fire = Cell::new(357, 642);
    let snap = one_fire(1000, fire);
    let geo = Geometry::new(1000, 1000, 400);
    assert!(geo.cell < 0.5);
    let p = raster(&snap, &geo, "t").expect("raster");
    let (x, y) = geo.centre(fire);
    let red = (-1..=1)
        .flat_map(|dx| (-1..=1).map(move |dy| (dx, dy)))
        .any(|(dx, dy)| {
            let c = p
                .pixel(
                    (x.floor() as i64 + dx) as u32,
                    (y.floor() as i64 + dy) as u32,
                )
                .expect("inside");
            (c.red(), c.green(), c.blue())
                == (colour::BURNING[0], colour::BURNING[1], colour::BURNING[2])
        });
    assert!(red, "the burning cell shows");
}

#[test]
fn a_long_caption_shrinks_then_is_cut_to_fit() {
    let snap = one_fire(4, Cell::new(1, 1));
    let long = "a-scenario-with-a-rather-long-name.toml, seed 12345678, 4 × 4 cells";
    let wide = svg(&snap, &Geometry::new(4, 4, 2000), long);
    assert!(wide.contains(long), "room enough at 2000 px");
    let narrow = svg(&snap, &Geometry::new(4, 4, MIN_SIZE), long);
    assert!(
        !narrow.contains(long) && narrow.contains("· a-scen") && narrow.contains("…<"),
        "cut at 120 px"
    );
}

#[test]
fn numbers_are_short_and_stable() {
    assert_eq!(num(1.0), "1");
    assert_eq!(num(2.5), "2.5");
    assert_eq!(num(-0.001), "0");
    assert_eq!(num(12.346), "12.35");
    assert_eq!(escape("a<b&\"c\""), "a&lt;b&amp;&quot;c&quot;");
    assert_eq!(
        escape("x\u{1b}[2J\ny"),
        "x\\e[2J\\ny",
        "no control character reaches XML"
    );
}
