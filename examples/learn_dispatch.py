"""Train a dispatch policy with stable-baselines3 (PPO) on wsan.env.vector_env and print its
row of the README's table beside the baselines: burned cells and the time until every fire
is out, mean with a 95% interval over seeds 0-99 (the seeds the baselines are measured on;
training draws its seeds from 10 000 up, so no evaluation seed is trained on).

    pip install "./crates/wsan_py[env]" stable-baselines3     # stable-baselines3 brings torch
    python examples/learn_dispatch.py [--scenario configs/learn/fleet-3.toml]
                                      [--timesteps 200000] [--envs 8] [--seeds 100]

Not run by CI (it needs torch). The observation is the environment's own; the policy is
stable-baselines3's MultiInputPolicy behind VecNormalize (the cells, actors and fires and the rewards
scaled by running statistics, frozen for the evaluation). The action is MultiDiscrete, one choice
per actor; a choice naming a masked fire is carried out as "carry on", so the policy learns
the mask from the reward.
"""

import argparse
import time
from pathlib import Path

import numpy as np

try:
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import VecEnv, VecNormalize
except ImportError:  # pragma: no cover - says what to install
    raise SystemExit("this example needs stable-baselines3 (and torch): pip install stable-baselines3") from None

from wsan.env import FireDispatchEnv, vector_env

from learn_baselines import mean_ci

ROOT = Path(__file__).resolve().parents[1]
MAX_FIRES = 64


class WsanVecEnv(VecEnv):
    """wsan's vector_env in stable-baselines3's terms. stable-baselines3 resets an env in the
    step its episode ends (the step returns the new episode's first observation and keeps the
    last one in ``info["terminal_observation"]``); wsan's vector_env resets it on the next
    step, so this resets the ended envs at once, on the env itself."""

    def __init__(self, scenario, num_envs: int, first_seed: int) -> None:
        self.v = vector_env(scenario, num_envs, seeds=[first_seed + i for i in range(num_envs)],
                            max_fires=MAX_FIRES)
        self.next_seed = first_seed + num_envs
        super().__init__(num_envs, self.v.single_observation_space, self.v.single_action_space)
        self.actions = None

    def _split(self, obs):
        return {k: np.array(obs[k]) for k in obs}

    def reset(self):
        obs, _ = self.v.reset(seed=self.next_seed)
        self.next_seed += self.num_envs
        return self._split(obs)

    def step_async(self, actions) -> None:
        self.actions = np.asarray(actions)

    def step_wait(self):
        obs, rewards, term, trunc, infos = self.v.step(self.actions)
        obs = self._split(obs)
        dones = term | trunc
        out = [{} for _ in range(self.num_envs)]
        for i in np.flatnonzero(dones):
            out[i]["terminal_observation"] = {k: obs[k][i].copy() for k in obs}
            out[i]["TimeLimit.truncated"] = bool(trunc[i] and not term[i])
            first, _ = self.v.envs[i].reset(seed=self.next_seed)
            self.next_seed += 1
            for k in obs:
                obs[k][i] = first[k]
        self.v._ended[:] = False  # reset here, not on the vector env's next step
        return obs, rewards.astype(np.float32), dones, out

    def close(self) -> None:
        self.v.close()

    def get_attr(self, attr_name, indices=None):
        return [getattr(e, attr_name) for e in self._envs(indices)]

    def set_attr(self, attr_name, value, indices=None) -> None:
        for e in self._envs(indices):
            setattr(e, attr_name, value)

    def env_method(self, method_name, *args, indices=None, **kwargs):
        return [getattr(e, method_name)(*args, **kwargs) for e in self._envs(indices)]

    def env_is_wrapped(self, wrapper_class, indices=None):
        return [False for _ in self._envs(indices)]

    def _envs(self, indices):
        if indices is None:
            return self.v.envs
        if isinstance(indices, int):
            indices = [indices]
        return [self.v.envs[i] for i in indices]


def evaluate(model, norm: VecNormalize, scenario, seeds: int):
    env = FireDispatchEnv(scenario, max_fires=MAX_FIRES)
    burned, times, never = [], [], 0
    for seed in range(seeds):
        obs, info = env.reset(seed=seed)
        while True:
            batch = {k: v[None] for k, v in obs.items()}
            action, _ = model.predict(norm.normalize_obs(batch), deterministic=True)
            obs, _, terminated, truncated, info = env.step(action[0])
            if terminated or truncated:
                s = info["summary"]
                burned.append(s["fire"]["burned_cells"])
                out = s["fleet"]["all_out_ns"]
                if out is None:
                    never += 1
                else:
                    times.append(out * 1e-9)
                break
    return burned, times, never


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--scenario", type=Path, default=ROOT / "configs" / "learn" / "fleet-3.toml")
    p.add_argument("--timesteps", type=int, default=200_000)
    p.add_argument("--envs", type=int, default=8)
    p.add_argument("--seeds", type=int, default=100)
    p.add_argument("--train-seed", type=int, default=0)
    a = p.parse_args()

    venv = VecNormalize(WsanVecEnv(a.scenario, a.envs, first_seed=10_000), norm_obs=True, norm_reward=True,
                        norm_obs_keys=["cells", "actors", "fires"])
    model = PPO("MultiInputPolicy", venv, n_steps=256, batch_size=256, learning_rate=3e-4,
                ent_coef=0.01, seed=a.train_seed, verbose=0, device="cpu")
    t = time.perf_counter()
    model.learn(total_timesteps=a.timesteps)
    trained = time.perf_counter() - t
    venv.training = False
    burned, times, never = evaluate(model, venv, a.scenario, a.seeds)
    bm, bc = mean_ci(burned)
    tm, tc = mean_ci(times) if len(times) > 1 else (float("nan"), float("nan"))
    print(f"trained {a.timesteps} decisions on {a.envs} envs in {trained:.0f} s")
    print("| scenario | policy | burned cells | all out (s) | runs never all out |")
    print("|---|---|---|---|---|")
    print(f"| `{a.scenario.name}` | PPO ({a.timesteps} decisions) | {bm:.1f} ± {bc:.1f} | {tm:.0f} ± {tc:.0f} | {never} |")


if __name__ == "__main__":
    main()
