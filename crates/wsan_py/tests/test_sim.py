"""wsan.Sim: a run held in Python gives what the command line gives, looked at and answered
between its steps."""

import _thread
import json
import os
import subprocess
import threading
import time
from pathlib import Path

import numpy as np
import pytest

import wsan

ROOT = Path(__file__).resolve().parents[3]
WSAN_BIN = os.environ.get("WSAN_BIN", str(ROOT / "target" / "debug" / "wsan"))
PAPER = ROOT / "configs" / "paper-20x20.toml"
FLEET = ROOT / "configs" / "fleet.toml"


def cli_json(*args):
    p = subprocess.run([WSAN_BIN, "run", *map(str, args), "--json"], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    return json.loads(p.stdout)


def with_policy(path, policy):
    text = path.read_text()
    assert 'policy = "hungarian"' in text
    return text.replace('policy = "hungarian"', f'policy = "{policy}"')


def test_stepping_to_the_end_gives_the_command_lines_summary():
    sim = wsan.Sim(PAPER)
    assert sim.now_ns == 0 and not sim.done
    times = []
    while sim.step():
        times.append(sim.now_ns)
    assert sim.done and not sim.step()
    assert times == sorted(times) and len(times) > 10
    assert sim.now == pytest.approx(sim.now_ns * 1e-9)
    assert sim.summary() == cli_json(PAPER)
    assert wsan.Sim(PAPER, seed=3).run_to_end().summary() == cli_json(PAPER, "--seed", 3)


def test_run_until_stops_at_or_before_its_time_and_goes_on_to_the_same_end():
    sim = wsan.Sim(FLEET, frames=False)
    assert sim.run_until(600.0) is True
    assert 0 < sim.now <= 600.0
    mid = sim.observe()
    assert sim.run_until(600.0) is True and sim.now <= 600.0
    sim.run_to_end()
    assert sim.summary() == cli_json(FLEET)
    assert (sim.observe()["cells"] != mid["cells"]).any()


def test_observe_codes_every_cell_sensor_and_actor():
    sim = wsan.Sim(PAPER)
    o = sim.observe()
    assert o["cells"].shape == (20, 20) and o["cells"].dtype == np.uint8
    assert o["sensors_alive"].shape == (20, 20) and o["sensors_alive"].dtype == bool
    assert o["sensors_alive"].all()
    tomllib = pytest.importorskip("tomllib")
    obstacles = {tuple(c) for c in tomllib.loads(PAPER.read_text())["grid"]["obstacles"]}
    # Cells are numbered from 1, as in scenarios; the array from 0.
    assert {(int(r) + 1, int(c) + 1) for r, c in np.argwhere(o["cells"] == 5)} == obstacles
    assert set(np.unique(o["cells"])) <= set(wsan.CELL_CODES)
    assert o["actors"].shape == (1, 5) and o["actors"].dtype == np.int64
    assert list(o["actors"][0]) == [10, 10, 0, -1, 0]
    assert o["fires"].shape == (0, 3)
    sim.run_to_end()
    s = sim.summary()
    end = sim.observe()
    assert (end["cells"] == 4).sum() == s["fire"]["extinguished_cells"]
    assert end["actors"][0][2] in wsan.ACTOR_DOING


def test_a_burning_cell_shows_while_the_actor_is_on_its_way():
    sim = wsan.Sim(PAPER)
    seen_burning = seen_moving = False
    while sim.step():
        o = sim.observe()
        seen_burning |= bool((o["cells"] == 2).any())
        seen_moving |= o["actors"][0][2] == 1
    assert seen_burning and seen_moving


def test_frame_is_the_picture_render_draws(tmp_path):
    # Pillow comes with matplotlib (the package's [plot] extra) and decodes the PNG.
    Image = pytest.importorskip("PIL.Image")
    trace, png = tmp_path / "paper.mcap", tmp_path / "paper.png"
    cli_json(PAPER, "--trace", trace)
    for at in ("40", None):
        p = subprocess.run(
            [WSAN_BIN, "render", trace, "--out", png, "--size", "400"] + (["--at", at] if at else []),
            capture_output=True, text=True,
        )
        assert p.returncode == 0, p.stderr
        drawn = np.asarray(Image.open(png).convert("RGB"))
        sim = wsan.Sim(str(PAPER))
        if at:
            sim.run_until(float(at))
        else:
            sim.run_to_end()
        ours = sim.frame(size=400)
        assert ours.shape == drawn.shape
        # The legend's clock reads the instant drawn: render's --at, the Sim's last instant.
        rows_differing = np.nonzero((ours != drawn).any(axis=(1, 2)))[0]
        if at is None:
            assert len(rows_differing) == 0
        else:
            assert (ours[:400] == drawn[:400]).all(), "the grid itself is the same"


def test_frame_is_an_rgb_picture_of_the_instant():
    sim = wsan.Sim(PAPER)
    first = sim.frame(size=400)
    assert first.dtype == np.uint8 and first.ndim == 3 and first.shape[1] == 400 and first.shape[2] == 3
    sim.run_to_end()
    last = sim.frame(size=400)
    assert last.shape == first.shape and (last != first).any()
    with pytest.raises(wsan.ScenarioError, match="frames=False"):
        wsan.Sim(PAPER, frames=False).frame()


def nearest_rule(sim, d):
    """The documented `nearest` rule, from outside: each new or handed-back fire goes to the
    working actor, idle ones first, with the lowest plan cost (ties to the lower index),
    never back to the one that handed it back."""
    busy = [a["busy"] for a in d["actors"]]
    pending = {f["cell"] for f in d["fires"]}
    orders = {}
    for r in d["reasons"]:
        if r["kind"] == "free" or r["cell"] not in pending:
            continue
        best = None
        for a in d["actors"]:
            if a["out"] or (r["kind"] == "handed-back" and a["index"] == r["actor"]):
                continue
            c = sim.cost(a["index"], r["cell"])
            if c is None:
                continue
            key = (busy[a["index"]], c, a["index"])
            best = key if best is None or key < best else best
        if best is not None:
            busy[best[2]] = True
            orders.setdefault(best[2], []).append(r["cell"])
    return orders


def test_the_nearest_rule_from_python_reproduces_nearest():
    sim = wsan.Sim(with_policy(FLEET, "external"), frames=False)
    decisions = 0
    while True:
        d = sim.pending_decision()
        if d is not None:
            decisions += 1
            sim.decide(nearest_rule(sim, d))
            continue
        if not sim.step():
            break
    assert decisions > 3
    ours = sim.summary()
    theirs = wsan.run(with_policy(FLEET, "nearest"))
    assert ours["fleet"]["policy"] == "external"
    for s in (ours, theirs):
        s["fleet"].pop("policy")
    assert ours == theirs


def test_a_pending_decision_must_be_answered_and_bad_answers_are_refused():
    sim = wsan.Sim(with_policy(FLEET, "external"), frames=False)
    while sim.pending_decision() is None:
        assert sim.step()
    d = sim.pending_decision()
    assert d["reasons"][0]["kind"] == "alarm"
    fire = d["reasons"][0]["cell"]
    assert isinstance(fire, tuple) and {f["cell"] for f in d["fires"]} >= {fire}
    assert [a["index"] for a in d["actors"]] == [0, 1, 2]
    with pytest.raises(wsan.ScenarioError, match="decision"):
        sim.step()
    with pytest.raises(wsan.ScenarioError, match="no actor 9"):
        sim.decide({9: fire})
    with pytest.raises(wsan.ScenarioError, match="not a fire"):
        sim.decide({0: (0, 0)})
    with pytest.raises(ValueError, match="unknown order"):
        sim.decide({0: "somewhere"})
    assert sim.pending_decision() == d, "a refused answer changes nothing"
    assert isinstance(sim.cost(0, fire), int)
    sim.decide({0: fire, 1: "carry-on", 2: None})
    assert sim.pending_decision() is None
    assert sim.step()


def test_run_refuses_an_external_dispatcher_in_the_command_lines_words():
    with pytest.raises(wsan.ScenarioError, match="external"):
        wsan.run(with_policy(FLEET, "external"))


def test_two_sims_stepped_in_turn_each_give_what_they_give_alone():
    a, b = wsan.Sim(PAPER, frames=False), wsan.Sim(FLEET, frames=False)
    on = [True, True]
    while any(on):
        on = [on[0] and a.step(), on[1] and b.step()]
    assert a.summary() == cli_json(PAPER) and b.summary() == cli_json(FLEET)


def test_sims_sharing_a_host_thread_each_give_what_they_give_alone():
    host = wsan._native.Host()
    a, b = wsan.Sim(PAPER, frames=False, _host=host), wsan.Sim(FLEET, frames=False, _host=host)
    dropped = wsan.Sim(PAPER, frames=False, _host=host)
    dropped.step()
    del dropped
    on = [True, True]
    while any(on):
        on = [on[0] and a.step(), on[1] and b.step()]
    assert a.summary() == cli_json(PAPER) and b.summary() == cli_json(FLEET)


def test_a_sim_opened_without_waiting_gives_its_run_or_its_error_at_the_first_call():
    host = wsan._native.Host()
    busy = wsan.Sim(FLEET, frames=False, _host=host)
    busy._native.turn_send()
    # Asked of the host behind the busy run's turn, not waited for; then stepped as usual.
    later = wsan.Sim(PAPER, frames=False, _host=host, _wait=False)
    busy._native.turn_wait()
    assert later._native.external is False
    later.run_to_end()
    assert later.summary() == cli_json(PAPER)
    # A scenario that cannot open: its error comes with the first call, and every one after.
    bad = PAPER.read_text().replace("rows = 20", "rows = 0", 1)
    failed = wsan.Sim(bad, frames=False, _host=host, _wait=False)
    failed._native.turn_send()
    for call in (failed._native.turn_wait, failed.step, lambda: failed._native.external):
        with pytest.raises(wsan.ScenarioError, match="rows"):
            call()
    # The host goes on with the others.
    assert wsan.Sim(PAPER, frames=False, _host=host).run_to_end().summary() == cli_json(PAPER)


def test_ctrl_c_cuts_short_a_call_waiting_its_turn_on_a_shared_host():
    flood = ROOT / "configs" / "bench" / "flood-1000.toml"
    host = wsan._native.Host()
    long, short = wsan.Sim(flood, frames=False, _host=host), wsan.Sim(PAPER, frames=False, _host=host)
    other = threading.Thread(target=long.run_to_end)
    other.start()
    time.sleep(0.05)
    # The short run's call waits behind the long one's and is cut short before its turn.
    threading.Timer(0.1, _thread.interrupt_main).start()
    with pytest.raises(KeyboardInterrupt):
        short.run_to_end()
    other.join()
    assert long.done
    # Its cut call was never begun: the next step is the run's first instant, not its end.
    assert short.step() and not short.done
    short.run_to_end()
    assert short.summary() == cli_json(PAPER)


def test_sensors_that_stand_anywhere_run_as_the_command_line_runs_them(tmp_path):
    text = PAPER.read_text().replace(
        "[sensors]\n", '[sensors]\ndeployment = "uniform"\ncount = 500\nsensing_range_m = 7.0\n', 1
    )
    sim = wsan.Sim(text, frames=False)
    o = sim.observe()
    # Per cell: whether a live sensor stands in it (some cells have none).
    assert o["sensors_alive"].shape == (20, 20)
    assert 0 < o["sensors_alive"].sum() < 400
    sim.run_to_end()
    path = tmp_path / "uniform.toml"
    path.write_text(text)
    assert sim.summary() == cli_json(path)
    assert sim.summary()["coverage"]["deployment"] == "uniform"


def test_each_sensor_s_life_and_the_coverage_are_watched_as_sensors_burn(tmp_path):
    # A random drop whose sensors die when their cell has burned 20 s: the coverage falls
    # death by death, from what wsan.coverage measures to the summary's end.
    text = (ROOT / "configs" / "random-drop.toml").read_text()
    text = text.replace("sample_period_s = 1.0", "sample_period_s = 1.0\nsurvive_burning_s = 20.0")
    text = text.replace("speed_mps = 1.0", "speed_mps = 0.2").replace("spread_s = 60.0", "spread_s = 10.0")
    start = wsan.coverage(text)
    sim = wsan.Sim(text, frames=False)
    o = sim.observe()
    assert o["sensors"].shape == (start["sensors"],) and o["sensors"].dtype == bool
    assert o["sensors"].all() and o["coverage"] == start["covered"]
    seen = [(int(o["sensors"].sum()), o["coverage"])]
    while sim.step():
        o = sim.observe()
        alive = int(o["sensors"].sum())
        if alive != seen[-1][0]:
            assert alive < seen[-1][0] and o["coverage"] <= seen[-1][1]
            seen.append((alive, o["coverage"]))
        # Each cell's flag is whether one of its sensors lives.
        cells = wsan.positions(text)[o["sensors"]] // 10.0
        assert o["sensors_alive"].sum() == len({(int(y), int(x)) for x, y in cells})
    s = sim.summary()
    assert len(seen) > 3, seen
    assert sim.observe()["coverage"] == s["coverage"]["end"] == seen[-1][1] < start["covered"]
    # A scenario that names no deployment has no coverage to watch; its sensors are its cells'.
    grid = wsan.Sim(PAPER).observe()
    assert grid["coverage"] is None
    assert (grid["sensors"] == grid["sensors_alive"].ravel()).all()


def test_bad_arguments_fail_in_pythons_words():
    with pytest.raises(TypeError):
        wsan.Sim(42)
    with pytest.raises(wsan.ScenarioError, match="no_such"):
        wsan.Sim("no_such.toml")
    sim = wsan.Sim(PAPER)
    with pytest.raises(ValueError):
        sim.run_until(-1.0)
    with pytest.raises(TypeError):
        sim.cost(0, 3)
    with pytest.raises(wsan.ScenarioError, match="not over"):
        sim.summary()


def test_ctrl_c_stops_a_long_run_between_instants_and_the_sim_goes_on():
    flood = ROOT / "configs" / "bench" / "flood-1000.toml"
    sim = wsan.Sim(flood, frames=False)
    threading.Timer(0.2, _thread.interrupt_main).start()
    started = time.monotonic()
    with pytest.raises(KeyboardInterrupt):
        sim.run_to_end()
    assert time.monotonic() - started < 1.5
    assert not sim.done
    sim.run_to_end()
    assert sim.summary() == wsan.Sim(flood, frames=False).run_to_end().summary()
