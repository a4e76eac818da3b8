"""``num_envs`` ``FireDispatchEnv``s as one ``gymnasium.vector.VectorEnv``.

Each env's Sim runs on its own thread; ``step`` hands every env's answer over in one native
call (``wsan._native.turn_many``) and the Sims run on to their next decisions at the same
time. Env by env it gives what a single ``FireDispatchEnv`` gives for the same seeds and
actions. Autoreset is ``NEXT_STEP``: the step after an env's episode ends resets it (its
action is ignored, its reward 0). ``seeds`` gives each env's first seed (default: 0, 1, …,
``num_envs - 1``); ``reset(seed=s)`` seeds env ``i`` with ``s + i``.
"""

from __future__ import annotations

from typing import Any, Dict, List, Optional, Sequence

import numpy as np
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space, concatenate, create_empty_array

from .. import _native
from . import FireDispatchEnv


class FireDispatchVectorEnv(VectorEnv):
    """Vectorised ``FireDispatchEnv`` (see the module's documentation)."""

    def __init__(self, scenario, num_envs: int, *, seeds: Optional[Sequence[int]] = None, **kwargs) -> None:
        if isinstance(num_envs, bool) or not isinstance(num_envs, int) or num_envs < 1:
            raise ValueError(f"num_envs must be a whole number from 1, not {num_envs!r}")
        if seeds is not None and len(seeds) != num_envs:
            raise ValueError(f"seeds must give one seed per env ({num_envs}), not {len(seeds)}")
        self.num_envs = num_envs
        seeds = list(range(num_envs)) if seeds is None else [int(s) for s in seeds]
        self.envs: List[FireDispatchEnv] = [
            FireDispatchEnv(scenario, seed=seeds[i], **kwargs) for i in range(num_envs)
        ]
        first = self.envs[0]
        self.single_observation_space = first.observation_space
        self.single_action_space = first.action_space
        self.observation_space = batch_space(self.single_observation_space, num_envs)
        self.action_space = batch_space(self.single_action_space, num_envs)
        self.metadata = {"autoreset_mode": AutoresetMode.NEXT_STEP, "render_modes": ["rgb_array", "ansi"]}
        self.render_mode = first.render_mode
        self._seeds = seeds
        self._ended = np.zeros(num_envs, dtype=bool)

    #: Info entries kept whole, one object per env (None where an env has none).
    _WHOLE = ("decision", "reasons", "summary")

    def _infos(self, per_env: List[Dict[str, Any]]) -> Dict[str, Any]:
        infos: Dict[str, Any] = {}
        for i, info in enumerate(per_env):
            rest = {k: v for k, v in info.items() if k not in self._WHOLE}
            infos = self._add_info(infos, rest, i)
        for key in self._WHOLE:
            have = np.array([key in info for info in per_env])
            if have.any():
                whole = np.empty(self.num_envs, dtype=object)
                for i, info in enumerate(per_env):
                    whole[i] = info.get(key)
                infos[key] = whole
                infos["_" + key] = have
        return infos

    def _stack(self, items: List[Dict[str, np.ndarray]]):
        out = create_empty_array(self.single_observation_space, n=self.num_envs)
        return concatenate(self.single_observation_space, items, out)

    def reset(self, *, seed=None, options: Optional[dict] = None):
        if seed is None:
            seeds: List[Optional[int]] = [None] * self.num_envs
        elif isinstance(seed, int):
            seeds = [seed + i for i in range(self.num_envs)]
        else:
            seeds = list(seed)
        obs, per_env = [], []
        for env, s in zip(self.envs, seeds):
            o, info = env.reset(seed=s, options=options)
            obs.append(o)
            per_env.append(info)
        self._ended[:] = False
        return self._stack(obs), self._infos(per_env)

    def step(self, actions):
        actions = np.asarray(actions)
        n = self.num_envs
        results: List[Any] = [None] * n
        waiting: List[int] = []
        answers: List[Optional[list]] = []
        invalid = [0] * n
        for i, env in enumerate(self.envs):
            if self._ended[i]:
                o, info = env.reset()
                results[i] = (o, 0.0, False, False, info)
                continue
            done, answer, bad = env._begin(actions[i])
            if done is not None:
                results[i] = done
            elif answer is None:
                results[i] = env._end(None, bad)
            else:
                waiting.append(i)
                answers.append(answer)
                invalid[i] = bad
        if waiting:
            turns = _native.turn_many(
                [self.envs[i]._episode.sim._native for i in waiting], answers, self.envs[0].max_fires
            )
            for i, turn in zip(waiting, turns):
                results[i] = self.envs[i]._end(turn, invalid[i])
        obs, per_env = [], []
        rewards = np.zeros(n, dtype=np.float64)
        terminations = np.zeros(n, dtype=bool)
        truncations = np.zeros(n, dtype=bool)
        for i, (o, r, term, trunc, info) in enumerate(results):
            obs.append(o)
            rewards[i], terminations[i], truncations[i] = r, term, trunc
            per_env.append(info)
        self._ended = terminations | truncations
        return self._stack(obs), rewards, terminations, truncations, self._infos(per_env)

    def render(self):
        return tuple(env.render() for env in self.envs)

    def close_extras(self, **kwargs) -> None:
        for env in self.envs:
            env.close()
