"""Figures. Each function imports matplotlib when called and returns a Figure."""

from .theory import anisotropy_vs_e, excursion_vs_L, stresses_vs_e

__all__ = ["anisotropy_vs_e", "excursion_vs_L", "stresses_vs_e"]
