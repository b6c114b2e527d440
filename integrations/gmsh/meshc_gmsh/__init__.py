"""meshc-gmsh: mesh a gmsh model with meshc's corners and interval counts (see README.md)."""

from .cli import main, run

__all__ = ["main", "run"]
