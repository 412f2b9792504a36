"""A CasADi SX Function evaluated on a whole grid of samples at once, by numpy.

CasADi's virtual machine runs a Function's instruction list once per sample; a mapped Function
does the same N times. Run once over arrays instead, each instruction is one numpy operation on
all N samples: for the 1 kHz grids of the verifier (inverse dynamics, tool points) that is 5 to 10
times faster. :func:`grid_evaluator` turns the instruction list into a program of numpy calls
(read once per Function, then cached), or returns None where an instruction has no numpy form
here, and the caller keeps CasADi's own evaluation.

The arithmetic is the same IEEE double arithmetic; transcendental functions come from numpy's
implementations rather than the C library's and may differ in the last bit.
"""

from __future__ import annotations

from collections.abc import Callable

import casadi as ca
import numpy as np

#: numpy forms of CasADi's scalar operations (each the same IEEE operation as CasADi's C code)
_UNARY: dict[int, Callable] = {
    ca.OP_ASSIGN: lambda a: a, ca.OP_NEG: np.negative, ca.OP_SQ: np.square, ca.OP_TWICE: lambda a: a + a,
    ca.OP_INV: lambda a: 1.0 / a, ca.OP_SQRT: np.sqrt, ca.OP_EXP: np.exp, ca.OP_LOG: np.log,
    ca.OP_SIN: np.sin, ca.OP_COS: np.cos, ca.OP_TAN: np.tan, ca.OP_ASIN: np.arcsin, ca.OP_ACOS: np.arccos,
    ca.OP_ATAN: np.arctan, ca.OP_SINH: np.sinh, ca.OP_COSH: np.cosh, ca.OP_TANH: np.tanh, ca.OP_FABS: np.abs,
    ca.OP_SIGN: np.sign, ca.OP_FLOOR: np.floor, ca.OP_CEIL: np.ceil,
    ca.OP_NOT: lambda a: np.logical_not(a) * 1.0,
}
_BINARY: dict[int, Callable] = {
    ca.OP_ADD: np.add, ca.OP_SUB: np.subtract, ca.OP_MUL: np.multiply, ca.OP_DIV: np.divide,
    ca.OP_POW: np.power, ca.OP_CONSTPOW: np.power, ca.OP_ATAN2: np.arctan2, ca.OP_FMIN: np.fmin,
    ca.OP_FMAX: np.fmax, ca.OP_HYPOT: np.hypot, ca.OP_COPYSIGN: np.copysign, ca.OP_FMOD: np.fmod,
    ca.OP_LT: lambda a, b: np.less(a, b) * 1.0, ca.OP_LE: lambda a, b: np.less_equal(a, b) * 1.0,
    ca.OP_EQ: lambda a, b: np.equal(a, b) * 1.0, ca.OP_NE: lambda a, b: np.not_equal(a, b) * 1.0,
    ca.OP_AND: lambda a, b: np.logical_and(a, b) * 1.0, ca.OP_OR: lambda a, b: np.logical_or(a, b) * 1.0,
    ca.OP_IF_ELSE_ZERO: lambda a, b: np.where(np.not_equal(a, 0), b, 0.0),
}
_INPUT, _OUTPUT, _CONST, _CALL1, _CALL2 = range(5)  # the steps of a program

GRID_MIN = 128  # samples from which a grid is evaluated here rather than by CasADi's map (measured: faster
                # from about 64 on the robots' torques and tool points, 2-9x from a few hundred)

GridFunction = Callable[..., list[np.ndarray]]


def grid_evaluator(f: ca.Function) -> GridFunction | None:
    """``g(*inputs) -> [outputs]`` evaluating ``f`` on N samples at once, or None where it cannot.

    ``f`` must be an SX Function of dense inputs and outputs; ``inputs[i]`` holds input i's values
    as a (nnz_i, N) array (a matrix's column by column), one column per sample, and each output
    comes the same way, (nnz_o, N). Anything else (an MX Function, a sparse argument, calls, an
    operation not in the tables above) gives None.
    """
    if not f.is_a("SXFunction") or f.n_in() == 0 or not _dense(f):
        return None
    program: list[tuple] = []  # (step, target, what, operands), in CasADi's order over its work slots
    for k in range(f.n_instructions()):
        op, ins, outs = f.instruction_id(k), f.instruction_input(k), f.instruction_output(k)
        if op == ca.OP_INPUT:
            program.append((_INPUT, outs[0], ins[0], ins[1]))
        elif op == ca.OP_OUTPUT:
            program.append((_OUTPUT, ins[0], outs[0], outs[1]))
        elif op == ca.OP_CONST:
            program.append((_CONST, outs[0], float(f.instruction_constant(k)), None))
        elif op in _UNARY and len(ins) >= 1:
            program.append((_CALL1, outs[0], _UNARY[op], ins[0]))
        elif op in _BINARY and len(ins) == 2:
            program.append((_CALL2, outs[0], _BINARY[op], (ins[0], ins[1])))
        else:
            return None
    return _Program(program, f.sz_w(), [f.nnz_out(i) for i in range(f.n_out())])


class _Program:
    """An SX Function's instructions as numpy calls, run over N samples at once (:func:`grid_evaluator`)."""

    def __init__(self, steps: list[tuple], slots: int, sizes: list[int]):
        self.steps, self.slots, self.sizes = steps, slots, sizes

    def __call__(self, *x: np.ndarray) -> list[np.ndarray]:
        N = x[0].shape[1]
        w: list = [None] * self.slots
        out = [np.zeros((m, N)) for m in self.sizes]
        with np.errstate(all="ignore"):  # as in CasADi's evaluation, 1/0 is inf and 0/0 nan without a warning
            for step, target, what, operands in self.steps:
                if step == _CALL2:
                    w[target] = what(w[operands[0]], w[operands[1]])
                elif step == _CALL1:
                    w[target] = what(w[operands])
                elif step == _INPUT:
                    w[target] = x[what][operands]
                elif step == _CONST:
                    w[target] = what
                else:
                    out[what][operands] = w[target]
        return out


def column_form(f: ca.Function) -> bool:
    """``f`` takes column vectors and gives one: the form ``f.map(N)`` takes and gives as (k, N) arrays."""
    return f.n_out() == 1 and all(f.size_in(i)[1] == 1 for i in range(f.n_in())) and f.size_out(0)[1] == 1


def _dense(f: ca.Function) -> bool:
    """Every input and output of ``f`` dense."""
    return all(f.sparsity_in(i).is_dense() for i in range(f.n_in())) and \
        all(f.sparsity_out(i).is_dense() for i in range(f.n_out()))


class GridEvaluators:
    """:func:`grid_evaluator` of each Function asked for, by name and size, built on first use.

    A pickled holder (a robot sent to a worker) carries none: the programs hold numpy callables,
    which do not pickle.
    """

    def __init__(self) -> None:
        self._store: dict[tuple, GridFunction | None] = {}

    def get(self, f: ca.Function) -> GridFunction | None:
        key = (f.name(), f.n_instructions(), f.nnz_in(), f.nnz_out())
        if key not in self._store:
            self._store[key] = grid_evaluator(f)
        return self._store[key]

    def __getstate__(self) -> dict:
        return {}

    def __setstate__(self, state: dict) -> None:
        self._store = {}
