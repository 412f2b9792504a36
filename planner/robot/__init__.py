"""Robot models: model files (DH rows, a URDF) and bare URDFs -> CasADi serial arms; the planar 3-RRR robot."""

from __future__ import annotations

import os
from functools import cache
from pathlib import Path
from typing import TYPE_CHECKING

from planner.errors import ModelFileError, UnknownNameError
from planner.yamlio import load_yaml, validate

if TYPE_CHECKING:
    from planner.robot.parallel import Parallel3RRR
    from planner.robot.serial import SerialRobot

MODELS_DIR = Path(os.environ.get("PLANNER_MODELS", Path(__file__).resolve().parents[2] / "models"))


def available_models() -> list[str]:
    """Names of the model files in the models folder."""
    return sorted(p.stem for p in MODELS_DIR.glob("*.yaml"))


def resolve_model_path(name_or_path: str | os.PathLike, relative_to: Path | None = None) -> Path:
    """``models/NAME.yaml`` for a bare name, else a path (relative to ``relative_to`` if given)."""
    s = str(name_or_path)
    if not any(c in s for c in "/\\") and not s.endswith((".yaml", ".yml", ".urdf")):
        if not MODELS_DIR.is_dir():
            raise ModelFileError(str(MODELS_DIR), "", "the models folder does not exist: the shipped models come "
                                 "with the repository (install it from a clone, pip install -e .), or set "
                                 "PLANNER_MODELS to a folder of model files")
        path = MODELS_DIR / f"{s}.yaml"
        if not path.exists():
            raise UnknownNameError("robot", s, available_models())
        return path
    path = Path(s)
    if not path.is_absolute() and relative_to is not None:
        path = relative_to / path
    if not path.exists():
        raise UnknownNameError("robot", s, available_models(), resolved=path)
    return path


def load_robot(name_or_path: str | os.PathLike, relative_to: Path | None = None):
    """Load a robot by model name (``models/NAME.yaml``) or by path (a model file or a bare ``.urdf``).

    Returns:
        A :class:`~planner.robot.serial.SerialRobot` or a
        :class:`~planner.robot.parallel.Parallel3RRR`, cached per file.

    Raises:
        UnknownNameError: no such model.
        ModelFileError: the file is malformed; the message names the file, line and field.
    """
    return _load(resolve_model_path(name_or_path, relative_to).resolve())


@cache
def _load(path: Path) -> SerialRobot | Parallel3RRR:
    from planner.robot.spec import Parallel3RRRSpec, SerialSpec, UrdfModelSpec

    if path.suffix.lower() == ".urdf":
        from planner.robot.serial import SerialRobot
        from planner.robot.urdf import arm_from_urdf

        return SerialRobot(arm_from_urdf(path), str(path))
    data, lines = load_yaml(path, ModelFileError)
    if not isinstance(data, dict):
        raise ModelFileError(str(path), "", "expected a mapping at the top level", 1)
    kind = data.get("kind", "serial")
    if kind == "serial" and "urdf" in data:
        from planner.robot.serial import SerialRobot
        from planner.robot.urdf import arm_from_urdf

        spec = validate(UrdfModelSpec, data, path, lines, ModelFileError)
        urdf = Path(spec.urdf) if Path(spec.urdf).is_absolute() else path.parent / spec.urdf
        if not urdf.is_file():
            raise ModelFileError(str(path), "urdf", f"no such file {str(urdf)!r}", lines.get(("urdf",)))
        return SerialRobot(arm_from_urdf(urdf, spec, path, lines), str(path), model_spec=spec)
    if kind == "serial":
        from planner.robot.serial import SerialRobot

        return SerialRobot(validate(SerialSpec, data, path, lines, ModelFileError), str(path))
    if kind == "planar_3rrr":
        from planner.robot.parallel import Parallel3RRR

        return Parallel3RRR(validate(Parallel3RRRSpec, data, path, lines, ModelFileError), str(path))
    raise ModelFileError(str(path), "kind", f"unknown kind {kind!r}; expected serial or planar_3rrr",
                         lines.get(("kind",)))
