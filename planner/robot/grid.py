"""Evaluating CasADi Functions on grids of samples: through numpy buffers, and once per grid.

:func:`call_dense` hands a Function caller-owned numpy buffers (``casadi.FunctionBuffer``)
instead of converting every argument to and from ``DM`` element by element, which on long grids
costs more than the evaluation itself. :class:`GridMemo` keeps the last results by the exact bytes
of their arguments, so that two consumers of one sampled trajectory (the verifier and the CSV
writer) evaluate its torques once.
"""

from __future__ import annotations

import hashlib
import threading
from collections import OrderedDict
from collections.abc import Callable

import casadi as ca
import numpy as np


def call_dense(f: ca.Function, args: list[np.ndarray]) -> np.ndarray:
    """``f(*args)`` for a Function of dense matrix inputs and one dense output, as an array of its shape.

    The values pass through a ``casadi.FunctionBuffer`` (caller-owned column-major buffers): the
    same evaluation as ``f(*args)`` without its element-by-element conversion of every argument
    to and from ``DM``, which costs more than the evaluation itself on long grids. A Function of
    another shape is called the ordinary way.
    """
    args = [np.asarray(a, float) for a in args]
    if f.n_out() != 1 or not f.sparsity_out(0).is_dense() or len(args) != f.n_in() or \
            any(a.shape != f.size_in(i) or not f.sparsity_in(i).is_dense() for i, a in enumerate(args)):
        return np.asarray(f(*args))
    buffer, evaluate = f.buffer()  # one per call: a buffer holds work vectors, not to be shared by threads
    flat = [np.ascontiguousarray(a.T).ravel() for a in args]  # each input's values in column-major order
    for i, a in enumerate(flat):
        buffer.set_arg(i, memoryview(a))  # type: ignore[call-arg, arg-type]  # SWIG takes (buffer, size) as one
    rows, cols = f.size_out(0)
    out = np.empty(rows * cols)
    buffer.set_res(0, memoryview(out))  # type: ignore[call-arg, arg-type]
    evaluate()
    return np.ascontiguousarray(out.reshape(cols, rows).T)  # row-major, as np.asarray(DM) gives it


class GridMemo:
    """The last ``size`` results of a pure function of arrays, keyed by the arguments' exact bytes.

    Equal bytes give the stored result (a copy: callers may write into it); anything else is computed.
    """

    def __init__(self, size: int = 16):
        self._empty(size)

    def _empty(self, size: int) -> None:
        self.size = size
        self._store: OrderedDict[bytes, np.ndarray] = OrderedDict()
        self._lock = threading.Lock()  # dask runs problems in threads

    @staticmethod
    def key(parts: tuple) -> bytes:
        h = hashlib.blake2b(digest_size=20)
        for x in parts:
            if isinstance(x, np.ndarray):
                a = np.ascontiguousarray(x)
                h.update(f"{a.dtype.str}{a.shape}".encode())
                h.update(a.data)
            else:
                h.update(repr(x).encode())
        return h.digest()

    def get(self, parts: tuple, compute: Callable[[], np.ndarray]) -> np.ndarray:
        """The result stored for ``parts`` (strings, numbers, arrays), else ``compute()`` (then stored)."""
        k = self.key(parts)
        with self._lock:
            hit = self._store.get(k)
            if hit is not None:
                self._store.move_to_end(k)
                return hit.copy(order="K")  # the computed array's memory layout (it orders numpy's sums)
        value = np.asarray(compute())
        with self._lock:
            self._store[k] = value.copy(order="K")
            while len(self._store) > self.size:
                self._store.popitem(last=False)
        return value

    def __getstate__(self) -> dict:  # a pickled robot carries no results and no lock
        return {"size": self.size}

    def __setstate__(self, state: dict) -> None:
        self._empty(state["size"])
