"""se2sim: a planar SE(2) robot motion simulator (Lie groups, pymunk physics, rerun logs)."""

from se2sim.lie import SE2, SO2

__version__ = "0.3.1"
__all__ = ["SE2", "SO2", "__version__"]
