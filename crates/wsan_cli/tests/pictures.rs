//! `wsan render` and `wsan plot` end to end: sizes, the colours where the trace puts
//! obstacles, fire and actor, the path through its planned cells, GIF frame counts, and
//! exit 2 with one line for a corrupt trace or table.

mod common;

use std::path::Path;

use common::{files, root, stderr, traced_paper, wsan};
use resvg::tiny_skia::Pixmap;
use wsan_model::Cell;
use wsan_trace::topics::{Move, PlanMsg};
use wsan_trace::view::colour;
use wsan_trace::Topic;
use wsan_view::picture::Geometry;

fn ok(args: &[&str]) {
    let o = wsan(args);
    assert_eq!(o.status.code(), Some(0), "{args:?}: {}", stderr(&o));
    assert!(stderr(&o).is_empty(), "quiet by default: {}", stderr(&o));
}

fn s(p: &Path) -> &str {
    p.to_str().expect("utf-8 path")
}

fn png(path: &Path) -> Pixmap {
    Pixmap::decode_png(&std::fs::read(path).expect("picture")).expect("a PNG")
}

/// The pixel at a point (the picture is opaque, so premultiplied is plain RGB).
fn px(p: &Pixmap, (x, y): (f64, f64)) -> [u8; 3] {
    let c = p.pixel(x.floor() as u32, y.floor() as u32).expect("inside");
    [c.red(), c.green(), c.blue()]
}

fn rgb(c: [u8; 4]) -> [u8; 3] {
    [c[0], c[1], c[2]]
}

fn trace(path: &Path) -> wsan_trace::Trace {
    wsan_trace::read(&std::fs::read(path).expect("trace")).expect("valid")
}

/// Where actor 0 stands at `t_ns`, from the trace's moves.
fn actor_at(t: &wsan_trace::Trace, t_ns: u64) -> Cell {
    let mut at = Cell::new(10, 10);
    for m in t
        .messages
        .iter()
        .filter(|m| m.topic == Topic::Move && m.time_ns <= t_ns)
    {
        at = serde_json::from_slice::<Move>(&m.data).expect("move").to;
    }
    at
}

#[test]
fn picture_width_follows_size_and_the_legend_sits_below_the_grid() {
    let dir = tempfile::tempdir().expect("tmp");
    let t = traced_paper(dir.path(), "paper.mcap");
    for size in [200u32, 800, 1500] {
        let out = dir.path().join(format!("p{size}.png"));
        ok(&[
            "render",
            s(&t),
            "--out",
            s(&out),
            "--size",
            &size.to_string(),
        ]);
        let p = png(&out);
        let geo = Geometry::new(20, 20, size);
        assert_eq!((p.width(), p.height()), (size, geo.height));
        assert!(p.height() > p.width(), "the legend goes under the grid");
    }
    let out = dir.path().join("default.png");
    ok(&["render", s(&t), "--out", s(&out)]);
    assert_eq!(png(&out).width(), 800);
    let svg = dir.path().join("p.svg");
    ok(&["render", s(&t), "--out", s(&svg), "--size", "640"]);
    let text = std::fs::read_to_string(&svg).expect("svg");
    let geo = Geometry::new(20, 20, 640);
    assert!(
        text.starts_with(&format!(
            "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"640\" height=\"{}\"",
            geo.height
        )),
        "{}",
        &text[..200]
    );
    assert!(text.contains("t = 239.736 s"), "the legend shows the time");
}

