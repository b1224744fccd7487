"""Type stubs of the Rust extension. The wrapper (`granshear.simulate`) is the documented API."""

from typing import Any, final

import numpy as np
import numpy.typing as npt

__all__ = [
    "__version__",
    "BUILD_PROFILE",
    "SPECTRUM_GRID_RANGE",
    "PROFILE_MAX_STRIPS",
    "DEFAULT_OVERLAP_RULE",
    "DEFAULT_DT_FLOOR",
    "DEFAULT_STEPS_PER_CONTACT",
    "Batch",
    "EventDiagnostics",
    "OverlapDiagnostics",
    "Scene",
    "Simulation",
    "SoftDiagnostics",
    "concentration_spectrum",
    "concentration_field",
    "set_parallel_min_disks",
]

__version__: str
BUILD_PROFILE: str
SPECTRUM_GRID_RANGE: tuple[int, int]
PROFILE_MAX_STRIPS: int
DEFAULT_OVERLAP_RULE: str
DEFAULT_DT_FLOOR: float
DEFAULT_STEPS_PER_CONTACT: float

@final
class Scene:
    def __new__(
        cls,
        *,
        nu: float,
        e: float,
        L: float,
        gamma: float = 1.0,
        seed: int = 0,
        initial_fluctuation: float | None = None,
        strategy: str = "overlap",
        tolerance: float | None = None,
        overlap_rule: str = ...,
        dt_floor: float = ...,
        correction: str | None = None,
        v0: float | None = None,
        contact_time: float | None = None,
        steps_per_contact: float = ...,
        tc: float | None = None,
        mu: float | None = None,
        beta0: float | None = None,
        size_ratio: float | None = None,
        large_fraction: float = 0.5,
        size_max: float | None = None,
    ) -> Scene: ...
    @property
    def n_disks(self) -> int: ...
    @property
    def real_nu(self) -> float: ...
    @property
    def tolerance(self) -> float: ...
    @property
    def strategy(self) -> str: ...

@final
class Batch:
    def __new__(cls, **fields: Any) -> Batch: ...
    @property
    def duration(self) -> float: ...
    @property
    def steps(self) -> int: ...
    @property
    def kinetic(self) -> list[float]: ...
    @property
    def impulse_moment(self) -> list[float]: ...
    @property
    def collisions(self) -> int: ...
    @property
    def first_contacts(self) -> int: ...
    @property
    def overlap_all(self) -> float: ...
    @property
    def overlap_first(self) -> float: ...
    @property
    def overlap_max(self) -> float: ...
    @property
    def impact_speed(self) -> float: ...
    @property
    def dt_min(self) -> float: ...
    @property
    def dt_max(self) -> float: ...
    @property
    def zero_offset_instants(self) -> int: ...
    @property
    def spin(self) -> list[float]: ...
    def __add__(self, value: Batch, /) -> Batch: ...
    def __radd__(self, value: Batch, /) -> Batch: ...
    def __eq__(self, value: object, /) -> bool: ...
    def as_dict(self) -> dict[str, Any]: ...

@final
class OverlapDiagnostics:
    @property
    def dt(self) -> float: ...
    @property
    def dt_history(self) -> npt.NDArray[np.float64]: ...
    @property
    def retunes(self) -> int: ...
    @property
    def floor_bound(self) -> int: ...
    @property
    def cap_bound(self) -> int: ...
    @property
    def rebuilds(self) -> int: ...

@final
class SoftDiagnostics:
    @property
    def dt(self) -> float: ...
    @property
    def rebuilds(self) -> int: ...

@final
class EventDiagnostics:
    @property
    def tc(self) -> float: ...
    @property
    def tc_fired(self) -> int: ...
    @property
    def events(self) -> int: ...

@final
class Simulation:
    def __new__(
        cls,
        scene: Scene,
        *,
        threads: int | None = None,
        positions: npt.NDArray[np.float64] | None = None,
        velocities: npt.NDArray[np.float64] | None = None,
        spins: list[float] | None = None,
        offset: float = 0.0,
        spectrum_grid: int | None = None,
        filter_half_width: int = 5,
        ic: float = 1.0,
        exact_field: bool = False,
        measure_impacts: bool = False,
        profile_strips: int | None = None,
    ) -> Simulation: ...
    @staticmethod
    def from_checkpoint(data: bytes, *, threads: int | None = None) -> Simulation: ...
    def checkpoint_bytes(self) -> bytes: ...
    def run_collisions(
        self, collisions: int, max_steps: int = ..., stop_at_zero_offset: bool = False
    ) -> bool: ...
    def run_steps(self, steps: int) -> None: ...
    def take_batch(self) -> Batch: ...
    def diagnostics(self) -> OverlapDiagnostics | SoftDiagnostics | EventDiagnostics: ...
    def take_spectrum(
        self,
    ) -> tuple[npt.NDArray[np.float64], float, int] | None: ...
    def take_impacts(
        self,
    ) -> tuple[float, int, int, npt.NDArray[np.uint64], int] | None: ...
    def take_profile(self) -> npt.NDArray[np.float64] | None: ...
    def positions(self) -> npt.NDArray[np.float64]: ...
    def velocities(self) -> npt.NDArray[np.float64]: ...
    def diameters(self) -> npt.NDArray[np.float64]: ...
    def spins(self) -> npt.NDArray[np.float64]: ...
    def peculiar_momentum(self) -> tuple[float, float]: ...
    def peculiar_energy(self) -> float: ...
    @property
    def strategy(self) -> str: ...
    @property
    def n_disks(self) -> int: ...
    @property
    def time(self) -> float: ...
    @property
    def steps(self) -> int: ...
    @property
    def collisions(self) -> int: ...
    @property
    def offset(self) -> float: ...
    @property
    def threads(self) -> int: ...

def set_parallel_min_disks(n: int) -> int: ...
def concentration_spectrum(
    positions: npt.NDArray[np.float64],
    box_length: float,
    grid: int,
    filter_half_width: int = 5,
    ic: float = 1.0,
    exact: bool = False,
    diameters: npt.NDArray[np.float64] | None = None,
) -> tuple[npt.NDArray[np.float64], float, int]: ...
def concentration_field(
    positions: npt.NDArray[np.float64],
    box_length: float,
    grid: int,
    filter_half_width: int = 5,
    ic: float = 1.0,
    exact: bool = False,
    diameters: npt.NDArray[np.float64] | None = None,
) -> npt.NDArray[np.float64]: ...
