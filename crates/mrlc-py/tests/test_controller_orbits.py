"""Exact orbits of a PID loop from Python (model.md §12: the integrator is
one more state of the shooting): the CLI's answer, and a waveform that
closes on its fixed point, controller state included."""

import mrlc

PID = {"controller.kind": "pid", "controller.ki_a_per_rad_s": 0.0146}


def test_a_pids_orbit_is_the_clis_and_names_its_integrator(paper, cli):
    pid = paper.with_values(PID)
    o = mrlc.orbit(pid, kp=0.5, kd=0.03, samples=500)
    expected = cli.json(
        "orbit", "--kp", "0.5", "--kd", "0.03",
        "--set", "controller.kind=pid", "--set", "controller.ki_a_per_rad_s=0.0146",
    )
    assert o["period_s"] == expected["period_s"]
    assert o["fixed_point"] == expected["fixed_point"]
    [state] = o["fixed_point"]["controller_state"]
    assert state["name"] == "integral_rad_s"
    # Five states: five multipliers, one of them the trivial 1.
    assert len(o["multipliers"]) == 5
    assert o["trivial_multiplier_error"] < 1e-7
    assert len(o["monodromy"]) == 5 and all(len(r) == 5 for r in o["monodromy"])
    # The waveform, integrated from the fixed point with its integrator
    # state, closes on it.
    assert abs(o.position_rad[-1] - o.position_rad[0]) < 1e-6
    assert abs(o.velocity_rad_s[-1]) < 1e-5


def test_a_pd_orbit_has_no_controller_state(paper):
    o = mrlc.orbit(paper, kp=0.5, kd=0.0)
    assert "controller_state" not in o["fixed_point"]
    assert len(o["multipliers"]) == 4
