#!/usr/bin/env bash
# The Python package's tests: builds and installs the wheel (`pip install ./python`) into a
# fresh virtual environment, runs the pytest suite against it and the example script on the
# tiny direct shear. Run it after the cargo tests, which build the `rockdem` binary the suite
# compares with (or set ROCKDEM_BIN). Needs Python >= 3.9 with pip and venv.
set -euo pipefail
cd "$(dirname "$0")/.."

export ROCKDEM_BIN="${ROCKDEM_BIN:-$PWD/target/release/rockdem}"
if [ ! -x "$ROCKDEM_BIN" ]; then
    cargo build --release -p rockdem
fi
venv="$(mktemp -d)/venv"
trap 'rm -rf "$(dirname "$venv")"' EXIT
python3 -m venv "$venv"
"$venv/bin/python" -m pip install -q --upgrade pip
"$venv/bin/python" -m pip install -q ./python pytest pandas matplotlib
"$venv/bin/python" -m pytest -q python/tests
example="$(dirname "$venv")/example"
"$venv/bin/python" examples/python/direct_shear.py examples/sweep-tiny/shear.toml --out "$example"
test -s "$example/stress-and-cracks.png"
echo "the example wrote $example/stress-and-cracks.png"
