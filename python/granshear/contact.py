"""Contact laws. Each is its own compiled inner loop in the core; a scene picks one."""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["Smooth", "Rough"]


@dataclass(frozen=True)
class Smooth:
    """Smooth disks: a normal impulse with restitution ``e`` (0 <= e <= 1); no spins."""

    e: float

    def core_kwargs(self) -> dict:
        return {}


@dataclass(frozen=True)
class Rough:
    """Rough disks (Walton's model, SPEC section 3): normal restitution ``e``, Coulomb friction
    ``mu`` >= 0 and tangential restitution ``beta0`` in [-1, 1] (sticking contacts reverse their
    slip by beta0, sliding ones are limited by mu). Spins are stored and measured only for
    these. ``mu = 0`` or ``beta0 = -1`` gives the smooth trajectory exactly."""

    e: float
    mu: float
    beta0: float

    def core_kwargs(self) -> dict:
        return dict(friction=float(self.mu), tangential_restitution=float(self.beta0))
