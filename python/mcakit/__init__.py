"""mcakit: load, step, read and record mcakit parts from Python.

Deterministic headless runs on the simulated clock, as the C++ API gives them::

    import mcakit
    part = mcakit.load("config/grasp_part.yaml", set={"hand.gripper.error_u_mm": 4.0})
    trace = part.record("hand.controller.so")
    part.run_for(1.5)                      # seconds of virtual time, all loops
    print(part["hand.controller.so.grasp_error"], trace.time, trace["grasp_error"])

The binding adds no behaviour of its own: what it can do, the C++ Part API can do.
"""
from __future__ import annotations

import base64
import json
from dataclasses import dataclass
from typing import Any, Dict, Iterable, List, Mapping, Optional, Sequence, Union

import numpy as np

from ._mcakit import ConfigError, ParameterError, Part, ModuleVector, _Trace, _register_module

__all__ = ["load", "Part", "Vector", "Trace", "Module", "Element", "Param", "ConfigError", "ParameterError"]


def _set_text(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value)
    return str(value)


def load(source: str, sim_clock: bool = True, set: Optional[Union[Mapping[str, Any], Iterable[str]]] = None,
         plugins: Sequence[str] = ()) -> Part:
    """Loads and builds a part.

    source: a config file, or YAML text (anything with a newline). Relative paths in a file are
    taken against that file's directory; in YAML text, `set` values and `plugins` against the
    current directory: the rule of the command line.
    set: overrides like the command line's --set: {"group.module.param": value} or ["g.m.p=value"].
    plugins: module libraries to load first (like --plugin).
    Raises ConfigError with the file:line:column message of the command line.
    """
    sets: List[str] = []
    if set is not None:
        if isinstance(set, Mapping):
            sets = [f"{k}={_set_text(v)}" for k, v in set.items()]
        else:
            sets = [str(s) for s in set]
    return Part(source, sim_clock, sets, [str(p) for p in plugins])


@dataclass
class Vector:
    """A data vector's values (float64 numpy array) with its element names and units."""
    path: str
    values: np.ndarray
    names: List[str]
    units: List[str]

    def __getitem__(self, name: str) -> float:
        return float(self.values[self.names.index(name)])

    def __len__(self) -> int:
        return len(self.values)

    def __array__(self, dtype=None):
        return self.values if dtype is None else self.values.astype(dtype)

    def as_dict(self) -> Dict[str, float]:
        return dict(zip(self.names, self.values.tolist()))


class Trace:
    """Columns of recorded elements, one row per cycle of their loop (numpy float64 arrays).

    Filled in C++ from the part's observer ring while the part runs: trace.time (seconds),
    trace.cycle, trace["grasp_error"] (an element name, or its full path when names repeat).
    """

    def __init__(self, data: _Trace):
        self._data = data

    @property
    def time(self) -> np.ndarray:
        return self._data.time

    @property
    def cycle(self) -> np.ndarray:
        return self._data.cycle

    @property
    def paths(self) -> List[str]:
        return self._data.paths

    @property
    def names(self) -> List[str]:
        return self._data.names

    @property
    def loop(self) -> str:
        return self._data.loop

    @property
    def dropped(self) -> int:
        """Snapshots the ring dropped (real clock, when nobody read them in time)."""
        return self._data.dropped

    def __getitem__(self, key: str) -> np.ndarray:
        return self._data.column(key)

    def __len__(self) -> int:
        return len(self._data.time)

    def as_dict(self) -> Dict[str, np.ndarray]:
        return {p: self._data.column(p) for p in self._data.paths}

    def to_mcap(self, path: str) -> None:
        """Writes the rows as MCAP: channel /trace/<loop>, one JSON message per row."""
        self._data.to_mcap(str(path))


def _vector(self: Part, path: str) -> Vector:
    """A data vector, "g.m.so" (or a selection "g.m.so[a, b]"), as a Vector."""
    values, names, units = self._vector(path)
    return Vector(path, values, names, units)


