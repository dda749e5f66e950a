"""mrlc.fit against the CLI's `fit --json` and the library's own test
figures, mrlc.bound's operating-point report and options against `bound
--json`, mrlc.nyquist against `describe --out`'s nyquist.json."""

import json
import time

import numpy as np
import pytest

import mrlc

LAMBDA_C = ["magnetic.lambda_per_s", "magnetic.c_per_m_s"]
# Fig. 13 (the paper's Sec. IV-B), as in mrlc_core::measure::FIG13_POINTS.
FIG13 = [(1.0, 0.0, 1.9048), (2.0, 0.0, 2.4876)]
TIMES = ("fit_time_s", "plan_time_s")


def without_times(record):
    d = dict(record)
    for key in TIMES:
        assert isinstance(d.pop(key), float), key
    return d


def test_fit_paper_is_fit_json(cli, paper):
    expected = cli.json("fit", "--paper", "--free", ",".join(LAMBDA_C))
    got = mrlc.fit(paper, free=LAMBDA_C, paper=True)
    assert list(got) == list(expected)
    assert without_times(got) == without_times(expected)


def test_fit_with_a_plan_and_settings_is_fit_json(cli, paper):
    start = paper.with_values({"magnetic.time_constant_s": 0.05})
    expected = cli.json(
        "fit", "--paper", "--free", "magnetic.lambda_per_s", "--plan",
        "--set", "magnetic.time_constant_s=0.05",
    )
    got = mrlc.fit(start, free="magnetic.lambda_per_s", paper=True, plan=True)
    assert without_times(got) == without_times(expected)
    assert len(got["plan"]) == 16  # the CLI's default 4 × 4 candidates


def test_a_plan_without_points_is_fit_json(cli, paper):
    args = ["fit", "--free", ",".join(LAMBDA_C), "--plan", "--plan-kp", "1,2", "--plan-kd", "0"]
    got = mrlc.fit(paper, free=LAMBDA_C, plan=True, plan_kp=[1, 2], plan_kd=[0])
    assert without_times(got) == without_times(cli.json(*args))
    assert "parameters" not in got and got.preset is None
    assert got.point_columns == {}


def test_fit_recovers_fig13_frequencies(paper):
    # λ and c free reproduce both Fig. 13 frequencies (the library's own
    # test, mrlc_core::fit docs and tests: to 1e-6 relative).
    r = mrlc.fit(paper, free=LAMBDA_C, points=np.array(FIG13))
    assert r["converged"] and r["degrees_of_freedom"] == 0
    for p, (_, _, f) in zip(r["points"], FIG13):
        assert p["fitted_frequency_hz"] == pytest.approx(f, rel=1e-6)
    cols = r.point_columns
    assert cols["label"] == ["points row 1", "points row 2"]
    assert cols["fitted_frequency_hz"].shape == (2,) and cols["stable"].dtype == bool
    np.testing.assert_allclose(cols["fitted_frequency_hz"], [f for *_, f in FIG13], rtol=1e-6)
    assert np.isnan(cols["amplitude_rad"]).all()


def test_the_fitted_preset_reproduces_fig13_independently(paper):
    # The calibrated preset, shot again from scratch (mrlc.orbit, its own
    # warm-up and Newton), gives Fig. 13 to the fit's 1e-6.
    r = mrlc.fit(paper, free=LAMBDA_C, paper=True)
    fitted = r.preset
    assert fitted.settings == [f"{k}={r['parameters'][k]['value']!r}" for k in LAMBDA_C]
    for kp, kd, f in FIG13:
        assert mrlc.orbit(fitted, kp=kp, kd=kd)["frequency_hz"] == pytest.approx(f, rel=1e-6)


def test_points_as_a_dict_of_columns_with_uncertainties(paper):
    columns = {
        "kp_a_per_rad": [1.0, 2.0],
        "kd_a_s_per_rad": [0.0, 0.0],
        "frequency_hz": [1.9048, 2.4876],
        "frequency_std_hz": [0.002, 0.003],
    }
    r = mrlc.fit(paper, free=LAMBDA_C, points=columns)
    assert [p["frequency_std_hz"] for p in r["points"]] == [0.002, 0.003]
    assert r["uncertainty_source"] != "assumed"
    # The same rows as a table, NaN for what is not given, agree exactly.
    table = [[1.0, 0.0, 1.9048, 0.002, np.nan], [2.0, 0.0, 2.4876, 0.003, np.nan]]
    assert without_times(mrlc.fit(paper, free=LAMBDA_C, points=table)) == without_times(r)


def test_logs_are_measured_as_the_cli_measures_them(cli, paper, tmp_path):
    # Two encoder logs of the model's own cycles: the module measures the
    # arrays, the CLI the files; the records agree exactly (same labels).
    logs, args = [], []
    for kp in (1.0, 2.0):
        path = tmp_path / f"kp{kp}.csv"
        cli.text("simulate", "--kp", kp, "--kd", 0, "--t-end", 40, "--log", path, "--log-rate", 500)
        data = np.loadtxt(path, delimiter=",", skiprows=1)
        logs.append((kp, 0.0, data[:, 0], data[:, 1], str(path)))
        args += ["--log", f"{kp},0,{path}"]
    expected = cli.json("fit", *args, "--free", "magnetic.lambda_per_s")
    got = mrlc.fit(paper, free=["magnetic.lambda_per_s"], logs=logs)
    assert without_times(got) == without_times(expected)
    assert all(p["amplitude_fitted"] for p in got["points"])


