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
        sensors: None,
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

/// One sensor at each cell centre of an `n x n` grid of 10 m cells, sensing `r` metres.
fn grid_centre(n: u32, r: f64) -> Arc<Sensing> {
    let positions = (0..n)
        .flat_map(|row| {
            (0..n).map(move |c| ((f64::from(c) + 0.5) * 10.0, (f64::from(row) + 0.5) * 10.0))
        })
        .collect();
    Arc::new(Sensing {
        positions,
        range_m: r,
        cell_m: 10.0,
    })
}

/// The fraction of the grid's pixels the coverage layer shades, on a white ground.
fn shaded_fraction(snap: &Snapshot, geo: &Geometry) -> f64 {
    let mut p = tiny_skia::Pixmap::new(geo.width, geo.height).expect("pixmap");
    p.fill(tiny_skia::Color::WHITE);
    coverage::paint(&mut p, snap, geo, geo.sensing.as_ref().expect("sensing"));
    let (mut inside, mut shaded) = (0u64, 0u64);
    let (x1, y1) = (
        geo.gx + geo.cell * f64::from(geo.cols),
        geo.gy + geo.cell * f64::from(geo.rows),
    );
    for y in 0..geo.height {
        for x in 0..geo.width {
            let (cx, cy) = (f64::from(x) + 0.5, f64::from(y) + 0.5);
            if cx > geo.gx && cx < x1 && cy > geo.gy && cy < y1 {
                inside += 1;
                let c = p.pixel(x, y).expect("inside");
                shaded += u64::from(c.red() != 255);
            }
        }
    }
    shaded as f64 / inside as f64
}

#[test]
fn the_coverage_layer_shades_the_ground_no_live_disc_holds() {
    // The paper's grid, r = L/2: each cell leaves its four corners, 1 - pi/4 of it, unsensed.
    let n = 4;
    let mut snap = one_fire(n, Cell::new(1, 1));
    let geo = Geometry::for_layer(n, n, 800, 0, Layer::Coverage, false)
        .with_sensing(Some(grid_centre(n, 5.0)));
    let lost = 1.0 - std::f64::consts::PI / 4.0;
    let f = shaded_fraction(&snap, &geo);
    assert!((f - lost).abs() < 0.005, "{f} against {lost}");
    // A dead sensor's cell is sensed by nobody (its neighbours' discs stay in their cells).
    snap.view
        .apply(&wsan_trace::topics::Msg::SensorDied(
            wsan_trace::topics::SensorDied {
                cell: Cell::new(2, 3),
                sensor: None,
                cause: "fire".into(),
            },
        ))
        .expect("a death");
    let f = shaded_fraction(&snap, &geo);
    let want = (15.0 * lost + 1.0) / 16.0;
    assert!((f - want).abs() < 0.005, "{f} against {want}");
    // Discs that reach the cells' corners leave nothing unsensed but the dead sensor's
    // cell's middle, and nothing at all with every sensor alive.
    let wide = geo
        .clone()
        .with_sensing(Some(grid_centre(n, 10.0 / 2f64.sqrt() * 1.001)));
    assert!(shaded_fraction(&snap, &wide) > 0.0);
    let fresh = one_fire(n, Cell::new(1, 1));
    assert_eq!(shaded_fraction(&fresh, &wide), 0.0);
    // No other layer shades anything.
    let fire = Geometry::for_layer(n, n, 800, 0, Layer::Fire, false)
        .with_sensing(Some(grid_centre(n, 5.0)));
    let plain = raster(&fresh, &fire, "t").expect("raster");
    let drawn = raster(&fresh, &geo, "t").expect("raster");
    let (cx, cy) = geo.centre(Cell::new(3, 3));
    let corner = ((cx + 0.45 * geo.cell) as u32, (cy + 0.45 * geo.cell) as u32);
    let bare = plain.pixel(corner.0, corner.1).expect("inside");
    let shade = coverage::shade([bare.red(), bare.green(), bare.blue(), 255]);
    let got = drawn.pixel(corner.0, corner.1).expect("inside");
    assert_eq!(
        (got.red(), got.green(), got.blue()),
        (shade[0], shade[1], shade[2])
    );
}

#[test]
fn the_coverage_layer_as_svg_shades_what_the_raster_shades() {
    let n = 5;
    let mut snap = one_fire(n, Cell::new(1, 1));
    snap.view
        .apply(&wsan_trace::topics::Msg::SensorDied(
            wsan_trace::topics::SensorDied {
                cell: Cell::new(3, 3),
                sensor: None,
                cause: "battery".into(),
            },
        ))
        .expect("a death");
    let geo = Geometry::for_layer(n, n, 600, 0, Layer::Coverage, false)
        .with_sensing(Some(grid_centre(n, 5.0)));
    let from_svg = {
        let tree = font::parse_svg(&svg(&snap, &geo, "t")).expect("the svg parses");
        let mut p = tiny_skia::Pixmap::new(geo.width, geo.height).expect("pixmap");
        resvg::render(&tree, tiny_skia::Transform::identity(), &mut p.as_mut());
        p
    };
    let from_raster = raster(&snap, &geo, "t").expect("raster");
    // Points well inside or well outside every disc, clear of the marks: the corners of a
    // live cell, the dead cell's ring, and a live disc's inside.
    let (cx, cy) = geo.centre(Cell::new(2, 2));
    let (dx, dy) = geo.centre(Cell::new(3, 3));
    let c = geo.cell;
    for (x, y, shaded) in [
        (cx + 0.45 * c, cy - 0.45 * c, true),
        (dx + 0.3 * c, dy, true),
        (cx + 0.3 * c, cy, false),
    ] {
        let (a, b) = (
            from_svg.pixel(x as u32, y as u32).expect("inside"),
            from_raster.pixel(x as u32, y as u32).expect("inside"),
        );
        for (p, q) in [
            (a.red(), b.red()),
            (a.green(), b.green()),
            (a.blue(), b.blue()),
        ] {
            assert!(p.abs_diff(q) <= 3, "({x}, {y}): svg {a:?}, raster {b:?}");
        }
        let white_ground = one_fire(n, Cell::new(1, 1));
        let plain = raster(
            &white_ground,
            &Geometry::for_layer(n, n, 600, 0, Layer::Fire, false),
            "t",
        )
        .expect("raster");
        let base = plain.pixel(x as u32, y as u32).expect("inside");
        assert_eq!(
            (b.red(), b.green(), b.blue()) != (base.red(), base.green(), base.blue()),
            shaded,
            "({x}, {y})"
        );
    }
}
