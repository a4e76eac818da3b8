"""wsan.env: the Gymnasium and PettingZoo environments over wsan.Sim."""

import json
import os
import time
from pathlib import Path

import numpy as np
import pytest

gymnasium = pytest.importorskip("gymnasium", reason='wsan.env needs the [env] extra')
pytest.importorskip("pettingzoo", reason='wsan.env needs the [env] extra')

import wsan  # noqa: E402
from wsan.sim import _decision_from_json  # noqa: E402
from wsan.env import FireDispatchEnv, parallel_env, policies, vector_env  # noqa: E402

ROOT = Path(__file__).resolve().parents[3]
LEARN = sorted((ROOT / "configs" / "learn").glob("*.toml"))
FLEET_3 = ROOT / "configs" / "learn" / "fleet-3.toml"


def play(env, policy, seed=None, rng=None):
    """One episode: the observations, rewards and the final info."""
    obs, info = env.reset(seed=seed)
    seen, rewards = [obs], []
    while True:
        action = policy(obs, info) if rng is None else policy(obs, info, rng)
        obs, reward, terminated, truncated, info = env.step(action)
        seen.append(obs)
        rewards.append(reward)
        if terminated or truncated:
            return seen, rewards, info, terminated


def as_policy(path, policy):
    return path.read_text().replace('policy = "external"', f'policy = "{policy}"')


def test_the_env_passes_gymnasiums_checker():
    from gymnasium.utils.env_checker import check_env

    env = FireDispatchEnv(FLEET_3)
    check_env(env, skip_render_check=True)
    env = gymnasium.make("wsan/FireDispatch-v0", scenario=str(FLEET_3), render_mode="ansi")
    env.reset(seed=1)
    assert "pending fires" in env.render()


def test_the_parallel_env_passes_pettingzoos_tests():
    from pettingzoo.test import parallel_api_test, parallel_seed_test

    parallel_api_test(parallel_env(FLEET_3), num_cycles=300)
    parallel_seed_test(lambda: parallel_env(FLEET_3))
    env = parallel_env(FLEET_3)
    env.reset(seed=3)
    assert env.agents == ["actor_0", "actor_1", "actor_2"]
    assert env.state().shape == env.state_space.shape


def test_same_seed_same_actions_same_episode_every_time():
    env = FireDispatchEnv(FLEET_3, reward="time")
    rng = np.random.default_rng(7)
    first = play(env, policies.random, seed=11, rng=rng)
    again = play(env, policies.random, seed=11, rng=np.random.default_rng(7))
    other = FireDispatchEnv(FLEET_3, reward="time", seed=11)
    third = play(other, policies.random, rng=np.random.default_rng(7))
    for a, b in ((first, again), (first, third)):
        assert len(a[0]) == len(b[0])
        assert all((x[k] == y[k]).all() for x, y in zip(a[0], b[0]) for k in x)
        assert a[1] == b[1] and a[2]["summary"] == b[2]["summary"]
    # Episodes after the first follow from the seed too.
    e1 = FireDispatchEnv(FLEET_3, seed=5)
    e2 = FireDispatchEnv(FLEET_3, seed=5)
    for _ in range(3):
        s1 = play(e1, policies.nearest)[2]["summary"]
        s2 = play(e2, policies.nearest)[2]["summary"]
        assert s1 == s2
    assert play(e1, policies.nearest, seed=5)[2]["summary"] == play(FireDispatchEnv(FLEET_3), policies.nearest, seed=5)[2]["summary"]


@pytest.mark.parametrize("config", LEARN, ids=lambda p: p.name)
def test_the_nearest_baseline_through_the_env_is_policy_nearest(config):
    # Enough rows for every fire that is ever pending: hidden fires cannot be given.
    env = FireDispatchEnv(config, max_fires=256)
    for seed in range(20):
        _, _, info, _ = play(env, policies.nearest, seed=seed)
        ours = info["summary"]
        theirs = wsan.run(as_policy(config, "nearest"), seed=seed)
        assert ours["fleet"].pop("policy") == "external"
        theirs["fleet"].pop("policy")
        assert ours == theirs, f"seed {seed}"


@pytest.mark.parametrize("reward", ["burned", "time"])
def test_rewards_add_up_to_what_burned(reward):
    env = FireDispatchEnv(FLEET_3, reward=reward)
    seen, rewards, info, terminated = play(env, policies.nearest, seed=2)
    f = info["summary"]["fire"]
    if reward == "burned":
        # Cells alight before the first decision are not the policy's doing.
        before = int(np.isin(seen[0]["cells"], (2, 3, 4)).sum())
        assert before - sum(rewards) == f["burned_cells"]
    else:
        assert sum(rewards) < 0
        # No cell burns longer than the run: the cell-seconds are bounded by it.
        assert -sum(rewards) <= f["burned_cells"] * info["summary"]["end_ns"] * 1e-9
    assert terminated == (f["burning_at_end"] == 0)


def test_the_vector_env_is_the_single_env_env_by_env_through_autoresets():
    n = 3
    v = vector_env(FLEET_3, n, max_fires=32)
    singles = [FireDispatchEnv(FLEET_3, max_fires=32) for _ in range(n)]
    obs, infos = v.reset(seed=20)
    state = [e.reset(seed=20 + i) for i, e in enumerate(singles)]
    ended = [False] * n
    resets = 0
    for _ in range(250):
        actions = []
        for i in range(n):
            so, sinfo = state[i][0], state[i][-1]
            assert all((obs[k][i] == so[k]).all() for k in so)
            actions.append(policies.nearest(so, sinfo))
        obs, rewards, terms, truncs, infos = v.step(np.stack(actions))
        for i in range(n):
            if ended[i]:
                state[i] = singles[i].reset()
                ended[i] = False
                resets += 1
                assert rewards[i] == 0.0
                continue
            so, r, te, tr, sinfo = singles[i].step(actions[i])
            assert (r, te, tr) == (rewards[i], terms[i], truncs[i])
            if te or tr:
                assert infos["summary"][i] == sinfo["summary"]
                ended[i] = True
            state[i] = (so, sinfo)
    assert resets >= 2, "autoresets were exercised"


