"""The one protocol every measurement implements, and what the run shows it at each hook.

A measurement checks its options against the scene before the run (``check``), says what it
asks of the core (``core_keywords``: keywords of
``_core.Simulation``), keeps its whole state in one JSON-friendly dict (``new_state()``; a
checkpoint stores it, so runs with measurements resume bit for bit), and is called by the runner
at three hooks: after every batch, at the end of every period, and at every instant the sliding
offset is zero (only if ``samples_at_zero_offset``); one that ``watches_steps`` is also called
before every advance of the core and bounds how many steps it may take (``before_steps``).
``result`` gives its entries of ``Result.measurements``; ``drift`` may veto the steady state.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, ClassVar

import numpy as np

if TYPE_CHECKING:
    from .. import _core
    from ..bands import Drift
    from ..scene import Scene

__all__ = ["Measurement", "RunView", "ZeroOffsetMeasurement"]


@dataclass(frozen=True)
class RunView:
    """What a measurement sees of the run at a hook: the simulation, the scene, the finished
    periods' batches and the open period's batches so far."""

    sim: Any  # _core.Simulation
    scene: Scene
    periods: Sequence[Sequence[_core.Batch]]
    current: Sequence[_core.Batch]

    @property
    def batch(self) -> _core.Batch:
        """The batch just finished (at ``on_batch``)."""
        return self.current[-1]

    @property
    def last_period(self) -> Sequence[_core.Batch]:
        """The batches of the last finished period (at ``on_period_end`` and ``result``)."""
        return self.periods[-1]

    @property
    def period(self) -> int:
        """The number (from 1) of the open period."""
        return len(self.periods) + 1


class Measurement:
    """Base of the measurements: every hook does nothing unless overridden."""

    name: ClassVar[str] = ""
    #: Whether the runner stops at every zero of the sliding offset for ``on_zero_offset``.
    samples_at_zero_offset: ClassVar[bool] = False
    #: Whether the runner calls ``before_steps`` before every advance of the core.
    watches_steps: ClassVar[bool] = False

    def check(self, scene: Scene) -> None:
        """Raise ParameterError, before anything is computed, if the options do not fit the
        scene."""

    def core_keywords(self, scene: Scene) -> dict[str, Any]:
        """Keywords of ``_core.Simulation`` (what the core must measure itself)."""
        return {}

    def new_state(self) -> dict[str, Any]:
        """The state at the start of a run (numbers, lists and arrays: JSON in checkpoints)."""
        return {}

    def on_batch(self, state: dict[str, Any], run: RunView) -> None:
        """After every batch (``run.batch``)."""

    def on_period_end(self, state: dict[str, Any], run: RunView) -> None:
        """After every period (``run.last_period``)."""

    def on_zero_offset(self, state: dict[str, Any], run: RunView) -> None:
        """At an instant the sliding offset is zero (the cell is then plainly periodic)."""

    def before_steps(self, state: dict[str, Any], run: RunView) -> int:
        """Before every advance of the core (only if ``watches_steps``): look at the run, and
        return the most steps (events) the core may take before the next call, >= 1. Stopping
        the core more often never changes the flow."""
        raise NotImplementedError

    def before_checkpoint(self, state: dict[str, Any]) -> None:
        """Just before a checkpoint stores ``state``: put on disk whatever it says is there."""

    def drift(self, state: dict[str, Any], run: RunView) -> Drift | None:
        """A drift test that keeps the run from being steady, or None."""
        return None

    def result(self, state: dict[str, Any], run: RunView) -> dict[str, Any]:
        """Entries of ``Result.measurements`` for the measured (last) period."""
        return {}

    def options(self) -> dict[str, Any]:
        """The options, JSON-friendly (the class is rebuilt from them on resume)."""
        from dataclasses import asdict, is_dataclass

        return asdict(self) if is_dataclass(self) else {}  # type: ignore[arg-type]


class ZeroOffsetMeasurement(Measurement):
    """A measurement of snapshots at zero offset: an accumulator filled by ``sample`` over the
    open period, the last finished period's kept for the result."""

    samples_at_zero_offset: ClassVar[bool] = True

    def new_accumulator(self) -> dict[str, Any]:
        raise NotImplementedError

    def sample(self, st: dict[str, Any], pos: np.ndarray, vel: np.ndarray, time: float,
               L: float, gamma: float) -> None:
        raise NotImplementedError

    def summarize(self, st: dict[str, Any], *, L: float, **_: Any) -> Any:
        raise NotImplementedError

    def new_state(self) -> dict[str, Any]:
        return {"open": self.new_accumulator(), "last": None}

    def on_zero_offset(self, state: dict[str, Any], run: RunView) -> None:
        sim, sc = run.sim, run.scene
        self.sample(state["open"], sim.positions(), sim.velocities(), sim.time, sc._L, sc.gamma)

    def on_period_end(self, state: dict[str, Any], run: RunView) -> None:
        state["last"], state["open"] = state["open"], self.new_accumulator()

    def result(self, state: dict[str, Any], run: RunView) -> dict[str, Any]:
        acc = state["last"] if state["last"] is not None else self.new_accumulator()
        return {self.name: self.summarize(acc, L=run.scene._L)}
