#!/usr/bin/env python3
"""MuJoCo beside the sandbox's plants: every Fig. 2 peak and its time, the final errors and the
joint torques over the run, each relative to the exact plant (docs/python.md).

    sandbox --no-render --set simulation.engine=exact --set output.dir=out/exact
    sandbox --no-render --set output.dir=out/rapier
    python examples/python/mujoco_wipe.py --out out/mujoco
    python examples/python/compare_plants.py out/exact out/rapier out/mujoco

Each argument is a run folder (summary.json, timeseries.csv); the first is the reference.
"""

import argparse
import csv
import json
import pathlib
import sys

import numpy as np

KEYS = [
    ("peak_hand_position_error_mm", "peak_hand_position_error_t_s"),
    ("peak_hand_force_error_n", "peak_hand_force_error_t_s"),
    ("peak_com_error_mm", "peak_com_error_t_s"),
    ("peak_angular_momentum", None),
    ("peak_joint_speed_rad_s", None),
    ("peak_joint_torque_nm", None),
    ("final_hand_position_error_mm", None),
    ("final_hand_force_error_n", None),
    ("final_com_error_mm", None),
    ("final_angular_momentum", None),
    ("max_joint_speed_last_second_rad_s", None),
]


def load(folder):
    folder = pathlib.Path(folder)
    summary = json.loads((folder / "summary.json").read_text())
    with open(folder / "timeseries.csv") as f:
        rows = list(csv.reader(f))
    header = rows[0]
    cols = [i for i, h in enumerate(header) if h.startswith("tau_")]
    t = np.array([float(r[0]) for r in rows[1:]])
    tau = np.array([[float(r[i]) for i in cols] for r in rows[1:]])
    return summary, t, tau, [header[i] for i in cols]


def compare(folders):
    runs = [load(f) for f in folders]
    ref_summary, ref_t, ref_tau, ref_names = runs[0]
    table = []
    for key, tkey in KEYS:
        row = {"quantity": key, "values": [], "relative": [], "times": []}
        for summary, *_ in runs:
            v = summary[key]
            row["values"].append(v)
            row["relative"].append((v - ref_summary[key]) / ref_summary[key] if ref_summary[key] else float("nan"))
            row["times"].append(summary[tkey] if tkey else None)
        table.append(row)
    torque = []
    for summary, t, tau, names in runs:
        assert names == ref_names and np.array_equal(t, ref_t), "runs of different joints or sampling"
        torque.append(float(np.max(np.abs(tau - ref_tau))))
    return table, torque


def markdown(folders, table, torque):
    names = [pathlib.Path(f).name for f in folders]
    out = ["| quantity | " + " | ".join(names) + " | " + " | ".join(f"{n} vs {names[0]}" for n in names[1:]) + " |"]
    out.append("|---" * (1 + 2 * len(names) - 1) + "|")
    for row in table:
        cells = []
        for v, t in zip(row["values"], row["times"]):
            cells.append(f"{v:.4g}" + (f" ({t:.3f} s)" if t is not None else ""))
        rel = [f"{r * 100:+.3f} %" for r in row["relative"][1:]]
        out.append(f"| {row['quantity']} | " + " | ".join(cells) + " | " + " | ".join(rel) + " |")
    out.append("| max \\|τ − τ_ref\\| over the run, N·m | " + " | ".join(f"{x:.3g}" for x in torque) + " |"
               + " |" * (len(names) - 1))
    return "\n".join(out)


LABELS = {
    "peak_hand_position_error_mm": "peak hand position error, mm (time)",
    "peak_hand_force_error_n": "peak hand force error, N (time)",
    "peak_com_error_mm": "peak CoM error, mm (time)",
    "peak_angular_momentum": "peak \\|l_c\\|, kg·m²/s",
    "peak_joint_speed_rad_s": "peak joint speed, rad/s",
    "peak_joint_torque_nm": "peak joint torque, N·m",
    "final_hand_position_error_mm": "final hand position error, mm",
    "final_hand_force_error_n": "final hand force error, N",
    "final_com_error_mm": "final CoM error, mm",
    "final_angular_momentum": "final \\|l_c\\|, kg·m²/s",
    "max_joint_speed_last_second_rad_s": "max joint speed over the last second, rad/s",
}


def docs_table(table, torque, names=("exact", "Rapier", "MuJoCo")):
    """The comparison as docs/python.md quotes it (tests/test_compare_plants.py checks it)."""
    out = ["| quantity | " + " | ".join(names) + " | " + " | ".join(f"{n} vs {names[0]}" for n in names[1:]) + " |",
           "|---" * (2 * len(names)) + "|"]
    for row in table:
        cells = [f"{v:.4g}" + (f" ({t:.3f} s)" if t is not None else "") for v, t in zip(row["values"], row["times"])]
        rel = [f"{r * 100:+.3f} %" for r in row["relative"][1:]]
        out.append(f"| {LABELS[row['quantity']]} | " + " | ".join(cells) + " | " + " | ".join(rel) + " |")
    out.append("| max \\|τ − τ_exact\\| over the run (every 10 ms), N·m | " + " | ".join(f"{x:.2g}" for x in torque)
               + " |" * (len(names) - 1) + " |")
    return "\n".join(out)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("runs", nargs="+", help="run folders; the first is the reference (the exact plant)")
    p.add_argument("--json", help="also write the comparison as JSON here")
    p.add_argument("--docs", action="store_true", help="print the table as docs/python.md quotes it")
    a = p.parse_args(argv)
    table, torque = compare(a.runs)
    print(docs_table(table, torque) if a.docs else markdown(a.runs, table, torque))
    if a.json:
        pathlib.Path(a.json).write_text(json.dumps({"runs": a.runs, "table": table, "max_torque_difference_nm": torque},
                                                   indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
