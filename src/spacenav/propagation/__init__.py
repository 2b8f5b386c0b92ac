"""Propagators: how the protected object and the other objects move.

A propagator is built for one situation (``get_propagator(name)(situation)``) and
answers three questions in batch form, with times in seconds from the
situation's start:

- :meth:`Propagator.propagate`: states of a batch of (maneuvered) protected-object
  states, each given at its own time, at other times;
- :meth:`Propagator.object_states`: every other object on a shared time grid;
- :meth:`Propagator.object_states_at`: chosen objects at chosen times.

The engine only talks to this interface, so J2, SGP4 (objects from TLEs, see
:mod:`spacenav.propagation.sgp4`) or numerical propagators plug in by registering a
subclass; the engine does not change.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING

from ..errors import registered
from .propagator import KeplerPropagator, Propagator

if TYPE_CHECKING:  # a plug-in takes the domain's Situation but never imports the domain
    from ..model import Situation


def _sgp4(situation: Situation) -> Propagator:
    from .sgp4 import SGP4Propagator

    return SGP4Propagator(situation)


def _numerical(situation: Situation) -> Propagator:
    from .numerical import NumericalPropagator

    return NumericalPropagator(situation)


PROPAGATORS: dict[str, Callable[[Situation], Propagator]] = {"kepler": KeplerPropagator, "sgp4": _sgp4,
                                                             "numerical": _numerical}


def register_propagator(name: str, factory: Callable[[Situation], Propagator]) -> None:
    """Make a propagator available under ``name`` (ModelSettings.propagator)."""
    PROPAGATORS[name] = factory


def get_propagator(name: str, field: str = "propagator") -> Callable[[Situation], Propagator]:
    """The propagator factory registered as ``name``; a SpaceNavError naming ``field``, the known
    propagators and the closest one otherwise."""
    return registered(PROPAGATORS, name, "propagator", field)


__all__ = ["PROPAGATORS", "KeplerPropagator", "Propagator", "get_propagator", "register_propagator"]
