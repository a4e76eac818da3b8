"""Learn who fights which fire: Gymnasium and PettingZoo environments on ``wsan.Sim``.

Install with ``pip install "./crates/wsan_py[env]"`` (gymnasium and pettingzoo).

- ``FireDispatchEnv(scenario, *, seed=None, reward="burned", max_fires=16,
  render_mode=None, max_decisions=100_000)``: a ``gymnasium.Env``, registered as
  ``wsan/FireDispatch-v0``. The scenario's dispatcher must be the caller
  (``[dispatch] policy = "external"``); one step is one of its decisions.
- ``parallel_env(scenario, ...)``: the same as a PettingZoo ``ParallelEnv``, one agent per
  actor.
- ``vector_env(scenario, num_envs, *, seeds=None, ...)``: a ``gymnasium.vector.VectorEnv``
  whose ``step`` steps every Sim at once, each on its own thread.

The observation is a dict:

- ``cells``: rows × cols uint8, each cell's code (``wsan.CELL_CODES``; cell (r, c) is
  ``cells[r - 1, c - 1]``);
- ``actors``: float32, one row per actor: row, col, what it is doing (``wsan.ACTOR_DOING``),
  cells of water left (−1: unlimited), broken down (0/1), idle (0/1);
- ``fires``: float32, ``max_fires`` × 3: row, col and seconds since first heard of each
  pending fire (heard, still burning, nobody putting it out), in cell order; zero rows
  beyond them. Fires beyond ``max_fires`` are not shown (nor can they be chosen);
- ``fire_mask``: ``MultiBinary(max_fires)``, 1 where a row of ``fires`` is a pending fire.

The action is ``MultiDiscrete([max_fires + 2] * actors)``: for each actor the row of
``fires`` it is sent to (the fire joins its queue), or ``max_fires`` (carry on), or
``max_fires + 1`` (go home). An action naming a masked row, a fire the actor cannot reach,
or sending an actor out of action, is carried out as "carry on" and counted in
``info["invalid_actions"]``.

An action that sends an actor to a fire while other pending fires are left unassigned
keeps the decision open: the next observation is the same instant (reward 0), the fires
given are no longer pending and their actors count as busy, so an actor can be given
several fires at one instant. An action that sends nobody to a fire, or leaves no pending
fire unassigned, closes the decision: its orders are carried out and the run goes on to the
next decision.

Rewards: ``"burned"`` is minus the cells that caught fire since the last step;
``"time"`` is minus the burning cell-seconds since the last step. ``terminated`` when the
run is over with no cell burning; ``truncated`` when it is over with cells still burning
(``run.until_s``) or after ``max_decisions`` steps. ``info`` carries ``time_s``,
``reasons`` (the decision's reasons, as ``Sim.pending_decision`` gives them),
``decision`` (the whole decision), ``costs`` (actors × ``max_fires`` float64: each actor's
plan cost to each shown fire in cells, ``inf`` where it has no way or is out),
``invalid_actions`` and, at the end, ``summary``.
"""

from __future__ import annotations

import math
from typing import Any, Dict, List, Mapping, Optional, Tuple, Union

import numpy as np

try:
    import gymnasium
    from gymnasium import spaces
except ImportError:  # pragma: no cover - says what to install
    raise ImportError(
        'wsan.env needs gymnasium (and pettingzoo for parallel_env): pip install "./crates/wsan_py[env]"'
    ) from None

from .. import _native
from ..sim import ScenarioError, Sim

__all__ = ["FireDispatchEnv", "parallel_env", "vector_env", "REWARDS"]

#: The reward kinds.
REWARDS = ("burned", "time")

#: Plan costs are fixed point, 10⁹ per cell.
_COST_UNIT = 1e9

#: The bound of what has none (water, seconds): the largest float32.
_BIG = float(np.finfo(np.float32).max)


