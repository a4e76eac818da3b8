"""wsan for Python: run scenarios and sweeps, measure deployments, read traces and plan
paths.

Every call does what the ``wsan`` command line does, in-process: ``run`` returns exactly the
object ``wsan run --json`` prints, ``batch`` writes the folder ``wsan batch`` writes, and a
bad scenario, sweep, map or trace raises ``ScenarioError`` or ``TraceError`` with the
command line's one-line message. Long calls release the interpreter and answer Ctrl-C
(a batch keeps the runs it finished; the same call resumes it).

    >>> import wsan
    >>> summary = wsan.run("configs/paper-20x20.toml")
    >>> summary["fire"]["extinguished_cells"]
    1
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any, Dict, Iterable, Iterator, Mapping, Optional, Sequence, Tuple, Union

from ._native import ScenarioError, TraceError, TraceReader, __version__
from . import _native
from .sim import ACTOR_DOING, CELL_CODES, Sim, _looks_like_toml, _source, _whole

__all__ = [
    "ScenarioError",
    "TraceError",
    "OutputError",
    "run",
    "Sim",
    "CELL_CODES",
    "ACTOR_DOING",
    "batch",
    "load_runs",
    "read_trace",
    "trace_frame",
    "plan",
    "coverage",
    "positions",
    "__version__",
]

PathLike = Union[str, "os.PathLike[str]"]

_PREFIX = "wsan: error: "


class OutputError(OSError):
    """An output could not be written: its folder is missing, not writable, or a file in the
    way is not one wsan writes over (a folder, a link in an output folder). An ``OSError``,
    as Python's own file errors are; the message is the command line's one line."""


# The command line's words for a file it could not write (see wsan_fs and the CLI's input.rs).
_OUTPUT_WORDS = ("cannot write", "cannot use '")


def _error(message: str, error: type) -> Exception:
    """The exception for one of the command line's error lines."""
    if message.startswith(_OUTPUT_WORDS):
        return OutputError(message)
    return error(message)


def _cli(args: Sequence[str], error: type = ScenarioError) -> str:
    """Runs ``wsan ARGS`` in-process and returns what it printed; exit 2 raises ``error``
    (``OutputError`` for an output it could not write)."""
    code, out, err = _native.cli([str(a) for a in args])
    if code != 0:
        line = err.strip().splitlines()[-1] if err.strip() else f"exit code {code}"
        raise _error(line[len(_PREFIX):] if line.startswith(_PREFIX) else line, error)
    return out


def _path(name: str, value: Any) -> str:
    """``value`` as a path for the argument ``name``, or ``TypeError``."""
    try:
        return os.fspath(value)
    except TypeError:
        raise TypeError(f"{name} must be a path (str or os.PathLike), not {type(value).__name__}") from None


def run(
    scenario: Union[PathLike, str, Mapping[str, Any]],
    seed: Optional[int] = None,
    trace: Optional[PathLike] = None,
) -> Dict[str, Any]:
    """Runs one scenario and returns its summary, exactly the object ``wsan run --json``
    prints.

    ``scenario`` is a path to a scenario file, the TOML text of one, or a dict of its keys
    (``{"grid": {"rows": 20, "cols": 20}, ...}``). Files a text or dict scenario names (a
    Moving AI map) are read relative to the current folder. ``seed`` overrides the
    scenario's seed; ``trace`` records the run to that ``.mcap`` file (written as the
    command line writes it: to a temporary file of its own, renamed when complete).
    Without ``trace`` this is ``Sim(scenario, seed).run_to_end().summary()``.

    Raises ``ScenarioError`` for a scenario wsan refuses, ``OutputError`` (an ``OSError``)
    for a trace it cannot write, and ``TypeError``/``ValueError`` for arguments of the wrong
    kind.
    """
    if seed is not None:
        seed = _whole("seed", seed, 0)
    if trace is None:
        # One path with the stepping simulation: the summary a held run ends with.
        return Sim(scenario, seed=seed, frames=False, _caller=False).run_to_end().summary()
    trace = _path("trace", trace)
    if isinstance(scenario, Mapping):
        text = _native.toml_from_json(json.dumps(scenario))
        return _run_text(text, "<dict>", seed, trace)
    if isinstance(scenario, str) and _looks_like_toml(scenario) and not Path(scenario).is_file():
        return _run_text(scenario, "<string>", seed, trace)
    args = ["run", _path("scenario", scenario), "--json", "--trace", trace]
    if seed is not None:
        args += ["--seed", str(seed)]
    return json.loads(_cli(args))


