"""Simulated stresses beside the kinetic theory that applies to them (`Result.theory()`).

As in Hopkins & Louge (1991): the dilute limit of Jenkins & Richman for the kinetic stresses
(offered for nu <= DILUTE_MAX_NU), the dense limit for the collisional stresses (for
nu >= DENSE_MIN_NU), and, beyond the paper, the full Gaussian theory of
:func:`granshear.theory.full` for both parts and their sum at any nu.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from typing import TYPE_CHECKING

from . import theory
from .contact import Rough
from .errors import ParameterError

if TYPE_CHECKING:
    from .result import Result

__all__ = ["TheoryComparison", "compare_with_theory"]

DILUTE_MAX_NU = 0.25
DENSE_MIN_NU = 0.4
_COMPONENTS = (("T11", 0, 0, 1.0), ("-T21", 1, 0, -1.0), ("T22", 1, 1, 1.0))


@dataclass(frozen=True)
class TheoryComparison:
    """Rows of (theory, part, component, simulated, standard error, predicted, rel. diff);
    ``caveat`` says why the theory does not describe the run, where it does not (the
    theories are those of smooth disks of one size, restitution the same at every speed)."""

    rows: tuple[dict, ...]
    caveat: str | None = None

    def table(self) -> str:
        lines = [] if self.caveat is None else [f"note: {self.caveat}"]
        lines += [f"{'theory':<8}{'part':<13}{'comp':>5}{'simulated':>20}{'theory':>10}"
                  f"{'rel diff':>10}"]
        for r in self.rows:
            lines.append(f"{r['theory']:<8}{r['part']:<13}{r['component']:>5}"
                         f"{r['simulated']:>11.4f} ± {r['sem']:<6.4f}{r['predicted']:>10.4f}"
                         f"{100 * r['rel_diff']:>+9.1f}%")
        return "\n".join(lines)

    def __str__(self) -> str:
        return self.table()


def compare_with_theory(result: Result, *, g0: str = "henderson") -> TheoryComparison:
    """Compare a result with the dilute (kinetic), dense (collisional) and full theories. For a
    run the theories do not describe (rough disks, several sizes, a restitution that rises
    below an impact speed) the comparison comes with a caveat and a warning: a reference, not
    a test."""
    nu, e = result.nu, result.e
    if not e < 1.0:
        raise ParameterError("e = 1 has no steady state: the kinetic theory has nothing to "
                             "predict")
    caveat = _caveat(result.scene)
    if caveat is not None:
        warnings.warn(f"Result.theory(): {caveat}", UserWarning, stacklevel=3)
    s = result.stress
    plan = []
    if nu <= DILUTE_MAX_NU:
        dil = theory.dilute(e=e, nu=nu, g0=g0)
        plan.append(("dilute", "kinetic", dil.stress, s.kinetic, s.kinetic_err))
    if nu >= DENSE_MIN_NU:
        den = theory.dense(nu=nu, e=e, g0=g0)
        plan.append(("dense", "collisional", den.stress, s.collisional, s.collisional_err))
    ful = theory.full(nu=nu, e=e, g0=g0)
    plan += [("full", "kinetic", ful.kinetic, s.kinetic, s.kinetic_err),
             ("full", "collisional", ful.collisional, s.collisional, s.collisional_err),
             ("full", "total", ful.stress, s.total, s.total_err)]
    rows = []
    for name, part, pred, sim, err in plan:
        for comp, i, j, sign in _COMPONENTS:
            p, v = sign * float(pred[i, j]), sign * float(sim[i, j])
            rows.append(dict(theory=name, part=part, component=comp, simulated=v,
                             sem=float(err[i, j]), predicted=p, rel_diff=v / p - 1.0))
    return TheoryComparison(rows=tuple(rows), caveat=caveat)


def _caveat(scene) -> str | None:
    """Why the smooth, equal-disk theories do not describe ``scene``, if they do not."""
    why = []
    if isinstance(scene.contact, Rough):
        why.append(f"rough disks (mu = {scene.contact.mu}, beta0 = {scene.contact.beta0})")
    elif scene.contact.v0:
        why.append(f"a restitution that rises to 1 below v0 = {scene.contact.v0}")
    if scene.diameters is not None:
        why.append(f"disks of several sizes ({scene.diameters})")
    if not why:
        return None
    return (f"the theories are those of smooth disks of one size with a constant restitution; "
            f"this run has {' and '.join(why)}: the comparison is a reference, not a test")
