"""What wsan.env costs, on configs/learn/fleet-3.toml with the nearest baseline:

1. an episode through FireDispatchEnv against the same scenario run with the built-in
   policy = "nearest" (wsan.run): median wall time of each over the seeds, and the ratio;
2. decisions per second of vector_env with 16 envs against 16 single envs stepped in a
   Python loop, the same seeds and actions; `--repeat` pairs of the two, taken in turn, and
   the median of the pairs' ratios.

    pip install "./crates/wsan_py[env]"     # the release build
    python scripts/bench-env.py [--seeds 20] [--steps 2000] [--repeat 5]
"""

import argparse
import statistics
import time
from pathlib import Path

import numpy as np

import wsan
from wsan.env import FireDispatchEnv, policies, vector_env

ROOT = Path(__file__).resolve().parents[1]
CONFIG = ROOT / "configs" / "learn" / "fleet-3.toml"


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--seeds", type=int, default=20)
    p.add_argument("--steps", type=int, default=2000)
    p.add_argument("--repeat", type=int, default=5, help="loop/vector pairs, taken in turn")
    a = p.parse_args()
    built_in = CONFIG.read_text().replace('policy = "external"', 'policy = "nearest"')
    env = FireDispatchEnv(CONFIG, max_fires=64)
    through, alone = [], []
    for seed in range(a.seeds):
        t = time.perf_counter()
        obs, info = env.reset(seed=seed)
        done = False
        while not done:
            obs, _, te, tr, info = env.step(policies.nearest(obs, info))
            done = te or tr
        through.append(time.perf_counter() - t)
        t = time.perf_counter()
        wsan.run(built_in, seed=seed)
        alone.append(time.perf_counter() - t)
    mt, ma = statistics.median(through), statistics.median(alone)
    print(f"episode through the env: median {mt * 1e3:.1f} ms; wsan.run with policy nearest: "
          f"median {ma * 1e3:.1f} ms; ratio {mt / ma:.2f}")

    n = 16
    loops, vecs = [], []
    # The loop and the vector env take turns, so that a noisy machine slows both alike.
    for _ in range(a.repeat):
        singles = [FireDispatchEnv(CONFIG, max_fires=64) for _ in range(n)]
        state = [e.reset(seed=i) for i, e in enumerate(singles)]
        t = time.perf_counter()
        for _ in range(a.steps // n):
            for i, e in enumerate(singles):
                obs, info = state[i][0], state[i][-1]
                obs, _, te, tr, info = e.step(policies.nearest(obs, info))
                state[i] = e.reset() if te or tr else (obs, info)
        loops.append((a.steps // n) * n / (time.perf_counter() - t))
        v = vector_env(CONFIG, n, max_fires=64)
        obs, infos = v.reset(seed=0)
        t = time.perf_counter()
        for _ in range(a.steps // n):
            actions = np.stack([
                policies.nearest({k: obs[k][i] for k in obs},
                                 {"decision": infos["decision"][i], "costs": infos["costs"][i]})
                for i in range(n)
            ])
            obs, _, _, _, infos = v.step(actions)
        vecs.append((a.steps // n) * n / (time.perf_counter() - t))
    ratios = [v / l for v, l in zip(vecs, loops)]
    print(f"16 single envs in a loop: median {statistics.median(loops):.0f} decisions/s; "
          f"vector_env(16): median {statistics.median(vecs):.0f} decisions/s; "
          f"ratio median {statistics.median(ratios):.2f} ({min(ratios):.2f}-{max(ratios):.2f} over {a.repeat})")

if __name__ == "__main__":
    main()
