"""Shared fixtures: the repository root, HOAP-2, and the Rust reference run.

The reference is written by the Rust example `python_reference` of rns-control
(`cargo run -p rns-control --example python_reference`), run once per session with the
environment's cargo (`CARGO_TARGET_DIR` as set); `RNS_PY_REFERENCE=<file>` uses a file
written before instead.
"""

import json
import os
import pathlib
import subprocess

import numpy as np
import pytest

import rns_control as rc

ROOT = pathlib.Path(__file__).resolve().parents[3]


@pytest.fixture(scope="session")
def root():
    return ROOT


@pytest.fixture(scope="session")
def hoap2():
    return rc.Model.from_urdf(str(ROOT / "assets" / "hoap2.urdf"))


@pytest.fixture(scope="session")
def reference(tmp_path_factory):
    given = os.environ.get("RNS_PY_REFERENCE")
    if given:
        path = pathlib.Path(given)
    else:
        path = tmp_path_factory.mktemp("reference") / "reference.json"
        subprocess.run(
            ["cargo", "run", "-q", "-p", "rns-control", "--example", "python_reference", "--", str(path)],
            cwd=ROOT,
            check=True,
        )
    with open(path) as f:
        ref = json.load(f)
    for s in ref["states"] + ref["steps"]:
        for k, v in list(s.items()):
            if isinstance(v, list):
                s[k] = np.array(v, dtype=np.float64)
            elif isinstance(v, dict):
                s[k] = {name: np.array(m, dtype=np.float64) for name, m in v.items()}
    return ref
