#!/usr/bin/env bash
# The Python and FMU exports end to end: export each module of plants.rs
# with `blf export --lang python`, install it with `pip install DIR` into a
# virtual environment of its own, write the Rust laws' values
# (python-vectors) and run pytest against them: test_export.py on the
# Python classes, test_fmu.py on FMUs that it exports and loads with FMPy.
set -euo pipefail
cd "$(dirname "$0")/../.."
target_dir="$(cargo metadata --no-deps --format-version 1 \
  | sed -n 's/.*"target_directory":"\([^"]*\)".*/\1/p')"
work="$target_dir/python"
mkdir -p "$work"
if [ ! -x "$work/venv/bin/python" ]; then
  python3 -m venv "$work/venv"
fi
# shellcheck disable=SC1091
. "$work/venv/bin/activate"
python -m pip install --quiet --upgrade "maturin>=1.5,<2" numpy pytest fmpy
cargo build --quiet -p blf-cli -p blf-python-tests
# The extensions share one target directory: PyO3 and NumPy's bindings
# build once.
export CARGO_TARGET_DIR="$work/target"
for module in ex1 chain3 funnel load single; do
  rm -rf "${work:?}/$module"
  "$target_dir/debug/blf" export --lang python --module "$module" --out "$work/$module" \
    --runtime blf-runtime tests/python/plants.rs > /dev/null
  if [ "$module" = ex1 ]; then
    # As the docs say: `pip install DIR`, maturin fetched by pip itself.
    python -m pip install --quiet --force-reinstall --no-deps "$work/$module"
  else
    python -m pip install --quiet --no-build-isolation --force-reinstall --no-deps "$work/$module"
  fi
done
"$target_dir/debug/python-vectors" "$work/vectors" > /dev/null
BLF_VECTORS="$work/vectors" BLF_BIN="$target_dir/debug/blf" \
  python -m pytest -q -p no:cacheprovider tests/python
