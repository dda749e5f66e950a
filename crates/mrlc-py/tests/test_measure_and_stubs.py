"""mrlc.measure against the exact orbit, and the stubs against the module."""

import ast
import pathlib

import numpy as np
import pytest

import mrlc


def test_measure_finds_the_exact_orbits_cycle(paper):
    # 200 s at 1 kHz of the kp = 0.5 cycle, started near it: the measured
    # frequency and amplitude against shooting (docs/measurement.md: the
    # estimators' error on a clean log is far below 1e-4).
    o = mrlc.orbit(paper, kp=0.5, kd=0.0)
    r = mrlc.simulate(paper, kp=0.5, t_end=200.0, x0=(2.4, 0.0, 0.0, 0.0), sample_rate=1000.0)
    m = mrlc.measure(r.time_s, r.position_rad)
    assert m["class"] == "limit_cycle"
    assert m["samples"] == 200_001 and m["log"] == "<arrays>"
    assert m["frequency_hz"] == pytest.approx(o["frequency_hz"], rel=1e-4)
    assert m["amplitude_rad"] == pytest.approx(o["amplitude_rad"], rel=1e-4)


def test_noise_is_no_cycle_and_counts_are_reported():
    # Issue 26: white noise is no cycle, with the detection that says so;
    # a cycle of three encoder counts is measured as one, its amplitude
    # within its stated uncertainty of the truth (which includes the count).
    rng = np.random.default_rng(26)
    t = np.arange(20_000) * 1e-3
    m = mrlc.measure(t, rng.normal(0.0, 1.0, t.size))
    assert m["verdict"] == "no_cycle" and "frequency_hz" not in m
    assert m["detection"]["false_alarm_probability"] > m["detection"]["false_alarm_rate"]
    q = 2 * np.pi / 4096
    x = np.round(3.3 * np.sin(2 * np.pi * 1.3 * t + 0.1)) * q
    m = mrlc.measure(t, x, counts_per_rev=4096)
    assert m["verdict"] == "cycle" and m["quantum_rad"] == pytest.approx(q)
    assert abs(m["amplitude_rad"] - 3.3 * q) <= m["amplitude_std_rad"]
    assert [w["kind"] for w in m["warnings"]] == ["few_counts"]


def test_measure_accepts_lists_and_integer_arrays():
    t = np.arange(0, 2000)  # integer samples, s
    x = np.rint(1000 * np.sin(2 * np.pi * t / 50.0)).astype(np.int64)
    m = mrlc.measure(list(t), x)
    assert m["period_s"] == pytest.approx(50.0, rel=1e-3)


def test_every_public_name_has_a_stub_and_every_stub_a_name():
    stub = pathlib.Path(__file__).resolve().parents[1] / "mrlc.pyi"
    tree = ast.parse(stub.read_text())
    stubbed = {
        node.name for node in tree.body if isinstance(node, (ast.FunctionDef, ast.ClassDef))
    }
    public = {name for name in dir(mrlc) if not name.startswith("_")} - {"mrlc"}
    assert stubbed == public
    for node in tree.body:
        if isinstance(node, ast.FunctionDef):
            runtime = getattr(mrlc, node.name).__text_signature__
            accepted = request_keywords(node) if "**request" in runtime else set()
            for arg in node.args.args + node.args.kwonlyargs:
                assert arg.arg in runtime or arg.arg in accepted, (node.name, arg.arg)


def request_keywords(node):
    """The keywords a function taking ``**request`` accepts: the list its
    refusal of an unknown keyword gives (the library request's fields and
    their aliases)."""
    positional = [None] * (len(node.args.args) - 1)
    with pytest.raises(TypeError, match="unknown keyword") as caught:
        getattr(mrlc, node.name)(mrlc.Preset.paper(), *positional, __probe__=1)
    return set(str(caught.value).split("accepted: ")[1].split(", "))


def test_an_unknown_keyword_names_the_one_meant(paper):
    with pytest.raises(TypeError, match="did you mean `t_end`") as caught:
        mrlc.simulate(paper, t_ned=10.0)
    assert "simulate()" in str(caught.value)
    with pytest.raises(TypeError, match="did you mean `warmup_time`"):
        mrlc.orbit(paper, warmup_tme=10.0)
    with pytest.raises(TypeError, match="did you mean `range"):
        mrlc.bound(paper, kp=0.5, kd=0.03, range_s={"fluid.viscosity_pa_s": (0.1, 0.3)})
