"""Figures. Each function imports matplotlib when called and returns a Figure."""

from .microstructure import snapshot, spectrum
from .theory import anisotropy_vs_e, excursion_vs_L, stresses_vs_e

__all__ = ["anisotropy_vs_e", "excursion_vs_L", "snapshot", "spectrum", "stresses_vs_e"]
