"""mrlc.design and mrlc.reproduce against the CLI's design and reproduce
folders (the same library records: the JSON files equal, the tables the
CSV files column for column), and their verdicts against the numbers they
rest on, computed by another path."""

import csv
import json
import re

import numpy as np
import pytest

import mrlc


def assert_columns_are_csv(columns, path):
    """The columns of a table are the CSV the CLI wrote, name for name and
    value for value (shortest round-trip numbers: exact)."""
    with open(path) as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    assert list(columns) == header, path
    for i, name in enumerate(header):
        text = [r[i] for r in body]
        got = columns[name]
        if isinstance(got, np.ndarray) and got.dtype == bool:
            assert list(got) == [t == "true" for t in text], name
        elif isinstance(got, np.ndarray):
            expected = np.array([float(t) if t else np.nan for t in text])
            assert np.array_equal(got, expected, equal_nan=True), name
        else:
            shown = ["" if v is None else str(v).lower() if isinstance(v, bool) else str(v) for v in got]
            assert shown == text, name


@pytest.fixture(scope="module")
def design_folder(cli, tmp_path_factory):
    out = tmp_path_factory.mktemp("design") / "d"
    cli.text("design", "--kp", 0.5, "--kd", 0.03, "--map-points", 4, "--out", out,
             "--range", "fluid.viscosity_pa_s=0.2:0.3")
    return out


def test_design_is_the_clis_design_folder(design_folder):
    p = mrlc.Preset.paper()
    d = mrlc.design(p, kp=0.5, kd=0.03, map_points=4, ranges={"fluid.viscosity_pa_s": (0.2, 0.3)})
    data = design_folder / "data"
    assert d["bound"] == json.loads((data / "design.json").read_text())
    for name in ["nyquist_cycle", "nyquist_operating_point"]:
        assert d[name] == json.loads((data / f"{name}.json").read_text())
    assert_columns_are_csv(d["stability_map"]["rows"], data / "stability_map.csv")
    assert_columns_are_csv(d["kd_min_vs_time_constant"]["rows"], data / "kd_min_vs_time_constant.csv")
    assert_columns_are_csv(d["outside"]["run"]["waveform"], data / "orbit_waveform.csv")
    assert_columns_are_csv(d["outside"]["run"]["trajectory"], data / "cycle_trajectory.csv")
    assert len(d["stability_map"]["rows"]["class"]) == 16


def test_the_design_shows_the_cycle_at_half_the_exact_kd_min(paper):
    d = mrlc.design(paper, kp=0.5, kd=0.03, map_points=3)
    # The exact kd_min at kp = 0.5, from mrlc.bound (another report): 0.0238 A·s/rad,
    # below kd = 0.03, so the point is cycle-free and the cycle shown is at half of it.
    exact = mrlc.bound(paper, kp=0.5, simulated=False)["kd_min"]["exact_fluid_damping"]
    op = d["bound"]["operating_point"]
    assert op["kd_min_a_s_per_rad"] == exact
    assert op["cycle_free"] is True
    assert d["outside"]["kd_a_s_per_rad"] == 0.5 * exact
    # The orbit shown is mrlc.orbit's at those gains.
    orbit = mrlc.orbit(paper, kp=0.5, kd=0.5 * exact)
    assert d["outside"]["orbit"]["period_s"] == pytest.approx(orbit["period_s"], rel=1e-6)


def test_a_bad_map_size_is_refused_by_name(paper):
    with pytest.raises(mrlc.OutOfRangeError) as e:
        mrlc.design(paper, map_points=2)
    assert e.value.field == "map_points" and e.value.value == 2.0


@pytest.fixture(scope="module")
def reproduction(cli, tmp_path_factory):
    out = tmp_path_factory.mktemp("reproduce") / "r"
    cli.text("reproduce", "--out", out)
    return out, mrlc.reproduce()


CLAIMS = ["fig6", "fig10", "fig11", "fig12", "prediction", "conditions", "frequency", "bandwidth", "rig"]
WORDS = {
    "holds": "holds",
    "holds_with_a_different_value": "holds with a different value",
    "does_not_hold": "does not hold",
}


def test_reproduce_has_the_reports_verdicts_and_data(reproduction):
    out, r = reproduction
    report = (out / "report.md").read_text()
    verdicts = re.findall(r"^\*\*Verdict: (.*)\.\*\*$", report, flags=re.M)
    assert verdicts == [WORDS[r[c]["verdict"]] for c in CLAIMS]
    assert [r[c]["number"] for c in CLAIMS] == list(range(1, 10))
    for claim in CLAIMS:
        assert f"## Claim {r[claim]['number']}: {r[claim]['title']}" in report
    data = out / "data"
    assert_columns_are_csv(r["fig6"]["rows"], data / "fig06_torque_velocity.csv")
    assert_columns_are_csv(r["fig10"]["case"]["trajectory"], data / "fig10_trajectory.csv")
    assert_columns_are_csv(r["fig12"]["above"]["trajectory"], data / "fig12b_trajectory.csv")
    assert_columns_are_csv(r["prediction"]["rows"], data / "eq24_27_predictions.csv")
    assert_columns_are_csv(r["conditions"]["rows"], data / "eq29_gains.csv")
    assert_columns_are_csv(r["frequency"]["rows"], data / "fig13_frequency_vs_kp.csv")
    assert_columns_are_csv(r["bandwidth"]["rows"], data / "kd_min_vs_tau_t.csv")
    assert_columns_are_csv(r["rig"]["rows"], data / "kd_min_vs_sample_period.csv")


def test_each_verdict_follows_from_its_numbers(reproduction, paper):
    _, r = reproduction
    # Fig. 11: the paper shows a limit cycle at kp = 0.5, kd = 0; mrlc.simulate agrees.
    run = mrlc.simulate(paper, kp=0.5, kd=0.0, t_end=300.0, sample_rate=None)
    assert r["fig11"]["case"]["classification"]["class"] == run.summary["class"] == "limit_cycle"
    assert r["fig11"]["verdict"] == "holds"
    # Fig. 12: the paper's kd_min is 0.025 (Sec. IV-A); the exact boundary is
    # mrlc.bound's; the value "holds" only within the claim's tolerance of 0.025.
    g = r["fig12"]
    assert g["paper_kd_min_a_s_per_rad"] == 0.025
    exact = mrlc.bound(paper, kp=0.5, simulated=False)["kd_min"]["exact_fluid_damping"]
    assert g["exact_fluid_kd_min_a_s_per_rad"] == pytest.approx(exact, rel=1e-12)
    simulated = g["simulated"]["kd_min_a_s_per_rad"]
    assert g["reported_value"] == (abs(simulated / 0.025 - 1) < g["tolerance"])
    expected = "holds" if g["reported_value"] else "holds_with_a_different_value"
    assert g["verdict"] == (expected if g["cases_hold"] and g["bracketed"] else "does_not_hold")
    # Eqs. 28-29: holds exactly when every pair converges.
    classes = r["conditions"]["rows"]["class"]
    assert (r["conditions"]["verdict"] == "holds") == all(c == "converged" for c in classes)
    # Eq. 30: the exponent of the trend is read off the simulated kp = 1 and 2.
    t = r["frequency"]["trend"]
    assert t["exponent"] == pytest.approx(np.log2(t["frequency_at_kp2_hz"] / t["frequency_at_kp1_hz"]))
    assert abs(t["exponent"] - 0.5) <= r["frequency"]["exponent_tolerance"]
