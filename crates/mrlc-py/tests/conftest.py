"""Shared fixtures: the built-in preset and the `mrlc` CLI, the reference
the module's values are held against (both run the same library).

The CLI is $MRLC_CLI, else target/release/mrlc under $CARGO_TARGET_DIR or
the repository's target/. Without it the comparisons are skipped, unless
MRLC_REQUIRE_CLI=1 (CI) makes that a failure.
"""

import json
import os
import pathlib
import subprocess

import pytest

import mrlc

ROOT = pathlib.Path(__file__).resolve().parents[3]


def _cli_path():
    if os.environ.get("MRLC_CLI"):
        return pathlib.Path(os.environ["MRLC_CLI"])
    target = pathlib.Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
    return target / "release" / "mrlc"


class Cli:
    """Runs the CLI and parses its --json output."""

    def __init__(self, path):
        self.path = path

    def text(self, *args):
        done = subprocess.run(
            [str(self.path), *map(str, args)], capture_output=True, text=True, check=False
        )
        assert done.returncode == 0, f"mrlc {' '.join(map(str, args))}: {done.stderr}"
        return done.stdout

    def json(self, *args):
        return json.loads(self.text(*args, "--json"))


@pytest.fixture(scope="session")
def cli():
    path = _cli_path()
    if not path.exists():
        if os.environ.get("MRLC_REQUIRE_CLI") == "1":
            pytest.fail(f"the mrlc CLI is not at {path} (cargo build --release -p mrlc)")
        pytest.skip(f"the mrlc CLI is not at {path}")
    return Cli(path)


@pytest.fixture
def paper():
    return mrlc.Preset.paper()