class _Episode:
    """One Sim in the environment's terms: turns in, observations, rewards and infos out."""

    def __init__(self, scenario, seed: Optional[int], max_fires: int, frames: bool, host=None, wait: bool = True) -> None:
        # Not waiting for the host (a vector env's autoreset): the opening is taken in with
        # the first turn, and the scenario is the one the env's first episode opened.
        self.sim = Sim(scenario, seed=seed, frames=frames, _host=host, _wait=wait)
        if wait and not self.sim._native.external:
            raise ScenarioError(
                'an environment needs the caller to dispatch: set [dispatch] policy = "external"'
            )
        self.max_fires = max_fires
        self.decisions = 0
        self.last = None
        self.ignited = 0
        self.burning_cell_s = 0.0

    def take(self, turn) -> Tuple[Dict[str, np.ndarray], Dict[str, Any], float, float]:
        """Reads one turn: the observation, the info and the two rewards since the last."""
        invalid, rows, cols, cells, d, costs, ignited, burning, cell_s, env = turn
        env_actors, env_fires, env_mask, env_costs, env_all = env
        n, mf = len(env_actors) // 24, self.max_fires
        self.raw = {
            "cells": np.frombuffer(cells, dtype=np.uint8).reshape(rows, cols).copy(),
            "decision": d,
            "costs": _cost_matrix(costs, n),
            "now_ns": self.sim.now_ns,
            "invalid": int(invalid),
            # The observation of the decision as it came, built natively.
            "obs_actors": np.frombuffer(env_actors, dtype="<f4").reshape(n, 6),
            "obs_fires": np.frombuffer(env_fires, dtype="<f4").reshape(mf, 3),
            "obs_mask": np.frombuffer(env_mask, dtype=np.int8),
            "obs_costs": np.frombuffer(env_costs, dtype="<f8").reshape(n, mf),
            # Every fire of the decision: row, col, when heard (ns).
            "all_fires": np.frombuffer(env_all, dtype="<i8").reshape(-1, 3),
        }
        self.given: List[Tuple[int, str, int, int]] = []
        burned = -(ignited - self.ignited)
        time = -(cell_s - self.burning_cell_s)
        self.ignited, self.burning_cell_s, self.burning = ignited, cell_s, burning
        obs, info = self.view()
        return obs, info, float(burned), float(time)

    def view(self) -> Tuple[Dict[str, np.ndarray], Dict[str, Any]]:
        """The observation and info of the decision as it stands: the fires already given
        in it (an open decision) are no longer pending, their actors busy."""
        raw = self.raw
        d = raw["decision"]
        given_cells = {(o[2], o[3]) for o in self.given if o[1] == "fire"}
        if given_cells:
            obs, view, cost = self._open_view(given_cells)
        else:
            obs = {
                "cells": raw["cells"],
                "actors": raw["obs_actors"].copy(),
                "fires": raw["obs_fires"].copy(),
                "fire_mask": raw["obs_mask"].copy(),
            }
            view = None if d is None else dict(d, fires=d["fires"][:self.max_fires])
            cost = raw["obs_costs"].copy()
        info = {
            "time_s": raw["now_ns"] * 1e-9,
            "reasons": [] if view is None else view["reasons"],
            "decision": view,
            "costs": cost,
            "invalid_actions": raw["invalid"],
        }
        self.last = (obs, view)
        return obs, info

    def _open_view(self, given_cells):
        """The observation, decision and costs of an open decision: the fires given in it
        left out, their actors busy."""
        raw = self.raw
        d = raw["decision"]
        mf = self.max_fires
        given_actors = {o[0] for o in self.given if o[1] == "fire"}
        obs_actors = raw["obs_actors"].copy()
        for j in given_actors:
            obs_actors[j, 5] = 0
        n = len(obs_actors)
        obs_fires = np.zeros((mf, 3), dtype=np.float32)
        mask = np.zeros(mf, dtype=np.int8)
        cost = np.empty((n, mf), dtype=np.float64)
        cost.fill(np.inf)
        fires = d["fires"]
        keep = [i for i, f in enumerate(fires[:mf + len(given_cells)]) if f["cell"] not in given_cells][:mf]
        k = len(keep)
        if k:
            if "all_shown" not in raw:
                # Every fire of the decision as a row of `fires` (row, col, seconds since).
                all_fires = raw["all_fires"]
                shown = np.empty((len(all_fires), 3), dtype=np.float32)
                shown[:, :2] = all_fires[:, :2]
                shown[:, 2] = (np.int64(raw["now_ns"]) - all_fires[:, 2]) * 1e-9
                raw["all_shown"] = shown
            idx = np.array(keep, dtype=np.intp)
            obs_fires[:k] = raw["all_shown"].take(idx, axis=0)
            mask[:k] = 1
            if keep[-1] >= raw["costs"].shape[1]:
                self._weigh_to(keep[-1] + 1)
            cost[:, :k] = raw["costs"].take(idx, axis=1)
        view = {
            "actors": [dict(a, busy=True) if a["index"] in given_actors else a for a in d["actors"]],
            "at_ns": d["at_ns"],
            "fires": [fires[i] for i in keep],
            "reasons": [r for r in d["reasons"] if r.get("cell") not in given_cells],
        }
        obs = {"cells": raw["cells"], "actors": obs_actors, "fires": obs_fires, "fire_mask": mask}
        return obs, view, cost

    def _weigh_to(self, count: int) -> None:
        """Weighs the decision's first `count` fires (an open decision shows fires past
        those its turn weighed), each once."""
        raw = self.raw
        d = raw["decision"]
        have = raw["costs"].shape[1]
        more = np.full((len(d["actors"]), count - have), np.inf)
        cells = [d["fires"][i]["cell"] for i in range(have, count)]
        for j, a in enumerate(d["actors"]):
            if a["out"]:
                continue
            for i, c in enumerate(self.sim._native.costs(j, cells)):
                if c is not None:
                    more[j, i] = c / _COST_UNIT
        raw["costs"] = np.concatenate([raw["costs"].reshape(len(d["actors"]), have), more], axis=1)

    def orders(self, action) -> Tuple[List[Tuple[int, str, int, int]], int]:
        """An action as orders, and how many of its entries named a masked row."""
        obs, view = self.last
        mf = self.max_fires
        # The shown fires are the view's, row by row (the mask is theirs).
        shown = [] if view is None else view["fires"]
        orders: List[Tuple[int, str, int, int]] = []
        invalid = 0
        for actor, a in enumerate(np.asarray(action).reshape(-1).tolist()):
            a = int(a)
            if a < mf:
                if a < len(shown):
                    row, col = shown[a]["cell"]
                    orders.append((actor, "fire", row, col))
                else:
                    invalid += 1
            elif a == mf + 1:
                orders.append((actor, "home", 0, 0))
        return orders, invalid

    def prepare(self, action) -> Tuple[Optional[list], int]:
        """Takes an action in: either the decision stays open (it sent an actor to a fire
        while others are left unassigned: `None`) or the answer to carry out, all of this
        decision's orders; and how many entries named a masked row."""
        orders, invalid = self.orders(action)
        self.given.extend(orders)
        gave = any(o[1] == "fire" for o in orders)
        d = self.raw["decision"]
        if gave and d is not None:
            given_cells = {(o[2], o[3]) for o in self.given if o[1] == "fire"}
            if any(f["cell"] not in given_cells for f in d["fires"]):
                return None, invalid
        order = {} if d is None else {f["cell"]: i for i, f in enumerate(d["fires"])}
        # Fires in the decision's order, as the dispatcher would give them.
        answer = sorted(self.given, key=lambda o: (o[1] != "fire", order.get((o[2], o[3]), 0)))
        return answer, invalid

    def ended(self) -> Tuple[bool, bool]:
        """(terminated, truncated) by the run alone."""
        if not self.sim.done:
            return False, False
        terminated = self.burning == 0
        return terminated, not terminated


