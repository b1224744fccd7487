"""The scene: what is simulated (SPEC sections 1 and 8)."""

from __future__ import annotations

import dataclasses
import inspect
import math
import numbers
import re
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from . import _core
from .checks import as_float, shown
from .contact import Bidisperse, Rough, Smooth, UniformSizes
from .errors import KeywordError, ParameterError

__all__ = ["Scene", "CLASSIC_L", "STRATEGIES", "KNOBS", "SOFT_CONTACT_FRACTION", "mean_free_time"]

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


@dataclass(frozen=True)
class Scene:
    """A sheared cell of inelastic disks, validated on creation (by the core, ``_core.Scene``:
    every bad value or combination is a :class:`~granshear.errors.ParameterError` naming the
    parameter).

    Parameters
    ----------
    nu : float
        Area fraction nu of the disks, 0 < nu < 0.9069; what the initializer can place depends
        on L (random insertion up to 0.45, a perturbed triangular lattice above).
    e : float
        Normal coefficient of restitution, 0 <= e <= 1. At e = 1 shear heats the flow without
        bound and there is no steady state. ``e=`` alone means smooth disks.
    L : float
        Side of the square periodic cell in disk diameters d, 4 <= L <= 1e5. The paper's cells
        are ``CLASSIC_L[32] = 20.82``, ``CLASSIC_L[64] = 41.63``, 83.27 and 166.53.
    seed : int
        Seed of the initial state (positions and velocity fluctuations).
    tolerance : float or None
        Target mean overlap of detected collisions as a fraction of d, 0 < tolerance <= 0.1.
        ``None`` picks the classic value for nu (2% at 0.1, 1% at 0.3, 0.5% at 0.6,
        interpolated in log). The overlap strategy only, as are ``overlap_rule``, ``dt_floor``
        and ``correction``: another strategy refuses them (and keeps ``tolerance`` None).
    gamma : float
        Shear rate, gamma = 0 or 1e-12 <= gamma <= 1e12 (stresses, scaled by rho d^2 gamma^2,
        do not depend on it). A scene without shear (0) can be stepped by the core
        (``_core.Simulation``);
        ``simulate`` and the other run protocols need gamma > 0.
    overlap_rule : {"all", "first"}
        Which collisions the step controller averages the overlap over: ``"all"`` (the paper's
        literal rule, repeat contacts included) or ``"first"`` (only pairs that did not overlap
        the step before).
    dt_floor : float
        The step never falls below this fraction of what the first-contact rule asks for, so
        repeat contacts in dense inelastic flows cannot collapse it; 0 <= dt_floor <= 1.
    correction : {None, "contact_time"}
        When in its step the overlap method applies a collision. ``None``: the paper's classic
        rule, at the end of the step along the normal found there (first-order error, about
        the tolerance). ``"contact_time"``: at the instant of contact within the step, along
        the normal at contact, after which both disks fly the rest of the step with their new
        velocities (positions and kinetic stress). The overlap strategy only.
    strategy : {"overlap", "soft", "event"}
        ``"overlap"``: the hard-particle/overlap method (default; accuracy knob ``tolerance``).
        ``"soft"``: spring-dashpot soft disks (accuracy knob ``contact_time``), 0 < e <= 1.
        ``"event"``: exact event-driven hard disks (no knob; the TC model against inelastic
        collapse, see ``tc``), the reference for what accuracy costs. Smooth or rough disks,
        equal or of several sizes; every measurement and checkpoints, as the overlap method.
    contact_time : float or None
        Soft disks (and only they, as ``steps_per_contact``): duration t_c of a contact in
        1/gamma. ``None`` picks
        ``SOFT_CONTACT_FRACTION`` of the mean free time that the kinetic theory
        (:func:`granshear.theory.full`) predicts for the scene.
    steps_per_contact : float
        Soft disks: the fixed step is t_c / steps_per_contact (default 50).
    tc : float or None
        Event-driven strategy only: the TC time (in 1/gamma) of the TC model; a collision of a disk
        that collided less than ``tc`` before is elastic, which prevents inelastic collapse.
        ``None`` picks the core's default (1e-6); 0 turns the rule off.
    contact : Smooth or Rough, optional
        The contact law, ``granshear.Smooth(e)`` (the default, from ``e``) or
        ``granshear.Rough(e, mu, beta0)``.
    diameters : Bidisperse or UniformSizes, optional
        Disks of two sizes, ``granshear.Bidisperse(ratio=1.4, fraction=0.5)``, or an even
        spread, ``granshear.UniformSizes(max=1.5)``; default: all of diameter d. Every
        strategy, contact law and measurement takes sizes (soft disks have no rough law: the
        core says why).
    """

    nu: float
    e: float | None = None
    L: float | None = None
    seed: int = 0
    tolerance: float | None = None
    gamma: float = 1.0
    overlap_rule: str = _core.DEFAULT_OVERLAP_RULE
    dt_floor: float = _core.DEFAULT_DT_FLOOR
    strategy: str = "overlap"
    contact_time: float | None = None
    steps_per_contact: float = _core.DEFAULT_STEPS_PER_CONTACT
    contact: Smooth | Rough | None = None
    diameters: Bidisperse | UniformSizes | None = None
    tc: float | None = None
    correction: str | None = None
    n_disks: int = field(init=False)
    real_nu: float = field(init=False)

    def __post_init__(self) -> None:
        if self.L is None:
            raise ParameterError("L: the scene needs L, the side of the cell in d")
        contact = self.contact
        if contact is None:
            if self.e is None:
                raise ParameterError("e: the scene needs e, or a contact law: "
                                     "contact=granshear.Smooth(e)")
            contact = Smooth(self.e)
            object.__setattr__(self, "contact", contact)
        elif not isinstance(contact, (Smooth, Rough)):
            raise ParameterError(f"contact: must be granshear.Smooth or granshear.Rough, got "
                                 f"{type(contact).__name__}")
        elif self.e is not None and self.e != contact.e:
            raise ParameterError(f"e = {self.e} contradicts the contact law's e = "
                                 f"{contact.e}")
        object.__setattr__(self, "e", contact.e)
        if self.diameters is not None and not isinstance(self.diameters,
                                                         (Bidisperse, UniformSizes)):
            raise ParameterError(f"diameters: must be granshear.Bidisperse or UniformSizes, "
                                 f"got {type(self.diameters).__name__}")
        core = self._build(resolved=False)
        # Plain Python numbers from here on (numpy scalars in, JSON-friendly fields out).
        for name in _FLOATS:
            if getattr(self, name) is not None:
                object.__setattr__(self, name, float(getattr(self, name)))
        object.__setattr__(self, "seed", int(self.seed))
        object.__setattr__(self, "tolerance",
                           core.tolerance if self.strategy == "overlap" else None)
        object.__setattr__(self, "n_disks", core.n_disks)
        object.__setattr__(self, "real_nu", core.real_nu)

    # L, e and contact as typed for the rest of the package: never None once built
    # (__post_init__ refuses None or fills it in).
    @property
    def _L(self) -> float:
        assert self.L is not None
        return self.L

    @property
    def _e(self) -> float:
        assert self.e is not None
        return self.e

    @property
    def _contact(self) -> Smooth | Rough:
        assert self.contact is not None
        return self.contact

    def _keywords(self) -> dict[str, Any]:
        kw: dict[str, Any] = dict(
            nu=self.nu, e=self.e, L=self.L, gamma=self.gamma, seed=self.seed,
            strategy=self.strategy, tolerance=self.tolerance, overlap_rule=self.overlap_rule,
            dt_floor=self.dt_floor, contact_time=self.contact_time,
            steps_per_contact=self.steps_per_contact, tc=self.tc, correction=self.correction)
        kw.update(self._contact.core_keywords())
        if self.diameters is not None:
            kw.update(self.diameters.core_keywords())
        return kw

    def _build(self, *, resolved: bool) -> _core.Scene:
        """The core's scene (which validates). Soft disks get the resolved contact time; its
        default needs the real area fraction, so a first scene without it gives that."""
        kw = self._keywords()
        if kw["strategy"] == "soft" and kw["contact_time"] is None:
            if resolved:
                kw["contact_time"] = self.resolved_contact_time()
            else:
                # The same disks as an overlap scene (the soft knobs its defaults).
                probe = _new_core_scene({**kw, "strategy": "overlap",
                                         **{k: _DEFAULTS[k] for k in KNOBS["soft"]}})
                kw["contact_time"] = _default_contact_time(probe.real_nu, self._e, self.gamma)
            try:
                return _new_core_scene(kw)
            except ParameterError as err:
                if not str(err).startswith("contact_time"):
                    raise
                raise ParameterError(
                    f"contact_time: the default, {SOFT_CONTACT_FRACTION} of the mean free time "
                    f"at gamma = {self.gamma}, is {kw['contact_time']:.6g}, out of the soft "
                    f"disks' range ({err}); give contact_time") from None
        return _new_core_scene(kw)

    def core_scene(self) -> _core.Scene:
        """The core's scene (``_core.Scene``), built anew (a Scene stays picklable)."""
        return self._build(resolved=True)

    def __repr__(self) -> str:
        """The fields, without the other strategies' knobs (all at their defaults)."""
        others = {n for s, names in KNOBS.items() if s != self.strategy for n in names}
        fields = [f"{f.name}={getattr(self, f.name)!r}" for f in dataclasses.fields(self)
                  if f.repr and f.name not in others]
        return f"Scene({', '.join(fields)})"

    def with_strategy(self, strategy: str, **knobs: Any) -> Scene:
        """The same flow simulated another way: ``strategy`` with ``knobs`` (its own:
        ``tolerance``, ``overlap_rule``, ``dt_floor``, ``correction`` for ``"overlap"``;
        ``contact_time``, ``steps_per_contact`` for ``"soft"``; ``tc`` for ``"event"``). The
        new strategy's other knobs are kept, those of the others go back to their defaults
        (a scene refuses a knob its strategy does not read)."""
        others = {name: _DEFAULTS[name] for s, names in KNOBS.items() if s != strategy
                  for name in names}
        return dataclasses.replace(self, strategy=strategy, **{**others, **knobs})

    def settings(self) -> dict[str, Any]:
        """How the scene is simulated, flat and JSON-friendly (the leading columns of a result's
        row): the geometry and seed, the strategy and its knobs, the contact law and the sizes.
        Every key is always there, None where it does not apply (a knob of another strategy,
        a rough disk's friction on smooth disks), so that rows of different scenes share
        their columns. ``correction`` None is the classic rule; ``tc`` None the core's
        default; ``contact_time`` is the one in use."""
        contact, sizes = self.contact, self.diameters
        overlap, soft = self.strategy == "overlap", self.strategy == "soft"
        return dict(
            nu_requested=self.nu, e=self.e, L=self.L, seed=self.seed, gamma=self.gamma,
            strategy=self.strategy,
            tolerance=self.tolerance if overlap else None,
            overlap_rule=self.overlap_rule if overlap else None,
            dt_floor=self.dt_floor if overlap else None,
            correction=self.correction if overlap else None,
            contact_time=self.resolved_contact_time() if soft else None,
            steps_per_contact=self.steps_per_contact if soft else None,
            tc=self.tc if self.strategy == "event" else None,
            contact="rough" if isinstance(contact, Rough) else "smooth",
            v0=contact.v0 if isinstance(contact, Smooth) else None,
            mu=contact.mu if isinstance(contact, Rough) else None,
            beta0=contact.beta0 if isinstance(contact, Rough) else None,
            diameters=("bidisperse" if isinstance(sizes, Bidisperse) else
                       "uniform" if isinstance(sizes, UniformSizes) else "equal"),
            size_ratio=sizes.ratio if isinstance(sizes, Bidisperse) else None,
            large_fraction=sizes.fraction if isinstance(sizes, Bidisperse) else None,
            size_max=sizes.max if isinstance(sizes, UniformSizes) else None,
        )

    @property
    def steady_possible(self) -> bool:
        """False for e = 1: nothing dissipates the viscous heating."""
        return self._e < 1.0

    @property
    def free_time(self) -> float:
        """The kinetic theory's mean free time of this scene, in 1/gamma (e taken at most 0.99):
        the unit of the soft disks' contact-time ladders."""
        return _free_time(self.real_nu, self._e, self.gamma)

    def resolved_contact_time(self) -> float:
        """Soft disks: the contact time in 1/gamma (``contact_time``, or the default)."""
        if self.contact_time is not None:
            return self.contact_time
        return _default_contact_time(self.real_nu, self._e, self.gamma)


