"""The issue's example (issue 16): it prints the paper's cycle and boundary.

Reference values: the library's, as `mrlc simulate|bound|orbit --kp 0.5
--kd 0 --json` print them for the paper preset (README, docs/validation.md:
the Fig. 11 cycle of about 2.45 rad at 5.08 s; kd_min 0.0238 A·s/rad by the
exact boundary with the fluid's damping, E7).
"""

import math

import mrlc


def test_the_issue_example_prints_the_papers_cycle_and_boundary(capsys):
    p = mrlc.Preset.paper()
    r = mrlc.simulate(p, kp=0.5, kd=0.0, t_end=300.0)
    print(r.summary["class"], r.summary["amplitude_rad"], r.position_rad.shape)
    print(mrlc.bound(p, kp=0.5)["kd_min"]["exact_fluid_damping"])
    print(mrlc.orbit(p, kp=0.5, kd=0.0)["period_s"])
    lines = capsys.readouterr().out.splitlines()
    cls, amplitude, shape = lines[0].split(" ", 2)
    assert cls == "limit_cycle"
    # The simulated cycle against the exact orbit's amplitude (2.4487 rad): 1e-4.
    assert math.isclose(float(amplitude), 2.4487, rel_tol=1e-4)
    # 300 s at 100 Hz, both ends: 30 001 samples.
    assert shape == "(30001,)"
    # The exact Routh–Hurwitz kd_min (fluid damping), closed form (model.md §8).
    assert math.isclose(float(lines[1]), 0.023844582147336486, rel_tol=1e-12)
    # The exact orbit's period, shooting at rtol 1e-11 (mrlc orbit): 1e-9.
    assert math.isclose(float(lines[2]), 5.07505029281836, rel_tol=1e-9)
