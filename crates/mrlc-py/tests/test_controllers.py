"""Controllers beyond the PD (model.md §12) from Python: the families are
preset values like any other, and every report follows them."""

import math

import pytest

import mrlc

PID = {"controller.kind": "pid", "controller.ki_a_per_rad_s": 0.005}


def test_a_pids_bound_is_the_clis_and_its_ki_max_is_the_stability_edge(paper, cli):
    pid = paper.with_values(PID)
    got = mrlc.bound(pid, kp=0.5, kd=0.03)
    expected = cli.json(
        "bound", "--kp", "0.5", "--kd", "0.03",
        "--set", "controller.kind=pid", "--set", "controller.ki_a_per_rad_s=0.005",
    )
    assert got == expected
    op = got["operating_point"]
    assert op["margins"]["controller_kind"] == "pid"
    # eq. 29 is the paper's PD formula: not given for a PID.
    assert got["kd_min"]["paper_eq29"] is None
    ki_max = op["ki_max_a_per_rad_s"]
    assert 0.005 < ki_max < math.inf

    def stable(ki):
        p = paper.with_values({**PID, "controller.ki_a_per_rad_s": ki})
        return mrlc.bound(p, kp=0.5, kd=0.03)["operating_point"]["margins"]["stable"]

    # The edge, from outside the bound's own scan: stable just below it only.
    assert stable(ki_max * (1 - 1e-6)) and not stable(ki_max * (1 + 1e-6))


def test_a_transfer_function_takes_its_coefficients_as_lists(paper):
    tf = paper.with_values(
        {
            "controller.kind": "transfer_function",
            "controller.kp_a_per_rad": 0.0,
            "controller.kd_a_s_per_rad": 0.0,
            # C(s) = (0.06 s + 0.5)/(0.01 s + 1): a PD with a filtered derivative.
            "controller.numerator": [0.06, 0.5],
            "controller.denominator": [0.01, 1.0],
        }
    )
    op = mrlc.bound(tf, kp=0.0, kd=0.0)["operating_point"]
    assert op["margins"]["controller_kind"] == "transfer_function"
    assert op["margins"]["stable"]
    r = mrlc.simulate(tf, t_end=100.0)
    assert r.summary["class"] == "converged"


def test_a_bad_controller_raises_naming_the_key(paper):
    with pytest.raises(mrlc.OutOfRangeError, match="controller.lead_pole_s"):
        paper.with_values(
            {"controller.kind": "lead_lag", "controller.lead_zero_s": 0.5, "controller.lead_pole_s": 0.0}
        )
    with pytest.raises(mrlc.OutOfRangeError, match="controller.numerator"):
        paper.with_values(
            {
                "controller.kind": "transfer_function",
                "controller.kp_a_per_rad": 0.0,
                "controller.kd_a_s_per_rad": 0.0,
                "controller.numerator": [1.0, 2.0, 3.0],
                "controller.denominator": [1.0, 1.0],
            }
        )
