"""The controller through Python against a Rust run of the same steps: bit-identical tau_ref."""

import numpy as np

import rns_control as rc


def controller(hoap2, root, q0):
    return rc.RnsController(
        hoap2,
        q0,
        config=str(root / "assets" / "sandbox.toml"),
        feet=("RLEGEE", "LLEGEE"),
        hands=("RARMEE", "LARMEE"),
    )


def test_tau_ref_is_bit_identical_to_rust(hoap2, root, reference):
    steps = reference["steps"]
    assert len(steps) >= 300
    ctl = controller(hoap2, root, steps[0]["q"])
    assert ctl.frames == ["RLEGEE", "LLEGEE", "RARMEE", "LARMEE"]
    for s in steps:
        r = ctl.step(s["t"], s["q"], s["v"], s["push"])
        assert r.t == s["t"]
        # Bit for bit: the same code on the same inputs.
        assert np.array_equal(r.tau_ref, s["tau_ref"]), s["t"]
        assert np.array_equal(r.momentum_rate_ref, s["momentum_rate_ref"]), s["t"]
        assert np.array_equal(r.acceleration_ref, s["acceleration_ref"]), s["t"]
        assert np.array_equal(r.foot_wrench_ref, s["foot_wrench_ref"]), s["t"]
        assert np.array_equal(r.com_error, s["com_error"]), s["t"]
        assert np.array_equal(r.hand_position_error[0], s["hand_position_error"]), s["t"]
    # The run moved: the references are not a trivial constant.
    assert np.max(np.abs(steps[-1]["tau_ref"] - steps[0]["tau_ref"])) > 1e-4
    assert np.max(np.abs(steps[-1]["push"])) > 0.0


def test_report_fields(hoap2, root, reference):
    s = reference["steps"][10]
    ctl = controller(hoap2, root, reference["steps"][0]["q"])
    r = ctl.step(s["t"], s["q"], s["v"], np.stack([s["push"], np.zeros(3)]))
    assert r.tau_ref.shape == (20,)
    assert r.acceleration_ref.shape == r.null_space_acceleration.shape == (26,)
    assert r.foot_wrench_ref.shape == r.foot_wrench_paper.shape == (2, 6)
    # The pseudo-inverse distribution: the paper's wrenches are the ones used, no QP.
    assert np.array_equal(r.foot_wrench_ref, r.foot_wrench_paper)
    assert (r.qp["solved"], r.qp["relaxed"], r.qp["iterations"]) == (False, "none", 0)
    assert np.array_equal(r.qp["wrench_residual"], np.zeros(6))
    # 𝓕_imp = 𝓛̇^ref + G_B: the momentum-rate reference plus the weight on the base rows.
    assert np.allclose(r.impressed_wrench[:3] - r.momentum_rate_ref[:3], [0, 0, 9.81 * hoap2.total_mass], atol=1e-9)
    assert np.allclose(r.com_error, r.com_desired - r.com, atol=1e-15)
    assert np.array_equal(r.hand_push_force[0], s["push"])
    assert ctl.gains["k_d"] == 10.0 and ctl.gains["distribution"] == "pseudo-inverse"


def test_a_dict_config_is_read_like_a_file(hoap2, root, reference):
    s = reference["steps"][5]
    q0 = reference["steps"][0]["q"]
    from_file = controller(hoap2, root, q0).step(s["t"], s["q"], s["v"], s["push"]).tau_ref
    # None: the shipped defaults with HOAP-2's frames.
    assert np.array_equal(rc.RnsController(hoap2, q0).step(s["t"], s["q"], s["v"], s["push"]).tau_ref, from_file)
    softer = rc.RnsController(hoap2, q0, config={"controller": {"k_d": 5.0}, "task": {"feet": ["RLEGEE", "LLEGEE"]}},
                              hands=("RARMEE", "LARMEE"))
    assert softer.gains["k_d"] == 5.0
    assert not np.array_equal(softer.step(s["t"], s["q"], s["v"], s["push"]).tau_ref, from_file)


def test_qp_distribution(hoap2, reference):
    q0 = reference["steps"][0]["q"]
    ctl = rc.RnsController(hoap2, q0, config={"controller": {"distribution": "qp"}},
                           feet=("RLEGEE", "LLEGEE"), hands=("RARMEE", "LARMEE"))
    s = reference["steps"][50]
    r = ctl.step(s["t"], s["q"], s["v"], s["push"])
    assert r.qp["relaxed"] == "none" and r.qp["solved"] is False
    assert np.allclose(r.tau_ref, s["tau_ref"], atol=1e-9)
