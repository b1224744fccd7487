"""Type stubs of the Rust extension. The wrapper (`granshear.simulate`) is the documented API."""

from typing import Any, final

import numpy as np
import numpy.typing as npt

__all__ = [
    "__version__",
    "BUILD_PROFILE",
    "Simulation",
    "check_scene",
    "concentration_spectrum",
    "concentration_field",
    "EventSimulation",
]

__version__: str
BUILD_PROFILE: str

@final
class Simulation:
    def __new__(
        cls,
        *,
        area_fraction: float,
        restitution: float,
        box_length: float,
        shear_rate: float = 1.0,
        seed: int = 0,
        tolerance: float | None = None,
        overlap_rule: str = "all",
        dt_floor: float = 0.1,
        initial_fluctuation: float = 0.1,
        threads: int | None = None,
        positions: npt.NDArray[np.float64] | None = None,
        velocities: npt.NDArray[np.float64] | None = None,
        offset: float = 0.0,
        spectrum_grid: int | None = None,
        filter_half_width: int = 5,
        ic: float = 1.0,
        exact_field: bool = False,
        strategy: str = "overlap",
        contact_time: float | None = None,
        steps_per_contact: float = 50.0,
        friction: float | None = None,
        tangential_restitution: float | None = None,
        spins: list[float] | None = None,
        measure_impacts: bool = False,
        size_ratio: float | None = None,
        large_fraction: float = 0.5,
        size_max: float | None = None,
        profile_strips: int | None = None,
    ) -> Simulation: ...
    def take_profile(self) -> npt.NDArray[np.float64] | None: ...
    def diameters(self) -> npt.NDArray[np.float64]: ...
    def take_impacts(
        self,
    ) -> tuple[float, int, int, npt.NDArray[np.uint64], int] | None: ...
    def spins(self) -> npt.NDArray[np.float64]: ...
    def take_spectrum(
        self,
    ) -> tuple[npt.NDArray[np.float64], float, int] | None: ...
    def checkpoint_bytes(self) -> bytes: ...
    @staticmethod
    def from_checkpoint(data: bytes, *, threads: int | None = None) -> Simulation: ...
    def run_collisions(
        self, collisions: int, max_steps: int = ..., stop_at_zero_offset: bool = False
    ) -> bool: ...
    def run_steps(self, steps: int) -> None: ...
    def take_batch(self) -> dict[str, Any]: ...
    def take_dt_history(self) -> npt.NDArray[np.float64]: ...
    def positions(self) -> npt.NDArray[np.float64]: ...
    def velocities(self) -> npt.NDArray[np.float64]: ...
    def peculiar_momentum(self) -> tuple[float, float]: ...
    def peculiar_energy(self) -> float: ...
    @property
    def n_disks(self) -> int: ...
    @property
    def time(self) -> float: ...
    @property
    def steps(self) -> int: ...
    @property
    def collisions(self) -> int: ...
    @property
    def dt(self) -> float: ...
    @property
    def offset(self) -> float: ...
    @property
    def threads(self) -> int: ...
    @property
    def controller_counts(self) -> tuple[int, int, int]: ...
    @property
    def rebuilds(self) -> int: ...

@final
class EventSimulation:
    """Exact event-driven hard disks in the same sliding cell (the accuracy reference)."""

    def __new__(
        cls,
        *,
        area_fraction: float,
        restitution: float,
        box_length: float,
        shear_rate: float = 1.0,
        seed: int = 0,
        initial_fluctuation: float = 0.1,
        threads: int | None = None,
        positions: npt.NDArray[np.float64] | None = None,
        velocities: npt.NDArray[np.float64] | None = None,
        offset: float = 0.0,
        tc: float | None = None,
        spectrum_grid: int | None = None,
        filter_half_width: int = 5,
        ic: float = 1.0,
        exact_field: bool = False,
    ) -> EventSimulation: ...
    def run_collisions(self, collisions: int, max_steps: int = ...) -> bool: ...
    def run_steps(self, steps: int) -> None: ...
    def take_batch(self) -> dict[str, Any]: ...
    def take_dt_history(self) -> npt.NDArray[np.float64]: ...
    def take_spectrum(self) -> tuple[npt.NDArray[np.float64], float, int] | None: ...
    def positions(self) -> npt.NDArray[np.float64]: ...
    def velocities(self) -> npt.NDArray[np.float64]: ...
    def peculiar_momentum(self) -> tuple[float, float]: ...
    def peculiar_energy(self) -> float: ...
    @property
    def n_disks(self) -> int: ...
    @property
    def time(self) -> float: ...
    @property
    def steps(self) -> int: ...
    @property
    def collisions(self) -> int: ...
    @property
    def dt(self) -> float: ...
    @property
    def offset(self) -> float: ...
    @property
    def threads(self) -> int: ...
    @property
    def tc(self) -> float: ...
    @property
    def controller_counts(self) -> tuple[int, int, int]: ...

def check_scene(
    *,
    area_fraction: float,
    restitution: float,
    box_length: float,
    shear_rate: float = 1.0,
    tolerance: float | None = None,
    dt_floor: float = 0.1,
    strategy: str = "overlap",
    contact_time: float | None = None,
    steps_per_contact: float = 50.0,
    friction: float | None = None,
    tangential_restitution: float | None = None,
    size_ratio: float | None = None,
    large_fraction: float = 0.5,
    size_max: float | None = None,
) -> tuple[int, float, float]: ...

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
