"""``wsan.Sim``: one run held in Python, stepped an instant at a time.

    >>> import wsan
    >>> sim = wsan.Sim("configs/paper-20x20.toml")
    >>> while sim.step():
    ...     pass
    >>> sim.summary()["fire"]["extinguished_cells"]
    1

The run lives on a thread of its own in the extension; every call releases the interpreter
while it works, and Ctrl-C stops a long call between two instants (the Sim stays usable).
"""

from __future__ import annotations

import json
import math
import os
from pathlib import Path
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

from . import _native
from ._native import ScenarioError

PathLike = Union[str, "os.PathLike[str]"]

#: What ``observe()["cells"]`` holds, by code.
CELL_CODES = {
    0: "no fuel",
    1: "fuel",
    2: "burning",
    3: "burned out",
    4: "put out",
    5: "obstacle",
    6: "fallen tree",
}

#: What ``observe()["actors"][:, 2]`` holds, by code.
ACTOR_DOING = {
    0: "idle",
    1: "going to a fire",
    2: "putting one out",
    3: "going to refill",
    4: "refilling",
    5: "going home",
    6: "failed",
    7: "broken down",
}

Order = Union[str, Tuple[int, int], List[Tuple[int, int]], None]


def _looks_like_toml(text: str) -> bool:
    return "\n" in text or "=" in text or text.lstrip().startswith("[")


def _whole(name: str, value: Any, minimum: int, maximum: int = 2**64 - 1) -> int:
    """``value`` as a whole number for the argument ``name``, or ``TypeError``/``ValueError``
    in Python's words (a bool is not a number here)."""
    if isinstance(value, bool) or not isinstance(value, int):
        raise TypeError(f"{name} must be an int, not {type(value).__name__}")
    if not minimum <= value <= maximum:
        raise ValueError(f"{name} must be from {minimum} to {maximum}, not {value}")
    return value


def _decision_from_json(text: str) -> Dict[str, Any]:
    """A decision from the extension's JSON text, its cells as (row, col) tuples."""
    d = json.loads(text)
    for r in d["reasons"]:
        if "cell" in r:
            r["cell"] = tuple(r["cell"])
    for a in d["actors"]:
        a["cell"] = tuple(a["cell"])
        if a["task"] is not None:
            a["task"] = tuple(a["task"])
    for f in d["fires"]:
        f["cell"] = tuple(f["cell"])
    return d


def _numpy():
    try:
        import numpy
    except ImportError:  # pragma: no cover - numpy is a dependency of the package
        raise ImportError("wsan.Sim.observe and frame need numpy: pip install numpy") from None
    return numpy


def _source(scenario: Any) -> Dict[str, Any]:
    """The native calls' words for a scenario given as a path, TOML text or a dict: its
    ``path``, or its ``text`` with the ``name`` messages call it and the ``dir`` the files it
    names are read from (the current folder)."""
    if isinstance(scenario, Mapping):
        text = _native.toml_from_json(json.dumps(scenario))
        return {"text": text, "name": "<dict>", "dir": os.getcwd()}
    if isinstance(scenario, str) and _looks_like_toml(scenario) and not Path(scenario).is_file():
        return {"text": scenario, "name": "<string>", "dir": os.getcwd()}
    try:
        return {"path": os.fspath(scenario)}
    except TypeError:
        raise TypeError(
            f"scenario must be a path, TOML text or a dict, not {type(scenario).__name__}"
        ) from None


def _cell(name: str, value: Any) -> Tuple[int, int]:
    try:
        row, col = value
    except (TypeError, ValueError):
        raise TypeError(f"{name} must be a (row, col) pair, not {value!r}") from None
    return _whole(f"{name} row", row, 0, 2**32 - 1), _whole(f"{name} col", col, 0, 2**32 - 1)


