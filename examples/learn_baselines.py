"""The baselines of wsan.env on the shipped learning scenarios (configs/learn/): burned
cells and the time until every fire is out, mean with a 95% interval over seeds.

    pip install "./crates/wsan_py[env]"
    python examples/learn_baselines.py --seeds 100

Prints a Markdown table (the README's). Random actions draw from one generator seeded 0.
"""

import argparse
import math
import statistics
from pathlib import Path

import numpy as np

from wsan.env import FireDispatchEnv, policies

ROOT = Path(__file__).resolve().parents[1]

# Student's t quantile (0.975) for n - 1 degrees of freedom, n ≥ 2, from a short table.
_T = {1: 12.706, 2: 4.303, 3: 3.182, 4: 2.776, 5: 2.571, 9: 2.262, 19: 2.093, 29: 2.045,
      49: 2.010, 99: 1.984}


def t975(df: int) -> float:
    if df in _T:
        return _T[df]
    return 1.96 + 2.4 / df  # close enough beyond the table, and above 1.96


def mean_ci(xs):
    m = statistics.fmean(xs)
    if len(xs) < 2:
        return m, float("nan")
    return m, t975(len(xs) - 1) * statistics.stdev(xs) / math.sqrt(len(xs))


def episode(env, policy, seed, rng):
    obs, info = env.reset(seed=seed)
    while True:
        action = policy(obs, info, rng) if policy is policies.random else policy(obs, info)
        obs, _, terminated, truncated, info = env.step(action)
        if terminated or truncated:
            s = info["summary"]
            out = s["fleet"]["all_out_ns"]
            return s["fire"]["burned_cells"], (None if out is None else out * 1e-9)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--seeds", type=int, default=100)
    a = p.parse_args()
    print("| scenario | policy | burned cells | all out (s) | runs never all out |")
    print("|---|---|---|---|---|", flush=True)
    for config in sorted((ROOT / "configs" / "learn").glob("*.toml")):
        env = FireDispatchEnv(config, max_fires=64)
        for name in ("random", "nearest", "hungarian"):
            rng = np.random.default_rng(0)
            burned, times, never = [], [], 0
            for seed in range(a.seeds):
                b, t = episode(env, getattr(policies, name), seed, rng)
                burned.append(b)
                if t is None:
                    never += 1
                else:
                    times.append(t)
            bm, bc = mean_ci(burned)
            tm, tc = mean_ci(times) if times else (float("nan"), float("nan"))
            print(f"| `{config.name}` | `{name}` | {bm:.1f} ± {bc:.1f} | {tm:.0f} ± {tc:.0f} | {never} |", flush=True)


if __name__ == "__main__":
    main()
