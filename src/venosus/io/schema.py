"""A small strict schema layer for YAML/JSON configuration.

A :class:`Section` wraps one mapping of a configuration file and hands out typed values key by key.
Every value read is checked (type, sign, range) and every error names the file, the key path, the value
found and what was expected. :meth:`Section.done` raises on keys nobody read, suggesting the nearest
valid key, so a misspelt key is an error rather than silently ignored.

Typical use, inside a frozen dataclass's ``from_section`` constructor::

    s = Section(data, "net.yaml", "solver")
    cfl = s.number("cfl", default=0.9, lo=0.0, hi=1.0, lo_open=True)
    s.done()
"""

from __future__ import annotations

import difflib
import math
from collections.abc import Mapping
from typing import Any

from venosus.errors import InputError

_MISSING = object()


def suggest(key: str, valid: list[str] | tuple[str, ...]) -> str:
    """Return ``" (did you mean 'x'?)"`` for the nearest valid key, or ``""``.

    A valid key that extends the given one (a missing unit suffix, ``D_DVout`` -> ``D_DVout_mm``) wins
    over the closest spelling.
    """
    valid = [v for v in valid if str(v) != str(key)]  # never suggest the word that was given
    longer = sorted((str(v) for v in valid if str(v).startswith(f"{key}_")), key=len)
    if key and longer:
        return f" (did you mean '{longer[0]}'?)"
    near = difflib.get_close_matches(str(key), [str(v) for v in valid], n=1, cutoff=0.5)
    if not near:
        lowered = {str(v).lower().replace("_", "").replace(" ", ""): v for v in valid}
        k = str(key).lower().replace("_", "").replace(" ", "")
        if k in lowered:
            near = [lowered[k]]
    return f" (did you mean '{near[0]}'?)" if near else ""