def _valid_action(action: np.ndarray, actors: int, max_fires: int) -> bool:
    """Whether `action` is `actors` whole numbers from 0 to `max_fires + 1` (what the action
    space contains, checked without building a space's sample)."""
    if action.shape != (actors,) or action.dtype.kind not in "iuf":
        return False
    values = action.tolist()
    if action.dtype.kind == "f" and not all(math.isfinite(v) and v == math.floor(v) for v in values):
        return False
    return all(0 <= v <= max_fires + 1 for v in values)


def _cost_matrix(costs: bytes, actors: int) -> np.ndarray:
    """The native costs (actor by actor, fire by fire, float64 cells, inf for no way)."""
    m = np.frombuffer(costs, dtype="<f8")
    return m.reshape(actors, -1) if actors else m.reshape(0, 0)


def _check(reward: str, max_fires: int, render_mode: Optional[str], max_decisions: int) -> None:
    if reward not in REWARDS:
        raise ValueError(f"reward must be one of {', '.join(REWARDS)}, not {reward!r}")
    if isinstance(max_fires, bool) or not isinstance(max_fires, int) or not 1 <= max_fires <= 4096:
        raise ValueError(f"max_fires must be a whole number from 1 to 4096, not {max_fires!r}")
    if render_mode not in (None, "rgb_array", "ansi"):
        raise ValueError(f"render_mode must be None, 'rgb_array' or 'ansi', not {render_mode!r}")
    if isinstance(max_decisions, bool) or not isinstance(max_decisions, int) or max_decisions < 1:
        raise ValueError(f"max_decisions must be a whole number from 1, not {max_decisions!r}")


