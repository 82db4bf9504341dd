"""docs/python.md's comparison table is what the three plants give now (a drift check)."""

import os
import pathlib
import subprocess
import sys

import pytest

pytest.importorskip("mujoco")

HERE = pathlib.Path(__file__).resolve().parent
ROOT = HERE.parents[1]
sys.path.insert(0, str(HERE))

import compare_plants  # noqa: E402


def sandbox_binary():
    if os.environ.get("SANDBOX"):
        return pathlib.Path(os.environ["SANDBOX"])
    target = pathlib.Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
    for profile in ("release", "debug"):
        if (target / profile / "sandbox").is_file():
            return target / profile / "sandbox"
    pytest.skip(f"no sandbox binary in {target}/{{release,debug}} (build it: cargo build --bin sandbox)")


def test_the_docs_table_is_what_the_plants_give(tmp_path):
    sandbox = sandbox_binary()
    runs = [tmp_path / "exact", tmp_path / "rapier", tmp_path / "mujoco"]
    subprocess.run([str(sandbox), "--no-render", "--set", "simulation.engine=exact", "--set",
                    f"output.dir={runs[0]}"], check=True, cwd=ROOT, capture_output=True)
    subprocess.run([str(sandbox), "--no-render", "--set", f"output.dir={runs[1]}"], check=True, cwd=ROOT,
                   capture_output=True)
    subprocess.run([sys.executable, str(HERE / "mujoco_wipe.py"), "--out", str(runs[2])], check=True, cwd=ROOT,
                   capture_output=True)
    table, torque = compare_plants.compare(runs)
    measured = compare_plants.docs_table(table, torque)
    docs = (ROOT / "docs" / "python.md").read_text()
    quoted = docs.split("<!--compare-plants:begin-->\n")[1].split("\n<!--compare-plants:end-->")[0]
    assert quoted == measured, f"docs/python.md's table drifted; now:\n{measured}"
    # The agreement the docs state: every peak and final error of MuJoCo within 0.11 % of the
    # exact plant, every peak time within a step.
    for row in table:
        assert abs(row["relative"][2]) < 1.1e-3, row
        if row["times"][0] is not None:
            assert abs(row["times"][2] - row["times"][0]) <= 1.5e-3, row
    # The sandbox's own tools read MuJoCo's folder: its times are the sandbox's, to the bit
    # (the step count times dt, written without float noise), and `sandbox plot` draws it.
    times = [[line.split(",", 1)[0] for line in (run / "timeseries.csv").read_text().splitlines()] for run in runs]
    assert times[2] == times[0], "MuJoCo's t_s column is not the sandbox's"
    png = tmp_path / "plot.png"
    subprocess.run([str(sandbox), "plot", str(runs[2] / "timeseries.csv"), "hand_err_z_mm", "com_err_y_mm",
                    "--out", str(png)], check=True, cwd=ROOT, capture_output=True)
    assert png.stat().st_size > 10_000


@pytest.mark.parametrize("robot", ["g1", "talos"])
def test_g1_and_talos_beside_the_exact_plant_as_the_docs_say(tmp_path, robot):
    """The numbers docs/python.md quotes for G1 and Talos (MuJoCo against the exact plant)."""
    sandbox = sandbox_binary()
    scenario = str(ROOT / "assets" / "scenarios" / f"{robot}_wipe.toml")
    runs = [tmp_path / "exact", tmp_path / "mujoco"]
    subprocess.run([str(sandbox), "--no-render", "--config", scenario, "--set", "simulation.engine=exact",
                    "--out", str(runs[0])], check=True, cwd=ROOT, capture_output=True)
    subprocess.run([sys.executable, str(HERE / "mujoco_wipe.py"), "--config", scenario, "--out", str(runs[1])],
                   check=True, cwd=ROOT, capture_output=True)
    table, _ = compare_plants.compare(runs)
    rows = {row["quantity"]: row for row in table}
    rel = {k: row["relative"][1] for k, row in rows.items()}
    hand = rows["final_hand_position_error_mm"]["values"]
    if robot == "talos":
        assert all(abs(rel[k]) < 5e-4 for k in rel if k.startswith("peak_")), rel
        assert all(abs(rel[k]) < 8e-4 for k in rel if not k.startswith("peak_") and k != "final_hand_position_error_mm"), rel
        assert (f"{hand[1]:.2g}", f"{hand[0]:.2g}") == ("4.9e-07", "7.2e-09"), hand
    else:
        assert f"{rel['peak_hand_force_error_n'] * 100:.2f}" == "-0.26", rel
        assert f"{rel['peak_joint_speed_rad_s'] * 100:.2f}" == "-0.56", rel
        assert (f"{hand[1]:.2g}", f"{hand[0]:.2g}") == ("5.4e-06", "2.9e-08"), hand
