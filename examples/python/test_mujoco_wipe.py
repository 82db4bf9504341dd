"""The MuJoCo example runs the shipped scenario end to end and reproduces the paper's outcome."""

import csv
import json
import pathlib
import subprocess
import sys

import pytest

pytest.importorskip("mujoco")

HERE = pathlib.Path(__file__).resolve().parent
ROOT = HERE.parents[1]


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    out = tmp_path_factory.mktemp("mujoco")
    subprocess.run([sys.executable, str(HERE / "mujoco_wipe.py"), "--out", str(out)], check=True, cwd=ROOT)
    return out


def test_the_paper_outcome_on_mujoco(run):
    s = json.loads((run / "summary.json").read_text())
    assert s["status"] == "ok" and s["plant"] == "mujoco" and s["robot"] == "HOAP-2"
    assert s["steps"] == 12001 and s["sim_time_s"] == pytest.approx(12.0)
    # The paper's outcome (README, "The paper's outcome, reproduced"): the errors converge.
    assert s["final_hand_position_error_mm"] < 1.0
    assert s["final_hand_force_error_n"] < 0.05
    assert s["final_com_error_mm"] < 1.0
    assert s["max_joint_speed_last_second_rad_s"] < 1e-2
    assert s["max_foot_drift_mm"] < 0.1
    assert s["joint_limit_violations"] == 0
    # The 3 mm the hand presses into the 1000 N/m wall at 3 N, around t = 5 s, as on the
    # project's plants (3.00 mm at 5.2 s): the wall and the push are applied as in the sandbox.
    assert s["peak_hand_position_error_mm"] == pytest.approx(3.0, abs=0.05)
    assert 4.5 < s["peak_hand_position_error_t_s"] < 6.0
    assert 0.3 < s["peak_com_error_mm"] < 1.0
    assert s["peak_angular_momentum"] > 1e-3 and s["final_angular_momentum"] < 1e-4


def test_the_timeseries_has_the_sandbox_columns(run):
    with open(run / "timeseries.csv") as f:
        rows = list(csv.reader(f))
    header = rows[0]
    assert header[:5] == ["t_s", "hand_err_x_mm", "hand_err_y_mm", "hand_err_z_mm", "hand_force_err_n"]
    assert "dq_RLEG1_rad_s" in header and "tau_LARM4_nm" in header and "foot_drift_mm" in header
    assert len(rows) == 1 + 1201  # one row per 10 ms, t = 0 .. 12 s
    assert float(rows[-1][0]) == pytest.approx(12.0)
    assert all(len(r) == len(header) for r in rows)