#[test]
fn obstacle_fire_and_actor_cells_have_the_papers_colours() {
    let dir = tempfile::tempdir().expect("tmp");
    let t = traced_paper(dir.path(), "paper.mcap");
    let tr = trace(&t);
    let out = dir.path().join("at60.png");
    ok(&["render", s(&t), "--out", s(&out), "--at", "60"]);
    let p = png(&out);
    let geo = Geometry::new(20, 20, 800);
    let at = |r, c| px(&p, geo.centre(Cell::new(r, c)));
    // On the way: the actor stands neither at home nor at the fire.
    let actor = actor_at(&tr, 60_000_000_000);
    assert!(
        actor != Cell::new(10, 10) && actor != Cell::new(3, 17),
        "{actor}"
    );
    assert_eq!(at(7, 13), rgb(colour::OBSTACLE), "obstacle [7, 13]");
    assert_eq!(at(3, 17), rgb(colour::BURNING), "fire [3, 17]");
    assert_eq!(
        at(actor.row, actor.col),
        rgb(colour::ACTOR),
        "actor {actor}"
    );
    assert_eq!(at(18, 2), rgb(colour::FUEL), "an untouched cell");
    assert_eq!(at(10, 10), rgb(colour::PATH), "the path so far leaves home");
    // At the end the fire is out and the actor is back home.
    let end = dir.path().join("end.png");
    ok(&["render", s(&t), "--out", s(&end)]);
    let p = png(&end);
    assert_eq!(px(&p, geo.centre(Cell::new(10, 10))), rgb(colour::ACTOR));
    assert_eq!(px(&p, geo.centre(Cell::new(7, 13))), rgb(colour::OBSTACLE));
    // The SVG names the same colours.
    let svg = dir.path().join("at60.svg");
    ok(&["render", s(&t), "--out", s(&svg), "--at", "60"]);
    let text = std::fs::read_to_string(&svg).expect("svg");
    for c in [
        colour::OBSTACLE,
        colour::BURNING,
        colour::ACTOR,
        colour::PATH,
    ] {
        let hex = format!("#{:02x}{:02x}{:02x}", c[0], c[1], c[2]);
        assert!(text.contains(&hex), "{hex}");
    }
}

#[test]
fn the_path_line_passes_through_every_planned_cell() {
    let dir = tempfile::tempdir().expect("tmp");
    let t = traced_paper(dir.path(), "paper.mcap");
    let tr = trace(&t);
    let plan: PlanMsg = tr
        .messages
        .iter()
        .filter(|m| m.topic == Topic::Plan)
        .map(|m| serde_json::from_slice::<PlanMsg>(&m.data).expect("plan"))
        .find(|p| p.goal == "fire")
        .expect("a plan to the fire");
    assert!(plan.path.len() > 5, "{:?}", plan.path);
    let out = dir.path().join("end.png");
    ok(&["render", s(&t), "--out", s(&out), "--size", "600"]);
    let p = png(&out);
    let geo = Geometry::new(20, 20, 600);
    // Every planned cell but home (under the oval), and every point half-way between two.
    for c in &plan.path[1..] {
        assert_eq!(
            px(&p, geo.centre(*c)),
            rgb(colour::PATH),
            "planned cell {c}"
        );
    }
    for w in plan.path.windows(2) {
        let (a, b) = (geo.centre(w[0]), geo.centre(w[1]));
        let mid = ((a.0 + b.0) / 2.0, (a.1 + b.1) / 2.0);
        assert_eq!(
            px(&p, mid),
            rgb(colour::PATH),
            "between {} and {}",
            w[0],
            w[1]
        );
    }
    // No cell the actor never stood on is cyan at its centre.
    let visited: Vec<Cell> = tr
        .messages
        .iter()
        .filter(|m| m.topic == Topic::Move)
        .flat_map(|m| {
            let v: Move = serde_json::from_slice(&m.data).expect("move");
            [v.from, v.to]
        })
        .collect();
    let mut off = 0;
    for c in (1..=20).flat_map(|r| (1..=20).map(move |c| Cell::new(r, c))) {
        if !visited.contains(&c) {
            assert_ne!(
                px(&p, geo.centre(c)),
                rgb(colour::PATH),
                "{c} is off the path"
            );
            off += 1;
        }
    }
    assert!(off > 300, "{off}");
}

