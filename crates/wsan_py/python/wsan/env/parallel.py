"""``FireDispatchEnv`` as a PettingZoo ``ParallelEnv``: one agent per actor.

Agents are ``actor_0`` … ``actor_{n-1}``. Each sees the shared observation of
``FireDispatchEnv`` with ``me``, its own row of ``actors``, and acts with
``Discrete(max_fires + 2)``: the row of ``fires`` it goes to, ``max_fires`` (carry on) or
``max_fires + 1`` (go home). Every agent gets the same reward, the team's. ``state()`` is
the global view: ``cells``, ``actors``, ``fires`` and ``fire_mask`` flattened into one
float32 vector. An actor that breaks down leaves the agents (terminated that step); all
leave when the episode ends.
"""

from __future__ import annotations

from typing import Any, Dict, Optional

import numpy as np

try:
    from pettingzoo import ParallelEnv
except ImportError:  # pragma: no cover - says what to install
    raise ImportError('wsan.env.parallel_env needs pettingzoo: pip install "./crates/wsan_py[env]"') from None
from gymnasium import spaces

from . import FireDispatchEnv


class FireDispatchParallelEnv(ParallelEnv):
    """One agent per actor over ``FireDispatchEnv`` (see the module's documentation)."""

    metadata = {"name": "wsan_fire_dispatch_v0", "render_modes": ["rgb_array", "ansi"], "is_parallelizable": True}

    def __init__(self, scenario, **kwargs) -> None:
        self.env = FireDispatchEnv(scenario, **kwargs)
        self.render_mode = self.env.render_mode
        n = self.env.num_actors
        self.possible_agents = [f"actor_{i}" for i in range(n)]
        self.agents = []
        shared = self.env.observation_space
        self._obs_space = spaces.Dict(
            dict(shared.spaces, me=spaces.Box(-1.0, float(np.finfo(np.float32).max), (6,), dtype=np.float32))
        )
        self._act_space = spaces.Discrete(self.env.max_fires + 2)
        rows, cols = shared["cells"].shape
        mf = self.env.max_fires
        size = rows * cols + n * 6 + mf * 3 + mf
        self.state_space = spaces.Box(-1.0, float(np.finfo(np.float32).max), (size,), dtype=np.float32)
        self._obs: Optional[Dict[str, np.ndarray]] = None

    def observation_space(self, agent: str):
        return self._obs_space

    def action_space(self, agent: str):
        return self._act_space

    def _split(self, obs: Dict[str, np.ndarray]) -> Dict[str, Dict[str, np.ndarray]]:
        out = {}
        for a in self.agents:
            i = int(a.split("_")[1])
            out[a] = dict(obs, me=obs["actors"][i].copy())
        return out

    def reset(self, seed: Optional[int] = None, options: Optional[dict] = None):
        obs, info = self.env.reset(seed=seed, options=options)
        self._obs = obs
        self.agents = [a for i, a in enumerate(self.possible_agents) if obs["actors"][i][4] == 0]
        if self.env.sim.done:
            self.agents = []
        return self._split(obs), {a: dict(info) for a in self.agents}

    def step(self, actions: Dict[str, Any]):
        mf = self.env.max_fires
        action = np.full(self.env.num_actors, mf, dtype=np.int64)
        for a, act in actions.items():
            if a not in self.agents:
                raise ValueError(f"{a} is not one of the live agents ({', '.join(self.agents)})")
            action[int(a.split("_")[1])] = int(act)
        obs, reward, terminated, truncated, info = self.env.step(action)
        self._obs = obs
        live = list(self.agents)
        observations = {a: dict(obs, me=obs["actors"][int(a.split("_")[1])].copy()) for a in live}
        rewards = {a: reward for a in live}
        broken = {a: bool(obs["actors"][int(a.split("_")[1])][4]) for a in live}
        terminations = {a: terminated or broken[a] for a in live}
        truncations = {a: truncated for a in live}
        infos = {a: dict(info) for a in live}
        self.agents = [a for a in live if not (terminations[a] or truncations[a])]
        return observations, rewards, terminations, truncations, infos

    def state(self) -> np.ndarray:
        o = self._obs
        if o is None:
            raise RuntimeError("call reset() before state()")
        return np.concatenate(
            [o["cells"].ravel(), o["actors"].ravel(), o["fires"].ravel(), o["fire_mask"].ravel()]
        ).astype(np.float32)

    def render(self):
        return self.env.render()

    def close(self) -> None:
        self.env.close()
