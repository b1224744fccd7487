"""The loop: the core stepped in chunks to every batch's collision count, checkpoints on a
wall-clock timer, the progress bar, the measurements' hooks (at a batch, at a period's end, at
every zero of the sliding offset) and the protocol's decision at each period's end."""

from __future__ import annotations

import dataclasses
import os
import sys
import time
from typing import Any

from .. import _core
from ..checkpoint import write_checkpoint
from ..measure import Measurement, RunView
from ..result import Result
from ..scene import Scene
from .assemble import assemble
from .protocol import BATCHES, after_period, stress_scale
from .state import RunState

__all__ = ["Run"]


class Run:
    """Drives the core through the protocol; can stop at any chunk and go on from a checkpoint."""

    def __init__(self, scene: Scene, sim: _core.Simulation, state: RunState,
                 measures: dict[str, Measurement], checkpoint: str | os.PathLike | None,
                 every: float, progress: bool | None) -> None:
        self.scene, self.sim, self.state = scene, sim, state
        self.path, self.every = checkpoint, every
        self.progress = sys.stderr.isatty() if progress is None else progress
        self.t0 = time.perf_counter()
        self.last_save = self.t0
        # About a tenth of a second of stepping between two looks at the clock.
        self.chunk = max(1, 5_000_000 // sim.n_disks)
        self.measures = list(measures.values())
        for m in self.measures:
            state.states.setdefault(m.name, m.new_state())
        self.sampling = [m for m in self.measures if m.samples_at_zero_offset]
        self.watching = [m for m in self.measures if m.watches_steps]

    def view(self) -> RunView:
        return RunView(sim=self.sim, scene=self.scene, periods=self.state.periods,
                       current=self.state.current)

    def wall(self) -> float:
        return self.state.wall_before + time.perf_counter() - self.t0

    def save(self) -> None:
        if self.path is None:
            return
        for m in self.measures:
            m.before_checkpoint(self.state.states[m.name])
        st = dataclasses.replace(self.state, wall_before=self.wall())
        write_checkpoint(self.path, {"scene": st.scene_fields, "run": st.to_json(),
                                     "version": _core.__version__}, self.sim.checkpoint_bytes())
        self.last_save = time.perf_counter()

    def execute(self) -> Result:
        bar = None
        if self.progress:
            from tqdm.auto import tqdm

            bar = tqdm(total=self.state.max_periods * BATCHES, unit="batch", desc="granshear",
                       leave=False, initial=len(self.state.periods) * BATCHES
                       + len(self.state.current))
        try:
            self.loop(bar)
        except KeyboardInterrupt:
            self.save()
            raise
        finally:
            if bar is not None:
                bar.close()
        self.save()
        return assemble(self.scene, self.sim, self.state, self.measures, self.view(),
                        wall=self.wall())

    def loop(self, bar: Any) -> None:
        st, sim = self.state, self.sim
        tp = time.perf_counter()
        while not st.done:
            self.run_batch()
            if bar is not None:
                bar.update(1)
                bar.set_postfix(period=len(st.periods) + 1,
                                collisions_per_disk=2 * sim.collisions // sim.n_disks)
            if len(st.current) < BATCHES:
                continue
            st.period_walls.append(time.perf_counter() - tp)
            tp = time.perf_counter()
            self.end_period()
            self.save()

    def run_batch(self) -> None:
        """Step to the batch's collision count, sampling at every zero of the offset and
        saving on the timer; then take the batch and call the batch hooks."""
        st, sim = self.state, self.sim
        sampling = bool(self.sampling)
        while True:
            steps = self.chunk
            for m in self.watching:
                steps = min(steps, m.before_steps(st.states[m.name], self.view()))
            reached = sim.run_collisions(st.per_batch, steps, sampling)
            if sampling and sim.offset == 0.0 and sim.time != st.last_sample_time:
                for m in self.sampling:
                    m.on_zero_offset(st.states[m.name], self.view())
                st.last_sample_time = sim.time
            if reached:
                break
            if time.perf_counter() - self.last_save >= self.every:
                self.save()
        st.current.append(sim.take_batch())
        record_diagnostics(sim.diagnostics(), st)
        for m in self.measures:
            m.on_batch(st.states[m.name], self.view())

    def end_period(self) -> None:
        """Close the period: the period hooks, the drift tests and the protocol's decision."""
        st, sc = self.state, self.scene
        st.periods.append(st.current)
        st.current = []
        view = self.view()
        for m in self.measures:
            m.on_period_end(st.states[m.name], view)
        drifts = [m.drift(st.states[m.name], view) for m in self.measures]
        st.steady_at, st.done = after_period(
            st.periods, st.steady_at, scale=stress_scale(sc._L, sc.gamma),
            max_periods=st.max_periods, steady_possible=sc.steady_possible,
            drifting=any(d is not None and d.drifting for d in drifts))


def record_diagnostics(diag: Any, st: RunState) -> None:
    """Keep what a strategy's diagnostics hand out only once (the overlap dt history)."""
    history = getattr(diag, "dt_history", None)
    if history is not None:
        st.dt_history.extend(history.tolist())