def as_scene(scene: Scene | None, scene_kwargs: dict[str, Any], entry: Any = None) -> Scene:
    """The scene of an entry point (``entry``, the function) that takes a Scene or its fields
    as keywords; a keyword that is neither a field nor one of the entry's options is a
    KeywordError naming it and what it may have meant."""
    fields = [f.name for f in dataclasses.fields(Scene) if f.init]
    unknown = [k for k in scene_kwargs if k not in fields]
    if unknown:
        import inspect

        options = [] if entry is None else [
            n for n, p in inspect.signature(entry).parameters.items()
            if p.kind is p.KEYWORD_ONLY]
        where = f"{entry.__name__}()" if entry is not None else "this call"
        raise KeywordError(not_a_keyword(unknown[0], where, fields, options))
    if scene is None:
        return Scene(**scene_kwargs)
    if scene_kwargs:
        raise KeywordError("give either a Scene or its fields as keywords, not both")
    if not isinstance(scene, Scene):
        raise ParameterError(f"scene must be a granshear.Scene, got {type(scene).__name__}")
    return scene


def not_a_keyword(name: str, where: str, fields: list[str], options: list[str],
                  besides: str = "") -> str:
    """The message for a keyword ``name`` that ``where`` does not take: the nearest of its
    scene fields and options, and all of them."""
    import difflib

    near = difflib.get_close_matches(name, fields + options, n=1)
    hint = f" (did you mean {near[0]}?)" if near else ""
    return (f"{name}: not a keyword of {where}{hint}; it takes the scene's fields "
            f"{', '.join(fields)}" + (f" and the options {', '.join(options)}" if options else "")
            + (f" ({besides})" if besides else ""))


