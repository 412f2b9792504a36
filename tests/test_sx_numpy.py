"""SX Functions on whole grids by numpy (planner.robot.sx_numpy): the values of CasADi's own evaluation, for
every operation in its tables and for the robots' inverse dynamics, tool points and path coefficients; None
for what it does not evaluate."""

import pickle

import casadi as ca
import numpy as np
import pytest

from planner.robot import load_robot
from planner.robot.sx_numpy import _BINARY, _UNARY, GRID_MIN, GridEvaluators, column_form, grid_evaluator

N = 300


def _casadi(f: ca.Function, *columns: np.ndarray) -> np.ndarray:
    """CasADi's own evaluation, sample by sample."""
    return np.column_stack([np.asarray(f(*(c[:, k] for c in columns))).ravel() for k in range(columns[0].shape[1])])


def test_every_tabled_operation_equals_casadi():
    """One Function using every unary and binary operation of the tables gives CasADi's values (1e-15
    relative: numpy's transcendental functions may differ from the C library's in the last bit)."""
    x, y = ca.SX.sym("x"), ca.SX.sym("y")
    cases = {
        ca.OP_NEG: -x, ca.OP_SQ: x * x, ca.OP_TWICE: 2 * x, ca.OP_INV: 1 / x, ca.OP_SQRT: ca.sqrt(y),
        ca.OP_EXP: ca.exp(x), ca.OP_LOG: ca.log(y), ca.OP_SIN: ca.sin(x), ca.OP_COS: ca.cos(x), ca.OP_TAN: ca.tan(x),
        ca.OP_ASIN: ca.asin(x / 4), ca.OP_ACOS: ca.acos(x / 4), ca.OP_ATAN: ca.atan(x), ca.OP_SINH: ca.sinh(x),
        ca.OP_COSH: ca.cosh(x), ca.OP_TANH: ca.tanh(x), ca.OP_FABS: ca.fabs(x), ca.OP_SIGN: ca.sign(x),
        ca.OP_FLOOR: ca.floor(x), ca.OP_CEIL: ca.ceil(x), ca.OP_NOT: ca.logic_not(x > 0),
        ca.OP_ADD: x + y, ca.OP_SUB: x - y, ca.OP_MUL: x * y, ca.OP_DIV: x / y, ca.OP_POW: y ** x,
        ca.OP_CONSTPOW: y ** 3.5, ca.OP_ATAN2: ca.atan2(x, y), ca.OP_FMIN: ca.fmin(x, y), ca.OP_FMAX: ca.fmax(x, y),
        ca.OP_HYPOT: ca.hypot(x, y), ca.OP_COPYSIGN: ca.copysign(y, x), ca.OP_FMOD: ca.fmod(x, y),
        ca.OP_LT: x < y, ca.OP_LE: x <= y, ca.OP_EQ: ca.floor(x) == ca.floor(y), ca.OP_NE: x != y,
        ca.OP_AND: ca.logic_and(x > 0, y > 1), ca.OP_OR: ca.logic_or(x > 0, y > 1),
        ca.OP_IF_ELSE_ZERO: ca.if_else(x > 0, y, 0),
    }
    f = ca.Function("every_op", [x, y], [ca.vertcat(*cases.values(), 7.5)])
    ops = {f.instruction_id(k) for k in range(f.n_instructions())}
    tabled = (set(_UNARY) | set(_BINARY)) - {ca.OP_ASSIGN}
    assert tabled <= ops, f"not exercised: {tabled - ops}"
    rng = np.random.default_rng(4)
    a = np.concatenate([rng.uniform(-3, 3, N - 4), [0.0, -0.0, 1.0, 2.0]])
    b = np.concatenate([rng.uniform(0.5, 3, N - 4), [1.0, 1.0, 1.0, 2.0]])
    g = grid_evaluator(f)
    assert g is not None
    out, ref = g(a[None], b[None])[0], _casadi(f, a[None], b[None])
    assert out.shape == ref.shape == (len(cases) + 1, N)
    np.testing.assert_allclose(out, ref, rtol=1e-15, atol=1e-300)


@pytest.mark.parametrize("model", ["lynxmotion", "panda"])
def test_robot_grids_equal_casadi(model):
    """A robot's inverse dynamics (payload column included), tool points and gravity torques on a long grid,
    through call_mapped, equal CasADi's evaluation sample by sample, bit for bit."""
    robot = load_robot(model)
    rng = np.random.default_rng(7)
    q, qd, qdd = (rng.normal(size=(N, robot.n_joints)) for _ in range(3))
    one = np.array([robot.inverse_dynamics(q[k], qd[k], qdd[k], 0.4) for k in range(N)])
    np.testing.assert_array_equal(robot.inverse_dynamics(q, qd, qdd, 0.4), one)
    np.testing.assert_array_equal(robot.tool_positions(q), _casadi(robot.tool_fun, q.T).T)
    np.testing.assert_array_equal(robot.gravity_torque(q, 0.4),
                                  np.array([robot.gravity_torque(q[k], 0.4) for k in range(N)]))
    assert N >= GRID_MIN and robot.__dict__["_grid_cache"].get(robot.id_fun) is not None


def test_what_it_does_not_evaluate_is_none():
    """MX Functions, sparse arguments and calls of other Functions give None."""
    x = ca.SX.sym("x", 3)
    inner = ca.Function("inner", [x], [ca.sin(x)])
    mx = ca.MX.sym("m", 3)
    assert grid_evaluator(ca.Function("mx", [mx], [inner(mx)])) is None
    assert grid_evaluator(ca.Function("sparse_out", [x], [ca.diag(x)])) is None
    s = ca.SX.sym("s", ca.Sparsity.diag(3))
    assert grid_evaluator(ca.Function("sparse_in", [s], [ca.sum1(ca.sum2(s))])) is None


def test_matrices_and_several_outputs():
    """Matrix inputs and outputs (column by column) and several outputs give CasADi's values; only the
    column form goes through call_mapped."""
    m, x = ca.SX.sym("m", 2, 3), ca.SX.sym("x", 3)
    f = ca.Function("mats", [m, x], [m @ x, ca.densify(x @ x.T), ca.sin(m)])
    g = grid_evaluator(f)
    assert g is not None and not column_form(f) and column_form(ca.Function("c", [x], [2 * x]))
    rng = np.random.default_rng(1)
    M, X = rng.normal(size=(6, N)), rng.normal(size=(3, N))
    outs = g(M, X)
    for i, o in enumerate(outs):
        ref = np.column_stack([np.asarray(f(M[:, k].reshape(3, 2).T, X[:, k])[i]).ravel(order="F") for k in range(N)])
        np.testing.assert_array_equal(o, ref)


def test_evaluators_pickle_empty_and_rebuild():
    """A robot sent to a worker carries no generated functions; they are built again on first use."""
    robot = load_robot("lynxmotion")
    cache = GridEvaluators()
    assert cache.get(robot.tool_fun) is not None
    back = pickle.loads(pickle.dumps(cache))
    assert back._store == {} and back.get(robot.tool_fun) is not None
