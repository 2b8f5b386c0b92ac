"""Errors SpaceNav raises for bad input.

Every user mistake surfaces as a :class:`SpaceNavError` (a ``ValueError``) whose
message names the file (when there is one), the field and the offending value, so
the command line can print it as one line without a traceback.
"""

from __future__ import annotations

import difflib
from collections.abc import Iterable, Mapping
from typing import Any, TypeVar

T = TypeVar("T")


class SpaceNavError(ValueError):
    """Base class of all input errors.

    Attributes
    ----------
    source : str or None
        The file (or other input) the value came from.
    field : str or None
        Dotted path of the field, e.g. ``objects[2].elements.e``.
    value : Any
        The offending value (``MISSING`` when the field is absent).
    reason : str
        What is wrong, in words.
    """

    def __init__(self, reason: str, *, field: str | None = None, value: Any = None,
                 source: str | None = None, has_value: bool = True) -> None:
        self.reason = reason
        self.field = field
        self.value = value
        self.source = source
        self.has_value = has_value
        super().__init__(self._message())

    def _message(self) -> str:
        parts = []
        if self.source:
            parts.append(str(self.source))
        if self.field:
            parts.append(f"field '{self.field}'")
        if self.field and self.has_value:
            text = repr(self.value)
            parts.append(f"value {text if len(text) <= 120 else text[:117] + '...'}")
        head = ": ".join([", ".join(parts)]) if parts else ""
        return f"{head}: {self.reason}" if head else self.reason

    def with_source(self, source: str) -> SpaceNavError:
        """Return this error with the file name filled in (keeps the type)."""
        if self.source is None:
            self.source = str(source)
            self.args = (self._message(),)
        return self

    def within(self, prefix: str) -> SpaceNavError:
        """Prefix the field path, e.g. ``within('objects[2]')``."""
        self.field = f"{prefix}.{self.field}" if self.field else prefix
        self.args = (self._message(),)
        return self


class ScenarioError(SpaceNavError):
    """A scenario (situation) file or object is invalid."""


class PlanError(SpaceNavError):
    """A maneuver plan is invalid or breaks the situation's restrictions."""


class FormatError(SpaceNavError):
    """A file cannot be parsed in its declared format."""


def missing(field: str, source: str | None = None, cls: type[SpaceNavError] = ScenarioError) -> SpaceNavError:
    """Error for a mandatory field that is absent."""
    return cls("is missing (required)", field=field, source=source, has_value=False)


def registered(registry: Mapping[str, T], name: Any, kind: str, field: str) -> T:
    """``registry[name]``, or the :func:`unknown_name` error naming ``field`` (the one lookup of every
    plug-in registry: propagators, Pc methods, rewards, agents)."""
    try:
        return registry[name]
    except (KeyError, TypeError):
        raise unknown_name(kind, name, registry, field) from None


def unknown_name(kind: str, value: Any, known: Iterable[str], field: str,
                 cls: type[SpaceNavError] = SpaceNavError) -> SpaceNavError:
    """Error for a name that no registry holds: the known names and, for a near miss, the closest
    one ("unknown propagator (known: kepler, sgp4); did you mean 'sgp4'?"), as Gymnasium's
    ``make`` says for an environment id."""
    names = sorted(known)
    hint = ""
    if isinstance(value, str):
        close = difflib.get_close_matches(value, names, n=1, cutoff=0.6)
        hint = f"; did you mean '{close[0]}'?" if close else ""
    return cls(f"unknown {kind} (known: {', '.join(names)}){hint}", field=field, value=value)