@pytest.mark.parametrize(
    "kwargs, error, field, words",
    [
        ({"points": [[1.0, 0.0, -1.9]]}, mrlc.OutOfRangeError, "frequency_hz", "> 0"),
        ({"points": [[1.0, 0.0, 1.9, -0.1]]}, mrlc.OutOfRangeError, "frequency_std_hz", "> 0"),
        ({"points": [[np.inf, 0.0, 1.9]]}, mrlc.OutOfRangeError, "kp_a_per_rad", "finite"),
        ({"paper": True, "frequency_rel_std": 1.5}, mrlc.OutOfRangeError, "assumed_frequency_rel_std", "(0, 1)"),
        ({"points": [[1.0, 0.0]]}, ValueError, None, "3 to 6 are allowed"),
        ({"points": [[1.0, 0.0, 1.9, np.nan, np.nan, 0.01]]}, ValueError, None, "amplitude_std_rad without amplitude_rad"),
        ({"points": {"kp_a_per_rad": [1.0], "frequency_hz": [1.9]}}, ValueError, None, "kd_a_s_per_rad is missing"),
        ({"points": {"kp": [1.0]}}, ValueError, None, "unknown column"),
        ({}, ValueError, None, "no measured points"),
        ({"paper": True, "free": "kp"}, ValueError, None, "gains are set by each measured point"),
        ({"paper": True, "free": "magnetic.lambda"}, ValueError, None, "not a key"),
        ({"points": [[1.0, 0.0, 1.9]], "free": LAMBDA_C}, ValueError, None, "cannot determine"),
    ],
)
def test_bad_fit_input_raises_naming_the_field(paper, kwargs, error, field, words):
    kwargs = {"free": "magnetic.lambda_per_s", **kwargs}
    with pytest.raises(error) as caught:
        mrlc.fit(paper, **kwargs)
    assert words in str(caught.value)
    if field is not None:
        assert caught.value.field == field


def test_a_point_without_a_cycle_is_a_numerical_error(paper):
    # kp = 0.1, kd = 0.05: the loop settles (Fig. 10, kd far above kd_min).
    with pytest.raises(mrlc.NumericalError, match="no limit cycle there"):
        mrlc.fit(paper, free="magnetic.lambda_per_s", points=[[0.1, 0.05, 1.0]])


def test_a_log_that_is_not_a_settled_cycle_is_refused(paper):
    t = np.linspace(0.0, 100.0, 20_001)
    decaying = np.exp(-0.05 * t) * np.sin(2 * np.pi * t)
    with pytest.raises(ValueError, match="not a settled limit cycle"):
        mrlc.fit(paper, free="magnetic.lambda_per_s", logs=[(1.0, 0.0, t, decaying)])
    with pytest.raises(TypeError, match="kp, kd, time_s, position_rad"):
        mrlc.fit(paper, free="magnetic.lambda_per_s", logs=[(1.0, 0.0, t)])


# --- bound at an operating point, and its options --------------------------


@pytest.mark.parametrize(
    "args, kwargs",
    [
        (["--kp", 0.5, "--kd", 0.03], {"kp": 0.5, "kd": 0.03}),
        (["--kp", 0.5, "--kd", 0.01, "--damping", "paper"], {"kp": 0.5, "kd": 0.01, "damping": "paper"}),
        (["--preset", "paper-rig", "--kp", 0.5, "--kd", 0.03], {"kp": 0.5, "kd": 0.03}),
        (
            ["--kp", 0.5, "--kd", 0.03, "--solve", "magnetic.time_constant_s", "--range", "fluid.viscosity_pa_s=0.1:0.3"],
            {"kp": 0.5, "kd": 0.03, "solve": "magnetic.time_constant_s", "ranges": {"fluid.viscosity_pa_s": (0.1, 0.3)}},
        ),
        (
            ["--kp", 0.5, "--kd", 0.03, "--solve", "magnetic.time_constant_s", "--no-confirm",
             "--range", "fluid.viscosity_pa_s=0.1:0.3", "--range", "link.link_inertia_kg_m2=0.01:0.02"],
            {"kp": 0.5, "kd": 0.03, "solve": "magnetic.time_constant_s", "confirm": False,
             "ranges": ["fluid.viscosity_pa_s=0.1:0.3", ("link.link_inertia_kg_m2", 0.01, 0.02)]},
        ),
    ],
)
def test_bound_at_an_operating_point_is_bound_json(cli, args, kwargs):
    preset = mrlc.Preset.builtin("paper-rig" if "paper-rig" in args else "paper")
    expected = cli.json("bound", *args)
    got = mrlc.bound(preset, **kwargs)
    assert list(got) == list(expected)
    assert got == expected
    assert "operating_point" in got and got["kd_min"]["simulated"] is None