def _spaces(rows: int, cols: int, actors: int, max_fires: int):
    obs = spaces.Dict(
        {
            "cells": spaces.Box(0, 6, (rows, cols), dtype=np.uint8),
            "actors": spaces.Box(-1.0, _BIG, (actors, 6), dtype=np.float32),
            "fires": spaces.Box(0.0, _BIG, (max_fires, 3), dtype=np.float32),
            "fire_mask": spaces.MultiBinary(max_fires),
        }
    )
    act = spaces.MultiDiscrete([max_fires + 2] * actors)
    return obs, act


class FireDispatchEnv(gymnasium.Env):
    """Dispatch a fleet of actors to fires, one decision of ``policy = "external"`` a step
    (see the module's documentation for the spaces, rewards and info)."""

    metadata = {"render_modes": ["rgb_array", "ansi"], "render_fps": 4}

    def __init__(
        self,
        scenario: Union[str, Mapping[str, Any]],
        *,
        seed: Optional[int] = None,
        reward: str = "burned",
        max_fires: int = 16,
        render_mode: Optional[str] = None,
        max_decisions: int = 100_000,
    ) -> None:
        _check(reward, max_fires, render_mode, max_decisions)
        self.scenario = scenario
        self.reward_kind = reward
        self.max_fires = max_fires
        self.render_mode = render_mode
        self.max_decisions = max_decisions
        self._seed = seed
        self._episodes = 0
        probe = _Episode(scenario, seed, max_fires, frames=False)
        o = probe.sim.observe()
        rows, cols = o["cells"].shape
        self.num_actors = len(o["actors"])
        # Each turn weighs the actors' ways to the shown fires and as many again as there
        # are actors: the fires an open decision shows once some are given.
        self._weigh = (max_fires + self.num_actors, max_fires)
        self.observation_space, self.action_space = _spaces(rows, cols, self.num_actors, max_fires)
        self._episode: Optional[_Episode] = None
        # The thread the episodes' Sims run on (None: one of their own); a vector env's envs
        # share a few.
        self._host = None

    def reset(self, *, seed: Optional[int] = None, options: Optional[dict] = None):
        self._open(seed)
        return self._opened(self._episode.sim._native.turn(None, *self._weigh))

    def _open(self, seed: Optional[int], wait: bool = True) -> None:
        """The first half of a reset: the next episode's Sim, before its first turn (with
        ``wait=False``, asked of the host and not waited for)."""
        first = self._episodes == 0
        # The constructor's seed is the first episode's, as reset(seed=...) would be.
        if seed is None and first:
            seed = self._seed
        super().reset(seed=seed)
        if seed is not None:
            run_seed: Optional[int] = int(seed)
        elif first:
            run_seed = None  # the scenario's own seed
        else:
            run_seed = int(self.np_random.integers(0, 2**63))
        self._episodes += 1
        self._run_seed = run_seed
        self._episode = _Episode(self.scenario, run_seed, self.max_fires, self.render_mode == "rgb_array", self._host, wait)

    def _opened(self, turn):
        """The second half: the first turn taken in, as reset returns it."""
        obs, info, _, _ = self._episode.take(turn)
        info["seed"] = self._run_seed
        self._finish_info(info)
        return obs, info

    def step(self, action):
        done, answer, invalid = self._begin(action)
        if done is not None:
            return done
        turn = None if answer is None else self._episode.sim._native.turn(answer, *self._weigh)
        return self._end(turn, invalid)

    def _begin(self, action):
        """The first half of a step: `(result, None, 0)` when the step needs no run (the
        episode is over), else `(None, answer, invalid)`, `answer` None when the decision
        stays open."""
        ep = self._episode
        if ep is None:
            raise RuntimeError("call reset() before step()")
        action = np.asarray(action)
        if not _valid_action(action, self.num_actors, self.max_fires):
            raise ValueError(
                f"action must be {self.num_actors} whole numbers from 0 to {self.max_fires + 1}, not {action!r}"
            )
        if ep.sim.done:
            obs, _ = ep.last
            terminated, truncated = ep.ended()
            info = {"time_s": ep.sim.now, "invalid_actions": 0, "reasons": [], "decision": None,
                    "costs": np.full((self.num_actors, self.max_fires), np.inf)}
            self._finish_info(info)
            return (obs, 0.0, terminated, truncated, info), None, 0
        answer, invalid = ep.prepare(action)
        return None, answer, invalid

    def _end(self, turn, invalid: int):
        """The second half: `turn` is what the Sim did with the answer (None: the decision
        stays open)."""
        ep = self._episode
        ep.decisions += 1
        if turn is None:
            obs, info = ep.view()
            info["invalid_actions"] = invalid
            truncated = ep.decisions >= self.max_decisions
            return obs, 0.0, False, truncated, info
        obs, info, burned, time = ep.take(turn)
        info["invalid_actions"] += invalid
        reward = burned if self.reward_kind == "burned" else time
        terminated, truncated = ep.ended()
        if not (terminated or truncated) and ep.decisions >= self.max_decisions:
            truncated = True
        self._finish_info(info)
        return obs, reward, terminated, truncated, info

    def _finish_info(self, info: Dict[str, Any]) -> None:
        if self._episode is not None and self._episode.sim.done:
            info["summary"] = self._episode.sim.summary()

    @property
    def sim(self) -> Optional[Sim]:
        """The episode's ``wsan.Sim``, to look at (not to step)."""
        return None if self._episode is None else self._episode.sim

    def render(self):
        ep = self._episode
        if ep is None or self.render_mode is None:
            return None
        if self.render_mode == "rgb_array":
            return ep.sim.frame()
        return _ansi(ep)

    def close(self) -> None:
        self._episode = None