def _opt(p: Optional[PathLike]) -> Optional[str]:
    return None if p is None else os.fspath(p)


def _run_text(text: str, name: str, seed: Optional[int], trace: Optional[str]) -> Dict[str, Any]:
    try:
        return json.loads(_native.run_text(text, name, os.getcwd(), seed, _opt(trace)))
    except ScenarioError as e:
        raise _error(str(e), ScenarioError) from None


def batch(
    sweep: PathLike,
    out: PathLike,
    jobs: Optional[int] = None,
    shard: Optional[Union[str, Tuple[int, int]]] = None,
    traces: bool = False,
) -> Path:
    """Runs a sweep as ``wsan batch SWEEP --out OUT`` does and returns the path of its
    ``runs.csv``.

    ``jobs`` is the number of worker threads (default: the cores); ``shard`` is ``"I/N"``
    or ``(I, N)``, running share I of N of the run list; ``traces`` also writes one trace per
    run. Calling it again on the same folder resumes the batch. Ctrl-C stops it after the
    runs under way, which are kept, and raises ``KeyboardInterrupt``.
    """
    args = ["batch", _path("sweep", sweep), "--out", _path("out", out)]
    if jobs is not None:
        args += ["--jobs", str(_whole("jobs", jobs, 1, 256))]
    if shard is not None:
        if isinstance(shard, tuple):
            if len(shard) != 2:
                raise ValueError(f"shard must be (I, N), not a tuple of {len(shard)}")
            i, n = _whole("shard's I", shard[0], 1), _whole("shard's N", shard[1], 1)
            if i > n:
                raise ValueError(f"shard ({i}, {n}): I must be from 1 to N")
            shard = f"{i}/{n}"
        elif not isinstance(shard, str):
            raise TypeError(f"shard must be \"I/N\" or (I, N), not {type(shard).__name__}")
        args += ["--shard", shard]
    if traces:
        args.append("--traces")
    _cli(args)
    return Path(out) / "runs.csv"


# columns.json's types, as pandas dtypes (nullable, so a missing value stays typed).
_PANDAS_TYPES = {"int": "Int64", "float": "float64", "bool": "boolean", "string": "string"}


def _columns(out: PathLike) -> list:
    path = Path(out) / "columns.json"
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise ScenarioError(f"{path}: no such file (is '{out}' a batch output folder?)") from None


def load_runs(out: PathLike, engine: str = "pandas"):
    """The ``runs.csv`` of a batch folder as a DataFrame with the types ``columns.json``
    gives: integers as ``Int64``, floats as ``float64``, booleans as ``boolean`` and text as
    ``string`` (all nullable: a missing value is ``<NA>``, never a changed type).

    ``engine`` is ``"pandas"`` (default) or ``"polars"``.
    """
    columns = _columns(out)
    path = Path(out) / "runs.csv"
    if engine == "pandas":
        import pandas as pd

        dtypes = {c["name"]: _PANDAS_TYPES[c["type"]] for c in columns}
        # Booleans are read as text and mapped, so that an empty cell is <NA>.
        bools = [n for n, t in dtypes.items() if t == "boolean"]
        frame = pd.read_csv(
            path,
            dtype={n: ("string" if t == "boolean" else t) for n, t in dtypes.items()},
            keep_default_na=False,
            na_values={n: [""] for n in dtypes},
        )
        for n in bools:
            frame[n] = frame[n].map({"true": True, "false": False}).astype("boolean")
        return frame
    if engine == "polars":
        import polars as pl

        types = {"int": pl.Int64, "float": pl.Float64, "bool": pl.Boolean, "string": pl.Utf8}
        return pl.read_csv(path, schema={c["name"]: types[c["type"]] for c in columns})
    raise ValueError(f"unknown engine '{engine}' (expected 'pandas' or 'polars')")


