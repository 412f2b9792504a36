"""Evaluating CasADi Functions on grids of samples through numpy buffers.

:func:`call_dense` hands a Function caller-owned numpy buffers (``casadi.FunctionBuffer``)
instead of converting every argument to and from ``DM`` element by element, which on long grids
costs more than the evaluation itself. (Long grids of an SX Function go to numpy instead,
:mod:`planner.robot.sx_numpy`; the verifier hands its samples and torques to the CSV writer,
:class:`planner.verify.Samples`.)
"""

from __future__ import annotations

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
