"""Overhead of the Python call: `mrlc.simulate(p, kp=0.5, kd=0.0, t_end=100.0)`
(a 100 s run of the paper preset, samples at 100 Hz as NumPy arrays, the
summary dict) against the same library work in Rust, the criterion bench
`simulate_call` (issue 16: within 1.5x).

    cargo bench -p mrlc-py --bench simulate_call      # the Rust figure
    python crates/mrlc-py/benches/overhead.py         # the Python one, and the ratio

The Rust figure is read from criterion's estimates under
$CARGO_TARGET_DIR (default: target/) /criterion/rust_simulate_call/new/.
Both are medians; run them back to back on a quiet machine.
"""

import json
import os
import pathlib
import sys
import timeit

import mrlc

LIMIT = 1.5


def python_median_s(repeats=30, number=20):
    preset = mrlc.Preset.paper()
    call = lambda: mrlc.simulate(preset, kp=0.5, kd=0.0, t_end=100.0)  # noqa: E731
    call()  # warm up (imports, allocator)
    times = sorted(timeit.repeat(call, repeat=repeats, number=number))
    return times[len(times) // 2] / number


def rust_median_s():
    root = pathlib.Path(__file__).resolve().parents[3]
    target = pathlib.Path(os.environ.get("CARGO_TARGET_DIR", root / "target"))
    path = target / "criterion" / "rust_simulate_call" / "new" / "estimates.json"
    if not path.exists():
        sys.exit(f"no Rust figure at {path}: run `cargo bench -p mrlc-py --bench simulate_call` first")
    return json.loads(path.read_text())["median"]["point_estimate"] * 1e-9


def main():
    python_s = python_median_s()
    rust_s = rust_median_s()
    ratio = python_s / rust_s
    print(f"Python mrlc.simulate 100 s: {python_s * 1e3:.3f} ms (median)")
    print(f"Rust call (criterion):      {rust_s * 1e3:.3f} ms (median)")
    print(f"ratio {ratio:.3f} (limit {LIMIT})")
    return 0 if ratio <= LIMIT else 1


if __name__ == "__main__":
    sys.exit(main())
