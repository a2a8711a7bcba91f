#!/usr/bin/env bash
# The tests: the Rust library and the command line (`cargo test`), then the
# Python package (pytest, python/tests) in a virtual environment made here:
# the package built from this checkout with maturin (`pip install .[test]`)
# and checked against the command line just built.
#
#   ./test.sh            # reuses target/python-venv if it is there
#   ./test.sh --fresh    # a fresh virtual environment (what CI runs)
#   ./test.sh --rust     # cargo test only
#   ./test.sh --python   # the Python tests only
set -euo pipefail
cd "$(dirname "$0")"
fresh=0 rust=1 python=1
for a in "$@"; do
    case "$a" in
        --fresh) fresh=1 ;;
        --rust) python=0 ;;
        --python) rust=0 ;;
        *) echo "test.sh: unknown option $a (--fresh, --rust, --python)" >&2; exit 2 ;;
    esac
done
venv="${CORRUGATION_VENV:-target/python-venv}"
# The Python part's requirements (the package's, its test extra's and its
# build backend's, maturin), read from pyproject.toml; none where this
# Python has no tomllib (< 3.11): pip then fetches them with the package.
requirements() {
    python3 -c 'import sys, tomllib
p = tomllib.load(open("pyproject.toml", "rb"))
print("\n".join(p["build-system"]["requires"] + p["project"]["dependencies"]
                + p["project"]["optional-dependencies"]["test"]))' 2>/dev/null || true
}
mapfile -t reqs < <(requirements)
# The virtual environment with the requirements installed: made fresh with
# --fresh or where there is none.
prepare_venv() {
    if [ "$fresh" = 1 ] || [ ! -x "$venv/bin/python" ]; then
        rm -rf "$venv"
        python3 -m venv "$venv"
    fi
    "$venv/bin/python" -m pip install --quiet --upgrade pip
    if [ "${#reqs[@]}" -gt 0 ]; then
        "$venv/bin/python" -m pip install --quiet "${reqs[@]}"
    fi
}
start=$(date +%s)
venv_pid=
if [ "$rust" = 1 ] && [ "$python" = 1 ]; then
    # Made while cargo test runs: its time is mostly the network and the
    # disk (about 40 s here for 18 s of CPU), which the tests' CPU-bound
    # run hides. Its output is shown only if it fails.
    mkdir -p target
    prepare_venv > target/python-venv.log 2>&1 &
    venv_pid=$!
    beside=" (beside cargo test)"
    trap '[ -z "$venv_pid" ] || kill "$venv_pid" 2>/dev/null || true' EXIT
fi
if [ "$rust" = 1 ]; then
    # The core and the command line (the Python crate has no Rust tests);
    # also builds target/debug/corrugation (the test profile), used below.
    # `--workspace` resolves the features over all three crates, as the
    # extension's build does with its pins (python/Cargo.toml), so that
    # build reuses the core built here.
    cargo test --workspace
fi
if [ "$python" = 1 ]; then
    # The program the Python tests compare with: the one `cargo test` just
    # built, or built here in the same (test) profile.
    [ "$rust" = 1 ] || cargo build --quiet --profile test --bin corrugation
    if [ -n "$venv_pid" ]; then
        wait "$venv_pid" || {
            cat target/python-venv.log >&2
            echo "test.sh: making the virtual environment failed" >&2
            exit 1
        }
        venv_pid=
    else
        start=$(date +%s)
        prepare_venv
    fi
    echo "test.sh: the virtual environment took $(( $(date +%s) - start )) s${beside:-}"
    start=$(date +%s)
    # The extension in the dev profile, the test profile's twin (Cargo.toml):
    # only pyo3, numpy and the bindings are compiled here, the core and the
    # rest are those cargo test left in target/debug; a plain `pip install .`
    # builds the release profile (pyproject.toml). Without build isolation
    # where the requirements are installed: maturin is the environment's.
    isolation=
    [ "${#reqs[@]}" -eq 0 ] || isolation=--no-build-isolation
    # (maturin's build hook runs the `maturin` program: the environment's
    # bin/ on PATH.)
    PATH="$(cd "$venv/bin" && pwd):$PATH" MATURIN_PEP517_ARGS="--profile dev" \
        "$venv/bin/python" -m pip install --quiet $isolation ".[test]"
    echo "test.sh: the extension took $(( $(date +%s) - start )) s"
    # Two workers at most (pytest-xdist): the tests are single-threaded
    # mostly, and a worker per core halves their time on 2 cores; more
    # workers would each start dask and numpy for little.
    CORRUGATION_BIN="$PWD/target/debug/corrugation" "$venv/bin/python" -m pytest -q -n auto --maxprocesses=2 python/tests
    echo "test.sh: the Python part took $(( $(date +%s) - start )) s from the extension's build"
fi