def read_trace(
    path: PathLike, topics: Optional[Iterable[str]] = None
) -> Iterator[Tuple[str, int, Dict[str, Any]]]:
    """The messages of a trace as ``(topic, time_ns, message)``, in file order, read as a
    stream (memory stays bounded however long the trace is). ``time_ns`` is the virtual
    time; ``topics`` keeps only those (``["/actors/move", "/fire/ignition"]``).

    Every check ``wsan replay`` makes is made on the way: a corrupt, truncated or foreign
    file raises ``TraceError`` (at the first message asked for if its footer or metadata is
    wrong, else when the reading reaches the damage).
    """
    reader = TraceReader(os.fspath(path), None if topics is None else list(topics))
    try:
        for topic, time_ns, data in reader:
            yield topic, time_ns, json.loads(data)
    finally:
        reader.close()


def trace_frame(path: PathLike, topic: str, engine: str = "pandas"):
    """One topic of a trace as a DataFrame: a ``time_ns`` column and one column per field
    of the message (nested fields joined with dots, as ``pandas.json_normalize`` does)."""
    rows = [dict(message, time_ns=t) for _, t, message in read_trace(path, [topic])]
    # A topic with no messages still has its columns: the fields its schema names.
    fields = list(json.loads(_native.topic_schema(topic)).get("properties", {}))
    if engine == "pandas":
        import pandas as pd

        frame = pd.json_normalize(rows) if rows else pd.DataFrame({c: [] for c in ["time_ns"] + fields})
        ordered = ["time_ns"] + [c for c in frame.columns if c != "time_ns"]
        return frame[ordered].astype({"time_ns": "int64"})
    if engine == "polars":
        import polars as pl

        return pl.DataFrame(rows) if rows else pl.DataFrame({c: [] for c in ["time_ns"] + fields})
    raise ValueError(f"unknown engine '{engine}' (expected 'pandas' or 'polars')")


def plan(
    map_or_scenario: PathLike,
    start: Tuple[int, int],
    goal: Tuple[int, int],
    planner: str = "astar",
    corner_cutting: bool = False,
) -> Dict[str, Any]:
    """Plans one path as ``wsan plan --json`` does, on a scenario's grid (``.toml``) or a
    Moving AI ``.map``: cells are ``(row, col)``, 1-based. Returns the plan (planner, from,
    to, path, moves, length, reached, failure); a failed plan is a result, not an error.
    """
    for name, cell in (("start", start), ("goal", goal)):
        if not (isinstance(cell, (tuple, list)) and len(cell) == 2):
            raise TypeError(f"{name} must be a (row, col) pair, not {cell!r}")
        for x in cell:
            _whole(f"{name}'s row and column", x, 1, 2**32 - 1)
    args = [
        "plan",
        "--map",
        _path("map_or_scenario", map_or_scenario),
        "--from",
        f"{start[0]},{start[1]}",
        "--to",
        f"{goal[0]},{goal[1]}",
        "--planner",
        planner,
        "--json",
    ]
    if corner_cutting:
        args.append("--corner-cutting")
    return json.loads(_cli(args))


def coverage(scenario: Union[PathLike, str, Mapping[str, Any]], seed: Optional[int] = None) -> Dict[str, Any]:
    """How well a scenario's sensors cover its domain, without running it: exactly the
    object ``wsan coverage --json`` prints (``covered``, ``covered_k``,
    ``uncovered_per_cell_m2``, ``uncovered_per_cell_r2``, ``holes``, ``largest_hole_m2``,
    ``disconnected_sensors``, with ``deployment``, ``sensors`` and ``sensing_range_m``).

    ``scenario`` is a path, TOML text or a dict, as for ``run``; ``seed`` overrides the
    scenario's (a random deployment is drawn from it). Raises ``ScenarioError`` for a
    scenario wsan refuses.
    """
    if seed is not None:
        seed = _whole("seed", seed, 0)
    return json.loads(_native.coverage(**_source(scenario), seed=seed))


def positions(scenario: Union[PathLike, str, Mapping[str, Any]], seed: Optional[int] = None):
    """Where a scenario's sensors stand, as ``wsan coverage --positions`` writes them: a
    float64 NumPy array of shape ``(sensors, 2)``, each row a sensor's ``x_m, y_m`` (metres
    from the domain's top-left corner, x along the columns, y along the rows), in sensor
    order. ``scenario`` and ``seed`` as for ``coverage``.
    """
    import numpy as np

    if seed is not None:
        seed = _whole("seed", seed, 0)
    raw = _native.positions(**_source(scenario), seed=seed)
    return np.frombuffer(raw, dtype="<f8").reshape(-1, 2).copy()
