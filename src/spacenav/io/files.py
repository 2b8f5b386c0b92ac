"""Reading input files with errors that name the file."""

from __future__ import annotations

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
