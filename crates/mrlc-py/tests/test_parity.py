"""The module against the CLI: the same library calls, so the records are
the same JSON, byte for byte (keys, order, values), and the arrays are the
CSV columns the CLI writes (shortest round-trip numbers: exact)."""

import csv
import json

import numpy as np
import pytest

import mrlc


def test_simulate_summary_is_summary_json(cli, paper, tmp_path):
    out = tmp_path / "run"
    text = cli.text("simulate", "--kp", 0.5, "--kd", 0.004, "--t-end", 120, "--out", out, "--json")
    r = mrlc.simulate(paper, kp=0.5, kd=0.004, t_end=120.0)
    assert r.to_json() + "\n" == text
    assert r.summary == json.loads((out / "summary.json").read_text())
    assert list(r.summary) == list(json.loads(text))


def test_simulate_arrays_are_trajectory_csv(cli, paper, tmp_path):
    out = tmp_path / "run"
    cli.text("simulate", "--kp", 0.8, "--kd", 0.01, "--t-end", 30, "--sample-rate", 50, "--out", out)
    r = mrlc.simulate(paper, kp=0.8, kd=0.01, t_end=30.0, sample_rate=50.0)
    with open(out / "trajectory.csv") as f:
        header = next(csv.reader(f))
    assert header == list(r.trajectory)
    table = np.loadtxt(out / "trajectory.csv", delimiter=",", skiprows=1)
    assert np.array_equal(table, np.column_stack(list(r.trajectory.values())))


def test_sampled_loop_currents_are_the_clis(cli, tmp_path):
    out = tmp_path / "rig"
    cli.text("simulate", "--preset", "paper-rig", "--t-end", 5, "--sample-rate", 2000, "--out", out)
    rig = mrlc.Preset.builtin("paper-rig")
    r = mrlc.simulate(rig, t_end=5.0, sample_rate=2000.0)
    table = np.loadtxt(out / "trajectory.csv", delimiter=",", skiprows=1)
    assert np.array_equal(table[:, 5], r.current_a)
    assert np.array_equal(table[:, 6], r.commanded_current_a)
    assert r.summary == json.loads((out / "summary.json").read_text())


def test_orbit_is_orbit_json(cli, paper):
    text = cli.text("orbit", "--kp", 0.7, "--kd", 0.005, "--json")
    o = mrlc.orbit(paper, kp=0.7, kd=0.005)
    assert o.to_json() + "\n" == text


@pytest.mark.parametrize(
    "args, kwargs",
    [
        (["--kp", 0.5], {"kp": 0.5}),
        (["--kp", 0.9, "--no-simulated"], {"kp": 0.9, "simulated": False}),
        (["--kd", 0.01, "--no-simulated"], {"kd": 0.01, "simulated": False}),
        (["--preset", "paper-rig", "--kp", 0.5, "--no-simulated"], {"kp": 0.5, "simulated": False}),
    ],
)
def test_bound_is_bound_json(cli, args, kwargs):
    preset = mrlc.Preset.builtin("paper-rig" if "paper-rig" in args else "paper")
    assert mrlc.bound(preset, **kwargs) == cli.json("bound", *args)


@pytest.mark.parametrize("damping", ["fluid", "paper"])
def test_predict_is_predict_json(cli, paper, damping):
    expected = cli.json("predict", "--kp", 1.1, "--kd", 0.01, "--damping", damping)
    assert mrlc.predict(paper, kp=1.1, kd=0.01, damping=damping) == expected


def test_predict_under_gravity_is_predict_json_with_its_bias(cli, paper):
    loaded = paper.with_values({"load.gravity_moment_n_m": 0.1})
    expected = cli.json("predict", "--kd", 0.01, "--set", "load.gravity_moment_n_m=0.1")
    got = mrlc.predict(loaded, kd=0.01)
    assert got == expected
    bias = got["corrected"]["bias"]
    assert bias["solved_for"] == "mean_position_rad"
    assert bias["mean_current_a"] == -0.5 * bias["mean_position_rad"]


def test_settings_are_recorded_as_the_clis_set_flags(cli, paper):
    changed = paper.with_values({"magnetic.time_constant_s": 0.05, "link.link_inertia_kg_m2": 0.02})
    expected = cli.json(
        "bound", "--kp", 0.5, "--no-simulated",
        "--set", "magnetic.time_constant_s=0.05", "--set", "link.link_inertia_kg_m2=0.02",
    )
    got = mrlc.bound(changed, kp=0.5, simulated=False)
    assert got == expected
    assert got["settings"] == ["magnetic.time_constant_s=0.05", "link.link_inertia_kg_m2=0.02"]


def test_measure_is_measure_json(cli, paper, tmp_path):
    log = tmp_path / "log.csv"
    cli.text("simulate", "--kp", 0.5, "--kd", 0, "--t-end", 60, "--log", log, "--log-rate", 500)
    expected = cli.json("measure", log)
    data = np.loadtxt(log, delimiter=",", skiprows=1)
    got = mrlc.measure(data[:, 0], data[:, 1], log=str(log))
    assert got == expected


def test_map_summary_and_points_are_the_clis(cli, paper, tmp_path):
    out = tmp_path / "map"
    cli.text("map", "--x", "kp=0:1.2:7", "--y", "kd=0:0.05:5", "--t-end", 60, "--out", out, "--no-plot")
    m = mrlc.map(paper, x=("kp", 0, 1.2, 7), y="kd=0:0.05:5", t_end=60.0)
    assert m.to_json() + "\n" == (out / "summary.json").read_text()
    with open(out / "map.csv") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == m.class_code.size
    for index, row in enumerate(rows):
        j, i = divmod(index, len(m.x_values))
        assert float(row["kp_a_per_rad"]) == m.x_values[i]
        assert float(row["kd_a_s_per_rad"]) == m.y_values[j]
        assert m.class_names[m.class_code[j, i]] == row["class"]
        assert m.decided_by_names[m.decided_by_code[j, i]] == row["decided_by"]
        for column in ("amplitude_rad", "frequency_hz", "growth_per_period"):
            value = float(row[column]) if row[column] else np.nan
            assert np.array_equal(value, getattr(m, column)[j, i], equal_nan=True), column


def test_keys_are_the_clis(cli):
    listed = cli.text("preset", "keys").splitlines()[1:]
    assert [k["key"] for k in mrlc.keys()] == [line.split()[0] for line in listed]


def test_the_same_request_gives_the_clis_record(cli, paper):
    # Non-default options of the orbit request (`mrlc_core::request::OrbitRequest`),
    # spelt as each front end spells them.
    expected = cli.json(
        "orbit", "--kp", 0.6, "--kd", 0, "--rtol", 1e-10, "--warmup-x0", "2.5,0,0,0", "--warmup-time", 50
    )
    r = mrlc.orbit(paper, kp=0.6, kd=0.0, rtol=1e-10, warmup_x0=(2.5, 0.0, 0.0, 0.0), warmup_time=50.0)
    assert r.to_dict() == expected
    assert expected["rtol"] == 1e-10
