"""Reading input files with errors that name the file."""

from __future__ import annotations

import math
import re
from pathlib import Path

from ..errors import FormatError, SpaceNavError
from ..ranges import shown

#: Largest input file read (bytes): a whole CelesTrak catalog is ~30 MB as OMM CSV, a CDM a few kB.
MAX_INPUT_BYTES = 256 * 1024 * 1024


def read_bytes(path: str | Path, *, cls: type[SpaceNavError] = FormatError) -> bytes:
    """The bytes of an input file; a missing, unreadable or larger than :data:`MAX_INPUT_BYTES` file is
    a ``cls`` error naming it."""
    path = Path(path)
    try:
        size = path.stat().st_size
        if size > MAX_INPUT_BYTES:
            raise cls(f"is {size / 2**20:.0f} MiB: larger than an input can be ({MAX_INPUT_BYTES / 2**20:.0f} MiB)",
                      source=str(path), has_value=False)
        return path.read_bytes()
    except OSError as err:
        raise cls(f"cannot read file: {err.strerror}", source=str(path)) from None


def read_text(path: str | Path) -> str:
    """The UTF-8 text of an input file (:func:`read_bytes`); other bytes are a :class:`FormatError`."""
    try:
        return read_bytes(path).decode("utf-8")
    except UnicodeDecodeError:
        raise FormatError("not a text file (cannot decode it as UTF-8)", source=str(path)) from None


def write_text(path: str | Path, text: str) -> None:
    """Write a file; a path that cannot be written is a :class:`FormatError`."""
    try:
        Path(path).write_text(text)
    except OSError as err:
        raise FormatError(f"cannot write file: {err.strerror}", source=str(path)) from None


_NUMBER = re.compile(r"^\s*[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?\s*$")


def parse_number(text: str, *, field: str, lineno: int, source: str, allow_nan: bool = False) -> float:
    """A decimal number from a text file (no '_' separators, no inf; 'nan' only when
    allowed); anything else is a :class:`FormatError` naming the line, field and text."""
    if allow_nan and text.strip().lower() == "nan":
        return math.nan
    if not _NUMBER.match(text) or not math.isfinite(float(text)):  # 5000 digits match, and are inf
        raise FormatError(f"line {lineno}: not a finite number", field=field, value=shown(text.strip()),
                          source=source)
    return float(text)
