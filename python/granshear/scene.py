"""The scene: what is simulated (SPEC sections 1 and 8)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from . import _core
from .contact import Bidisperse, Rough, Smooth, UniformSizes

__all__ = ["Scene", "CLASSIC_L", "STRATEGIES", "SOFT_CONTACT_FRACTION", "mean_free_time"]

#: The ways to simulate a scene.
STRATEGIES = ("overlap", "soft", "event")
#: Default soft-disk contact time, as a fraction of the kinetic theory's mean free time.
SOFT_CONTACT_FRACTION = 0.02


def mean_free_time(nu: float, e: float) -> float:
    """Mean time between a disk's collisions, 1 / (2 n d g0 sqrt(pi T)), with T from the full
    kinetic theory (units d = 1, gamma = 1)."""
    from . import theory

    t = float(theory.full(nu=nu, e=e).temperature)
    n = 4.0 * nu / math.pi
    return 1.0 / (2.0 * n * float(theory.g0_henderson(nu)) * math.sqrt(math.pi * t))

#: The paper's cell sizes L = N a d, a = 0.92/sqrt(2), N = 32, 64, 128, 256 (SPEC section 1).
CLASSIC_L = {n: n * 0.92 / math.sqrt(2.0) for n in (32, 64, 128, 256)}


def _number(name: str, value: object) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        try:
            import numpy as np

            if isinstance(value, np.generic) and np.issubdtype(type(value), np.number):
                return float(value)  # type: ignore[arg-type]
        except ImportError:  # pragma: no cover
            pass
        raise TypeError(f"{name} must be a real number, got {type(value).__name__}")
    return float(value)


@dataclass(frozen=True)
class Scene:
    """A sheared cell of identical smooth inelastic disks, validated on creation.

    Parameters
    ----------
    nu : float
        Area fraction nu of the disks, 0 < nu < 0.9069; what the initializer can place depends
        on L (random insertion up to 0.45, a perturbed triangular lattice above).
    e : float
        Normal coefficient of restitution, 0 <= e <= 1. At e = 1 shear heats the flow without
        bound and there is no steady state. ``e=`` alone means smooth disks.
    L : float
        Side of the square periodic cell in disk diameters d, L >= 4. The paper's cells are
        ``CLASSIC_L[32] = 20.82``, ``CLASSIC_L[64] = 41.63``, 83.27 and 166.53.
    seed : int
        Seed of the initial state (positions and velocity fluctuations).
    tolerance : float or None
        Target mean overlap of detected collisions as a fraction of d, 0 < tolerance <= 0.1.
        ``None`` picks the classic value for nu (2% at 0.1, 1% at 0.3, 0.5% at 0.6,
        interpolated in log).
    gamma : float
        Shear rate gamma > 0 (stresses, scaled by rho d^2 gamma^2, do not depend on it).
    overlap_rule : {"all", "first"}
        Which collisions the step controller averages the overlap over: ``"all"`` (the paper's
        literal rule, repeat contacts included) or ``"first"`` (only pairs that did not overlap
        the step before).
    dt_floor : float
        The step never falls below this fraction of what the first-contact rule asks for, so
        repeat contacts in dense inelastic flows cannot collapse it; 0 <= dt_floor <= 1.
    strategy : {"overlap", "soft", "event"}
        ``"overlap"``: the hard-particle/overlap method (default; accuracy knob ``tolerance``).
        ``"soft"``: spring-dashpot soft disks (accuracy knob ``contact_time``), 0 < e <= 1.
        ``"event"``: exact event-driven hard disks (no knob; the TC model against inelastic
        collapse), the reference for what accuracy costs. Smooth equal disks; measures
        stresses and the spectrum; no checkpoints.
    contact_time : float or None
        Soft disks: duration t_c of a contact in 1/gamma. ``None`` picks
        ``SOFT_CONTACT_FRACTION`` of the mean free time that the kinetic theory
        (:func:`granshear.theory.full`) predicts for the scene.
    steps_per_contact : float
        Soft disks: the fixed step is t_c / steps_per_contact (default 50).
    contact : Smooth or Rough, optional
        The contact law, ``granshear.Smooth(e)`` (the default, from ``e``) or
        ``granshear.Rough(e, mu, beta0)``.
    diameters : Bidisperse or UniformSizes, optional
        Disks of two sizes, ``granshear.Bidisperse(ratio=1.4, fraction=0.5)``, or an even
        spread, ``granshear.UniformSizes(max=1.5)``; default: all of diameter d. Rough disks
        and the event-driven strategy need equal disks.
    """

    nu: float
    e: float | None = None
    L: float | None = None
    seed: int = 0
    tolerance: float | None = None
    gamma: float = 1.0
    overlap_rule: str = "all"
    dt_floor: float = 0.1
    strategy: str = "overlap"
    contact_time: float | None = None
    steps_per_contact: float = 50.0
    contact: Smooth | Rough | None = None
    diameters: Bidisperse | UniformSizes | None = None
    n_disks: int = field(init=False)
    real_nu: float = field(init=False)

    def __post_init__(self) -> None:
        if self.L is None:
            raise TypeError("Scene needs L, the side of the cell in d")
        if self.contact is None:
            if self.e is None:
                raise TypeError("Scene needs e, or a contact law: contact=granshear.Smooth(e)")
            object.__setattr__(self, "contact", Smooth(_number("e", self.e)))
        elif not isinstance(self.contact, (Smooth, Rough)):
            raise TypeError(f"contact must be granshear.Smooth or granshear.Rough, got "
                            f"{type(self.contact).__name__}")
        elif self.e is not None and _number("e", self.e) != self.contact.e:
            raise ValueError(f"e = {self.e} contradicts the contact law's e = {self.contact.e}")
        object.__setattr__(self, "e", self.contact.e)
        if self.diameters is not None and not isinstance(self.diameters,
                                                         (Bidisperse, UniformSizes)):
            raise TypeError(f"diameters must be granshear.Bidisperse or UniformSizes, got "
                            f"{type(self.diameters).__name__}")
        if self.strategy == "event" and self.diameters is not None:
            raise ValueError("the event-driven strategy has equal disks only")
        if isinstance(self.contact, Rough) and self.strategy != "overlap":
            raise ValueError(f"rough disks run with strategy 'overlap', not {self.strategy!r}")
        for name in ("nu", "e", "L", "gamma", "dt_floor", "steps_per_contact"):
            object.__setattr__(self, name, _number(name, getattr(self, name)))
        for name in ("tolerance", "contact_time"):
            if getattr(self, name) is not None:
                object.__setattr__(self, name, _number(name, getattr(self, name)))
        if self.strategy not in STRATEGIES:
            raise ValueError(f"strategy = {self.strategy!r} is not one of {STRATEGIES}")
        if isinstance(self.seed, bool) or not isinstance(self.seed, int) or self.seed < 0:
            raise TypeError(f"seed must be a non-negative integer, got {self.seed!r}")
        if self.overlap_rule not in ("all", "first"):
            raise ValueError(f"overlap_rule = {self.overlap_rule!r} is not one of 'all', 'first'")
        if not (self.gamma > 0.0):
            from .errors import ParameterError

            raise ParameterError(f"gamma = {self.gamma} is out of range: 0 < gamma <= 1e12")
        n, real_nu, tol = _core.check_scene(
            area_fraction=self.nu,
            restitution=self.e,
            box_length=self.L,
            shear_rate=self.gamma,
            tolerance=self.tolerance,
            dt_floor=self.dt_floor,
            strategy=self.strategy,
            contact_time=self.contact_time,
            steps_per_contact=self.steps_per_contact,
            **self.contact.core_kwargs(),
            **self._size_kwargs(),
        )
        object.__setattr__(self, "tolerance", tol)
        object.__setattr__(self, "n_disks", n)
        object.__setattr__(self, "real_nu", real_nu)

    def _size_kwargs(self) -> dict:
        return self.diameters.core_kwargs() if self.diameters is not None else {}

    @property
    def steady_possible(self) -> bool:
        """False for e = 1: nothing dissipates the viscous heating."""
        return self.e < 1.0

    def resolved_contact_time(self) -> float:
        """Soft disks: the contact time in 1/gamma (``contact_time``, or the default)."""
        if self.contact_time is not None:
            return self.contact_time
        return SOFT_CONTACT_FRACTION * mean_free_time(self.real_nu, min(self.e, 0.99)) / self.gamma

    def core_kwargs(self) -> dict:
        """The keyword arguments of ``_core.Simulation`` (or, for ``strategy="event"``,
        ``_core.EventSimulation``) for this scene."""
        if self.strategy == "event":
            return dict(area_fraction=self.nu, restitution=self.e, box_length=self.L,
                        shear_rate=self.gamma, seed=self.seed,
                        initial_fluctuation=0.1 * self.gamma)
        soft = {}
        if self.strategy == "soft":
            soft = dict(strategy="soft", contact_time=self.resolved_contact_time(),
                        steps_per_contact=self.steps_per_contact)
        return dict(**soft, **self.contact.core_kwargs(), **self._size_kwargs(),
            area_fraction=self.nu,
            restitution=self.e,
            box_length=self.L,
            shear_rate=self.gamma,
            seed=self.seed,
            tolerance=self.tolerance,
            overlap_rule=self.overlap_rule,
            dt_floor=self.dt_floor,
            initial_fluctuation=0.1 * self.gamma,
        )