class Sim:
    """One run of a scenario, held: it goes on an instant at a time and can be looked at
    and answered between steps.

    ``scenario`` is a path to a scenario file, the TOML text of one, or a dict of its keys,
    as for ``wsan.run``; ``seed`` overrides its seed. ``frames`` keeps what ``frame()``
    draws from (every trace message so far, in memory); pass ``frames=False`` for long runs
    that need no pictures.

    After ``run_to_end()``, ``summary()`` is exactly what ``wsan.run`` (and ``wsan run
    --json``) gives for the same scenario and seed: ``wsan.run`` is this path.

    Under ``[dispatch] policy = "external"`` the run stops after every round that leaves a
    decision (see docs/scenario.md, "Decisions from outside"): ``pending_decision()`` says
    what is asked, ``cost()`` weighs an actor's way to a fire, and ``decide()`` answers;
    stepping past an unanswered decision raises ``ScenarioError`` naming it.
    """

    def __init__(
        self,
        scenario: Union[PathLike, str, Mapping[str, Any]],
        seed: Optional[int] = None,
        *,
        frames: bool = True,
        _caller: bool = True,
        _host: Optional["_native.Host"] = None,
        _wait: bool = True,
    ) -> None:
        if seed is not None:
            seed = _whole("seed", seed, 0)
        if not isinstance(frames, bool):
            raise TypeError(f"frames must be a bool, not {type(frames).__name__}")
        kw: Dict[str, Any] = {"seed": seed, "frames": frames, "caller": _caller, "host": _host, "wait": _wait}
        self._native = _native.Sim(**_source(scenario), **kw)

    # The clock.

    @property
    def now_ns(self) -> int:
        """The virtual time of the last instant carried out, in ns."""
        return self._native.now_ns

    @property
    def now(self) -> float:
        """The virtual time of the last instant carried out, in seconds."""
        return self._native.now_ns * 1e-9

    @property
    def done(self) -> bool:
        """Whether the run is over."""
        return self._native.done

    def step(self) -> bool:
        """Carries out the next instant (its world events and every round of its mail, or,
        under an external dispatcher, up to the round that leaves a decision); returns
        False once the run is over."""
        return self._native.step()

    def run_until(self, t_s: float) -> bool:
        """Carries out every instant up to ``t_s`` seconds (stopping early at a decision);
        returns False once the run is over. ``now`` is then the last instant carried out,
        at or before ``t_s``."""
        if isinstance(t_s, bool) or not isinstance(t_s, (int, float)):
            raise TypeError(f"t_s must be a number of seconds, not {type(t_s).__name__}")
        if not math.isfinite(t_s) or t_s < 0 or t_s * 1e9 >= 2**64:
            raise ValueError(f"t_s must be from 0 to 1.8e10 seconds, not {t_s}")
        return self._native.run_until(int(round(t_s * 1e9)))

    def run_to_end(self) -> "Sim":
        """Runs to the end; returns the Sim, so ``Sim(s).run_to_end().summary()`` reads."""
        self._native.run_to_end()
        return self

    # Looking.

    def observe(self) -> Dict[str, Any]:
        """The state now, as numpy arrays. Cells are numbered from 1 as in scenarios,
        decisions and the trace, so cell (row, col) is ``cells[row - 1, col - 1]``.

        - ``cells``: rows × cols uint8, each cell's code (``CELL_CODES``: 0 no fuel, 1 fuel,
          2 burning, 3 burned out, 4 put out, 5 obstacle, 6 fallen tree);
        - ``sensors_alive``: rows × cols bool (sensors that stand anywhere: whether a live one
          stands in the cell);
        - ``actors``: int64, one row per actor: row, col, what it is doing
          (``ACTOR_DOING``: 0 idle, 1 going to a fire, 2 putting one out, 3 going to
          refill, 4 refilling, 5 going home, 6 failed, 7 broken down), cells of water left
          (−1: unlimited), broken down (0/1);
        - ``fires``: int64, one row per fire the fleet knows of that still burns and that
          nobody is putting out: row, col, when it was first heard (ns);
        - ``sensors``: bool, one per sensor in sensor order, whether it lives (the rows of
          ``wsan.positions(scenario)`` say where each stands);
        - ``coverage``: the share of the domain the live sensors cover, as the summary's
          ``coverage`` keeps it (a float, for a scenario that names ``[sensors]
          deployment`` or ``sensing_range_m``), else ``None``. The first look waits for the
          coverage at the start to be found (a second or so for a million sensors).
        """
        np = _numpy()
        rows, cols, cells, alive, actors, fires, sensors, coverage = self._native.observe()
        return {
            "cells": np.frombuffer(cells, dtype=np.uint8).reshape(rows, cols).copy(),
            "sensors_alive": np.frombuffer(alive, dtype=np.uint8).reshape(rows, cols).astype(bool),
            "actors": np.array(actors, dtype=np.int64).reshape(len(actors), 5),
            "fires": np.array(fires, dtype=np.int64).reshape(len(fires), 3),
            "sensors": np.frombuffer(sensors, dtype=np.uint8).astype(bool),
            "coverage": coverage,
        }

    def frame(self, size: Optional[int] = None):
        """The picture ``wsan render`` draws, at this instant: an RGB uint8 numpy array of
        height × width × 3 (``size`` is the width in pixels, 800 by default)."""
        np = _numpy()
        if size is not None:
            size = _whole("size", size, 1, 2**32 - 1)
        width, height, pixels = self._native.frame(size)
        return np.frombuffer(pixels, dtype=np.uint8).reshape(height, width, 3).copy()

    def summary(self) -> Dict[str, Any]:
        """The run's summary, once it is over: the object ``wsan run --json`` prints."""
        return json.loads(self._native.summary())

    # Deciding.

    def pending_decision(self) -> Optional[Dict[str, Any]]:
        """The decision the external dispatcher waits for, or None:

        ``{"at_ns": int, "reasons": [...], "actors": [...], "fires": [...]}``, where a
        reason is ``{"kind": "alarm", "cell": (r, c)}`` (a new fire),
        ``{"kind": "free", "actor": i}`` (an actor out of work) or
        ``{"kind": "handed-back", "actor": i, "cell": (r, c)}``; an actor is
        ``{"index", "cell", "busy", "available", "task", "out"}``; a fire is
        ``{"cell", "heard_at_ns"}``. Cells are (row, col) tuples.
        """
        text = self._native.pending_decision()
        return None if text == "null" else _decision_from_json(text)

    def decide(self, orders: Union[Mapping[int, Order], Sequence[Order]]) -> None:
        """Answers the pending decision. ``orders`` maps an actor's index (or, as a list,
        its position) to what it does: a ``(row, col)`` fire to take (it joins the actor's
        queue), a list of such fires (all join it), ``"carry-on"`` or ``None`` (nothing
        changes), or ``"home"`` (it drops its fires and goes home; one it is putting out it
        finishes). Actors not named carry on. A bad answer raises ``ScenarioError`` and
        nothing of it is carried out."""
        items = orders.items() if isinstance(orders, Mapping) else enumerate(orders)
        native: List[Tuple[int, str, int, int]] = []
        for actor, order in items:
            actor = _whole("actor", actor, 0, 2**32 - 1)
            if order is None or order == "carry-on":
                native.append((actor, "carry-on", 0, 0))
            elif order == "home":
                native.append((actor, "home", 0, 0))
            elif isinstance(order, str):
                raise ValueError(
                    f"actor {actor}: unknown order {order!r} "
                    "(expected (row, col), a list of them, 'carry-on', 'home' or None)"
                )
            elif isinstance(order, list):
                for cell in order:
                    row, col = _cell(f"actor {actor}'s fire", cell)
                    native.append((actor, "fire", row, col))
            else:
                row, col = _cell(f"actor {actor}'s fire", order)
                native.append((actor, "fire", row, col))
        self._native.decide(native)

    def cost(self, actor: int, cell: Tuple[int, int]) -> Optional[int]:
        """The cost of ``actor``'s own plan from where it stands to ``cell`` (what
        ``hungarian`` weighs: the plan's cost in the planner's units, 10⁹ a straight
        step), or None when its planner finds no way."""
        actor = _whole("actor", actor, 0, 2**32 - 1)
        row, col = _cell("cell", cell)
        return self._native.cost(actor, row, col)

    def __repr__(self) -> str:
        state = "done" if self.done else "running"
        return f"<wsan.Sim at {self.now:.3f} s, {state}>"


__all__ = ["Sim", "CELL_CODES", "ACTOR_DOING", "ScenarioError"]
