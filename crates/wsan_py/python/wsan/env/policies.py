"""Baseline policies for ``FireDispatchEnv``: functions from an observation (and the step's
``info``) to an action.

- ``random(obs, info, rng=None)``: each actor is sent to a random pending fire, or carries
  on, with equal chances.
- ``nearest(obs, info)``: the rule of ``policy = "nearest"``, from outside: each new or
  handed-back fire, in the decision's order, goes to the working actor with the lowest
  ``(busy, cost, index)`` (never back to the one that gave it back), an actor given one
  counting as busy for the next. Played through the environment it gives the summary
  ``policy = "nearest"`` gives, for as long as no actor is due two fires in one decision
  (an action sends an actor to one fire) and no more than ``max_fires`` are pending.
- ``hungarian(obs, info)``: the available actors (idle or busy, working, with water) and the
  pending fires matched by a minimum-cost assignment, as many fires served as can be, at the
  least total cost; an actor left without a fire carries on.
"""

from __future__ import annotations

import itertools
from typing import Any, Dict, Optional

import numpy as np

__all__ = ["random", "nearest", "hungarian"]


def _sizes(obs: Dict[str, np.ndarray]):
    actors = obs["actors"].shape[0]
    max_fires = obs["fire_mask"].shape[0]
    return actors, max_fires


def random(obs: Dict[str, np.ndarray], info: Optional[Dict[str, Any]] = None, rng=None) -> np.ndarray:
    """A random valid action (``rng``: a ``numpy.random.Generator``; a fresh one if None)."""
    rng = rng if rng is not None else np.random.default_rng()
    actors, mf = _sizes(obs)
    choices = [i for i in range(mf) if obs["fire_mask"][i]] + [mf]
    return np.array([choices[int(rng.integers(len(choices)))] for _ in range(actors)], dtype=np.int64)


def _rows(obs: Dict[str, np.ndarray], info: Dict[str, Any]) -> Dict[tuple, int]:
    """Each shown fire's (row, col) to its row of ``fires``: the decision's fires, shown in
    its order (``info["decision"]["fires"]`` are the shown rows, one by one)."""
    d = info.get("decision")
    shown = d["fires"] if d is not None else []
    mask = obs["fire_mask"].tolist()
    return {f["cell"]: i for i, f in enumerate(shown[:len(mask)]) if mask[i]}


def nearest(obs: Dict[str, np.ndarray], info: Dict[str, Any]) -> np.ndarray:
    """The ``nearest`` rule (see the module's documentation)."""
    actors, mf = _sizes(obs)
    action = [mf] * actors
    d = info.get("decision")
    if d is None:
        return np.array(action, dtype=np.int64)
    busy = [a["busy"] for a in d["actors"]]
    out = [a["out"] for a in d["actors"]]
    costs = info["costs"].tolist()
    rows = _rows(obs, info)
    inf = float("inf")
    for r in d["reasons"]:
        if r["kind"] == "free":
            continue
        row = rows.get(r["cell"])
        if row is None:
            continue
        gave_back = r["actor"] if r["kind"] == "handed-back" else -1
        best = None
        for j in range(actors):
            if out[j] or j == gave_back:
                continue
            c = costs[j][row]
            if c == inf or c != c:
                continue
            key = (busy[j], c, j)
            if best is None or key < best:
                best = key
        if best is not None:
            j = best[2]
            busy[j] = True
            if action[j] == mf:
                action[j] = row
    return np.array(action, dtype=np.int64)


def hungarian(obs: Dict[str, np.ndarray], info: Dict[str, Any]) -> np.ndarray:
    """A minimum-cost assignment of available actors to pending fires: as many fires served
    as can be, then the least total cost (ties to the lower actor, then the lower row)."""
    actors, mf = _sizes(obs)
    action = np.full(actors, mf, dtype=np.int64)
    d = info.get("decision")
    if d is None:
        return action
    free = [a["index"] for a in d["actors"] if a["available"] and not a["out"]]
    rows = [i for i in range(mf) if obs["fire_mask"][i]]
    costs = info["costs"]
    if not free or not rows:
        return action
    # An actor's fire in a best assignment is one of its len(free) cheapest (were it not,
    # one of those would be left over by the others, and cheaper), so few choices remain:
    # (len(free) + 1) ** len(free) at most.
    k = len(free)
    choices = []
    for j in free:
        ranked = sorted((float(costs[j][i]), i) for i in rows if np.isfinite(costs[j][i]))
        choices.append([None] + [i for _, i in ranked[:k]])
    best = None
    for pick in itertools.product(*choices):
        taken = [i for i in pick if i is not None]
        if len(taken) != len(set(taken)):
            continue
        total = sum(float(costs[j][i]) for j, i in zip(free, pick) if i is not None)
        key = (-len(taken), total, tuple(mf if i is None else i for i in pick))
        if best is None or key < best:
            best = key
    if best is not None:
        for j, i in zip(free, best[2]):
            if i != mf:
                action[j] = i
    return action
