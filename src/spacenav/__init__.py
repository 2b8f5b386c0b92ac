"""SpaceNav: automatic planning of satellite collision-avoidance maneuvers."""

__version__ = "0.1.0"
