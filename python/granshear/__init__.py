"""granshear: rapid granular shear flows of inelastic disks in a sliding periodic cell.

The quick path is one call::

    import granshear as gs
    r = gs.simulate(nu=0.3, e=0.5, L=41.63, seed=1)
    print(r.stress.table())

Every public submodule is an attribute too, imported on first use (PEP 562), so that
``import granshear`` stays fast: ``gs.theory.dense(nu=0.5, e=0.5)``, ``gs.plot``,
``gs.trajectory``, ``gs.bands``, ...
"""

import importlib as _importlib

from ._core import __version__
from .accuracy import AccuracyCost, accuracy_cost
from .advisor import Advice, advise
from .bands import Drift, ProfileHistory, fourier_amplitudes
from .contact import Bidisperse, Rough, Smooth, UniformSizes
from .errors import (
    CheckpointError,
    KeywordError,
    NoSteadyStateWarning,
    ParameterError,
    SimulationError,
    ToleranceWarning,
)
from .measure import (
    CollisionsMeasure,
    PairCorrelationMeasure,
    ProfileMeasure,
    SnapshotsMeasure,
    SpectrumMeasure,
    VelocityDistributionMeasure,
)
from .result import EventDiagnostics, OverlapDiagnostics, Period, Result, SoftDiagnostics, Stress
from .run import resume, simulate
from .scene import CLASSIC_L, Scene
from .spectrum import Spectrum, power_spectrum
from .study import SizeStudy, size_study
from .sweep import sweep

__all__ = [
    "AccuracyCost",
    "Advice",
    "Bidisperse",
    "CLASSIC_L",
    "CheckpointError",
    "CollisionsMeasure",
    "Drift",
    "EventDiagnostics",
    "OverlapDiagnostics",
    "SoftDiagnostics",
    "PairCorrelationMeasure",
    "ProfileHistory",
    "ProfileMeasure",
    "SnapshotsMeasure",
    "VelocityDistributionMeasure",
    "NoSteadyStateWarning",
    "ToleranceWarning",
    "ParameterError",
    "KeywordError",
    "Period",
    "Result",
    "Rough",
    "Scene",
    "SimulationError",
    "SizeStudy",
    "Smooth",
    "Spectrum",
    "SpectrumMeasure",
    "UniformSizes",
    "Stress",
    "__version__",
    "accuracy_cost",
    "advise",
    "fourier_amplitudes",
    "power_spectrum",
    "resume",
    "simulate",
    "size_study",
    "sweep",
    "theory",
]

#: Public submodules, reachable as attributes (``gs.theory``); imported on first access. The
#: function ``gs.sweep`` keeps its name: its module is ``import granshear.sweep``.
SUBMODULES = ("accuracy", "advisor", "bands", "checkpoint", "cli", "cli_options", "comparison",
              "contact", "errors", "measure", "modes", "observers", "plot", "result", "run",
              "scene", "spectrum", "stability", "store", "study", "theory", "trajectory",
              "validate")


def __getattr__(name: str):
    if name in SUBMODULES:
        return _importlib.import_module(f".{name}", __name__)
    raise AttributeError(f"module 'granshear' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(SUBMODULES))
