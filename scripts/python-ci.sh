#!/usr/bin/env bash
# CI for the Python module (crates/mrlc-py): in a fresh virtual environment,
# install the module with the README's one command, run its pytest suite
# against the CLI and execute the example notebook (docs/examples/).
# A few minutes, most of it compiling the extension.
set -euo pipefail
cd "$(dirname "$0")/.."
root="$PWD"

work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
python3 -m venv "$work/venv"
py="$work/venv/bin/python"
"$py" -m pip install --quiet --upgrade pip
"$py" -m pip install --quiet maturin pytest numpy nbclient nbformat ipykernel matplotlib

# The CLI the tests hold the module against (built by the test step already).
cargo build --release -p mrlc
cli="${CARGO_TARGET_DIR:-$root/target}/release/mrlc"

# The README's install: one pip install of the crate's folder (maturin builds the abi3 wheel).
"$py" -m pip install --quiet ./crates/mrlc-py
"$py" -c 'import mrlc; print("mrlc", mrlc.__version__, "from", mrlc.__file__)'

# Outside the source tree, so the installed package is what is tested.
(cd "$work" && MRLC_CLI="$cli" MRLC_REQUIRE_CLI=1 MPLBACKEND=Agg \
    "$py" -m pytest -q -p no:cacheprovider "$root/crates/mrlc-py/tests")

# The example notebook, executed on a kernel of this environment.
"$py" -m ipykernel install --sys-prefix --name mrlc-ci --display-name "mrlc CI" > /dev/null
for notebook in docs/examples/*.ipynb; do
    MPLBACKEND=Agg "$py" - "$notebook" "$work" <<'PY'
import pathlib, sys, time
import nbclient, nbformat
path, work = pathlib.Path(sys.argv[1]), sys.argv[2]
notebook = nbformat.read(path, as_version=4)
start = time.perf_counter()
nbclient.NotebookClient(notebook, timeout=600, kernel_name="mrlc-ci",
                        resources={"metadata": {"path": work}}).execute()
print(f"{path}: {len(notebook.cells)} cells executed in {time.perf_counter() - start:.1f} s")
PY
done
