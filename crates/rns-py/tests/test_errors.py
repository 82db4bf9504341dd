"""Bad input gives a Python exception with the Rust message, never a crash."""

import numpy as np
import pytest

import rns_control as rc


def test_bad_urdf(tmp_path, root):
    with pytest.raises(OSError, match="no_such.urdf"):
        rc.Model.from_urdf(str(tmp_path / "no_such.urdf"))
    bad = tmp_path / "bad.urdf"
    bad.write_text("<robot name='x'><link name='a'/><joint name='j' type='revolute'><parent link='a'/>"
                   "<child link='missing'/></joint></robot>")
    with pytest.raises(ValueError, match="bad.urdf"):
        rc.Model.from_urdf(str(bad))
    with pytest.raises(ValueError, match="RLEG9"):
        rc.Model.from_urdf(str(root / "assets" / "hoap2.urdf"), locked_joints=["RLEG9"])


def test_wrong_shapes_name_the_argument(hoap2):
    data = rc.Data(hoap2)
    q, v = hoap2.neutral(), np.zeros(hoap2.nv)
    with pytest.raises(ValueError, match=r"q: expected an array of shape \(27,\).*got shape \(26,\)"):
        rc.update_all(hoap2, data, q[:-1], v)
    with pytest.raises(ValueError, match=r"v: expected an array of shape \(26,\), got shape \(2, 13\)"):
        rc.update_all(hoap2, data, q, v.reshape(2, 13))
    bad = q.copy()
    bad[6] = 2.0
    with pytest.raises(ValueError, match="unit norm"):
        rc.update_all(hoap2, data, bad, v)
    ctl = rc.RnsController(hoap2, q)
    with pytest.raises(ValueError, match=r"hand_push_force: expected an array of shape \(3,\)"):
        ctl.step(0.0, q, v, np.zeros(4))
    with pytest.raises(ValueError, match="frame \"NOPE\""):
        rc.frame_jacobian(hoap2, data, "NOPE")
    with pytest.raises(ValueError, match="while processing 'q'"):
        rc.update_all(hoap2, data, "not an array", v)


def test_bad_config(hoap2, tmp_path):
    q = hoap2.neutral()
    with pytest.raises(ValueError, match=r"controller.k_d = -1 is invalid"):
        rc.RnsController(hoap2, q, config={"controller": {"k_d": -1.0}})
    with pytest.raises(ValueError, match=r"<dict>: \[controller\]: unknown field `k_dd`"):
        rc.RnsController(hoap2, q, config={"controller": {"k_dd": 1.0}})
    f = tmp_path / "run.toml"
    f.write_text("[task.com]\ny = [{ start = 1.0, end = 2.0, to = 0.0 }]\n")
    with pytest.raises(ValueError, match=r"run.toml: .*task.com.y\[0\]"):
        rc.RnsController(hoap2, q, config=str(f))
    with pytest.raises(ValueError, match=r"task.feet\[0\]: empty frame name"):
        rc.RnsController(hoap2, q, config={"task": {}})
    with pytest.raises(ValueError, match="task.right_hand.frame = \"HAND\""):
        rc.RnsController(hoap2, q, config={"task": {"right_hand": {"frame": "HAND"}}}, feet=("RLEGEE", "LLEGEE"),
                         hands=("", "LARMEE"))
    with pytest.raises(OSError, match="cannot read"):
        rc.RnsController(hoap2, q, config=str(tmp_path / "missing.toml"))
    with pytest.raises(ValueError, match="a set cannot be a config value"):
        rc.RnsController(hoap2, q, config={"controller": {"k_pv": {1, 2}}})


def test_data_of_another_model(hoap2, root):
    other = rc.Model.from_urdf(str(root / "assets" / "hoap2.urdf"))
    data = rc.Data(other)
    other.add_frame("probe", "RARMEE", [0.0, 0.0, 0.01])
    with pytest.raises(ValueError, match="made for another model"):
        rc.update_all(other, data, other.neutral(), np.zeros(other.nv))
