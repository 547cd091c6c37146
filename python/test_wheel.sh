#!/usr/bin/env bash
# Builds the Python wheel (abi3: one wheel for CPython 3.9 and later), installs it into a
# fresh virtual environment with the test dependencies from PyPI, and runs the pytest
# suite against the installed wheel with no Rust toolchain on PATH.
set -euo pipefail
cd "$(dirname "$0")/.."
out=target/wheels
venv=target/wheel-venv
rm -rf "$out" "$venv"
# The wheel-test profile (Cargo.toml) is release without LTO: a cheaper build of the same code.
maturin build --profile wheel-test --quiet --out "$out"
wheel=$(ls "$out"/splashdown-*-abi3-*.whl)
echo "built $wheel"
python3 -m venv "$venv"
"$venv/bin/python" -m pip install --quiet "$wheel" pytest mcap mcap-protobuf-support "dask[distributed]" meshio
# The Rust binary, for the test that runs `splashdown sweep` through it (`cargo test`
# has built it already in CI).
cli=target/debug/splashdown
[ -x "$cli" ] || cargo build --quiet --bin splashdown
# No cargo, rustc or maturin from here on: the import must need nothing but the wheel.
clean_path="$PWD/$venv/bin:/usr/local/bin:/usr/bin:/bin"
env PATH="$clean_path" "$venv/bin/python" - <<'PY'
import shutil, splashdown
assert "site-packages" in splashdown.__file__, f"imported from the tree: {splashdown.__file__}"
assert shutil.which("cargo") is None and shutil.which("rustc") is None, "a Rust toolchain is on PATH"
print("splashdown", splashdown.__version__, "from", splashdown.__file__)
PY
env PATH="$clean_path" SPLASHDOWN_CLI="$PWD/$cli" SPLASHDOWN_PYTHON="$PWD/$venv/bin/python" \
    "$venv/bin/python" -m pytest -q python/tests
