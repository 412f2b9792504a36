"""A CasADi SX Function evaluated on a whole grid of samples at once, by numpy.

CasADi's virtual machine runs a Function's instruction list once per sample; a mapped Function
does the same N times. Run once over arrays instead, each instruction is one numpy operation on
all N samples: for the 1 kHz grids of the verifier (inverse dynamics, tool points) that is 5 to 10
times faster. :func:`grid_evaluator` turns the instruction list into a Python function (its
source is generated once per Function, then cached) or returns None where an instruction has no
numpy form here, and the caller keeps CasADi's own evaluation.

The arithmetic is the same IEEE double arithmetic; transcendental functions come from numpy's
implementations rather than the C library's and may differ in the last bit.
"""

from __future__ import annotations

from collections.abc import Callable

import casadi as ca
import numpy as np

#: numpy forms of CasADi's scalar operations, as expression templates over the operands ``a`` and ``b``
_UNARY = {
    ca.OP_ASSIGN: "{a}", ca.OP_NEG: "-{a}", ca.OP_SQ: "{a} * {a}", ca.OP_TWICE: "{a} + {a}",
    ca.OP_INV: "1.0 / {a}", ca.OP_SQRT: "np.sqrt({a})", ca.OP_EXP: "np.exp({a})", ca.OP_LOG: "np.log({a})",
    ca.OP_SIN: "np.sin({a})", ca.OP_COS: "np.cos({a})", ca.OP_TAN: "np.tan({a})",
    ca.OP_ASIN: "np.arcsin({a})", ca.OP_ACOS: "np.arccos({a})", ca.OP_ATAN: "np.arctan({a})",
    ca.OP_SINH: "np.sinh({a})", ca.OP_COSH: "np.cosh({a})", ca.OP_TANH: "np.tanh({a})",
    ca.OP_FABS: "np.abs({a})", ca.OP_SIGN: "np.sign({a})", ca.OP_FLOOR: "np.floor({a})",
    ca.OP_CEIL: "np.ceil({a})", ca.OP_NOT: "np.logical_not({a}) * 1.0",
}
_BINARY = {
    ca.OP_ADD: "{a} + {b}", ca.OP_SUB: "{a} - {b}", ca.OP_MUL: "{a} * {b}", ca.OP_DIV: "{a} / {b}",
    ca.OP_POW: "np.power({a}, {b})", ca.OP_CONSTPOW: "np.power({a}, {b})", ca.OP_ATAN2: "np.arctan2({a}, {b})",
    ca.OP_FMIN: "np.fmin({a}, {b})", ca.OP_FMAX: "np.fmax({a}, {b})", ca.OP_HYPOT: "np.hypot({a}, {b})",
    ca.OP_COPYSIGN: "np.copysign({a}, {b})", ca.OP_FMOD: "np.fmod({a}, {b})",
    ca.OP_LT: "({a} < {b}) * 1.0", ca.OP_LE: "({a} <= {b}) * 1.0", ca.OP_EQ: "({a} == {b}) * 1.0",
    ca.OP_NE: "({a} != {b}) * 1.0", ca.OP_AND: "np.logical_and({a}, {b}) * 1.0",
    ca.OP_OR: "np.logical_or({a}, {b}) * 1.0", ca.OP_IF_ELSE_ZERO: "np.where({a} != 0, {b}, 0.0)",
}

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
    lines: list[str] = []
    constants: dict[str, float] = {}
    for k in range(f.n_instructions()):
        op, ins, outs = f.instruction_id(k), f.instruction_input(k), f.instruction_output(k)
        if op == ca.OP_INPUT:
            lines.append(f"w{outs[0]} = x{ins[0]}[{ins[1]}]")
        elif op == ca.OP_OUTPUT:
            lines.append(f"out{outs[0]}[{outs[1]}] = w{ins[0]}")
        elif op == ca.OP_CONST:
            name = f"c{len(constants)}"
            constants[name] = float(f.instruction_constant(k))
            lines.append(f"w{outs[0]} = {name}")
        elif op in _UNARY and len(ins) >= 1:
            lines.append(f"w{outs[0]} = " + _UNARY[op].format(a=f"w{ins[0]}"))
        elif op in _BINARY and len(ins) == 2:
            lines.append(f"w{outs[0]} = " + _BINARY[op].format(a=f"w{ins[0]}", b=f"w{ins[1]}"))
        else:
            return None
    args = ", ".join(f"x{i}" for i in range(f.n_in()))
    outputs = [f"out{i} = np.zeros(({f.nnz_out(i)}, x0.shape[1]))" for i in range(f.n_out())]
    # As in CasADi's evaluation, 1/0 is inf and 0/0 nan without a warning.
    body = "\n        ".join([*outputs, *lines, "return [" + ", ".join(f"out{i}" for i in range(f.n_out())) + "]"])
    source = f"def evaluate({args}):\n    with np.errstate(all='ignore'):\n        {body}\n"
    scope: dict = {"np": np, **constants}
    exec(compile(source, f"<grid evaluator of {f.name()}>", "exec"), scope)  # noqa: S102 - our own generated code
    return scope["evaluate"]


def column_form(f: ca.Function) -> bool:
    """``f`` takes column vectors and gives one: the form ``f.map(N)`` takes and gives as (k, N) arrays."""
    return f.n_out() == 1 and all(f.size_in(i)[1] == 1 for i in range(f.n_in())) and f.size_out(0)[1] == 1


def _dense(f: ca.Function) -> bool:
    """Every input and output of ``f`` dense."""
    return all(f.sparsity_in(i).is_dense() for i in range(f.n_in())) and \
        all(f.sparsity_out(i).is_dense() for i in range(f.n_out()))


class GridEvaluators:
    """:func:`grid_evaluator` of each Function asked for, by name, built on first use.

    A pickled holder (a robot sent to a worker) carries none: generated functions do not pickle.
    """

    def __init__(self) -> None:
        self._store: dict[str, GridFunction | None] = {}

    def get(self, f: ca.Function) -> GridFunction | None:
        key = f.name()
        if key not in self._store:
            self._store[key] = grid_evaluator(f)
        return self._store[key]

    def __getstate__(self) -> dict:
        return {}

    def __setstate__(self, state: dict) -> None:
        self._store = {}
