"""mrlc.Preset: the one key vocabulary, in place and copied, TOML both ways."""

import pickle

import pytest

import mrlc


def test_set_changes_in_place_and_records(paper):
    same = paper.set("kp", 0.8).set("magnetic.time_constant_s", 0.05)
    assert same is paper
    assert paper.kp == 0.8
    assert paper.settings == ["kp=0.8", "magnetic.time_constant_s=0.05"]
    # The tied key: λ1 = λ2 = 1/τ_T, c scaled so k_T ∝ c/λ is held (model.md).
    assert paper.get("magnetic.lambda1_per_s") == pytest.approx(20.0, rel=1e-12)
    base = mrlc.Preset.paper()
    ratio = lambda p: p.get("magnetic.c1_per_m_s") / p.get("magnetic.lambda1_per_s")  # noqa: E731
    assert ratio(paper) == pytest.approx(ratio(base), rel=1e-12)


def test_with_values_is_a_validated_copy(paper):
    tanh = paper.with_values({"fluid.yield_stress.law": "tanh", "fluid.yield_stress.saturation_pa": 50e3})
    assert paper.settings == [] and paper == mrlc.Preset.paper()
    assert tanh.get("fluid.yield_stress.saturation_pa") == 50e3
    assert tanh.settings == ["fluid.yield_stress.law=tanh", "fluid.yield_stress.saturation_pa=50000"]
    pairs = paper.with_values([("kd", 0.01), ("kp", 0.3)])
    assert (pairs.kp, pairs.kd) == (0.3, 0.01)
    # The settings reach every report's provenance.
    assert mrlc.simulate(tanh, t_end=1.0).summary["settings"] == tanh.settings


def test_none_leaves_an_optional_value_out(paper):
    rig = mrlc.Preset.builtin("paper-rig")
    rig_keys = [
        "controller.sample_period_s",
        "controller.delay_s",
        "controller.velocity",
        "controller.velocity_filter_hz",
        "encoder.counts_per_rev",
    ]
    # None and "none" alike; the elements go together (validated once).
    continuous = rig.with_values({**{k: None for k in rig_keys}, "driver.bandwidth_hz": "none"})
    assert continuous.settings[-1] == "driver.bandwidth_hz=none"
    # The paper-rig without its rig is the paper's continuous loop.
    a = mrlc.simulate(continuous, t_end=20.0).summary
    b = mrlc.simulate(paper, t_end=20.0).summary
    for key in ["final_position_rad", "final_velocity_rad_s", "stats"]:
        assert a[key] == b[key], key
    with pytest.raises(mrlc.OutOfRangeError, match="controller.delay_s"):
        rig.set("controller.sample_period_s", None)
    with pytest.raises(ValueError, match="cannot be left out"):
        paper.set("magnetic.lambda1_per_s", None)


def test_counts_are_whole(paper):
    assert paper.with_values({"clutch.output_disks": 3}).get("clutch.output_disks") == 3
    with pytest.raises(mrlc.OutOfRangeError, match="whole"):
        paper.set("clutch.output_disks", 2.5)


def test_toml_round_trip_text_file_and_path(paper, tmp_path):
    paper.set("link.link_inertia_kg_m2", 0.02)
    text = paper.to_toml()
    assert mrlc.Preset.load(text) == paper
    path = tmp_path / "mine.toml"
    path.write_text(text)
    assert mrlc.Preset.load(path) == paper
    assert mrlc.Preset.load(str(path)) == paper
    with pytest.raises(FileNotFoundError):
        mrlc.Preset.load(tmp_path / "missing.toml")


def test_builtins_and_keys():
    rig = mrlc.Preset.builtin("paper-rig")
    assert rig.name == "paper-rig" and rig.get("controller.sample_period_s") == 0.001
    names = [k["key"] for k in mrlc.keys()]
    assert names[:2] == ["kp", "kd"]
    assert "magnetic.time_constant_s" in names and "magnetic.c_per_m_s" in names
    assert all(set(k) == {"key", "unit", "meaning"} for k in mrlc.keys())
    # The CLI's listing, row for row: which values KEY=none leaves out.
    meaning = {k["key"]: k["meaning"] for k in mrlc.keys()}
    assert meaning["driver.bandwidth_hz"].endswith("KEY=none leaves it out")
    assert "none" not in meaning["magnetic.lambda1_per_s"]


def test_pickle_keeps_values_and_settings(paper):
    paper.set("kd", 0.01)
    again = pickle.loads(pickle.dumps(paper))
    assert again == paper and again.settings == ["kd=0.01"]