#: Each strategy's knobs (a scene refuses those of another strategy).
KNOBS = {"overlap": ("tolerance", "overlap_rule", "dt_floor", "correction"),
         "soft": ("contact_time", "steps_per_contact"), "event": ("tc",)}
#: The fields' defaults.
_DEFAULTS = {f.name: f.default for f in dataclasses.fields(Scene) if f.init}
#: The fields that are numbers.
_FLOATS = ("nu", "e", "L", "gamma", "dt_floor", "steps_per_contact", "tolerance",
           "contact_time", "tc")
#: Core keywords that are not the scene's own field names.
_FIELD_OF = {"mu": "contact", "beta0": "contact", "v0": "contact", "size_ratio": "diameters",
             "large_fraction": "diameters", "size_max": "diameters"}


def _free_time(real_nu: float, e: float, gamma: float) -> float:
    """The kinetic theory's mean free time in 1/gamma, e capped at 0.99 (elastic disks under
    shear have no steady temperature to take it from)."""
    return mean_free_time(real_nu, min(e, 0.99)) / gamma


def _default_contact_time(real_nu: float, e: float, gamma: float) -> float:
    """SOFT_CONTACT_FRACTION of the kinetic theory's mean free time (of a scene the core has
    already accepted)."""
    try:
        return SOFT_CONTACT_FRACTION * _free_time(real_nu, e, gamma)
    except (ValueError, ArithmeticError) as err:
        raise ParameterError(f"contact_time: the kinetic theory gives no mean free time for "
                             f"nu = {real_nu}, e = {e} ({err}); give contact_time") from None


