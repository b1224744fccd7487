"""Measurements taken at the instants the sliding offset is zero (the cell is then exactly
periodic): snapshots, the pair correlation g(r, theta), the velocity distribution; and the
collision statistics. Each is switched on by name in ``simulate(..., measure=(...))``; one that
is not asked for is not computed. Every accumulator keeps its state in a dict of numbers and
arrays that a checkpoint stores as JSON, so runs with measurements resume bit for bit.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .bands import MODES, fourier_amplitudes

__all__ = ["SnapshotsMeasure", "PairCorrelationMeasure", "VelocityDistributionMeasure",
           "CollisionsMeasure", "ProfileMeasure", "PairCorrelation", "VelocityDistribution",
           "Snapshots", "CollisionStatistics", "Profile"]


def _frozen(a: Any) -> np.ndarray:
    arr = np.array(a, dtype=np.float64)
    arr.flags.writeable = False
    return arr


def _peculiar(pos: np.ndarray, vel: np.ndarray, L: float, gamma: float) -> np.ndarray:
    c = vel.copy()
    c[:, 0] -= gamma * (pos[:, 1] - L / 2)
    return c


# -- snapshots -------------------------------------------------------------------------------

@dataclass(frozen=True)
class Snapshots:
    """Frames at zero offset: ``times`` (n,), ``positions`` and ``velocities`` (n, J, 2)."""

    times: np.ndarray
    positions: np.ndarray
    velocities: np.ndarray


@dataclass(frozen=True)
class SnapshotsMeasure:
    """Positions and lab-frame velocities every ``every`` units of strain (at D = 0), at most
    ``max_frames`` per period."""

    every: int = 1
    max_frames: int = 1000
    name: str = field(default="snapshots", init=False)

    def new_state(self) -> dict:
        return {"count": 0, "times": [], "positions": [], "velocities": []}

    def sample(self, st: dict, pos, vel, time, L, gamma) -> None:
        st["count"] += 1
        if (st["count"] - 1) % self.every == 0 and len(st["times"]) < self.max_frames:
            st["times"].append(time)
            st["positions"].append(pos)
            st["velocities"].append(vel)

    def result(self, st: dict, **_: Any) -> Snapshots:
        return Snapshots(times=_frozen(st["times"]), positions=_frozen(st["positions"]),
                         velocities=_frozen(st["velocities"]))


# -- pair correlation ------------------------------------------------------------------------

@dataclass(frozen=True)
class PairCorrelation:
    """g(r, theta) of pair separations (theta folded into [0, 180) degrees, measured from the
    flow direction), its angular average g(r), and the bin centres."""

    r: np.ndarray
    theta_deg: np.ndarray
    g: np.ndarray
    g_r: np.ndarray
    n_samples: int


@dataclass(frozen=True)
class PairCorrelationMeasure:
    """g(r, theta) out to ``r_max`` (in d) in bins of ``dr`` and ``n_angles`` angles."""

    r_max: float = 5.0
    dr: float = 0.05
    n_angles: int = 36
    name: str = field(default="pair_correlation", init=False)

    def _bins(self) -> tuple[np.ndarray, np.ndarray]:
        return (np.linspace(0.0, self.r_max, round(self.r_max / self.dr) + 1),
                np.linspace(0.0, math.pi, self.n_angles + 1))

    def new_state(self) -> dict:
        r, t = self._bins()
        return {"n": 0, "n_disks": 0, "counts": np.zeros((len(r) - 1, len(t) - 1)).tolist()}

    def sample(self, st: dict, pos, vel, time, L, gamma) -> None:
        from scipy.spatial import cKDTree

        if self.r_max >= L / 2:
            raise ValueError(f"r_max = {self.r_max} must be below L/2 = {L / 2}")
        tree = cKDTree(np.mod(pos, L), boxsize=L)
        pairs = tree.query_pairs(self.r_max, output_type="ndarray")
        d = pos[pairs[:, 0]] - pos[pairs[:, 1]]
        d -= L * np.round(d / L)
        r = np.hypot(d[:, 0], d[:, 1])
        theta = np.mod(np.arctan2(d[:, 1], d[:, 0]), math.pi)
        rb, tb = self._bins()
        h, _, _ = np.histogram2d(r, theta, bins=(rb, tb))
        st["counts"] = np.asarray(st["counts"]) + h
        st["n"] += 1
        st["n_disks"] = len(pos)

    def result(self, st: dict, *, L: float, **_: Any) -> PairCorrelation | None:
        if st["n"] == 0:
            return None
        rb, tb = self._bins()
        j = st["n_disks"]
        # Ideal count of unordered pairs in a folded bin of area a: n_samples J (J-1) a / L^2.
        area = 0.5 * np.outer(rb[1:] ** 2 - rb[:-1] ** 2, np.diff(tb))
        g = np.array(st["counts"]) / (st["n"] * j * (j - 1) * area / L**2)
        return PairCorrelation(r=_frozen(0.5 * (rb[1:] + rb[:-1])),
                               theta_deg=_frozen(np.degrees(0.5 * (tb[1:] + tb[:-1]))),
                               g=_frozen(g), g_r=_frozen(g.mean(axis=1)), n_samples=st["n"])


# -- velocity distribution -------------------------------------------------------------------

@dataclass(frozen=True)
class VelocityDistribution:
    """Distribution of the peculiar velocity components scaled by their rms in each sample:
    ``x`` (bin centres), ``p_x``, ``p_y`` (normalised densities), and the flatness
    <C^4>/<C^2>^2 of each component (3 for a Gaussian)."""

    x: np.ndarray
    p_x: np.ndarray
    p_y: np.ndarray
    flatness_x: float
    flatness_y: float
    n_samples: int


@dataclass(frozen=True)
class VelocityDistributionMeasure:
    """Histogram of C_x / rms and C_y / rms over [-x_max, x_max] in ``bins`` bins."""

    bins: int = 120
    x_max: float = 6.0
    name: str = field(default="velocity_distribution", init=False)

    def new_state(self) -> dict:
        return {"n": 0, "hx": [0] * self.bins, "hy": [0] * self.bins, "m2": [0.0, 0.0],
                "m4": [0.0, 0.0]}

    def sample(self, st: dict, pos, vel, time, L, gamma) -> None:
        c = _peculiar(pos, vel, L, gamma)
        edges = np.linspace(-self.x_max, self.x_max, self.bins + 1)
        for k, key in ((0, "hx"), (1, "hy")):
            rms = math.sqrt(float(np.mean(c[:, k] ** 2))) or 1.0
            h, _ = np.histogram(c[:, k] / rms, bins=edges)
            st[key] = np.asarray(st[key]) + h
            st["m2"][k] += float(np.mean(c[:, k] ** 2))
            st["m4"][k] += float(np.mean(c[:, k] ** 4))
        st["n"] += 1

    def result(self, st: dict, **_: Any) -> VelocityDistribution | None:
        if st["n"] == 0:
            return None
        edges = np.linspace(-self.x_max, self.x_max, self.bins + 1)
        width = edges[1] - edges[0]
        px, py = (np.array(st[k], dtype=float) for k in ("hx", "hy"))
        n = st["n"]
        flat = [(st["m4"][k] / n) / (st["m2"][k] / n) ** 2 for k in (0, 1)]
        return VelocityDistribution(
            x=_frozen(0.5 * (edges[1:] + edges[:-1])), p_x=_frozen(px / px.sum() / width),
            p_y=_frozen(py / py.sum() / width), flatness_x=flat[0], flatness_y=flat[1],
            n_samples=n)


# -- collision statistics --------------------------------------------------------------------

@dataclass(frozen=True)
class CollisionStatistics:
    """Collision rate per disk (2 N / (J Theta), in gamma), mean impact speed g . k (gamma d),
    the share of repeat contacts, and the impact-speed density on log bins."""

    rate_per_disk: float
    mean_impact_speed: float
    repeat_fraction: float
    impact_speed: np.ndarray
    impact_density: np.ndarray


@dataclass(frozen=True)
class CollisionsMeasure:
    """Collision statistics; the impact speeds of all detected contacts are histogrammed in
    the core (only when this is asked for)."""

    name: str = field(default="collisions", init=False)
    core = {"measure_impacts": True}

    def from_core(self, batches: list[dict], impacts, n_disks: int, gamma: float
                  ) -> CollisionStatistics:
        n = sum(b["collisions"] for b in batches)
        dur = sum(b["duration"] for b in batches)
        first = sum(b["first_contacts"] for b in batches)
        lo, per_decade, _under, counts, _over = impacts
        k = np.arange(len(counts) + 1)
        edges = lo * 10.0 ** (k / per_decade)
        counts = np.asarray(counts, dtype=float)
        density = counts / max(counts.sum(), 1.0) / np.diff(edges)
        return CollisionStatistics(
            rate_per_disk=2.0 * n / (n_disks * dur) / gamma,
            mean_impact_speed=sum(b["impact_speed"] for b in batches) / max(n, 1) / gamma,
            repeat_fraction=1.0 - first / max(n, 1),
            impact_speed=_frozen(np.sqrt(edges[1:] * edges[:-1]) / gamma),
            impact_density=_frozen(density * gamma))


# -- mean-velocity profile -------------------------------------------------------------------

@dataclass(frozen=True)
class Profile:
    """The measured (strip- and time-averaged) mean-velocity and concentration profiles, and the
    kinetic stress against the measured profile beside the one against the imposed profile
    (SPEC section 4: a large-scale mode raises the latter).

    ``y`` strip centres in d; ``u`` measured mean velocity and ``u_imposed`` = gamma (y - L/2),
    both in gamma d; ``v`` the measured mean y-velocity (gamma d); ``nu`` the strip's area
    fraction; ``kinetic_stress`` and ``kinetic_stress_imposed`` (2, 2) in rho d^2 gamma^2. Their
    difference is the ``mean_flow_stress``, the strips' mean-flow energy (a band's): with
    du = u - u_imposed, ``(1/n) sum_j nu_j [[du du, du v], [v du, v v]]_j``.

    ``velocity_noise`` and ``concentration_noise`` are the root-mean-square Fourier amplitudes
    of strip means of independent disks, 2 sqrt(<C_x^2>/J)/gamma and 2 nu/sqrt(J) (see
    :mod:`granshear.bands`): a mode amplitude well above them is structure, not noise."""

    y: np.ndarray
    u: np.ndarray
    u_imposed: np.ndarray
    nu: np.ndarray
    kinetic_stress: np.ndarray
    kinetic_stress_imposed: np.ndarray
    v: np.ndarray
    velocity_noise: float
    concentration_noise: float

    @property
    def mean_flow_stress(self) -> np.ndarray:
        """(2, 2) the strips' mean-flow stress, kinetic_stress_imposed - kinetic_stress."""
        du = self.u - self.u_imposed
        return _frozen([[np.mean(self.nu * du * du), np.mean(self.nu * du * self.v)],
                        [np.mean(self.nu * self.v * du), np.mean(self.nu * self.v * self.v)]])

    def u_modes(self, modes=MODES) -> np.ndarray:
        """Amplitudes A_k of u - u_imposed (gamma d) at k = ``modes``."""
        return fourier_amplitudes(self.u - self.u_imposed, modes)

    def nu_modes(self, modes=MODES) -> np.ndarray:
        """Amplitudes A_k of nu(y) at k = ``modes``."""
        return fourier_amplitudes(self.nu, modes)


