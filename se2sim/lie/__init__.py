"""Lie groups over float64 numpy arrays: batched, immutable, exact. Numpy only."""

from se2sim.lie.frame import Frame
from se2sim.lie.se2 import SE2
from se2sim.lie.so2 import SO2

__all__ = ["SE2", "SO2", "Frame"]