class Section:
    """One mapping of a configuration, read strictly."""

    def __init__(self, data: Any, source: str, path: str = ""):
        self.source = source
        self.path = path
        if data is None:
            data = {}
        if not isinstance(data, Mapping):
            raise InputError(f"{self._where()}: expected a mapping of keys, got {_show(data)}")
        self.data = dict(data)
        for k in self.data:
            if not isinstance(k, str):
                raise InputError(f"{self._where()}: key {k!r} is not a string")
        self._read: set[str] = set()
        self._asked: set[str] = set()  # every key looked for: the valid keys, for suggestions

    # -- location -------------------------------------------------------------------------------
    def _where(self, key: str | None = None) -> str:
        p = self.path if key is None else (f"{self.path}.{key}" if self.path else key)
        return f"{self.source}: {p}" if p else self.source

    def error(self, key: str | None, message: str) -> InputError:
        return InputError(f"{self._where(key)}: {message}")

    # -- access ---------------------------------------------------------------------------------
    def has(self, key: str) -> bool:
        self._asked.add(key)
        return key in self.data

    def keys(self) -> list[str]:
        return list(self.data)

    def raw(self, key: str, default: Any = _MISSING) -> Any:
        self._asked.add(key)
        if key not in self.data:
            if default is _MISSING:
                raise self.error(key, f"missing (required){self._misspelt(key)}")
            return default
        self._read.add(key)
        return self.data[key]

    def section(self, key: str, default: Any = _MISSING) -> Section:
        value = self.raw(key, default)
        return Section(value, self.source, self._child(key))

    def _misspelt(self, key: str) -> str:
        """A hint naming an unknown key of this mapping that looks like ``key``, or ``""``."""
        unknown = [k for k in self.data if k not in self._read and k not in self._asked]
        near = difflib.get_close_matches(key, unknown, n=1, cutoff=0.5)
        if not near:
            k = key.lower().replace("_", "").replace(" ", "")
            near = [u for u in unknown if u.lower().replace("_", "").replace(" ", "") == k][:1]
        return f"; found unknown key '{near[0]}' (did you mean '{key}'?)" if near else ""

    def _child(self, key: str) -> str:
        return f"{self.path}.{key}" if self.path else key

    def number(self, key: str, default: Any = _MISSING, *, lo: float | None = None,
               hi: float | None = None, lo_open: bool = False, hi_open: bool = False,
               unit: str = "") -> float:
        value = self.raw(key, default)
        return check_number(value, self._where(key), lo=lo, hi=hi, lo_open=lo_open,
                            hi_open=hi_open, unit=unit)

    def positive(self, key: str, default: Any = _MISSING, unit: str = "") -> float:
        return self.number(key, default, lo=0.0, lo_open=True, unit=unit)

    def integer(self, key: str, default: Any = _MISSING, *, lo: int | None = None,
                hi: int | None = None) -> int:
        given = value = self.raw(key, default)
        where = self._where(key)
        if isinstance(value, str):  # PyYAML reads 1e3 as a string
            try:
                value = float(value)
            except ValueError:
                pass
        if isinstance(value, bool) or not isinstance(value, (int, float)) or (
                isinstance(value, float) and (not math.isfinite(value) or value != int(value))):
            raise InputError(f"{where}: expected an integer, got {_show(given)}")
        value = int(value)
        if lo is not None and value < lo:
            raise InputError(f"{where}: {value} is too small (expected >= {lo})")
        if hi is not None and value > hi:
            raise InputError(f"{where}: {value} is too large (expected <= {hi})")
        return value

    def string(self, key: str, default: Any = _MISSING, *, choices: tuple[str, ...] | None = None) -> str:
        value = self.raw(key, default)
        where = self._where(key)
        if not isinstance(value, str):
            raise InputError(f"{where}: expected a string, got {_show(value)}")
        if choices is not None and value not in choices:
            raise InputError(f"{where}: '{value}' is not one of {', '.join(choices)}"
                             f"{suggest(value, choices)}")
        return value

    def boolean(self, key: str, default: Any = _MISSING) -> bool:
        value = self.raw(key, default)
        if not isinstance(value, bool):
            raise InputError(f"{self._where(key)}: expected true or false, got {_show(value)}")
        return value

    def sequence(self, key: str, default: Any = _MISSING) -> list:
        value = self.raw(key, default)
        if not isinstance(value, (list, tuple)):
            raise InputError(f"{self._where(key)}: expected a list, got {_show(value)}")
        return list(value)

    def one_of(self, keys: tuple[str, ...]) -> str:
        """The single key of ``keys`` present in this mapping (exactly one must be)."""
        present = [k for k in keys if k in self.data]
        if len(present) != 1:
            unknown = [k for k in self.data if k not in keys]
            hint = suggest(unknown[0], keys) if unknown else ""
            found = ", ".join(map(str, self.data)) or "nothing"
            raise InputError(f"{self._where()}: expected exactly one of {', '.join(keys)}; "
                             f"found {found}{hint}")
        return present[0]

    def done(self) -> None:
        """Raise on keys that were never read (unknown or misspelt keys)."""
        extra = [k for k in self.data if k not in self._read]
        if extra:
            valid = sorted(self._asked | set(getattr(self, "_valid", ())))
            k = extra[0]
            if k in valid:  # a known key that the other keys given make meaningless
                used = ", ".join(sorted(self._read)) or "nothing"
                raise InputError(f"{self._where(k)}: '{k}' cannot be used together with the other keys "
                                 f"given here ({used})")
            raise InputError(f"{self._where(k)}: unknown key '{k}'"
                             f"{suggest(k, [v for v in valid if v not in self.data])}")

    def only(self, *keys: str) -> Section:
        """Raise at once on a key not in ``keys`` (with the nearest valid key), before anything is read.

        Checking this first means a misspelt key is reported as such, not as the required key it
        was meant to be being "missing".
        """
        self.allow(*keys)
        for k in self.data:
            if k not in keys:
                raise InputError(f"{self._where(k)}: unknown key '{k}'"
                                 f"{suggest(k, [v for v in keys if v not in self.data])}")
        return self

    def allow(self, *keys: str) -> Section:
        """Declare further valid keys (used for suggestions when those keys were absent)."""
        self._valid = tuple(getattr(self, "_valid", ())) + keys
        return self


def check_number(value: Any, where: str, *, lo: float | None = None, hi: float | None = None,
                 lo_open: bool = False, hi_open: bool = False, unit: str = "") -> float:
    """Check that ``value`` is a finite real number within the given bounds."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        if isinstance(value, str):
            try:
                value = float(value)
            except ValueError:
                raise InputError(f"{where}: expected a number{_u(unit)}, got {_show(value)}") from None
        else:
            raise InputError(f"{where}: expected a number{_u(unit)}, got {_show(value)}")
    try:
        value = float(value)
    except OverflowError:
        raise InputError(f"{where}: expected a finite number{_u(unit)}, got an integer of "
                         f"{len(str(abs(value)))} digits") from None
    if not math.isfinite(value):
        raise InputError(f"{where}: expected a finite number{_u(unit)}, got {value}")
    if lo is not None and (value <= lo if lo_open else value < lo):
        rel = ">" if lo_open else ">="
        raise InputError(f"{where}: {value:g}{_u(unit)} is out of range (expected {rel} {lo:g})")
    if hi is not None and (value >= hi if hi_open else value > hi):
        rel = "<" if hi_open else "<="
        raise InputError(f"{where}: {value:g}{_u(unit)} is out of range (expected {rel} {hi:g})")
    return value


def printable(text: str) -> str:
    """``text`` with every non-printable character (newline, tab, NUL, ...) escaped, so that a message
    quoting a user's key or value stays one readable line."""
    return "".join(c if c.isprintable() else repr(c)[1:-1] for c in str(text))


def _u(unit: str) -> str:
    return f" [{unit}]" if unit else ""


def _show(value: Any) -> str:
    text = repr(value)
    if len(text) > 60:
        text = text[:57] + "..."
    return f"{type(value).__name__} {text}"