def test_bound_at_an_operating_point_agrees_with_the_single_gain_bounds(paper):
    # Independent calls: kd_min at kp alone and kp_max at kd alone are the
    # operating point's boundaries, and its side follows from them.
    op = mrlc.bound(paper, kp=0.5, kd=0.03)["operating_point"]
    kd_min = mrlc.bound(paper, kp=0.5, simulated=False)["kd_min"]["exact_fluid_damping"]
    kp_max = mrlc.bound(paper, kd=0.03, simulated=False)["kp_max"]["exact_fluid_damping"]
    assert op["kd_min_a_s_per_rad"] == kd_min and op["kp_max_a_per_rad"] == kp_max
    assert op["cycle_free"] == (0.03 > kd_min and 0.5 < kp_max)
    assert op["margins"]["stable"] == op["cycle_free"]


def test_bad_bound_options_raise_naming_the_field(paper):
    with pytest.raises(ValueError, match="fluid, paper"):
        mrlc.bound(paper, kp=0.5, kd=0.03, damping="wet")
    with pytest.raises(ValueError, match="not a key"):
        mrlc.bound(paper, kp=0.5, kd=0.03, solve="magnetic.tau")
    with pytest.raises(mrlc.OutOfRangeError) as caught:
        mrlc.bound(paper, kp=0.5, kd=0.03, ranges={"fluid.viscosity_pa_s": (0.3, 0.1)})
    assert caught.value.field == "range fluid.viscosity_pa_s (LO)"
    with pytest.raises(ValueError, match="at most 4"):
        mrlc.bound(paper, kp=0.5, kd=0.03, ranges=[f"fluid.viscosity_pa_s=0.1:{h}" for h in (0.2, 0.3, 0.4, 0.5, 0.6)])
    with pytest.raises(ValueError, match="bad range"):
        mrlc.bound(paper, kp=0.5, kd=0.03, ranges=["fluid.viscosity_pa_s=0.1"])
    with pytest.raises(TypeError, match="KEY=LO:HI"):
        mrlc.bound(paper, kp=0.5, kd=0.03, ranges=[3.0])
    # A key with no boundary in its scan: an answer not found, not bad input.
    with pytest.raises(mrlc.NumericalError, match="no stability boundary"):
        mrlc.bound(paper, kp=0.5, kd=0.03, solve="link.link_inertia_kg_m2", confirm=False)


# --- nyquist ----------------------------------------------------------------


def test_nyquist_is_describes_nyquist_json(cli, paper, tmp_path):
    out = tmp_path / "describe"
    cli.text("describe", "--kp", 0.5, "--kd", 0, "--out", out)
    n = mrlc.nyquist(paper, kp=0.5, kd=0.0)
    assert n.to_json() == (out / "nyquist.json").read_text()
    assert n.to_dict() == json.loads((out / "nyquist.json").read_text())
    table = np.loadtxt(out / "nyquist.csv", delimiter=",", skiprows=1)
    assert np.array_equal(table, np.column_stack(list(n.loop_columns.values())))
    locus = np.loadtxt(out / "locus.csv", delimiter=",", skiprows=1)
    assert np.array_equal(locus, np.column_stack(list(n.locus_columns.values())))


def test_nyquists_intersection_is_the_predicted_cycle(paper):
    # The stable intersection of L(jω) with −1/N(A) is the harmonic balance's
    # cycle (mrlc.predict with the same roll-off, its own root find of
    # B(A) = B*): the same frequency and amplitude to 1e-6.
    n = mrlc.nyquist(paper, kp=0.5, kd=0.0)
    hb = mrlc.predict(paper, kp=0.5, kd=0.0, roll_off="clutch_law")["corrected"]
    stable = [i for i in n["intersections"] if i["stable"]]
    assert len(stable) == 1 and hb["stable"]
    assert stable[0]["frequency_hz"] == pytest.approx(hb["frequency_hz"], rel=1e-6)
    assert stable[0]["position_amplitude_rad"] == pytest.approx(hb["amplitude_rad"], rel=1e-6)
    with pytest.raises(mrlc.OutOfRangeError):
        mrlc.nyquist(paper, loop_points=1)


def test_absurd_fits_are_refused_up_front(paper):
    start = time.perf_counter()
    with pytest.raises(mrlc.OutOfRangeError) as caught:
        mrlc.fit(paper, free="magnetic.lambda_per_s", points=np.tile([1.0, 0.0, 1.9], (100_000, 1)))
    assert caught.value.field == "points" and "at most 1000" in caught.value.allowed
    with pytest.raises(mrlc.OutOfRangeError) as caught:
        mrlc.fit(paper, free="magnetic.lambda_per_s", plan=True, plan_kp=np.linspace(0.5, 4, 2000))
    assert caught.value.field == "plan candidates"
    assert time.perf_counter() - start < 1.0
