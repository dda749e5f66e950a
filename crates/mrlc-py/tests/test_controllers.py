"""Controllers beyond the PD (model.md §12) from Python: the families are
preset values like any other, and every report follows them."""

import csv
import math

import numpy as np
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


def test_a_pids_trajectory_shows_its_integrator_and_the_command_before_the_limit(paper, cli, tmp_path):
    # ki above ki_max (0.009713 at kp 0.5, kd 0.03): the integrator matters;
    # a 0.1 A limit below the 0.25 A the start (θ0 = 0.5 rad) asks for.
    sets = {**PID, "controller.ki_a_per_rad_s": 0.012, "controller.current_limit_a": 0.1}
    r = mrlc.simulate(paper.with_values(sets), kp=0.5, kd=0.03, t_end=30.0)
    columns = r.trajectory
    assert list(columns)[9:] == ["unsaturated_current_a", "integral_rad_s"]
    assert list(r.controller_states) == ["integral_rad_s"]
    assert r.controller_states["integral_rad_s"] is columns["integral_rad_s"]
    assert r.unsaturated_current_a is columns["unsaturated_current_a"]
    # The limit holds the current, not the command before it.
    assert np.abs(r.current_a).max() <= 0.1
    assert np.abs(r.unsaturated_current_a).max() > 0.2
    assert np.array_equal(r.current_a, np.clip(r.unsaturated_current_a, -0.1, 0.1))
    # z = ∫(θ_ref − θ) dt, θ_ref = 0 (no anti-windup): the trapezoid rule on
    # the 100 Hz samples, whose error (h²/12·max|θ̈|·T, h = 0.01 s, T = 30 s) bounds the gap.
    z = np.concatenate([[0.0], np.cumsum(-0.5 * (r.position_rad[1:] + r.position_rad[:-1]) * np.diff(r.time_s))])
    assert np.abs(r.controller_states["integral_rad_s"] - z).max() < 1e-3
    assert np.abs(z).max() > 0.1
    # The arrays are the CLI's trajectory.csv, its header included.
    out = tmp_path / "pid"
    args = [a for k, v in sets.items() for a in ("--set", f"{k}={v}")]
    cli.text("simulate", "--kp", 0.5, "--kd", 0.03, "--t-end", 30, "--out", out, *args)
    with open(out / "trajectory.csv") as f:
        assert next(csv.reader(f)) == list(columns)
    table = np.loadtxt(out / "trajectory.csv", delimiter=",", skiprows=1)
    assert np.array_equal(table, np.column_stack(list(columns.values())))


def test_a_pds_trajectory_has_no_controller_columns(paper):
    r = mrlc.simulate(paper, kp=0.5, kd=0.03, t_end=5.0)
    assert r.unsaturated_current_a is None
    assert r.controller_states == {}
    assert list(r.trajectory) == [
        "time_s", "position_rad", "velocity_rad_s", "field1_a_m", "field2_a_m",
        "current_a", "commanded_current_a", "torque1_n_m", "torque2_n_m",
    ]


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
