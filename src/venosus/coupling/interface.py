"""Interface data: the named blocks of values that the solvers exchange on the fluid-solid interface.

In the Dirichlet-Neumann partitioning of Sec. 3.2.3 the fluid takes the interface displacement
``D`` and gives the stress ``tau`` (Eq. 3.18), the solid takes ``tau`` and gives ``D`` (Eq. 3.19).
An :class:`Interface` holds such data as named numpy blocks, e.g. ``{"displacement": (m, 3)}`` or
``{"pressure": (m,)}``, in a fixed order. The coupling algorithms work on the flat vector
(:meth:`Interface.flatten`) and give their result back in the same layout (:meth:`Interface.unflatten`).

An interface is immutable: its blocks are read-only arrays, and arithmetic (``+``, ``-``, scalar
``*`` and ``/``) returns a new interface. Two interfaces combine only if they have the same layout
(the same block names in the same order, the same shapes); anything else is an
:class:`~venosus.errors.InputError` naming both layouts.

>>> import numpy as np
>>> x = Interface({"displacement": np.zeros(3), "rotation": np.ones(2)})
>>> x.size, x.names
(5, ('displacement', 'rotation'))
>>> (2.0 * x - x).flatten().tolist()
[0.0, 0.0, 0.0, 1.0, 1.0]
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from typing import Any

import numpy as np

from venosus.errors import InputError


class Interface:
    """Named numpy blocks of interface data, in a fixed order.

    Args:
        blocks: block name -> array-like of numbers (any shape); copied as float arrays.

    Raises:
        InputError: no block, a name that is not a non-empty string, or a block that is not numeric.
    """

    __slots__ = ("_blocks",)
    __hash__ = None  # mutable-looking equality (exact, element by element), so not hashable

    def __init__(self, blocks: Mapping[str, Any]):
        if not isinstance(blocks, Mapping) or not blocks:
            raise InputError(f"Interface blocks = {blocks!r}: expected a non-empty mapping name -> array")
        out: dict[str, np.ndarray] = {}
        for name, value in blocks.items():
            if not isinstance(name, str) or not name:
                raise InputError(f"Interface block name {name!r}: expected a non-empty string")
            try:
                arr = np.array(value, dtype=float)
            except (TypeError, ValueError):
                raise InputError(f"Interface block {name!r} = {value!r}: expected an array of numbers") from None
            arr.setflags(write=False)
            out[name] = arr
        self._blocks = out

    # -- layout --------------------------------------------------------------------------------
    @property
    def names(self) -> tuple[str, ...]:
        """The block names, in order."""
        return tuple(self._blocks)

    @property
    def shapes(self) -> dict[str, tuple[int, ...]]:
        """Block name -> shape."""
        return {k: v.shape for k, v in self._blocks.items()}

    @property
    def size(self) -> int:
        """Number of values in all blocks together (the length of :meth:`flatten`)."""
        return int(sum(v.size for v in self._blocks.values()))

    def layout(self) -> tuple[tuple[str, tuple[int, ...]], ...]:
        """``((name, shape), ...)``: what two interfaces must share to combine."""
        return tuple((k, v.shape) for k, v in self._blocks.items())

    def check_layout(self, other: Interface, what: str = "interface") -> None:
        """Raise :class:`InputError` unless ``other`` is an interface with this layout.

        Args:
            other: the interface to compare.
            what: the name of ``other`` in the message (e.g. the argument it came from).
        """
        if not isinstance(other, Interface):
            raise InputError(f"{what} = {type(other).__name__}: expected an Interface with blocks {self._describe()}")
        if other.layout() != self.layout():
            raise InputError(f"{what} has blocks {other._describe()}: expected {self._describe()}")

    def _describe(self) -> str:
        return "{" + ", ".join(f"{k!r}: {v.shape}" for k, v in self._blocks.items()) + "}"

    # -- access --------------------------------------------------------------------------------
    def __getitem__(self, name: str) -> np.ndarray:
        try:
            return self._blocks[name]
        except KeyError:
            raise InputError(f"interface block {name!r}: not among {list(self._blocks)}") from None

    def __contains__(self, name: object) -> bool:
        return name in self._blocks

    def __iter__(self) -> Iterator[str]:
        return iter(self._blocks)

    def items(self):
        """``(name, block)`` pairs, in order (the blocks are read-only)."""
        return self._blocks.items()

    def copy(self) -> Interface:
        """An independent copy."""
        return Interface(self._blocks)

    def replace(self, **blocks: Any) -> Interface:
        """A copy with the named blocks replaced (same names and shapes, else :class:`InputError`)."""
        new = dict(self._blocks)
        for name, value in blocks.items():
            arr = np.asarray(value, dtype=float)
            if name not in new or arr.shape != new[name].shape:
                raise InputError(f"Interface.replace({name}=array of shape {arr.shape}): expected one of "
                                 f"{self._describe()}")
            new[name] = arr
        return Interface(new)

    def zeros_like(self) -> Interface:
        """An interface of this layout filled with zeros."""
        return Interface({k: np.zeros_like(v) for k, v in self._blocks.items()})

    # -- the flat vector -----------------------------------------------------------------------
    def flatten(self) -> np.ndarray:
        """All blocks, each in C order, one after the other, as a new 1D array of length :attr:`size`."""
        return np.concatenate([v.ravel() for v in self._blocks.values()])

    def unflatten(self, vector: Any) -> Interface:
        """An interface of this layout holding ``vector`` (the inverse of :meth:`flatten`).

        Raises:
            InputError: ``vector`` is not 1D of length :attr:`size`.
        """
        vec = np.asarray(vector, dtype=float)
        if vec.ndim != 1 or vec.size != self.size:
            raise InputError(f"vector of shape {vec.shape}: expected a 1D vector of length {self.size} "
                             f"for blocks {self._describe()}")
        out, start = {}, 0
        for k, v in self._blocks.items():
            out[k] = vec[start:start + v.size].reshape(v.shape)
            start += v.size
        return Interface(out)

    # -- norms and arithmetic ------------------------------------------------------------------
    def norm(self, order: float = 2) -> float:
        """The ``order``-norm of the flat vector (2: Euclidean, ``numpy.inf``: largest magnitude)."""
        return float(np.linalg.norm(self.flatten(), ord=order))

    def dot(self, other: Interface) -> float:
        """The Euclidean inner product of the flat vectors (same layout required)."""
        self.check_layout(other, "other")
        return float(self.flatten() @ other.flatten())

    def _combine(self, other: Any, op) -> Interface:
        self.check_layout(other, "right operand")
        return Interface({k: op(v, other._blocks[k]) for k, v in self._blocks.items()})

    def __add__(self, other: Interface) -> Interface:
        return self._combine(other, np.add)

    def __sub__(self, other: Interface) -> Interface:
        return self._combine(other, np.subtract)

    def __mul__(self, factor: float) -> Interface:
        if isinstance(factor, Interface) or not np.isscalar(factor):
            return NotImplemented
        return Interface({k: v * float(factor) for k, v in self._blocks.items()})

    __rmul__ = __mul__

    def __truediv__(self, factor: float) -> Interface:
        if isinstance(factor, Interface) or not np.isscalar(factor):
            return NotImplemented
        return Interface({k: v / float(factor) for k, v in self._blocks.items()})

    def __neg__(self) -> Interface:
        return Interface({k: -v for k, v in self._blocks.items()})

    def __eq__(self, other: object) -> bool:
        """Exact equality: same layout and every value equal (bit for bit, NaN never equal)."""
        if not isinstance(other, Interface) or other.layout() != self.layout():
            return False
        return all(np.array_equal(v, other._blocks[k]) for k, v in self._blocks.items())

    def __reduce__(self):
        return (Interface, ({k: np.array(v) for k, v in self._blocks.items()},))

    def __repr__(self) -> str:
        return f"Interface({self._describe()}, norm={self.norm():.6g})"
