"""Type stubs of wsan's Rust extension (the public calls are in ``wsan``)."""

from typing import Iterator, List, Optional, Tuple

__version__: str

class ScenarioError(ValueError):
    """A scenario, sweep, map or argument wsan refuses; the message is the command line's line."""

class TraceError(ValueError):
    """A trace wsan cannot read (not MCAP, truncated, corrupt, another program's)."""

def cli(args: List[str]) -> Tuple[int, str, str]:
    """Runs ``wsan ARGS...`` in-process: (exit code, stdout, stderr)."""

def run_text(
    text: str, name: str, dir: str, seed: Optional[int] = None, trace: Optional[str] = None
) -> str:
    """Runs scenario text as ``wsan run --json`` runs a file; returns that JSON text."""

def topic_schema(topic: str) -> str:
    """The JSON Schema of a topic's messages."""
    ...

def toml_from_json(json: str) -> str:
    """A JSON object (a scenario given as a dict) as TOML text."""

def coverage(
    path: Optional[str] = None,
    text: Optional[str] = None,
    name: str = "",
    dir: str = "",
    seed: Optional[int] = None,
) -> str:
    """What ``wsan coverage --json`` prints for a scenario file or text: the JSON text."""

def positions(
    path: Optional[str] = None,
    text: Optional[str] = None,
    name: str = "",
    dir: str = "",
    seed: Optional[int] = None,
) -> bytes:
    """Each sensor's x then y in metres, little-endian float64, in sensor order."""

class TraceReader(Iterator[Tuple[str, int, str]]):
    """The messages of a trace as (topic, time_ns, JSON text), read as a stream."""

    def __init__(self, path: str, topics: Optional[List[str]] = None) -> None: ...
    def __iter__(self) -> "TraceReader": ...
    def __next__(self) -> Tuple[str, int, str]: ...
    def close(self) -> None:
        """Stops reading."""

class Host:
    """A thread that holds runs: the Sims opened on it take their commands in turn."""

    def __init__(self) -> None: ...

class Sim:
    """One run held on a host thread, its own unless ``host`` is given (``wsan.Sim`` is the
    public face)."""

    def __init__(
        self,
        path: Optional[str] = None,
        text: Optional[str] = None,
        name: str = "",
        dir: str = "",
        seed: Optional[int] = None,
        frames: bool = True,
        caller: bool = True,
        host: Optional[Host] = None,
        wait: bool = True,
    ) -> None: ...
    @property
    def now_ns(self) -> int: ...
    @property
    def done(self) -> bool: ...
    def step(self) -> bool: ...
    def run_until(self, t_ns: int) -> bool: ...
    def run_to_end(self) -> None: ...
    def observe(
        self,
    ) -> Tuple[
        int,
        int,
        bytes,
        bytes,
        List[Tuple[int, int, int, int, int]],
        List[Tuple[int, int, int]],
        bytes,
        Optional[float],
    ]: ...
    def pending_decision(self) -> str: ...
    def decide(self, orders: List[Tuple[int, str, int, int]]) -> None: ...
    def cost(self, actor: int, row: int, col: int) -> Optional[int]: ...
    def costs(self, actor: int, cells: List[Tuple[int, int]]) -> List[Optional[int]]: ...
    def summary(self) -> str: ...
    def frame(self, size: Optional[int] = None) -> Tuple[int, int, bytes]: ...
    @property
    def external(self) -> bool: ...
    def turn(
        self,
        orders: Optional[List[Tuple[int, str, int, int]]] = None,
        cost_fires: int = ...,
        shown: Optional[int] = None,
    ) -> tuple:
        """(invalid, rows, cols, cells as bytes, the decision as pending_decision()'s JSON
        reads with its cells as tuples or None, costs (actor by actor, each of the first
        cost_fires fires, in cells, as little-endian float64 bytes, inf for no way), ignited,
        burning, burning cell-seconds, the environment's arrays for the first `shown` fires
        (default cost_fires))."""
    def turn_send(
        self,
        orders: Optional[List[Tuple[int, str, int, int]]] = None,
        cost_fires: int = ...,
        shown: Optional[int] = None,
    ) -> None:
        """turn()'s first half: sends the turn and returns at once."""
    def turn_wait(self) -> tuple:
        """turn()'s second half: waits for the turn turn_send sent and gives it as turn()."""
