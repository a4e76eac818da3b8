"""The Python package against the command line: same results, same errors.

The command line compared against is `$WSAN_BIN` (default: the repository's
target/debug/wsan, which `cargo test` builds).
"""

import _thread
import json
import os
import subprocess
import threading
import time
from pathlib import Path

import pytest

import wsan

ROOT = Path(__file__).resolve().parents[3]
WSAN_BIN = os.environ.get("WSAN_BIN", str(ROOT / "target" / "debug" / "wsan"))
# Every shipped scenario and benchmark but the fleet benchmark, whose 200 floods of a million
# sensors take minutes a run (scripts/bench-fleet.sh runs it with every policy).
BENCH_ONLY = {"fleet-1000.toml"}
CONFIGS = sorted((ROOT / "configs").glob("*.toml")) + sorted(
    p for p in (ROOT / "configs" / "bench").glob("*.toml") if p.name not in BENCH_ONLY
)
GOLDEN = sorted((ROOT / "traces").glob("*.mcap"))
PAPER = ROOT / "configs" / "paper-20x20.toml"


def cli(*args, check=True):
    p = subprocess.run([WSAN_BIN, *map(str, args)], capture_output=True, text=True)
    if check:
        assert p.returncode == 0, p.stderr
    return p


def cli_error(*args):
    p = cli(*args, check=False)
    assert p.returncode == 2, p.stderr
    line = p.stderr.strip()
    assert line.startswith("wsan: error: ") and "\n" not in line, line
    return line[len("wsan: error: "):]


@pytest.mark.parametrize("config", CONFIGS, ids=lambda p: p.name)
def test_run_is_the_cli_json_for_every_shipped_config(config):
    assert wsan.run(config) == json.loads(cli("run", config, "--json").stdout)


def test_seed_and_trace_are_the_cli_flags(tmp_path):
    ours = wsan.run(str(PAPER), seed=7, trace=tmp_path / "py.mcap")
    theirs = json.loads(cli("run", PAPER, "--json", "--seed", 7, "--trace", tmp_path / "cli.mcap").stdout)
    assert ours == theirs
    assert (tmp_path / "py.mcap").read_bytes() == (tmp_path / "cli.mcap").read_bytes()


def test_a_scenario_as_text_or_dict_runs_as_its_file():
    text = PAPER.read_text()
    from_file = wsan.run(PAPER)
    assert wsan.run(text) == from_file
    scenario = {
        "seed": 42,
        "grid": {"rows": 20, "cols": 20, "cell_size_m": 10.0,
                 "obstacles": [[7, 13], [4, 5], [6, 12], [12, 4], [13, 15], [15, 9], [17, 17], [9, 3], [3, 10]]},
        "fire": {"model": "none", "ignitions": [{"cell": [3, 17], "at_s": 0.0}]},
        "sensors": {"sample_period_s": 1.0, "detection_delay_s": 0.0, "alarm": "every-cell"},
        "radio": {"hop_latency_ms": 5.0, "jitter_ms": 0.0, "loss": 0.0},
        "corners": {"link_latency_ms": 10.0, "link_loss": 0.0},
        "actors": [{"speed_mps": 1.0, "planner": "paper", "extinguish_s_per_cell": 30.0, "return_home": True}],
    }
    assert wsan.run(scenario) == from_file


