"""Friction with stiction (model.md §13) from Python: the same preset keys,
the same summary as the CLI's, the sticks included."""

import pytest

import mrlc

HUNTING = {
    "controller.kind": "pid",
    "controller.ki_a_per_rad_s": 0.2,
    "load.coulomb_friction_n_m": 0.03,
    "load.stiction_n_m": 0.05,
}


def test_a_hunting_pid_reports_its_sticks_as_the_cli_does(paper, cli):
    model = paper.with_values(HUNTING)
    got = mrlc.simulate(model, kp=0.5, kd=0.03, t_end=60.0, sample_rate=None).summary
    settings = [a for k, v in HUNTING.items() for a in ("--set", f"{k}={v}")]
    expected = cli.json("simulate", "--kp", "0.5", "--kd", "0.03", "--t-end", "60", *settings)
    assert got["stuck"] == expected["stuck"]
    stuck = got["stuck"]
    assert stuck["count"] >= 4
    assert 0.0 < stuck["longest_s"] <= stuck["total_s"] < 60.0
    assert got["class"] == expected["class"]


def test_stiction_below_coulomb_friction_is_refused_by_its_key(paper):
    with pytest.raises(mrlc.OutOfRangeError) as caught:
        paper.with_values({"load.coulomb_friction_n_m": 0.05, "load.stiction_n_m": 0.03})
    assert "load.stiction_n_m" in str(caught.value)


def test_predict_with_friction_carries_the_hunting_prediction_as_the_cli_does(paper, cli):
    model = paper.with_values(HUNTING)
    got = mrlc.predict(model, kp=0.5, kd=0.03)
    settings = [a for k, v in HUNTING.items() for a in ("--set", f"{k}={v}")]
    expected = cli.json("predict", "--kp", "0.5", "--kd", "0.03", *settings)
    assert got["hunting"] == expected["hunting"]
    assert got["hunting"]["hunting"] and got["hunting"]["integral_action"]
    assert 0.0 < got["hunting"]["cycle"]["stuck_fraction"] < 1.0
    assert "load.coulomb_friction_n_m" in got["left_out"][0]
