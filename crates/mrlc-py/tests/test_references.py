"""Tracking references from Python (docs/references.md): the keywords
`reference` and `settling`, the arrays `reference_rad` and
`tracking_error_rad`, the summary's `tracking` report (the CLI's, byte for
byte), and the refusals."""

import csv
import json

import numpy as np
import pytest

import mrlc

SINE = "sine:0,0.1,0.05"


def test_a_sine_run_has_its_reference_its_error_and_a_tracking_report(paper):
    r = mrlc.simulate(paper, kp=0.5, kd=0.1, x0=(0, 0, 0, 0), t_end=400.0, reference=SINE)
    expected = 0.1 * np.sin(2 * np.pi * 0.05 * r.time_s)
    assert np.max(np.abs(r.reference_rad - expected)) < 1e-15
    assert np.array_equal(r.tracking_error_rad, r.reference_rad - r.position_rad)
    names = list(r.trajectory)
    assert names[9:11] == ["reference_rad", "tracking_error_rad"]
    assert "reference_rad" not in r.controller_states
    tracking = r.summary["tracking"]
    assert tracking["class"] == "tracking" and tracking["reference"] == "sine"
    settled = r.tracking_error_rad[r.time_s >= tracking["settling_s"]]
    assert tracking["rms_error_rad"] == pytest.approx(np.sqrt(np.mean(settled**2)), rel=1e-12)
    assert tracking["peak_error_rad"] == np.max(np.abs(settled))


def test_the_report_is_the_clis_summary_json(cli, paper, tmp_path):
    args = ["--kp", 0.5, "--kd", 0, "--t-end", 600, "--reference", "sine:0,0.1,0.0437"]
    text = cli.text("simulate", *args, "--out", tmp_path / "run", "--json")
    r = mrlc.simulate(paper, kp=0.5, kd=0.0, t_end=600.0, reference="sine:0,0.1,0.0437")
    assert r.to_json() + "\n" == text
    assert r.summary["tracking"]["class"] == "tracking_with_cycle"
    with open(tmp_path / "run" / "trajectory.csv") as f:
        header = next(csv.reader(f))
    assert header == list(r.trajectory)
    table = np.loadtxt(tmp_path / "run" / "trajectory.csv", delimiter=",", skiprows=1)
    assert np.array_equal(table, np.column_stack(list(r.trajectory.values())))


def test_a_table_from_its_file_or_its_columns_is_the_same_run(paper, tmp_path):
    t = np.arange(0.0, 60.25, 0.25)
    y = 0.2 * np.tanh(t - 10.0)
    path = tmp_path / "ref.csv"
    rows = "".join(f"{float(a)!r},{float(b)!r}\n" for a, b in zip(t, y))
    path.write_text("time_s,position_rad\n" + rows)
    by_file = mrlc.simulate(paper, kd=0.1, t_end=60.0, reference=f"table:{path},cubic")
    columns = {"time_s": t.tolist(), "position_rad": y.tolist(), "interpolation": "cubic"}
    by_columns = mrlc.simulate(paper, kd=0.1, t_end=60.0, reference={"table": columns})
    assert by_file.summary == by_columns.summary
    assert np.array_equal(by_file.position_rad, by_columns.position_rad)
    assert by_file.summary["tracking"]["reference"] == "table"


def test_a_ramp_and_a_settling_time(paper):
    r = mrlc.simulate(
        paper, kp=0.5, kd=0.1, x0=(0, 0, 0, 0), t_end=200.0, reference="ramp:0.1,0,1000", settling=150.0
    )
    tracking = r.summary["tracking"]
    assert tracking["settling_s"] == 150.0
    # The clutches' static balance, as the core's tests compute it: 8.0210e-3 rad.
    assert tracking["mean_error_rad"] == pytest.approx(8.020953293e-3, rel=1e-8)


def test_without_arrays_the_summary_still_reports_the_tracking(paper):
    r = mrlc.simulate(paper, kd=0.1, t_end=400.0, reference=SINE, sample_rate=None)
    assert r.summary["tracking"]["class"] == "tracking"
    assert r.time_s.size == 0 and r.reference_rad is None


def test_a_step_run_has_no_tracking(paper):
    r = mrlc.simulate(paper, t_end=5.0, step=(1.0, 0.3))
    assert "tracking" not in r.summary
    assert r.reference_rad is None and r.tracking_error_rad is None
    assert len(r.trajectory) == 9


@pytest.mark.parametrize(
    "reference, field",
    [
        ("sine:0,0.1,-1", "sine frequency_hz"),
        ("sine:0,-0.1,1", "sine amplitude_rad"),
        ("ramp:0.1,2,1", "ramp end_s"),
        ("ramp:nan,0,1", "ramp rate_rad_s"),
    ],
)
def test_bad_values_raise_out_of_range_by_key(paper, reference, field):
    with pytest.raises(mrlc.OutOfRangeError) as caught:
        mrlc.simulate(paper, t_end=10.0, reference=reference)
    assert caught.value.field == field


def test_a_sine_above_the_sampled_controllers_nyquist_frequency_is_refused():
    rig = mrlc.Preset.builtin("paper-rig")
    with pytest.raises(mrlc.OutOfRangeError) as caught:
        mrlc.simulate(rig, t_end=1.0, reference="sine:0,0.1,600")
    assert caught.value.field == "sine frequency_hz" and "Nyquist" in caught.value.allowed


def test_bad_tables_and_texts_raise_value_errors_naming_the_line(paper, tmp_path):
    bad = tmp_path / "bad.csv"
    bad.write_text("time_s,position_rad\n0,0\n2,1\n1.5,0\n")
    for reference, words in [
        (f"table:{bad}", "line 4: time_s = 1.5 is not after the previous row's 2"),
        (f"table:{tmp_path / 'absent.csv'}", "cannot read the reference table"),
        ("sine:0,0.1", "sine takes OFFSET_RAD,AMPLITUDE_RAD,FREQUENCY_HZ[,PHASE_RAD]"),
        ({"table": {"time_s": [0, 0], "position_rad": [0, 1]}}, "row 1: time_s = 0 is not after"),
    ]:
        with pytest.raises(ValueError) as caught:
            mrlc.simulate(paper, t_end=10.0, reference=reference)
        assert words in str(caught.value), str(caught.value)
    with pytest.raises(ValueError) as caught:
        mrlc.simulate(paper, step=(1.0, 0.3), reference="ramp:0.1,0,1")
    assert "duplicate field `reference`" in str(caught.value)
    with pytest.raises(mrlc.OutOfRangeError) as caught:
        mrlc.simulate(paper, t_end=10.0, reference=SINE, settling=10.0)
    assert caught.value.field == "settling_s"