def _ansi(ep: _Episode) -> str:
    from ..sim import ACTOR_DOING

    obs, d = ep.last
    cells = obs["cells"]
    lines = [
        f"t = {ep.sim.now:.1f} s: {int((cells == 2).sum())} cells burning, "
        f"{int((cells == 4).sum())} put out, {int((cells == 3).sum())} burned out"
    ]
    for i, a in enumerate(obs["actors"]):
        water = "unlimited" if a[3] < 0 else f"{int(a[3])} cells of water"
        lines.append(f"actor {i} at ({int(a[0])}, {int(a[1])}): {ACTOR_DOING[int(a[2])]}, {water}")
    pending = [f"({int(f[0])}, {int(f[1])})" for f, m in zip(obs["fires"], obs["fire_mask"]) if m]
    lines.append("pending fires: " + (", ".join(pending) if pending else "none"))
    return "\n".join(lines) + "\n"


def parallel_env(scenario, **kwargs):
    """The environment as a PettingZoo ``ParallelEnv`` (see ``wsan.env.parallel``)."""
    from .parallel import FireDispatchParallelEnv

    return FireDispatchParallelEnv(scenario, **kwargs)


def vector_env(scenario, num_envs: int, *, seeds=None, **kwargs):
    """``num_envs`` environments as one ``gymnasium.vector.VectorEnv`` (see
    ``wsan.env.vector``)."""
    from .vector import FireDispatchVectorEnv

    return FireDispatchVectorEnv(scenario, num_envs, seeds=seeds, **kwargs)


if "wsan/FireDispatch-v0" not in gymnasium.registry:
    gymnasium.register(id="wsan/FireDispatch-v0", entry_point="wsan.env:FireDispatchEnv")
