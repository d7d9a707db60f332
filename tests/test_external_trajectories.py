"""``ompl-rolling verify`` of trajectories made elsewhere: poses alone (JSON without the
planner's state, or CSV ``t,x,y,z,qx,qy,qz,qw``), from the rigid-body roller (an independent
integration of rolling), and wrong ones: slipping, spinning, through an obstacle, another
object's. A physically wrong motion exits 1 naming the check and the sample; a file that cannot
be checked exits 2 with one line."""

from __future__ import annotations

import json

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from ompl_rolling.cli import main as cli_main
from ompl_rolling.trajectory import FORMAT
from ompl_rolling.verification import EllipsoidBody, roll_rigid_body

AXES = (0.12, 0.09, 0.06)
#: A quarter circle then a straight piece: the contact moves 0.47 m and the body turns.
PATH = [(0.0, 0.25, 2.0), (0.5, 0.22, 0.0)]


@pytest.fixture(scope="module")
def rolled():
    """The rigid-body roller's motion of a triaxial ellipsoid resting on its shortest axis."""
    body = EllipsoidBody(np.array(AXES))
    return roll_rigid_body(body, np.eye(3), np.array([0.0, 0.0, AXES[2]]), PATH, samples_per_metre=2000)


def task_text(R_end, contact_end, obstacles: str = "") -> str:
    q = Rotation.from_matrix(R_end).as_quat()
    return (f"object: {{shape: ellipsoid, semi_axes: {list(AXES)}}}\n"
            f"workspace: {{bounds: {{x: [-1, 1], y: [-1, 1]}}, obstacles: [{obstacles}]}}\n"
            f"start: {{orientation: [0, 0, 0, 1], contact: [0.0, 0.0]}}\n"
            f"goal: {{orientation: {q.tolist()}, contact: {list(map(float, contact_end))}}}\n")


def write_json(path, R, t, times=None, obj=True):
    q = Rotation.from_matrix(R).as_quat()
    samples = [{"position": p.tolist(), "quaternion": qi.tolist()} for p, qi in zip(t, q)]
    if times is not None:
        for sample, ti in zip(samples, times):
            sample["t"] = float(ti)
    document = {"format": FORMAT, "samples": samples}
    if obj:
        document["object"] = {"shape": "ellipsoid", "semi_axes": list(AXES)}
    path.write_text(json.dumps(document))
    return path


def verify(tmp_path, trajectory, task, capsys):
    task_file = tmp_path / "task.yaml"
    task_file.write_text(task)
    code = cli_main(["verify", str(trajectory), "--task", str(task_file), "--json"])
    out, err = capsys.readouterr()
    return code, (json.loads(out) if code in (0, 1) else err)


def test_poses_alone_from_the_rigid_body_roller_pass(rolled, tmp_path, capsys):
    task = task_text(rolled.final_R, rolled.contact[-1])
    code, result = verify(tmp_path, write_json(tmp_path / "roller.json", rolled.R, rolled.t, rolled.s), task, capsys)
    assert code == 0 and result == {"ok": True, "failures": []}
    # The same as CSV, its header in another order and without times.
    q = Rotation.from_matrix(rolled.R).as_quat()
    rows = ["qw,qx,qy,qz,x,y,z"] + [",".join(repr(float(v)) for v in (b[3], b[0], b[1], b[2], *p))
                                   for p, b in zip(rolled.t, q)]
    csv = tmp_path / "roller.csv"
    csv.write_text("\n".join(rows) + "\n")
    assert verify(tmp_path, csv, task, capsys) == (0, {"ok": True, "failures": []})


@pytest.mark.parametrize("fault, check", [("slip", "no_slip"), ("spin", "no_spin"), ("obstacle", "obstacles")])
def test_wrong_motions_exit_1_naming_the_check_and_where(rolled, tmp_path, capsys, fault, check):
    R, t = rolled.R.copy(), rolled.t.copy()
    obstacles = ""
    n = len(t)
    late = np.arange(n) >= n // 2
    if fault == "slip":  # the body slides 2 cm along x over the second half, as well as rolling
        t[:, 0] += 0.02 * np.clip((np.arange(n) - n // 2) / (n // 2), 0.0, 1.0)
    elif fault == "spin":  # it turns about the vertical through the contact by 0.2 rad in the second half
        angle = 0.2 * np.clip((np.arange(n) - n // 2) / (n // 2), 0.0, 1.0)
        for i in np.flatnonzero(late):
            Z = Rotation.from_rotvec([0.0, 0.0, angle[i]]).as_matrix()
            c = np.array([*rolled.contact[i], 0.0])
            R[i], t[i] = Z @ R[i], Z @ (t[i] - c) + c
    else:  # a box on the way
        middle = rolled.contact[n // 2]
        obstacles = f"{{type: box, center: [{middle[0]}, {middle[1]}, 0.05], size: [0.04, 0.04, 0.1]}}"
    task = task_text(R[-1], (R[-1] @ np.array([0, 0, -AXES[2]]) + t[-1])[:2] if fault != "obstacle"
                     else rolled.contact[-1], obstacles)
    code, result = verify(tmp_path, write_json(tmp_path / f"{fault}.json", R, t), task, capsys)
    assert code == 1, result
    failed = [line for line in result["failures"] if line.startswith(check + ":")]
    assert failed and " at sample " in failed[0] and "(s = " in failed[0], result["failures"]
    index = int(failed[0].split(" at sample ")[1].split()[0])
    assert index >= n // 2 - 2 if fault != "obstacle" else index > 0


def test_what_cannot_be_checked_exits_2_with_one_line(rolled, tmp_path, capsys):
    task = task_text(rolled.final_R, rolled.contact[-1])
    ball = tmp_path / "ball.json"
    write_json(ball, rolled.R, rolled.t)
    document = json.loads(ball.read_text())
    document["object"] = {"shape": "sphere", "radius": 0.1}
    ball.write_text(json.dumps(document))
    code, err = verify(tmp_path, ball, task, capsys)
    assert code == 2 and "made for another object (shape sphere, radius 0.1)" in err and len(err.strip().splitlines()) == 1
    document["object"] = {"shape": "ellipsoid", "semi_axes": list(AXES)}
    document["samples"][3]["quaternion"] = [0.0, 0.0, 0.68, 0.9]
    ball.write_text(json.dumps(document))
    code, err = verify(tmp_path, ball, task, capsys)
    assert code == 2 and "sample 3 has length 1.128" in err
    bad_csv = tmp_path / "bad.csv"
    bad_csv.write_text("t,x,y,z,qx,qy,qw\n0,0,0,0.06,0,0,1\n")
    code, err = verify(tmp_path, bad_csv, task, capsys)
    assert code == 2 and "lacks the column(s) qz" in err
    bad_csv.write_text("t,x,y,z,qx,qy,qz,qw\n0,0,0,0.06,0,0,0,1\n2,0,0,0.06,0,0,0,1\n1,0,0,0.06,0,0,0,1\n")
    code, err = verify(tmp_path, bad_csv, task, capsys)
    assert code == 2 and "'t' must not decrease: sample 2 is at 1 s, after 2 s" in err
    del document["samples"][5]["position"]
    ball.write_text(json.dumps(document))
    code, err = verify(tmp_path, ball, task, capsys)
    assert code == 2 and "every sample needs 'position' (sample 5 has none)" in err
