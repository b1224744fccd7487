"""The protocol's progress (everything a checkpoint needs besides the core state), and the
scene as JSON."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .. import _core
from ..contact import Bidisperse, Rough, Smooth, UniformSizes
from ..scene import Scene

__all__ = ["RunState", "scene_fields", "scene_from_fields"]


@dataclass
class RunState:
    """The protocol's progress. Batches are ``_core.Batch``; a checkpoint stores their
    ``as_dict()``."""

    scene_fields: dict[str, Any]
    collisions_per_disk: int
    max_periods: int
    per_batch: int
    periods: list[list[_core.Batch]] = field(default_factory=list)
    current: list[_core.Batch] = field(default_factory=list)
    period_walls: list[float] = field(default_factory=list)
    #: The overlap method's (time, dt) after every retune.
    dt_history: list[list[float]] = field(default_factory=list)
    steady_at: int | None = None
    wall_before: float = 0.0
    done: bool = False
    #: The measurements' options by name, and their states.
    measure: dict[str, Any] = field(default_factory=dict)
    states: dict[str, Any] = field(default_factory=dict)
    last_sample_time: float = -1.0

    def to_json(self) -> dict[str, Any]:
        out = {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}
        out["periods"] = [[b.as_dict() for b in p] for p in self.periods]
        out["current"] = [b.as_dict() for b in self.current]
        return _jsonable(out)

    @classmethod
    def from_json(cls, data: dict[str, Any]) -> RunState:
        data = dict(data)
        data["periods"] = [[_core.Batch(**b) for b in p] for p in data.get("periods", [])]
        data["current"] = [_core.Batch(**b) for b in data.get("current", [])]
        return cls(**data)


def _jsonable(x: Any) -> Any:
    """Arrays (of the measurements' states) as nested lists, for a checkpoint's JSON."""
    if isinstance(x, dict):
        return {k: _jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_jsonable(v) for v in x]
    if isinstance(x, np.ndarray):
        return x.tolist()
    if isinstance(x, np.generic):
        return x.item()
    return x


def scene_fields(scene: Scene) -> dict[str, Any]:
    """The scene's inputs, JSON-friendly (the contact law and sizes as tagged dicts)."""
    out = {f.name: getattr(scene, f.name) for f in dataclasses.fields(scene) if f.init}
    out["contact"] = {"law": type(scene._contact).__name__, **dataclasses.asdict(scene._contact)}
    if scene.diameters is not None:
        out["diameters"] = {"kind": type(scene.diameters).__name__,
                            **dataclasses.asdict(scene.diameters)}
    return out


def scene_from_fields(fields: dict[str, Any]) -> Scene:
    fields = dict(fields)
    # Files written before scenes refused other strategies' knobs carry the resolved
    # tolerance (and defaults) for every strategy: those knobs were never read.
    if fields.get("strategy", "overlap") != "overlap":
        fields["tolerance"] = None
    law = dict(fields.pop("contact"))
    law_kind = {"Smooth": Smooth, "Rough": Rough}[law.pop("law")]
    if fields.get("diameters") is not None:
        sizes = dict(fields["diameters"])
        size_kind = {"Bidisperse": Bidisperse, "UniformSizes": UniformSizes}[sizes.pop("kind")]
        fields["diameters"] = size_kind(**sizes)
    return Scene(**fields, contact=law_kind(**law))
