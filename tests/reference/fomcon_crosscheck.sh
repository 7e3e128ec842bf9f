#!/usr/bin/env bash
# `foadrc identify` against FOMCON's fid on the same log (not in CI). Needs GNU Octave with the
# optim package (Debian: apt-get install octave octave-optim) and FOMCON for MATLAB
# (github.com/extall/fomcon-matlab) in $FOMCON_DIR; builds the CLI if needed.
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
: "${FOMCON_DIR:?set FOMCON_DIR to a checkout of github.com/extall/fomcon-matlab}"
export THERMAL_LOG="$root/examples/data/thermal_step.csv"
cargo build --release --manifest-path "$root/Cargo.toml" --bin foadrc >/dev/null
start=$(date +%s.%N)
"$root/target/release/foadrc" identify --data "$THERMAL_LOG" | sed -n '1,12p'
end=$(date +%s.%N)
echo "foadrc identify: $(echo "$end - $start" | bc) s for the whole command"
octave --no-gui --quiet "$root/tests/reference/fomcon_fid.m" 2>&1 | grep -E '^FOMCON|Residual norm'