def _decode_board(schema: str, text: bytes) -> Any:
    msg = json.loads(text)
    if schema == "foxglove.RawImage" and msg.get("encoding") == "mono8":
        pixels = np.frombuffer(base64.b64decode(msg["data"]), dtype=np.uint8)
        return pixels.reshape(msg["height"], msg["step"])[:, : msg["width"]].copy()
    return msg


def _blackboard(self: Part, name: str) -> Any:
    """A blackboard's newest version: images as numpy arrays (H x W uint8 for gray8, H x W x 3
    for bgr8/rgb8 in the board's channel order), doubles boards as float64 arrays, tactile pads
    as the H x W uint8 heat map image, other types (plans, frames) as the dict of their channel
    message. None before the first write."""
    value = self._blackboard(name)
    if isinstance(value, tuple):
        return _decode_board(*value)
    return value


def _record(self: Part, *elements: str, capacity: int = 1 << 16) -> Trace:
    """Records elements of one loop after every cycle: "g.m.so.x", "g.m.so[a, b]" or a whole
    vector "g.m.so". Returns a Trace that fills as the part runs."""
    return Trace(self._record(list(elements), capacity))


def _enter(self: Part) -> Part:
    return self


def _exit(self: Part, *exc: Any) -> None:
    self.stop()


Part.vector = _vector
Part.blackboard = _blackboard
Part.record = _record
Part.__enter__ = _enter
Part.__exit__ = _exit


@dataclass
class Element:
    """An element of a Python module's vector: name, unit, default value, description."""
    name: str
    unit: str = ""
    default: float = 0.0
    description: str = ""


@dataclass
class Param:
    """A parameter of a Python module: its default (bool, int, float or str) fixes the type."""
    default: Union[bool, int, float, str]
    unit: str = ""
    min: Optional[float] = None
    max: Optional[float] = None
    runtime: bool = False
    description: str = ""


def _elements(items: Iterable[Any]) -> List[tuple]:
    out = []
    for e in items:
        if isinstance(e, str):
            e = Element(e)
        elif isinstance(e, tuple):
            e = Element(*e)
        out.append((e.name, e.unit, float(e.default), e.description))
    return out


class Module:
    """A module written in Python, for mock sensors and plants on the simulated clock.

    Declare the elements of its vectors (names, (name, unit[, default]) tuples or Elements)
    and its parameters (defaults or Params) as class attributes, and sense()/control()::

        class Sensor(mcakit.Module):
            type_name = "test.Sensor"           # the config's `type:` (default py.<class name>)
            so = [("position", "m")]
            params = {"offset": mcakit.Param(0.0, unit="m", runtime=True)}
            def sense(self):
                self.so["position"] = 0.5 + self.param("offset")

    Subclasses register themselves; use them in a part's config by type name. They run with
    the GIL held and only on the simulated clock (a real-clock part with one is refused).
    """

    type_name: str = ""
    si: Any = ()
    so: Any = ()
    ci: Any = ()
    co: Any = ()
    params: Mapping[str, Any] = {}
    sense = None
    control = None

    def __init_subclass__(cls, **kwargs: Any) -> None:
        super().__init_subclass__(**kwargs)
        name = cls.__dict__.get("type_name") or f"py.{cls.__name__}"
        cls.type_name = name
        vectors = {k: _elements(getattr(cls, k)) for k in ("si", "so", "ci", "co")}
        params = []
        for pname, p in dict(cls.params).items():
            if not isinstance(p, Param):
                p = Param(p)
            params.append((pname, p.default, p.unit, p.min, p.max, p.runtime, p.description))
        _register_module(name, cls, vectors, params)

    def _attach(self, handle: Any) -> None:
        self._module = handle
        self.si = handle.vector("si")
        self.so = handle.vector("so")
        self.ci = handle.vector("ci")
        self.co = handle.vector("co")

    def param(self, name: str) -> Any:
        """The current value of one of this module's parameters."""
        return self._module.parameter(name)

    @property
    def path(self) -> str:
        return self._module.path

    @property
    def now(self) -> float:
        """The cycle's time in seconds (virtual time)."""
        return self._module.now

    @property
    def cycle(self) -> int:
        return self._module.cycle

    @property
    def dt(self) -> float:
        """The loop's period in seconds."""
        return self._module.dt
