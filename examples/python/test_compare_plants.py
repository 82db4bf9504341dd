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