def _threads() -> int:
    return len(os.listdir("/proc/self/task"))


@pytest.mark.skipif(not os.path.isdir("/proc/self/task"), reason="counts threads in /proc")
def test_the_vector_envs_sims_share_a_thread_a_core():
    cores = len(os.sched_getaffinity(0))
    before = _threads()
    v = vector_env(FLEET_3, 16, max_fires=8)
    v.reset(seed=0)
    for _ in range(20):
        v.step(np.zeros((16, v.envs[0].num_actors), dtype=np.int64))
    # The envs' probes' threads end once their Sims are dropped.
    deadline = time.monotonic() + 10
    while _threads() > before + cores and time.monotonic() < deadline:
        time.sleep(0.05)
    assert _threads() <= before + cores
    assert len({id(e._host) for e in v.envs}) == min(16, cores)
    v.close()


def test_random_actions_end_every_episode_with_a_sound_summary():
    env = FireDispatchEnv(FLEET_3, max_fires=8)
    rng = np.random.default_rng(3)
    for episode in range(200):
        obs, rewards, info, terminated = play(env, policies.random, seed=1000 + episode, rng=rng)
        s = info["summary"]
        f = s["fire"]
        assert f["extinguished_cells"] + f["burned_out_cells"] + f["burning_at_end"] == f["burned_cells"]
        assert sum(a["cells_put_out"] for a in s["actors"]) == f["extinguished_cells"]
        assert terminated == (f["burning_at_end"] == 0)
        assert all(r <= 0 for r in rewards)


def test_masked_and_impossible_actions_carry_on_and_are_counted():
    env = FireDispatchEnv(FLEET_3, max_fires=4)
    obs, info = env.reset(seed=1)
    masked = [i for i in range(4) if not obs["fire_mask"][i]]
    assert masked, "a fire slot is free at the first decision"
    obs, _, _, _, info = env.step(np.array([masked[0]] * 3))
    assert info["invalid_actions"] == 3
    with pytest.raises(ValueError, match="whole numbers"):
        env.step(np.array([99, 0, 0]))


def test_a_turn_on_its_way_keeps_the_sim_busy_until_it_is_collected():
    env = FireDispatchEnv(FLEET_3, max_fires=8)
    env.reset(seed=2)
    native = env.sim._native
    native.turn_send(None, 8)
    with pytest.raises(ValueError, match="already on its way"):
        native.turn_send(None, 8)
    with pytest.raises(ValueError, match="busy"):
        native.pending_decision()
    turn = native.turn_wait()
    assert len(turn) == 10
    with pytest.raises(ValueError, match="no turn was sent"):
        native.turn_wait()
    # Usable again; the turn's decision, built natively, is pending_decision()'s JSON read.
    assert turn[4] == _decision_from_json(native.pending_decision())
    assert list(turn[4]) == list(json.loads(native.pending_decision()))


def test_non_integral_or_misshapen_actions_are_refused():
    env = FireDispatchEnv(FLEET_3, max_fires=4)
    env.reset(seed=1)
    for bad in (np.array([0.5, 0, 0]), np.array([0, 0]), np.array([[0, 0, 0]]), np.array([-1, 0, 0]),
                np.array([np.nan, 0, 0]), np.array(["a", "b", "c"])):
        with pytest.raises(ValueError, match="whole numbers"):
            env.step(bad)
    env.step(np.array([4.0, 4.0, 4.0]))  # whole numbers as floats are whole numbers


def test_a_scenario_the_caller_does_not_dispatch_is_refused():
    with pytest.raises(wsan.ScenarioError, match="external"):
        FireDispatchEnv(as_policy(FLEET_3, "nearest"))


def test_rgb_render_is_the_sims_frame():
    env = FireDispatchEnv(FLEET_3, render_mode="rgb_array")
    env.reset(seed=4)
    picture = env.render()
    assert picture.ndim == 3 and picture.shape[2] == 3 and picture.dtype == np.uint8


def test_the_hungarian_baseline_finds_the_least_cost_assignment():
    import itertools

    rng = np.random.default_rng(9)
    for _ in range(200):
        actors, fires, mf = 3, int(rng.integers(1, 7)), 8
        costs = np.full((actors, mf), np.inf)
        costs[:, :fires] = rng.integers(1, 20, (actors, fires))
        costs[rng.random((actors, mf)) < 0.2] = np.inf
        obs = {"actors": np.zeros((actors, 6), np.float32), "fire_mask": np.array([1] * fires + [0] * (mf - fires))}
        d = {"actors": [{"index": j, "available": True, "out": False} for j in range(actors)]}
        action = policies.hungarian(obs, {"decision": d, "costs": costs})
        got = [(j, int(a)) for j, a in enumerate(action) if a < mf]
        assert len({i for _, i in got}) == len(got)
        # Brute force: every injective partial assignment.
        best = None
        for pick in itertools.product(*[[None] + list(range(fires))] * actors):
            taken = [i for i in pick if i is not None]
            if len(taken) != len(set(taken)) or any(i is not None and not np.isfinite(costs[j][i]) for j, i in enumerate(pick)):
                continue
            key = (-len(taken), sum(costs[j][i] for j, i in enumerate(pick) if i is not None))
            best = key if best is None or key < best else best
        assert (-len(got), sum(costs[j][i] for j, i in got)) == best