#[test]
fn a_gif_has_one_frame_per_interval_plus_the_end() {
    let dir = tempfile::tempdir().expect("tmp");
    let t = traced_paper(dir.path(), "paper.mcap");
    let end_ns = trace(&t).messages.last().expect("messages").time_ns;
    let out = dir.path().join("run.gif");
    ok(&[
        "render",
        s(&t),
        "--out",
        s(&out),
        "--every",
        "10",
        "--speedup",
        "50",
    ]);
    let file = std::fs::File::open(&out).expect("gif");
    let mut dec = gif::DecodeOptions::new().read_info(file).expect("a GIF");
    assert_eq!(
        (dec.width(), dec.height()),
        (480, Geometry::new(20, 20, 480).height as u16)
    );
    let mut delays = Vec::new();
    while let Some(f) = dec.read_next_frame().expect("frame") {
        delays.push(f.delay);
    }
    let expected = end_ns.div_ceil(10_000_000_000) + 1;
    assert_eq!(
        delays.len() as u64,
        expected,
        "frames at 0, 10, 20 s … and the end"
    );
    assert!(
        delays[..delays.len() - 1].iter().all(|d| *d == 20),
        "10 s at 50x: 20 cs"
    );
    assert!(
        *delays.last().expect("last") >= 150,
        "the last frame is held"
    );
    // Byte-identical on a second render; the default plan makes about 120 frames.
    let again = dir.path().join("again.gif");
    ok(&[
        "render",
        s(&t),
        "--out",
        s(&again),
        "--every",
        "10",
        "--speedup",
        "50",
    ]);
    assert_eq!(
        std::fs::read(&out).expect("a"),
        std::fs::read(&again).expect("b")
    );
    let dflt = dir.path().join("default.gif");
    ok(&["render", s(&t), "--out", s(&dflt), "--size", "240"]);
    let mut dec = gif::DecodeOptions::new()
        .read_info(std::fs::File::open(&dflt).expect("gif"))
        .expect("a GIF");
    assert_eq!(dec.width(), 240);
    let mut n = 0;
    while dec.read_next_frame().expect("frame").is_some() {
        n += 1;
    }
    assert_eq!(n, 121);
}

fn one_line_exit_2(args: &[&str], want: &str) {
    let o = wsan(args);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
    assert_eq!(err.lines().count(), 1, "{args:?}: {err:?}");
    assert!(err.contains(want), "{args:?}: expected {want:?} in {err:?}");
}

#[test]
fn render_refuses_bad_traces_and_options_with_one_line() {
    let dir = tempfile::tempdir().expect("tmp");
    let t = traced_paper(dir.path(), "paper.mcap");
    let bytes = std::fs::read(&t).expect("trace");
    let corrupt = dir.path().join("corrupt.mcap");
    let mut flipped = bytes.clone();
    flipped[bytes.len() / 2] ^= 0x5a;
    std::fs::write(&corrupt, &flipped).expect("write");
    let cut = dir.path().join("cut.mcap");
    std::fs::write(&cut, &bytes[..bytes.len() * 2 / 3]).expect("write");
    let out = dir.path().join("x.png");
    let gif = dir.path().join("x.gif");
    let (t, out, gif) = (s(&t), s(&out), s(&gif));
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (vec!["render", s(&corrupt), "--out", out], "corrupt at byte"),
        (vec!["render", s(&cut), "--out", out], "truncated"),
        (
            vec!["render", "/nonexistent.mcap", "--out", out],
            "cannot read trace '/nonexistent.mcap'",
        ),
        (
            vec!["render", t, "--out", "x.bmp"],
            "(expected .png, .svg or .gif)",
        ),
        (
            vec!["render", t, "--out", out, "--size", "10"],
            "--size 10 (expected 120 to 8192 pixels)",
        ),
        (
            vec!["render", t, "--out", gif, "--size", "4000"],
            "--size 4000 (expected 120 to 2048 pixels)",
        ),
        (
            vec!["render", t, "--out", out, "--at", "9999"],
            "--at 9999 s is after the end of the run (239.736 s)",
        ),
        (
            vec!["render", t, "--out", out, "--at", "-1"],
            "invalid --at -1",
        ),
        (
            vec!["render", t, "--out", gif, "--at", "5"],
            "--at draws one instant",
        ),
        (
            vec!["render", t, "--out", out, "--every", "5"],
            "expected a .gif --out",
        ),
        (
            vec!["render", t, "--out", gif, "--every", "0.01"],
            "raise --every or --max-frames",
        ),
        (
            vec![
                "render",
                t,
                "--out",
                gif,
                "--every",
                "1",
                "--speedup",
                "1000",
            ],
            "lower --speedup or raise --every",
        ),
        (
            vec!["render", t, "--out", gif, "--speedup", "0"],
            "--speedup 0 (expected a number above 0)",
        ),
        (vec!["render", t], "--out <FILE>"),
    ];
    for (args, want) in cases {
        one_line_exit_2(&args, want);
    }
    let left: Vec<String> = std::fs::read_dir(dir.path())
        .expect("dir")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with("x."))
        .collect();
    assert!(
        left.is_empty(),
        "no picture, whole or partial, after a refusal: {left:?}"
    );
}

