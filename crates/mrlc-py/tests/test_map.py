"""mrlc.map: 2-D arrays (rows y, columns x), the exact boundary it carries,
classes on the right side of it, parallel with the interpreter released."""

import os
import threading

import numpy as np
import pytest

import mrlc


@pytest.fixture(scope="module")
def gains_map():
    return mrlc.map(mrlc.Preset.paper(), x=("kp", 0.2, 1.2, 6), y=("kd", 0.0, 0.06, 4), t_end=80.0)


def test_shapes_and_codes(gains_map):
    m = gains_map
    assert (m.x_name, m.y_name) == ("kp", "kd")
    assert m.x_values.shape == (6,) and m.y_values.shape == (4,)
    for name in ("class_code", "amplitude_rad", "frequency_hz", "growth_per_period", "decided_by_code"):
        assert getattr(m, name).shape == (4, 6), name
    assert m.class_code.dtype == np.uint8
    assert np.allclose(m.y_values, [0.0, 0.02, 0.04, 0.06], rtol=0, atol=1e-15)
    counts = {c["class"]: c["points"] for c in m.summary["classes"]}
    for code, name in enumerate(m.class_names):
        assert counts.get(name, 0) == int((m.class_code == code).sum()), name
    assert m.failures == []


def test_the_boundary_is_the_exact_kd_min_of_bound(gains_map, paper):
    b = gains_map.boundary
    assert b["exact_boundary"] == "continuous_hurwitz" and b["damping"] == "fluid"
    assert np.array_equal(b["kp_a_per_rad"], gains_map.x_values)
    for kp, kd_min in zip(b["kp_a_per_rad"], b["kd_min_a_s_per_rad"]):
        exact = mrlc.bound(paper, kp=float(kp), simulated=False)["kd_min"]["exact_fluid_damping"]
        assert kd_min == exact


def test_points_away_from_the_boundary_are_on_its_side(gains_map):
    # One kd step (0.02 A·s/rad) clear of kd_min: converged above, a cycle
    # below (docs/validation.md: the map agrees with the boundary to a step).
    m = gains_map
    kd_min = m.boundary["kd_min_a_s_per_rad"]
    converged = m.class_names.index("converged")
    cycle = m.class_names.index("limit_cycle")
    for i, edge in enumerate(kd_min):
        for j, kd in enumerate(m.y_values):
            if kd > edge + 0.02:
                assert m.class_code[j, i] == converged, (m.x_values[i], kd)
            if kd < edge - 0.02:
                assert m.class_code[j, i] == cycle, (m.x_values[i], kd)
            if m.class_code[j, i] == cycle:
                assert m.amplitude_rad[j, i] > 0 and m.frequency_hz[j, i] > 0


def test_other_axes_have_no_boundary(paper):
    m = mrlc.map(paper, x=("magnetic.time_constant_s", 0.05, 0.15, 2), y=("kd", 0, 0.03, 2), t_end=40.0)
    assert m.boundary is None
    assert m.summary["hurwitz"] == [] and "not the gains" in m.summary["hurwitz_note"]


def test_results_do_not_depend_on_the_thread_count(paper):
    spec = dict(x=("kp", 0.3, 0.9, 3), y=("kd", 0, 0.03, 3), t_end=40.0)
    one = mrlc.map(paper, threads=1, **spec)
    two = mrlc.map(paper, threads=2, **spec)
    assert one.to_json() == two.to_json()
    assert np.array_equal(one.amplitude_rad, two.amplitude_rad, equal_nan=True)


@pytest.mark.skipif(not os.path.isdir("/proc/self/task"), reason="Linux /proc needed")
def test_the_map_runs_on_worker_threads_with_the_interpreter_released(paper):
    before = set(os.listdir("/proc/self/task"))
    seen = set()
    ticks = []
    done = threading.Event()

    def watch():
        ticks.append(str(threading.get_native_id()))
        while not done.is_set():
            ticks.append(None)
            seen.update(os.listdir("/proc/self/task"))
            done.wait(0.005)

    watcher = threading.Thread(target=watch)
    watcher.start()
    try:
        mrlc.map(paper, x=("kp", 0.3, 1.2, 12), y=("kd", 0, 0.03, 6), t_end=100.0, threads=2)
    finally:
        done.set()
        watcher.join()
    # The watcher ran during the map (the interpreter was free) and saw two
    # threads that are neither the ones before nor itself: the workers.
    assert len(ticks) > 3
    assert len(seen - before - {ticks[0]}) >= 2


@pytest.mark.skipif(not hasattr(os, "kill") or os.name != "posix", reason="POSIX signals needed")
def test_ctrl_c_stops_a_long_map(paper):
    import signal
    import time

    # 40 000 points take minutes; SIGINT after 0.5 s must stop it within a
    # chunk of points (a fraction of a second of work).
    timer = threading.Timer(0.5, lambda: os.kill(os.getpid(), signal.SIGINT))
    start = time.perf_counter()
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        mrlc.map(paper, x=("kp", 0, 1.2, 200), y=("kd", 0, 0.05, 200), t_end=100.0)
    timer.join()
    assert time.perf_counter() - start < 10.0