def _new_core_scene(kw: dict[str, Any]) -> _core.Scene:
    """``_core.Scene(**kw)`` (which checks every range and combination), after the keywords are
    turned into the types the core takes, so that a wrong type is a ParameterError naming its
    field rather than pyo3's TypeError naming none."""
    typed = {k: _typed(k, v) for k, v in kw.items()}
    try:
        return _core.Scene(**typed)
    except ParameterError as err:
        # An int beyond the floats reached the core as inf: its message shows it as given.
        said = re.match(r"(\w+) = (-?inf)\b", str(err))
        given = [] if said is None else [
            v for k, v in kw.items() if isinstance(v, numbers.Integral)
            and str(typed[k]) == said[2] and k.endswith(said[1])]
        if said is None or len(given) != 1:
            raise
        raise ParameterError(f"{said[1]} = {shown(given[0])}{str(err)[said.end():]}") from None


#: The core keywords that take None (not given), from the core's own signature.
_TAKES_NONE = frozenset(k for k, p in inspect.signature(_core.Scene).parameters.items()
                        if p.default is None)


def _typed(key: str, value: Any) -> Any:
    """``value`` as the type of core keyword ``key`` (None stays None where the core takes
    it)."""
    name = _FIELD_OF.get(key, key)
    if value is None:
        if key in _TAKES_NONE:
            return None
        default = _DEFAULTS.get(name, dataclasses.MISSING)
        raise ParameterError(f"{name} = None: the scene needs {name}" if default is
                             dataclasses.MISSING else f"{name} = None: give a value or leave "
                             f"it out (its default is {default!r})")
    if key in ("strategy", "overlap_rule", "correction"):
        if not isinstance(value, str):
            raise ParameterError(f"{name} = {value!r} must be a string")
        return value
    if key == "seed":
        if (isinstance(value, bool) or not isinstance(value, (int, np.integer))
                or not 0 <= value < 2**64):
            raise ParameterError(f"seed = {value!r} must be an integer, 0 <= seed < 2^64")
        return int(value)
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ParameterError(f"{name} = {value!r} must be a real number ({key})")
    return as_float(value)  # an int beyond the floats is +-inf, which the core refuses by range
