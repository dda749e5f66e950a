"""Bad and hostile input raises, with the library's field, value and range;
never a crash, a hang or a silent answer."""

import math
import time

import numpy as np
import pytest

import mrlc


def out_of_range(call, field):
    with pytest.raises(mrlc.OutOfRangeError) as caught:
        call()
    e = caught.value
    assert isinstance(e, ValueError)
    assert e.field == field
    assert e.allowed and str(e).startswith(f"{field} = ")
    return e


def test_out_of_range_names_field_value_and_range(paper):
    e = out_of_range(lambda: paper.set("kd", -1.0), "controller.kd_a_s_per_rad")
    assert e.value == -1.0 and "0" in e.allowed
    out_of_range(lambda: mrlc.simulate(paper, rtol=2.0), "rtol")
    out_of_range(lambda: mrlc.simulate(paper, t_end=-1.0), "end_s")
    out_of_range(lambda: mrlc.simulate(paper, kp=float("nan")), "controller.kp_a_per_rad")
    out_of_range(lambda: paper.with_values({"magnetic.time_constant_s": 0.0}), "magnetic.time_constant_s")
    out_of_range(lambda: mrlc.orbit(paper, rtol=0.5), "rtol")
    out_of_range(lambda: mrlc.orbit(paper, samples=1), "samples")
    out_of_range(lambda: mrlc.map(paper, x=("kp", 0, 1, 3), y=("kd", 0, 1, 3), threads=0), "threads")
    out_of_range(lambda: mrlc.measure([0, 1, 2], [0, 1, 0], hysteresis=2.0), "hysteresis_fraction")
    out_of_range(lambda: mrlc.measure([0, 1, 2], [0, 1, 0], counts_per_rev=0), "counts_per_rev")
    out_of_range(lambda: mrlc.measure([0, 1, 2], [0, 1, 0], false_alarm_rate=0.9), "false_alarm_rate")


def test_a_failed_set_changes_nothing(paper):
    with pytest.raises(mrlc.OutOfRangeError):
        paper.set("link.link_inertia_kg_m2", -1.0)
    assert paper == mrlc.Preset.paper() and paper.settings == []


def test_other_bad_input_is_a_value_error(paper):
    for call, words in [
        (lambda: paper.set("magnetic.lambda_1", 1.0), "not a key"),
        (lambda: paper.get("fluid.yield_stress.saturation_pa"), "no `fluid.yield_stress.saturation_pa`"),
        (lambda: mrlc.Preset.builtin("nope"), "unknown preset"),
        (lambda: mrlc.Preset.load("name = 'x'"), "missing field"),
        (lambda: mrlc.predict(paper, damping="wet"), "fluid, paper"),
        (lambda: mrlc.map(paper, x="kp=0:1", y=("kd", 0, 1, 2)), "2 part(s)"),
        (lambda: mrlc.map(paper, x=("kp", 0, 1, 3), y=("kp", 0, 1, 3)), "both axes"),
        (lambda: mrlc.measure([0.0, 1.0, 2.0], [0.0, 1.0]), "3 time samples but 2"),
        (lambda: mrlc.measure([0.0, 2.0, 1.0] * 10, np.zeros(30)), "time must increase"),
        (lambda: mrlc.measure(np.arange(40.0), np.sin(2.2 * np.arange(40.0))), "samples per period"),
        (lambda: mrlc.orbit(mrlc.Preset.builtin("paper-rig")), "sample_period_s"),
    ]:
        with pytest.raises(ValueError, match=None) as caught:
            call()
        assert words in str(caught.value), (words, str(caught.value))


def test_numerical_failures_have_their_own_exception(paper):
    # kp = 0.1 settles (Fig. 10): no orbit to find.
    with pytest.raises(mrlc.NumericalError) as caught:
        mrlc.orbit(paper, kp=0.1, kd=0.0)
    assert not isinstance(caught.value, ValueError)
    # A step limit the run cannot meet.
    with pytest.raises(mrlc.NumericalError, match="steps"):
        mrlc.simulate(paper, t_end=100.0, max_steps=10)


def test_wrong_types_are_type_errors(paper):
    with pytest.raises(TypeError):
        paper.set("kp", True)
    with pytest.raises(TypeError):
        paper.set("kp", [1.0])
    with pytest.raises(ValueError, match="length 4"):
        mrlc.simulate(paper, x0=(0.5, 0.0))
    with pytest.raises(TypeError):
        mrlc.simulate("paper")
    with pytest.raises(TypeError):
        mrlc.simulate(paper, 0.5)  # the gains are keyword-only


def test_absurd_requests_are_refused_up_front(paper):
    start = time.perf_counter()
    out_of_range(lambda: mrlc.simulate(paper, t_end=1e9, sample_rate=1e3), "samples (t_end · sample_rate + 1)")
    out_of_range(lambda: mrlc.map(paper, x=("kp", 0, 1, 10_000), y=("kd", 0, 1, 10_000)), "points (x count · y count)")
    with pytest.raises(ValueError, match="at most"):
        mrlc.map(paper, x=("kp", 0, 1, 10**12), y=("kd", 0, 1, 2))
    out_of_range(lambda: mrlc.orbit(paper, samples=10**9), "samples")
    assert time.perf_counter() - start < 1.0


def test_non_finite_samples_are_refused():
    t = np.linspace(0, 10, 200)
    x = np.sin(t)
    x[50] = math.nan
    with pytest.raises(ValueError, match="finite"):
        mrlc.measure(t, x)
