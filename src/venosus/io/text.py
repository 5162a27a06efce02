"""Reading a user's text file with one-line errors (missing, unreadable, not text)."""

from __future__ import annotations

from pathlib import Path

from venosus.errors import InputError


def read_text(path, kind: str, encoding: str = "utf-8-sig") -> str:
    """The text of ``path``; ``kind`` names the file in messages ("scenario file", "IVC waveform table")."""
    try:
        return Path(path).read_text(encoding=encoding)
    except UnicodeDecodeError as exc:
        raise InputError(f"{path}: the {kind} is not a text file (byte {exc.start} is not UTF-8)") from None
    except OSError as exc:
        raise InputError(f"{path}: cannot read the {kind}: {exc.strerror}") from None
    except ValueError as exc:  # e.g. an embedded NUL in the path
        raise InputError(f"{path!r}: cannot read the {kind}: {exc}") from None
