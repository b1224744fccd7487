"""The measurements of :mod:`granshear.measure` under their former module name."""

from .measure import (
    CollisionsMeasure,
    CollisionStatistics,
    PairCorrelation,
    PairCorrelationMeasure,
    Profile,
    ProfileMeasure,
    Snapshots,
    SnapshotsMeasure,
    VelocityDistribution,
    VelocityDistributionMeasure,
)

__all__ = ["SnapshotsMeasure", "PairCorrelationMeasure", "VelocityDistributionMeasure",
           "CollisionsMeasure", "ProfileMeasure", "PairCorrelation", "VelocityDistribution",
           "Snapshots", "CollisionStatistics", "Profile"]
