"""Contact laws and size distributions. Each law is its own compiled inner loop in the core;
a scene picks one, and equal disks pay nothing for sizes."""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["Smooth", "Rough", "Bidisperse", "UniformSizes"]


@dataclass(frozen=True)
class Smooth:
    """Smooth disks: a normal impulse with restitution ``e`` (0 <= e <= 1); no spins.

    ``v0`` (in gamma d, optional): impacts slower than v0 are elastic, the restitution that
    rises to 1 at low impact speeds of DEM and experiments, which keeps dense inelastic flows
    of hard disks from collapsing. The hard-disk strategies only (overlap, event)."""

    e: float
    v0: float | None = None

    def core_keywords(self) -> dict:
        """Keywords of ``_core.Scene`` (none for the default, smooth at every speed)."""
        return {} if self.v0 is None else dict(v0=self.v0)


@dataclass(frozen=True)
class Rough:
    """Rough disks (Walton's model, SPEC section 3): normal restitution ``e``, Coulomb friction
    ``mu`` in [0, 1e6] and tangential restitution ``beta0`` in [-1, 1] (sticking contacts
    reverse their slip by beta0, sliding ones are limited by mu). Spins are stored and
    measured only for these. ``mu = 0`` or ``beta0 = -1`` gives the smooth trajectory exactly."""

    e: float
    mu: float
    beta0: float

    def core_keywords(self) -> dict:
        """Keywords of ``_core.Scene``."""
        return dict(mu=self.mu, beta0=self.beta0)


@dataclass(frozen=True)
class Bidisperse:
    """Two sizes: a number fraction ``fraction`` (0 to 1) of large disks of diameter
    ``ratio`` d (1 <= ratio <= 10), the rest of diameter d, the unit of length. Masses are
    proportional to areas, contacts at (d_i + d_j) / 2, and nu counts the real areas.
    ``ratio=1`` reproduces the equal-disk run exactly."""

    ratio: float
    fraction: float = 0.5

    def core_keywords(self) -> dict:
        """Keywords of ``_core.Scene``."""
        return dict(size_ratio=self.ratio, large_fraction=self.fraction)


@dataclass(frozen=True)
class UniformSizes:
    """Diameters spread evenly over [d, ``max`` d] (1 <= max <= 10): the J quantiles of a
    uniform distribution, so the spread is exact for any J. Masses are proportional to areas
    and nu counts the real areas."""

    max: float

    def core_keywords(self) -> dict:
        """Keywords of ``_core.Scene``."""
        return dict(size_max=self.max)
