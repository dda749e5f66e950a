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


def test_design_checks_its_gains_on_a_reference_as_simulate_from_rest_does(cli, paper, tmp_path):
    d = mrlc.design(paper, kp=0.5, kd=0.1, map_points=3, reference=SINE, tracking_t_end=400.0)
    tracking = d["tracking"]
    assert tracking["reference"] == {"sine": {"offset_rad": 0.0, "amplitude_rad": 0.1,
                                              "frequency_hz": 0.05, "phase_rad": 0.0}}
    assert tracking["initial_state"]["position_rad"] == 0.0 and tracking["t_end_s"] == 400.0
    # The same run as simulate's from rest: the same report, number for number.
    r = mrlc.simulate(paper, kp=0.5, kd=0.1, x0=(0, 0, 0, 0), t_end=400.0, reference=SINE)
    assert tracking["report"] == r.summary["tracking"]
    assert tracking["report"]["class"] == "tracking"
    assert "load" not in d
    # The CLI's data/tracking.json is the same record.
    out = tmp_path / "d"
    cli.text("design", "--kp", 0.5, "--kd", 0.1, "--map-points", 3, "--out", out,
             "--reference", SINE, "--tracking-t-end", 400)
    assert json.loads((out / "data" / "tracking.json").read_text()) == tracking


def test_design_states_a_friction_load_and_reads_a_table_file(paper, tmp_path):
    path = tmp_path / "ramp.csv"
    path.write_text("time_s,position_rad\n0,0\n1000,100\n")
    loaded = paper.with_values({"load.coulomb_friction_n_m": 0.005})
    d = mrlc.design(loaded, kp=0.5, kd=0.1, map_points=3, reference=f"table:{path}",
                    tracking_t_end=400.0)
    assert d["load"] == {"coulomb_friction_n_m": 0.005}
    assert d["tracking"]["report"]["reference"] == "table"
    assert d["tracking"]["stuck"]["count"] >= 1
    # The ramp's balance with F_c added (crates/mrlc-core/tests/design_tracking.rs).
    assert d["tracking"]["report"]["mean_error_rad"] == pytest.approx(3.133012e-2, rel=1e-6)


@pytest.mark.parametrize(
    "request_, field",
    [
        ({"settling": 10.0}, "settling_s"),
        ({"reference": "sine:0,0.1,nan"}, "sine frequency_hz"),
        ({"reference": SINE, "settling": 300.0}, "settling_s"),
        ({"reference": SINE, "tracking_t_end": -1.0}, "tracking_t_end_s"),
    ],
)
def test_design_refuses_a_bad_reference_by_key(paper, request_, field):
    with pytest.raises(mrlc.OutOfRangeError) as caught:
        mrlc.design(paper, map_points=3, **request_)
    assert caught.value.field == field


def test_design_refuses_a_step_reference_and_designs_under_gravity_about_its_rest(paper):
    with pytest.raises(ValueError) as caught:
        mrlc.design(paper, map_points=3, reference="step:1,0.1")
    assert "a step has no tracking report" in str(caught.value)
    hanging = paper.with_values({"load.gravity_moment_n_m": 0.5})
    d = mrlc.design(hanging, kp=0.5, kd=0.1, map_points=3, reference=SINE)
    assert d["load"] == {"gravity_moment_n_m": 0.5}
    assert d["loaded_rest"]["rest"]["position_rad"] < 0.0
    assert "tracking" in d