fn small_batch(dir: &Path) -> std::path::PathBuf {
    let sweep = dir.join("sweep.toml");
    let scenario = root()
        .join("configs/paper-20x20.toml")
        .canonicalize()
        .expect("config");
    std::fs::write(
        &sweep,
        format!(
            "scenario = \"{}\"\nseeds = 6\n[axes]\n\"actors.0.planner\" = [\"paper\", \"astar\"]\n\"grid.obstacles\" = [[]]\n\"obstacles.density\" = [0.1, 0.2, 0.3]\n\"fire.random_ignition\" = [true]\n",
            scenario.display()
        ),
    )
    .expect("sweep");
    let out = dir.join("batch");
    let o = wsan(&["batch", s(&sweep), "--out", s(&out)]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    out.join("runs.csv")
}

#[test]
fn plot_turns_a_batch_into_a_figure() {
    let dir = tempfile::tempdir().expect("tmp");
    let csv = small_batch(dir.path());
    let svg = dir.path().join("stretch.svg");
    ok(&[
        "plot",
        s(&csv),
        "--x",
        "obstacles.density",
        "--y",
        "stretch",
        "--by",
        "actors.0.planner",
        "--out",
        s(&svg),
    ]);
    let text = std::fs::read_to_string(&svg).expect("svg");
    for want in [
        "planner = paper",
        "planner = astar",
        "obstacle density (share of cells)",
        "path stretch (length / optimal)",
        "95% confidence interval",
    ] {
        assert!(text.contains(want), "{want:?} missing from the plot");
    }
    let p = dir.path().join("success.png");
    ok(&[
        "plot",
        s(&csv),
        "--x",
        "actors.0.planner",
        "--y",
        "success",
        "--out",
        s(&p),
        "--size",
        "640x400",
    ]);
    let img = png(&p);
    assert_eq!((img.width(), img.height()), (640, 400));
    // The first series' colour (Okabe–Ito blue) is drawn.
    let blue = img
        .pixels()
        .iter()
        .any(|c| (c.red(), c.green(), c.blue()) == (0, 114, 178));
    assert!(blue, "no point drawn");
    let again = dir.path().join("again.png");
    ok(&[
        "plot",
        s(&csv),
        "--x",
        "actors.0.planner",
        "--y",
        "success",
        "--out",
        s(&again),
        "--size",
        "640x400",
    ]);
    assert_eq!(
        std::fs::read(&p).expect("a"),
        std::fs::read(&again).expect("b")
    );
    // --where keeps the rows whose column holds the value: one planner, one series.
    let only = dir.path().join("only.svg");
    ok(&[
        "plot",
        s(&csv),
        "--x",
        "obstacles.density",
        "--y",
        "stretch",
        "--by",
        "actors.0.planner",
        "--where",
        "actors.0.planner=astar",
        "--out",
        s(&only),
    ]);
    let text = std::fs::read_to_string(&only).expect("svg");
    assert!(text.contains("planner = astar") && !text.contains("planner = paper"));
    for (w, want) in [
        ("actors.0.planner=dijkstra", "no runs in"),
        ("actors.0.planer=astar", "did you mean 'actors.0.planner'?"),
        ("astar", "invalid --where 'astar' (expected COL=VALUE"),
    ] {
        one_line_exit_2(
            &[
                "plot",
                s(&csv),
                "--x",
                "obstacles.density",
                "--y",
                "stretch",
                "--where",
                w,
                "--out",
                s(&only),
            ],
            want,
        );
    }
}

#[test]
fn plot_refuses_bad_tables_and_columns_with_one_line() {
    let dir = tempfile::tempdir().expect("tmp");
    let write = |name: &str, text: &[u8]| {
        let p = dir.path().join(name);
        std::fs::write(&p, text).expect("write");
        p.display().to_string()
    };
    let ragged = write("ragged.csv", b"run,seed,stretch\n0,1,1.0\n1,2\n");
    let text = write("text.csv", b"run,seed,stretch\n0,1,1.0\n1,2,fast\n");
    let empty = write("empty.csv", b"");
    let header = write("header.csv", b"run,seed,stretch\n");
    let binary = write("binary.csv", b"run,seed\n\xff\xfe,\x00\x01\n");
    let good = write("good.csv", b"run,seed,stretch\n0,1,1.0\n1,2,1.5\n");
    let plot = |f: &str, y: &str| -> Vec<String> {
        ["plot", f, "--x", "seed", "--y", y, "--out", "p.svg"]
            .iter()
            .map(|s| s.to_string())
            .collect()
    };
    let cases: Vec<(Vec<String>, String)> = vec![
        (
            plot(&ragged, "stretch"),
            format!("a row of 2 fields (expected 3, as in the header) at {ragged}:3"),
        ),
        (
            plot(&text, "stretch"),
            format!("column 'stretch' holds 'fast' (expected a number) at {text}:3"),
        ),
        (
            plot(&empty, "stretch"),
            format!("no header row (expected the columns of a wsan runs.csv) at {empty}:1"),
        ),
        (plot(&header, "stretch"), "no runs in".into()),
        (plot(&binary, "seed"), "not UTF-8".into()),
        (plot(&good, "strech"), "--y 'strech' is not a column".into()),
        (plot(&good, "strech"), "did you mean 'stretch'?".into()),
        (
            plot("/nonexistent/runs.csv", "stretch"),
            "cannot read table '/nonexistent/runs.csv': no such file".into(),
        ),
        (
            [
                "plot", &good, "--x", "seed", "--y", "stretch", "--out", "p.gif",
            ]
            .iter()
            .map(|s| s.to_string())
            .collect(),
            "(expected .svg or .png)".into(),
        ),
        (
            [
                "plot", &good, "--x", "seed", "--y", "stretch", "--out", "p.svg", "--size", "big",
            ]
            .iter()
            .map(|s| s.to_string())
            .collect(),
            "invalid --size 'big'".into(),
        ),
    ];
    for (args, want) in cases {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        one_line_exit_2(&args, &want);
    }
    assert!(!Path::new("p.svg").exists() && !Path::new("p.gif").exists());
}

/// Renders `golden` with `extra` arguments to a PNG and checks it is byte for byte the
/// README's `picture` (under `docs/`), which the README shows; `WSAN_BLESS=1` redraws it.
/// Returns the drawn bytes.
fn readme_picture(golden: &Path, extra: &[&str], picture: &str) -> Vec<u8> {
    let committed = root().join("docs").join(picture);
    let dir = tempfile::tempdir().expect("tmp");
    let out = dir.path().join(picture);
    let mut args = vec!["render", s(golden)];
    args.extend_from_slice(extra);
    args.extend_from_slice(&["--out", s(&out)]);
    ok(&args);
    let drawn = std::fs::read(&out).expect("drawn");
    if std::env::var_os("WSAN_BLESS").is_some() {
        std::fs::write(&committed, &drawn).expect("bless");
    }
    let readme = std::fs::read_to_string(root().join("README.md")).expect("README");
    assert!(
        readme.contains(&format!("docs/{picture}")),
        "the README shows docs/{picture}"
    );
    assert!(
        std::fs::read(&committed).ok().as_deref() == Some(&drawn[..]),
        "docs/{picture} is stale: rerun with WSAN_BLESS=1"
    );
    drawn
}

/// The README's picture is exactly what its command makes of the golden paper trace;
/// `WSAN_BLESS=1` redraws it.
#[test]
fn the_readme_picture_is_what_render_draws() {
    readme_picture(
        &root().join("traces/paper-20x20__seed42.mcap"),
        &[],
        "paper-20x20.png",
    );
}

/// The README's energy-hole picture is `render --layer energy` of the golden trace; the
/// layer needs a trace with energy frames, and says so in one line otherwise.
#[test]
fn the_energy_layer_is_what_the_readme_shows_and_needs_energy_frames() {
    let golden = root().join("traces/energy-hole__seed42.mcap");
    let drawn = readme_picture(&golden, &["--layer", "energy"], "energy-hole.png");
    let dir = tempfile::tempdir().expect("tmp");
    let out = dir.path().join("hole.png");
    // The fire layer of the same trace differs: the layer is what is drawn.
    let fire = dir.path().join("fire.png");
    ok(&["render", s(&golden), "--out", s(&fire)]);
    assert_ne!(std::fs::read(&fire).expect("drawn"), drawn);
    let gif = dir.path().join("hole.gif");
    ok(&[
        "render",
        s(&golden),
        "--layer",
        "energy",
        "--out",
        s(&gif),
        "--every",
        "1800",
    ]);
    let paper = root().join("traces/paper-20x20__seed42.mcap");
    one_line_exit_2(
        &["render", s(&paper), "--layer", "energy", "--out", s(&out)],
        "--layer energy: the trace has no energy frames",
    );
}

/// The README's fleet picture is `render` of the golden fleet trace: each actor wears its
/// own colour, every cell it put out carries a dot of that colour, and the actor that broke
/// down is crossed.
#[test]
fn the_fleet_picture_gives_each_actor_its_colour_and_its_fires() {
    let golden = root().join("traces/fleet__seed5.mcap");
    readme_picture(&golden, &[], "fleet.png");
    let dir = tempfile::tempdir().expect("tmp");
    let svg = dir.path().join("fleet.svg");
    ok(&["render", s(&golden), "--out", s(&svg)]);
    let text = std::fs::read_to_string(&svg).expect("svg");
    let summary = wsan_trace::replay::summary(&trace(&golden)).expect("summary");
    for a in &summary.actors {
        let fill = format!(
            "fill=\"#{:02x}{:02x}{:02x}\"",
            wsan_trace::view::colour::path(a.id as usize)[0],
            wsan_trace::view::colour::path(a.id as usize)[1],
            wsan_trace::view::colour::path(a.id as usize)[2]
        );
        let elements = |tag: &str| -> usize {
            text.split(tag)
                .skip(1)
                .filter(|e| e.split('>').next().unwrap_or("").contains(&fill))
                .count()
        };
        let (ovals, dots) = (elements("<ellipse"), elements("<circle"));
        assert!(ovals >= 1, "actor {} wears its colour", a.id);
        assert_eq!(
            dots as u64, a.cells_put_out,
            "actor {}: one dot per cell",
            a.id
        );
    }
    assert!(summary.actors.iter().any(|a| a.broke_down_ns.is_some()));
}

#[test]
fn every_golden_trace_renders_in_every_format() {
    let dir = tempfile::tempdir().expect("tmp");
    let traces = files("traces", "mcap");
    assert!(traces.len() >= 4, "{traces:?}");
    for t in &traces {
        let tr = trace(t);
        let start = wsan_trace::replay::start(&tr).expect("start");
        // A run whose grid changed names fallen trees in its legend: one line more.
        let changes = tr
            .messages
            .iter()
            .any(|m| m.topic == wsan_trace::Topic::WorldChange);
        for ext in ["png", "svg", "gif"] {
            let out = dir.path().join(format!("x.{ext}"));
            ok(&["render", s(t), "--out", s(&out), "--size", "320"]);
            let bytes = std::fs::read(&out).expect("picture");
            let geo = Geometry::for_layer(
                start.rows,
                start.cols,
                320,
                start.actors.len(),
                wsan_view::picture::Layer::Fire,
                changes,
            );
            match ext {
                "png" => assert_eq!((png(&out).width(), png(&out).height()), (320, geo.height)),
                "svg" => assert!(String::from_utf8(bytes)
                    .expect("utf-8")
                    .contains("width=\"320\"")),
                _ => assert!(bytes.starts_with(b"GIF89a"), "{}", t.display()),
            }
        }
    }
}

/// The README's falling-trees picture is `render` of the golden trace: each cell a grid
/// change blocked is brown, apart from the yellow of the scenario's obstacles, a cleared one
/// is drawn as it is now, and the legend names them; a `theta` path is drawn segment by
/// segment.
#[test]
fn fallen_trees_are_drawn_apart_from_obstacles() {
    let golden = root().join("traces/falling-trees__seed42.mcap");
    readme_picture(&golden, &["--at", "100"], "falling-trees.png");
    let dir = tempfile::tempdir().expect("tmp");
    let svg = dir.path().join("trees.svg");
    ok(&["render", s(&golden), "--at", "100", "--out", s(&svg)]);
    let text = std::fs::read_to_string(&svg).expect("svg");
    let hex = |c: [u8; 4]| format!("#{:02x}{:02x}{:02x}", c[0], c[1], c[2]);
    let fills = |c: [u8; 4]| text.matches(&format!("fill=\"{}\"", hex(c))).count();
    let tr = trace(&golden);
    let fallen: std::collections::BTreeSet<Cell> = tr
        .messages
        .iter()
        .filter(|m| m.topic == Topic::WorldChange && m.time_ns <= 100_000_000_000)
        .map(|m| {
            let w: wsan_trace::topics::WorldChange = wsan_trace::topics::parse(m).expect("change");
            assert!(w.blocked);
            w.cell
        })
        .collect();
    assert_eq!(fallen.len(), 6);
    // Every fallen tree is brown where the actor's path does not cross it, every original
    // obstacle yellow (the picture at 800 pixels).
    let png_out = dir.path().join("trees.png");
    ok(&["render", s(&golden), "--at", "100", "--out", s(&png_out)]);
    let p = png(&png_out);
    let geo = Geometry::for_layer(20, 20, 800, 1, wsan_view::picture::Layer::Fire, true);
    for c in &fallen {
        assert_eq!(px(&p, geo.centre(*c)), rgb(colour::FALLEN), "fallen {c}");
    }
    for c in wsan_trace::replay::start(&tr).expect("start").obstacles {
        assert_eq!(px(&p, geo.centre(c)), rgb(colour::OBSTACLE), "obstacle {c}");
    }
    assert!(fills(colour::FALLEN) >= 2, "cells and the legend's key");
    assert!(text.contains(">fallen tree<"), "the legend names them");
    // Without changes the legend has no such entry.
    let paper = dir.path().join("paper.svg");
    let golden_paper = root().join("traces/paper-20x20__seed42.mcap");
    ok(&["render", s(&golden_paper), "--out", s(&paper)]);
    assert!(!std::fs::read_to_string(&paper)
        .expect("svg")
        .contains("fallen tree"));
}

/// `--layer arrival` paints each cell the fire reached in the band of its ignition time
/// (the bands fit the run) and the rest as unreached fuel, with no paths over them; the
/// README's hill picture is what it draws of configs/fire/hill.toml.
#[test]
fn the_arrival_layer_paints_each_cell_by_its_ignition_time() {
    use wsan_view::picture::{band_ns, Layer, BANDS};
    let dir = tempfile::tempdir().expect("tmp");
    let mcap = dir.path().join("hill.mcap");
    let config = root().join("configs/fire/hill.toml");
    let o = wsan(&["run", s(&config), "--trace", s(&mcap)]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let drawn = readme_picture(&mcap, &["--layer", "arrival"], "fire-hill-arrival.png");
    let p = Pixmap::decode_png(&drawn).expect("a PNG");
    let tr = trace(&mcap);
    let end = tr.messages.last().expect("messages").time_ns;
    let band = band_ns(end);
    assert_eq!(band, 1_800_000_000_000, "3 h in 30 min bands");
    let mut lit = std::collections::BTreeMap::new();
    for m in tr.messages.iter().filter(|m| m.topic == Topic::Ignition) {
        let e: wsan_trace::topics::CellEvent = wsan_trace::topics::parse(m).expect("ignition");
        lit.insert(e.cell, m.time_ns);
    }
    assert!(lit.len() > 500, "{} cells", lit.len());
    let geo = Geometry::for_run_to(40, 40, 800, 0, Layer::Arrival, false, end);
    let mut bands = std::collections::BTreeSet::new();
    for r in 1..=40 {
        for c in 1..=40 {
            let cell = Cell::new(r, c);
            let want = match lit.get(&cell) {
                Some(t) => {
                    let b = ((t / band) as usize).min(BANDS.len() - 1);
                    bands.insert(b);
                    rgb(BANDS[b])
                }
                None => [0xee, 0xee, 0xee],
            };
            // The corner nodes' squares sit on the four corner cells.
            if (r == 1 || r == 40) && (c == 1 || c == 40) {
                continue;
            }
            assert_eq!(px(&p, geo.centre(cell)), want, "{cell}");
        }
    }
    assert!(bands.len() >= 6, "{bands:?}");
}

/// `--layer coverage` shades the ground no live sensor senses: the corners of every cell
/// (the paper's 2r = L leaves them), and the whole cell of a sensor that died; inside a
/// live sensor's disc the forest shows as the fire layer draws it. The README's picture is
/// what it draws of the golden dense-forest trace, and a GIF of the layer animates.
#[test]
fn the_coverage_layer_shades_what_no_live_sensor_senses() {
    use wsan_view::picture::Layer;
    let golden = root().join("traces/dense-forest__seed2011.mcap");
    let drawn = readme_picture(
        &golden,
        &["--layer", "coverage"],
        "dense-forest-coverage.png",
    );
    let p = Pixmap::decode_png(&drawn).expect("a PNG");
    let dir = tempfile::tempdir().expect("tmp");
    let fire = dir.path().join("fire.png");
    ok(&["render", s(&golden), "--out", s(&fire)]);
    let f = png(&fire);
    let tr = trace(&golden);
    let mut dead = std::collections::BTreeSet::new();
    for m in tr.messages.iter().filter(|m| m.topic == Topic::SensorDied) {
        let e: wsan_trace::topics::SensorDied = wsan_trace::topics::parse(m).expect("death");
        dead.insert(e.cell);
    }
    assert!(dead.len() > 50, "{} sensors died", dead.len());
    let geo = Geometry::for_layer(25, 25, 800, 2, Layer::Coverage, false);
    let c = geo.cell;
    // Only points the fire layer paints with a cell's own colour count: paths, actors and
    // marks drawn over a point are drawn over it on both layers.
    let fills = [
        colour::FUEL,
        colour::BARE,
        colour::BURNING,
        colour::BURNED,
        colour::EXTINGUISHED,
        colour::OBSTACLE,
    ]
    .map(rgb);
    let (mut looked, mut dead_seen) = (0, 0);
    for r in 2..25 {
        for col in 2..25 {
            let cell = Cell::new(r, col);
            let (x, y) = geo.centre(cell);
            let corner = (x + 0.44 * c, y + 0.44 * c);
            let side = (x + 0.3 * c, y);
            // Within the disc, clear of the sensor's dot.
            let inside = (x - 0.25 * c, y + 0.1 * c);
            let dead = dead.contains(&cell);
            for (at, shaded) in [(corner, true), (side, dead), (inside, dead)] {
                if fills.contains(&px(&f, at)) {
                    looked += 1;
                    dead_seen += usize::from(dead && at == side);
                    assert_eq!(px(&p, at) != px(&f, at), shaded, "{cell} at {at:?}");
                }
            }
        }
    }
    assert!(
        looked > 1000 && dead_seen > 50,
        "{looked} points, {dead_seen} dead cells"
    );
    let gif = dir.path().join("coverage.gif");
    ok(&[
        "render",
        s(&golden),
        "--layer",
        "coverage",
        "--out",
        s(&gif),
        "--every",
        "300",
    ]);
    assert!(std::fs::read(&gif).expect("gif").starts_with(b"GIF89a"));
}
