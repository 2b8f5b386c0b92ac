"""Reading input files with errors that name the file."""

from __future__ import annotations

import math
import re
from pathlib import Path

from ..errors import FormatError


def read_text(path: str | Path) -> str:
    """The text of a file; a missing or unreadable file is a :class:`FormatError`."""
    try:
        return Path(path).read_text()
    except OSError as err:
        raise FormatError(f"cannot read file: {err.strerror}", source=str(path)) from None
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
    if not _NUMBER.match(text):
        raise FormatError(f"line {lineno}: not a finite number", field=field, value=text.strip(), source=source)
    return float(text)