@dataclass(frozen=True)
class ProfileMeasure:
    """Strip sums of the peculiar velocity in the core (``strips`` strips across y; default one
    strip per 2 d). Besides the measured period's :class:`Profile`, the run keeps each period's
    and the band amplitudes and kinetic stresses of each batch
    (:class:`~granshear.bands.ProfileHistory`), and judges whether the flow drifts."""

    strips: int | None = None
    name: str = field(default="profile", init=False)

    def resolved_strips(self, L: float) -> int:
        return self.strips if self.strips is not None else max(1, round(L / 2))

    def from_core(self, sums, L: float, gamma: float, duration: float) -> Profile:
        s = np.asarray(sums, dtype=float)
        n = len(s)
        y = (np.arange(n) + 0.5) * L / n
        count, cx, cy, cxx, cxy, cyy = s.T
        with np.errstate(invalid="ignore", divide="ignore"):
            mean_cx = np.where(count > 0, cx / count, 0.0)
            mean_cy = np.where(count > 0, cy / count, 0.0)
        scale = math.pi / 4.0 / (L**2 * gamma**2 * duration)

        def tensor(xx, xy, yy):
            return _frozen([[xx.sum(), xy.sum()], [xy.sum(), yy.sum()]]) * scale

        measured = tensor(cxx - mean_cx * cx, cxy - mean_cx * cy, cyy - mean_cy * cy)
        imposed = tensor(cxx, cxy, cyy)
        imposed_u = gamma * (y - L / 2)
        disks = count.sum() / duration  # J: every disk is in one strip at every instant
        c2 = (cxx - mean_cx * cx).sum() / count.sum() if count.sum() > 0 else 0.0
        nu = count / duration * (math.pi / 4) / (L * L / n)
        return Profile(y=_frozen(y), u=_frozen((imposed_u + mean_cx) / gamma),
                       u_imposed=_frozen(imposed_u / gamma), nu=_frozen(nu),
                       kinetic_stress=_frozen(measured), kinetic_stress_imposed=imposed,
                       v=_frozen(mean_cy / gamma),
                       velocity_noise=2.0 * math.sqrt(max(c2, 0.0) / disks) / gamma,
                       concentration_noise=2.0 * float(nu.mean()) / math.sqrt(disks))
