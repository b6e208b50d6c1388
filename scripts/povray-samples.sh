#!/usr/bin/env bash
# POV-Ray's own sample scenes as rtaccel's conformance suite: every scene of Debian's
# povray-examples parsed and rendered through rtaccel's f64 path and through POV-Ray 3.7 at
# 40x30, compared by PSNR; the table and its summary replace the generated block of
# docs/povray-samples.md. POV-Ray's renders are kept in out/povray-samples (delete it to
# render them again).
#
#   scripts/povray-samples.sh [--size WxH] [--only SUBSTRING]
#
# Needs POV-Ray 3.7 and its sample scenes (Debian: apt-get install -y povray povray-examples;
# installed here when missing and apt-get is usable). Tests do not need them: the table is
# generated here and committed.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
examples=/usr/share/doc/povray/examples
if ! command -v povray >/dev/null || [ ! -d "$examples" ]; then
  if command -v apt-get >/dev/null && [ "$(id -u)" = 0 ]; then
    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq povray povray-examples
  else
    echo "needs povray and povray-examples (apt-get install -y povray povray-examples)" >&2
    exit 1
  fi
fi
cargo build --release -q -p testbenches --example povray_samples
echo "CPU: $(lscpu | sed -n 's/^Model name: *//p' | head -1); $(povray --version 2>&1 | grep -m1 -o 'POV-Ray [0-9.]*' || true)" >&2
exec target/release/examples/povray_samples --examples "$examples" --out docs/povray-samples.md "$@"
