"""Simulated stresses beside the kinetic theory that applies to them (`Result.theory()`).

As in Hopkins & Louge (1991): the dilute limit of Jenkins & Richman for the kinetic stresses
(offered for nu <= DILUTE_MAX_NU), the dense limit for the collisional stresses (for
nu >= DENSE_MIN_NU), and, beyond the paper, the full Gaussian theory of
:func:`granshear.theory.full` for both parts and their sum at any nu.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from . import theory

if TYPE_CHECKING:
    from .result import Result

__all__ = ["TheoryComparison", "compare_with_theory"]

DILUTE_MAX_NU = 0.25
DENSE_MIN_NU = 0.4
_COMPONENTS = (("T11", 0, 0, 1.0), ("-T21", 1, 0, -1.0), ("T22", 1, 1, 1.0))


@dataclass(frozen=True)
class TheoryComparison:
    """Rows of (theory, part, component, simulated, standard error, predicted, rel. diff)."""

    rows: tuple[dict, ...]

    def table(self) -> str:
        lines = [f"{'theory':<8}{'part':<13}{'comp':>5}{'simulated':>20}{'theory':>10}"
                 f"{'rel diff':>10}"]
        for r in self.rows:
            lines.append(f"{r['theory']:<8}{r['part']:<13}{r['component']:>5}"
                         f"{r['simulated']:>11.4f} ± {r['sem']:<6.4f}{r['predicted']:>10.4f}"
                         f"{100 * r['rel_diff']:>+9.1f}%")
        return "\n".join(lines)

    def __str__(self) -> str:
        return self.table()


def compare_with_theory(result: Result, *, g0: str = "henderson") -> TheoryComparison:
    """Compare a result with the dilute (kinetic), dense (collisional) and full theories."""
    nu, e = result.nu, result.e
    if not e < 1.0:
        raise ValueError("e = 1 has no steady state: the kinetic theory has nothing to predict")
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
    return TheoryComparison(rows=tuple(rows))
