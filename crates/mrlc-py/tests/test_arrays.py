"""Arrays: documented shapes, dtypes and units, each checked against an
independent quantity (the sample clock, a finite difference, the exact
orbit's own record, the sampled controller's clock)."""

import numpy as np
import pytest

import mrlc
from mrlc import Preset


def test_samples_are_on_the_clock_of_sample_rate(paper):
    r = mrlc.simulate(paper, t_end=20.0, sample_rate=50.0)
    assert r.time_s.shape == (20 * 50 + 1,)
    assert r.time_s.dtype == np.float64
    # Every column has one value per sample.
    for name, column in r.trajectory.items():
        assert column.shape == r.time_s.shape, name
    # t_k = k / 50 Hz, s (to rounding).
    assert np.allclose(r.time_s, np.arange(1001) / 50.0, rtol=0, atol=1e-12)
    assert r.position_rad[0] == 0.5  # x0's θ, rad
    assert r.summary["final_time_s"] == 20.0


def test_velocity_is_the_derivative_of_position(paper):
    # Central differences at 1 kHz of a 5 s swing: error O(h²·θ'''), far
    # below 1e-3 of the largest speed.
    r = mrlc.simulate(paper, kp=0.5, t_end=5.0, sample_rate=1000.0)
    slope = np.gradient(r.position_rad, r.time_s)
    scale = np.abs(r.velocity_rad_s).max()
    assert np.abs(slope[1:-1] - r.velocity_rad_s[1:-1]).max() < 1e-3 * scale


def test_continuous_loop_commands_what_the_clutches_see(paper):
    r = mrlc.simulate(paper, kp=0.5, kd=0.01, t_end=10.0)
    assert np.array_equal(r.current_a, r.commanded_current_a)
    # i = −kp·θ − kd·θ̇ (eq. 8, θ_ref = 0, no limit), A.
    expected = -0.5 * r.position_rad - 0.01 * r.velocity_rad_s
    assert np.allclose(r.current_a, expected, rtol=1e-12, atol=1e-15)


def test_sampled_loop_holds_its_command_between_controller_ticks():
    rig = Preset.builtin("paper-rig")
    period_s = rig.get("controller.sample_period_s")
    r = mrlc.simulate(rig, t_end=2.0, sample_rate=20.0 / period_s)
    command = r.commanded_current_a
    # 20 samples per tick: the command changes at most once in every 20.
    changes = np.flatnonzero(np.diff(command) != 0.0)
    assert changes.size > 0
    assert np.diff(changes).min() >= 19
    # The driver lags it: the current the clutches see is not a staircase.
    assert not np.array_equal(r.current_a, command)


def test_no_samples_without_a_rate(paper):
    r = mrlc.simulate(paper, t_end=10.0, sample_rate=None)
    assert r.time_s.shape == (0,)
    assert r.summary["class"] in ("converged", "limit_cycle", "undetermined")


def test_arrays_are_read_only(paper):
    r = mrlc.simulate(paper, t_end=1.0)
    with pytest.raises(ValueError):
        r.position_rad[0] = 1.0


def test_orbit_waveform_is_one_closed_period(paper):
    o = mrlc.orbit(paper, kp=0.5, kd=0.0, samples=2000)
    assert o.time_s.shape == (2001,)
    assert o.time_s[0] == 0.0
    assert abs(o.time_s[-1] - o["period_s"]) < 1e-9 * o["period_s"]
    # It starts on Σ (θ̇ = 0, θ > 0) at the fixed point and closes on it.
    fixed = o["fixed_point"]
    assert o.position_rad[0] == fixed["position_rad"] and o.velocity_rad_s[0] == 0.0
    assert abs(o.position_rad[-1] - o.position_rad[0]) < 1e-6
    assert abs(o.velocity_rad_s[-1]) < 1e-5
    # Its sampled extremes bound the record's range: the parabola at the
    # peak misses it by ≤ (π/2000)²/2 of the amplitude.
    for sampled, exact in [(o.position_rad.max(), o["position_max_rad"]), (o.position_rad.min(), o["position_min_rad"])]:
        assert abs(sampled - exact) <= 2e-6 * o["amplitude_rad"]


def test_branch_columns_follow_its_points(paper):
    b = mrlc.continuation(paper, "kp", 0.5, 0.9, kd=0.0, max_step=0.2)
    n = len(b["points"])
    assert n >= 2
    for name, column in b.columns.items():
        assert column.shape == (n,), name
    assert b.stable.dtype == np.bool_
    assert b.parameter_value[0] == 0.5
    assert list(b.period_s) == [p["orbit"]["period_s"] for p in b["points"]]
    # The first point is the orbit that shooting finds there (1e-8).
    o = mrlc.orbit(paper, kp=0.5, kd=0.0)
    assert abs(b.period_s[0] / o["period_s"] - 1) < 1e-8
