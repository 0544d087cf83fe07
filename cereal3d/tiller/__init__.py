"""Tiller traits from the actual-size model (automatic) or from CloudCompare picks (landmarks)."""

from cereal3d.tiller.measure import (  # noqa: F401
    AutoResult,
    SampleResult,
    Trait,
    measure_auto,
    measure_landmarks,
    measure_sample,
)
from cereal3d.tiller.params import TillerParams  # noqa: F401
