"""``num_envs`` ``FireDispatchEnv``s as one ``gymnasium.vector.VectorEnv``.

The envs' Sims run on as many host threads as the process has cores, env ``i``'s on host
``i`` mod their number; ``step`` hands each env's answer over as soon as it is read
(``Sim.turn_send``) and takes the turns in as they come (``Sim.turn_wait``), so the Sims run
on to their next decisions at the same time, and alongside the Python work of the step. Env by env it gives what a single ``FireDispatchEnv`` gives for the same seeds and
actions. Autoreset is ``NEXT_STEP``: the step after an env's episode ends resets it (its
action is ignored, its reward 0). ``seeds`` gives each env's first seed (default: 0, 1, …,
``num_envs - 1``); ``reset(seed=s)`` seeds env ``i`` with ``s + i``.
"""

from __future__ import annotations

import os
from typing import Any, Dict, List, Optional, Sequence, Tuple

import numpy as np
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from .. import _native
from . import FireDispatchEnv


def _cores() -> int:
    """The cores this process may run on."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not on Linux
        return max(1, os.cpu_count() or 1)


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
        # As many host threads as cores, env i's Sims on host i mod their number: a step
        # wakes a thread a core, each taking its envs' turns one after another.
        self._hosts = [_native.Host() for _ in range(min(num_envs, _cores()))]
        for i, env in enumerate(self.envs):
            env._host = self._hosts[i % len(self._hosts)]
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
        """The envs' infos as gymnasium's vector envs give them: each key an array over the
        envs (numbers and arrays stacked, anything else an object array) and ``_key`` the
        mask of the envs that have it. Built in one pass a key, not an env at a time."""
        n = self.num_envs
        keys: Dict[str, None] = dict.fromkeys(per_env[0])
        for info in per_env:
            if info.keys() != keys.keys():
                keys.update(dict.fromkeys(info))
        everyone_has = np.ones(n, dtype=bool)
        infos: Dict[str, Any] = {}
        for key in keys:
            everyone = all(key in info for info in per_env)
            if everyone:
                have = everyone_has.copy()
                present = [info[key] for info in per_env]
            else:
                have = np.fromiter((key in info for info in per_env), dtype=bool, count=n)
                present = [info[key] for info in per_env if key in info]
            first = present[0]
            kind = type(first)
            same = all(type(v) is kind for v in present)
            if same and kind is np.ndarray and all(v.shape == first.shape and v.dtype == first.dtype for v in present):
                if everyone:
                    infos[key] = np.stack(present)
                    infos["_" + key] = have
                    continue
                whole = np.zeros((n, *first.shape), dtype=first.dtype)
            elif same and key not in self._WHOLE and (kind in (int, float, bool) or issubclass(kind, np.number)):
                if everyone:
                    infos[key] = np.array(present, dtype=kind)
                    infos["_" + key] = have
                    continue
                whole = np.zeros(n, dtype=kind)
            else:
                whole = np.empty(n, dtype=object)
            for i, info in enumerate(per_env):
                if key in info:
                    whole[i] = info[key]
            infos[key] = whole
            infos["_" + key] = have
        return infos

    def _stack(self, items: List[Dict[str, np.ndarray]]) -> Dict[str, np.ndarray]:
        out = {}
        for key, space in self.single_observation_space.spaces.items():
            whole = np.empty((len(items), *space.shape), dtype=space.dtype)
            for i, o in enumerate(items):
                whole[i] = o[key]
            out[key] = whole
        return out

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
        # (env, whether a turn was sent): the envs whose step is taken in after the sends.
        waiting: List[Tuple[int, bool]] = []
        invalid = [0] * n
        # Each env's turn is sent as soon as its action is read, so its Sim runs while the
        # next actions are read and the earlier turns are taken in; then the envs that
        # ended open their next episodes and send their first turns.
        for i, env in enumerate(self.envs):
            if self._ended[i]:
                continue
            done, answer, bad = env._begin(actions[i])
            invalid[i] = bad
            if done is not None:
                results[i] = done
            elif answer is None:
                # The decision stays open: taken in once the turns are on their way.
                waiting.append((i, False))
            else:
                env._episode.sim._native.turn_send(answer, *env._weigh)
                waiting.append((i, True))
        for i in np.flatnonzero(self._ended).tolist():
            env = self.envs[i]
            env._open(None, wait=False)
            env._episode.sim._native.turn_send(None, *env._weigh)
            waiting.append((i, True))
        for i, sent in waiting:
            env = self.envs[i]
            if not sent:
                results[i] = env._end(None, invalid[i])
                continue
            turn = env._episode.sim._native.turn_wait()
            if self._ended[i]:
                o, info = env._opened(turn)
                results[i] = (o, 0.0, False, False, info)
            else:
                results[i] = env._end(turn, invalid[i])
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