def test_errors_carry_the_cli_line(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("[grid]\nrows = 10\ncols = 'ten'\n")
    with pytest.raises(wsan.ScenarioError) as e:
        wsan.run(bad)
    assert str(e.value) == cli_error("run", bad, "--json")
    with pytest.raises(wsan.ScenarioError, match="grid.cols"):
        wsan.run({"grid": {"rows": 10, "cols": "ten"}})
    with pytest.raises(wsan.ScenarioError, match="None"):
        wsan.run({"grid": {"rows": 10, "cols": None}})
    with pytest.raises(wsan.ScenarioError, match="no such file"):
        wsan.run(tmp_path / "missing.toml")
    with pytest.raises(ValueError, match="jobs must be from 1 to 256, not 0"):
        wsan.batch(ROOT / "configs/sweeps/paper-claim.toml", tmp_path / "out", jobs=0)


def test_arguments_and_output_folders_fail_in_pythons_words(tmp_path):
    # Arguments of the wrong kind are Python's TypeError and ValueError, not the command
    # line's flag errors.
    with pytest.raises(TypeError, match="seed must be an int, not str"):
        wsan.run(PAPER, seed="x")
    with pytest.raises(TypeError, match="seed must be an int, not bool"):
        wsan.run(PAPER, seed=True)
    with pytest.raises(ValueError, match="seed must be from 0"):
        wsan.run(PAPER, seed=-1)
    with pytest.raises(TypeError, match="trace must be a path"):
        wsan.run(PAPER, trace=3)
    with pytest.raises(TypeError, match="jobs must be an int"):
        wsan.batch(ROOT / "configs/sweeps/paper-claim.toml", tmp_path / "out", jobs="2")
    with pytest.raises(ValueError, match="I must be from 1 to N"):
        wsan.batch(ROOT / "configs/sweeps/paper-claim.toml", tmp_path / "out", shard=(3, 2))
    with pytest.raises(TypeError, match="start must be a \\(row, col\\) pair"):
        wsan.plan(PAPER, 5, (2, 2))
    # An output that cannot be written is an OSError, for a file scenario, text and a dict
    # alike; a bad scenario is still a ScenarioError, not an OSError.
    for scenario in (PAPER, PAPER.read_text(), {"grid": {"rows": 5, "cols": 5}}):
        with pytest.raises(wsan.OutputError, match="does not exist") as e:
            wsan.run(scenario, trace=tmp_path / "nope" / "t.mcap")
        assert isinstance(e.value, OSError) and not isinstance(e.value, wsan.ScenarioError)
    with pytest.raises(wsan.ScenarioError) as e:
        wsan.run({"grid": {"rows": "x"}})
    assert not isinstance(e.value, OSError)


def small_sweep(tmp_path, seeds):
    sweep = tmp_path / "sweep.toml"
    sweep.write_text(
        f'scenario = "{PAPER}"\nseeds = {seeds}\n[axes]\n'
        '"actors.0.planner" = ["paper", "astar"]\n"grid.obstacles" = [[]]\n'
        '"obstacles.count" = [9, 60]\n"fire.random_ignition" = [true]\n'
    )
    return sweep


def test_a_batch_is_the_cli_batch_and_loads_with_its_types(tmp_path):
    sweep = small_sweep(tmp_path, 25)
    csv = wsan.batch(sweep, tmp_path / "py", jobs=2)
    assert csv == tmp_path / "py" / "runs.csv"
    cli("batch", sweep, "--out", tmp_path / "cli", "--jobs", 1)
    for name in ["runs.csv", "summary.csv"]:
        assert (tmp_path / "py" / name).read_bytes() == (tmp_path / "cli" / name).read_bytes(), name
    runs = wsan.load_runs(tmp_path / "py")
    columns = json.loads((tmp_path / "py" / "columns.json").read_text())
    assert list(runs.columns) == [c["name"] for c in columns]
    assert len(runs) == 100
    want = {"int": "Int64", "float": "float64", "bool": "boolean", "string": "string"}
    for c in columns:
        assert str(runs[c["name"]].dtype) == want[c["type"]], c["name"]
    # With 60 obstacles some runs fail: their missing metrics are <NA>, the types unchanged.
    assert runs["success"].isna().sum() == 0
    assert not runs["success"].all() and runs["success"].any()
    assert runs["path_moves"].isna().any() or runs["stretch"].isna().any()
    assert runs.loc[~runs["success"], "failure"].notna().all()


def test_polars_when_asked(tmp_path):
    pl = pytest.importorskip("polars")
    wsan.batch(small_sweep(tmp_path, 5), tmp_path / "out", jobs=1)
    frame = wsan.load_runs(tmp_path / "out", engine="polars")
    assert frame.schema["success"] == pl.Boolean and frame.schema["stretch"] == pl.Float64


@pytest.mark.parametrize("trace", GOLDEN, ids=lambda p: p.name)
def test_trace_frames_have_the_counts_the_statistics_say(trace):
    from mcap.reader import make_reader

    with open(trace, "rb") as f:
        summary = make_reader(f).get_summary()
    counts = {summary.channels[c].topic: n for c, n in summary.statistics.channel_message_counts.items()}
    assert sum(1 for _ in wsan.read_trace(trace)) == summary.statistics.message_count
    for topic, n in counts.items():
        frame = wsan.trace_frame(trace, topic)
        assert len(frame) == n, topic
        assert frame["time_ns"].is_monotonic_increasing
    moves = wsan.trace_frame(trace, "/actors/move")
    assert list(moves.columns[:2]) == ["time_ns", "actor"]


def test_read_trace_is_the_replay_timeline():
    trace = ROOT / "traces" / "paper-20x20__seed42.mcap"
    messages = list(wsan.read_trace(trace, ["/run/summary"]))
    assert len(messages) == 1
    topic, _, summary = messages[0]
    assert topic == "/run/summary"
    assert summary == json.loads(cli("replay", trace, "--json").stdout)


def test_bad_traces_raise_trace_error_with_the_cli_line(tmp_path):
    golden = (ROOT / "traces" / "paper-20x20__seed42.mcap").read_bytes()
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(golden[: len(golden) // 2])
    with pytest.raises(wsan.TraceError) as e:
        list(wsan.read_trace(cut))
    assert str(e.value) == cli_error("replay", cut)
    flipped = bytearray(golden)
    flipped[len(golden) // 3] ^= 0x55
    (tmp_path / "flipped.mcap").write_bytes(bytes(flipped))
    with pytest.raises(wsan.TraceError):
        list(wsan.read_trace(tmp_path / "flipped.mcap"))
    with pytest.raises(wsan.TraceError, match="unknown topic"):
        wsan.read_trace(ROOT / "traces" / "paper-20x20__seed42.mcap", ["/no/such"]).__next__()


def test_plan_is_the_cli_plan():
    for planner in ["paper", "astar"]:
        ours = wsan.plan(ROOT / "configs/maps/arena.map", (10, 10), (40, 40), planner=planner)
        theirs = json.loads(cli("plan", "--map", ROOT / "configs/maps/arena.map", "--from", "10,10",
                                "--to", "40,40", "--planner", planner, "--json").stdout)
        assert ours == theirs
    assert wsan.plan(PAPER, (10, 10), (3, 17))["reached"] is True


def test_ctrl_c_stops_a_batch_and_keeps_its_runs(tmp_path):
    sweep = small_sweep(tmp_path, 200000)
    out = tmp_path / "out"
    threading.Timer(1.0, _thread.interrupt_main).start()
    started = time.monotonic()
    with pytest.raises(KeyboardInterrupt):
        wsan.batch(sweep, out, jobs=2)
    assert time.monotonic() - started < 30, "the interrupt was answered promptly"
    lines = (out / "runs.jsonl").read_text().splitlines()
    assert 1 < len(lines) < 800000, len(lines)
    assert not (out / "runs.csv").exists()


def test_the_gil_is_released_while_a_run_runs():
    ticks = []
    stop = threading.Event()

    def tick():
        while not stop.is_set():
            ticks.append(1)
            time.sleep(0.001)

    t = threading.Thread(target=tick)
    t.start()
    try:
        wsan.run(ROOT / "configs" / "bench" / "flood-300.toml")
    finally:
        stop.set()
        t.join()
    assert len(ticks) > 5


def test_ctrl_c_ends_a_long_run_at_once():
    # The 2000 x 2000 flood takes over a second; the interrupt comes after a fifth of one.
    threading.Timer(0.2, _thread.interrupt_main).start()
    started = time.monotonic()
    with pytest.raises(KeyboardInterrupt):
        wsan.run(ROOT / "configs" / "bench" / "flood-2000.toml")
    assert time.monotonic() - started < 1.0


def test_the_example_says_what_it_needs_before_it_works():
    import importlib.util

    spec = importlib.util.spec_from_file_location("paper_claim", ROOT / "examples" / "paper_claim.py")
    example = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(example)
    with pytest.raises(SystemExit) as e:
        example.needs("pandas", "no_such_module_for_wsan")
    assert "no_such_module_for_wsan" in str(e.value) and "[pandas,plot]" in str(e.value)
    assert "pandas" not in str(e.value).split("needs")[1].split(":")[0]
    example.needs("json")  # present: nothing happens


DEPLOYMENTS = sorted((ROOT / "configs" / "deployment").glob("*.toml"))


@pytest.mark.parametrize("config", DEPLOYMENTS, ids=lambda p: p.name)
def test_coverage_and_positions_are_the_clis(config, tmp_path):
    csv = tmp_path / "positions.csv"
    theirs = json.loads(cli("coverage", config, "--json", "--positions", csv).stdout)
    assert wsan.coverage(config) == theirs
    pts = wsan.positions(config)
    assert pts.shape == (theirs["sensors"], 2) and pts.dtype.name == "float64"
    lines = csv.read_text().splitlines()
    assert lines[0] == "x_m,y_m"
    # The command line writes each float as its shortest round trip: the same numbers.
    assert [tuple(map(float, l.split(","))) for l in lines[1:]] == [tuple(p) for p in pts.tolist()]


def test_coverage_takes_a_seed_text_and_a_dict_as_the_cli_does():
    uniform = ROOT / "configs" / "deployment" / "uniform.toml"
    seeded = json.loads(cli("coverage", uniform, "--json", "--seed", 9).stdout)
    assert wsan.coverage(uniform, seed=9) == seeded
    assert wsan.coverage(uniform, seed=9) != wsan.coverage(uniform), "another draw"
    assert (wsan.positions(uniform, seed=9) != wsan.positions(uniform)).any()
    assert wsan.coverage(uniform.read_text(), seed=9) == seeded
    # The paper's grid by its keys: (4 − π) r² uncovered per cell, r = L/2.
    grid = {"grid": {"rows": 4, "cols": 5, "cell_size_m": 10.0}, "sensors": {"deployment": "grid-centre"}}
    c = wsan.coverage(grid)
    assert c["sensors"] == 20 and c["sensing_range_m"] == 5.0
    assert abs(c["uncovered_per_cell_r2"] - (4 - 3.141592653589793)) < 1e-9
    pts = wsan.positions(grid)
    assert pts[0].tolist() == [5.0, 5.0] and pts[-1].tolist() == [45.0, 35.0]


def test_coverage_errors_are_the_clis(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text('[grid]\nrows = 4\ncols = 4\n[sensors]\ndeployment = "uniform"\ncount = 0\n')
    line = cli_error("coverage", bad)
    for call in (wsan.coverage, wsan.positions):
        with pytest.raises(wsan.ScenarioError) as e:
            call(bad)
        assert str(e.value) == line
    with pytest.raises(wsan.ScenarioError, match="no such file"):
        wsan.coverage(tmp_path / "missing.toml")
    with pytest.raises(TypeError):
        wsan.coverage(3.5)
    with pytest.raises(ValueError):
        wsan.coverage(bad, seed=-1)
