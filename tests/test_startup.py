"""Start-up: what ``import planner`` and a solve's imports load (each in a fresh interpreter)."""

import importlib
import subprocess
import sys

import pytest

HEAVY = ("matplotlib", "dask", "distributed", "pinocchio")


def _loaded(code: str, names: tuple[str, ...]) -> list[str]:
    probe = f"import sys\n{code}\nprint(','.join(m for m in {names!r} if m in sys.modules))"
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, check=True)
    return [m for m in out.stdout.strip().split(",") if m]


def test_import_planner_loads_no_heavy_module():
    """``import planner`` loads neither matplotlib, dask nor pinocchio (nor the solver stack)."""
    assert _loaded("import planner", HEAVY + ("casadi", "scipy", "toppra")) == []


@pytest.mark.parametrize("code", ["import planner.solve", "from planner.timing import PLANNERS",
                                  "import planner.cli; import planner.batch; import planner.outputs"])
def test_solve_path_loads_no_plotting_or_cluster(code):
    """The modules a solve runs through load neither matplotlib, dask, pinocchio nor scipy.interpolate."""
    assert _loaded(code, HEAVY + ("scipy.interpolate",)) == []


def test_toppra_loads_no_scipy_sparse():
    """Importing toppra (through planner) leaves scipy.sparse, which only its ECOS wrapper uses, unloaded."""
    assert _loaded("import planner.timing.toppra_lib", ("scipy.sparse", "scipy.interpolate", "matplotlib")) == []


def test_toppra_debug_names_resolve_after_import():
    """The stand-ins toppra imported for matplotlib.pyplot, scipy.interpolate and scipy.sparse reach the real
    modules later."""
    code = ("import planner.timing.toppra_lib\n"
            "import numpy as np\n"
            "import toppra.interpolator as ti\n"
            "import toppra.algorithm.algorithm as ta\n"
            "import toppra.solverwrapper.ecos_solverwrapper as te\n"
            "import scipy.sparse\n"
            "assert te.scipy.sparse.lil_matrix is scipy.sparse.lil_matrix\n"
            "from scipy.interpolate import PPoly\n"
            "import matplotlib\nmatplotlib.use('Agg')\nimport matplotlib.pyplot as plt\n"
            "assert ta.plt.figure is plt.figure\n"
            "assert float(ti.PPoly(np.array([[2.0], [1.0]]), [0.0, 1.0])(0.5)) == 2.0\n"
            "assert isinstance(PPoly(np.ones((1, 1)), [0.0, 1.0]), PPoly)")
    assert _loaded(code, ("matplotlib.pyplot",)) == ["matplotlib.pyplot"]


def test_package_names_are_the_functions():
    """``planner.solve`` and ``planner.verify`` stay the functions after their submodules are imported."""
    code = ("import planner\nfrom planner.solve import SolveResult\nimport planner.verify\n"
            "assert callable(planner.solve) and callable(planner.verify)\n"
            "assert planner.Problem.__name__ == 'Problem' and planner.SolveResult is SolveResult")
    assert _loaded(code, ()) == []
    listed = dir(importlib.import_module("planner"))
    assert {"solve", "verify", "load_problem", "load_robot", "Problem", "PlannerError", "__version__"} <= set(listed)
    assert not {"Any", "TYPE_CHECKING", "importlib", "sys", "annotations", "types"} & set(listed)
    with pytest.raises(AttributeError):
        import planner

        planner.no_such_name  # noqa: B018


def test_urdf_read_skips_trimesh_and_scipy():
    """Reading the Panda's URDF loads neither trimesh's package nor scipy; trimesh still imports for real later,
    and the names yourdfpy bound to it resolve to the real ones."""
    code = ("import planner\n"
            "arm = planner.load_robot('panda')\n"
            "assert arm.n_joints == 7\n"
            "print(','.join(m for m in ('trimesh', 'scipy') if m in sys.modules))\n"
            "import trimesh, yourdfpy.urdf\n"
            "assert yourdfpy.urdf.trimesh.Scene is trimesh.Scene\n"
            "assert trimesh.creation.box().is_volume\n")
    probe = f"import sys\n{code}"
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == ""
