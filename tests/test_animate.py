"""`planner animate`: the arm following a solved trajectory in real time, as a GIF and one PNG frame, for
any serial arm; a missing trajectory is a usage error naming the ones there are."""

from __future__ import annotations

import json

import numpy as np
import pytest
from PIL import Image

from planner.cli import main

PLANAR = """\
robot: planar3r
task:
  kind: free
  joint_waypoints:
    - [0.0, 0.5, -0.5]
    - [0.6, 0.9, -1.0]
planners: [cubic, toppra]
"""


def _solve(folder, out) -> None:
    assert main(["solve", str(folder), "--out", str(out), "--workers", "0", "--no-plots"]) == 0


@pytest.mark.parametrize("robot", ["lynxmotion", "planar3r"])
def test_animation_runs_in_real_time(tmp_path, write_problem, capsys, robot):
    """The GIF has a frame every 1/fps s of trajectory time, from 0 to the end, each shown 1/fps s; a PNG beside it."""
    src, out = tmp_path / "in", tmp_path / "out"
    if robot == "lynxmotion":
        write_problem(src, "p")
    else:
        src.mkdir()
        (src / "p.yaml").write_text(PLANAR)
    _solve(src, out)
    fps = 5
    assert main(["animate", str(out / "p"), "--fps", str(fps)]) == 0
    result = json.loads((out / "p" / "result.json").read_text())
    fastest = min((p["duration_s"], name) for name, p in result["planners"].items() if p["report"]["feasible"])
    gif, png = out / "p" / f"animation_{fastest[1]}.gif", out / "p" / f"animation_{fastest[1]}.png"
    assert f"wrote {gif}" in capsys.readouterr().out
    with Image.open(gif) as im:
        assert im.format == "GIF"
        n = im.n_frames
        durations = []
        for k in range(n):
            im.seek(k)
            durations.append(im.info["duration"])
    T = fastest[0]
    assert n == len(np.arange(0.0, T, 1.0 / fps)) + 1
    assert durations == [1000 / fps] * n
    with Image.open(png) as im:
        assert im.format == "PNG" and im.size[0] > 200


def test_animate_a_named_planner_and_a_missing_one(tmp_path, write_problem, capsys, monkeypatch):
    """--planner picks the trajectory; one that is not in the folder exits 2 and lists those that are."""
    src, out = tmp_path / "in", tmp_path / "out"
    write_problem(src, "p")
    _solve(src, out)
    target = tmp_path / "cubic.gif"
    assert main(["animate", str(out / "p"), "--planner", "cubic", "--fps", "2", "--out", str(target)]) == 0
    with Image.open(target) as im:
        assert im.n_frames == len(np.arange(0.0, 2.0, 0.5)) + 1  # the cubic baseline: 2 s
    assert (tmp_path / "cubic.png").exists()
    capsys.readouterr()
    assert main(["animate", str(out / "p"), "--planner", "warp"]) == 2
    err = capsys.readouterr().err
    assert "no trajectory of planner 'warp'; available: cubic, toppra" in err
    result = json.loads((out / "p" / "result.json").read_text())
    result["planners"]["cubic"]["report"]["feasible"] = False  # as a violating trajectory's
    (out / "p" / "result.json").write_text(json.dumps(result))
    titled = []
    from matplotlib.text import Text

    original = Text.set_text
    monkeypatch.setattr(Text, "set_text", lambda self, s: (titled.append(str(s)), original(self, s))[1])
    assert main(["animate", str(out / "p"), "--planner", "cubic", "--fps", "2", "--out", str(target)]) == 0
    assert any("p — cubic (NOT feasible): t = " in s for s in titled)
    assert main(["animate", str(out / "p"), "--planner", "warp"]) == 2
    err = capsys.readouterr().err
    assert "no trajectory of planner 'warp'; available: cubic, toppra" in err
    assert main(["animate", str(tmp_path / "nowhere")]) == 2


def test_animation_format_from_the_file_name(tmp_path):
    """Without --format the --out file's suffix names the format; a suffix the format cannot write is a usage
    error before any frame is drawn."""
    from planner.errors import PlannerError
    from planner.plot.animate import animation_format

    assert animation_format(None) == "gif" and animation_format(tmp_path / "a.gif") == "gif"
    assert animation_format(tmp_path / "a.MP4") == "mp4" and animation_format(tmp_path / "a.webp") == "gif"
    assert animation_format(tmp_path / "a.mp4", "mp4") == "mp4"
    with pytest.raises(PlannerError, match=r"cannot write a gif animation as 'a.mp4': name it '.gif', or give "
                                           r"--format mp4"):
        animation_format(tmp_path / "a.mp4", "gif")
    with pytest.raises(PlannerError, match="cannot write a mp4 animation as 'a.gif'"):
        animation_format(tmp_path / "a.gif", "mp4")
    with pytest.raises(PlannerError, match="cannot write a gif animation as 'a.mov'"):
        animation_format(tmp_path / "a.mov")
    with pytest.raises(PlannerError, match="unknown animation format 'avi'"):
        animation_format(None, "avi")
