#!/usr/bin/env bash
# The hierarchy builder's quality in BENCHMARKS.md, as ray-box plus ray-object tests per ray:
# on sphere scenes of many sizes against POV-Ray 3.7's own bounding hierarchy (its render
# statistics), and on meshes against a peer builder, the `obvhs` crate (the `bvh_peer`
# example: its tree walked by our traversal, so only the builders differ). Prints the tables;
# with --write, also replaces them in BENCHMARKS.md (between the "benches/builder.sh" marker
# comments). Needs `povray` (Debian's povray package); the assimp-testmodels package's models
# are added to the mesh table when installed.
#
#   benches/builder.sh [--write]
set -euo pipefail
cd "$(dirname "$0")/.."
write=0
if [ "${1:-}" = "--write" ]; then write=1; fi
command -v povray >/dev/null || { echo "benches/builder.sh needs povray (apt-get install povray)" >&2; exit 2; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cargo build --release -q -p testbenches --bin rtaccel --example gen_many --example gen_mesh --example bvh_peer
bin=${CARGO_TARGET_DIR:-target}/release
commit=$(git rev-parse --short HEAD)
cpu=$(lscpu | sed -n 's/^Model name: *//p' | head -1)
date=$(date -u +%Y-%m-%d)
header() {
  echo "Commit \`$commit\`, CPU \`$cpu\` (\`lscpu\`), $date. Command: \`$1\`."
  echo
}
# Sphere scenes: `gen_many --spheres N` (many.pov's square, the spheres smaller as N grows),
# `--field N` (the fields' spacing, the square growing with N), `--cloud N` (mixed sizes through
# a cube), and the committed sphere scenes.
scenes=""
for n in 1 3 10 30 100 300 1000; do "$bin/examples/gen_many" --spheres $n >"$work/spheres-$n.pov"; scenes="$scenes $work/spheres-$n.pov"; done
for n in 3000 10000 30000 100000; do "$bin/examples/gen_many" --field $n >"$work/field-$n.pov"; scenes="$scenes $work/field-$n.pov"; done
for n in 10 100 1000 10000 100000; do "$bin/examples/gen_many" --cloud $n >"$work/cloud-$n.pov"; scenes="$scenes $work/cloud-$n.pov"; done
scenes="$scenes scenes/seed.pov scenes/spheres.pov scenes/many.pov scenes/many-10k.pov"
{
  echo "## BVH builder: tests per ray against POV-Ray 3.7, sphere scenes"
  echo
  header "rtaccel render SCENE --preset bvh --format f64 --allow-unfit --fidelity untimed --size 320x240; povray +W320 +H240 -D +WT1"
  echo "\`spheres-N\` is \`gen_many --spheres N\` (N spheres on \`many.pov\`'s floor, smaller as N grows), \`field-N\` \`gen_many --field N\` (the fields of \`many-10k.pov\`), \`cloud-N\` \`gen_many --cloud N\` (mixed sizes scattered through a cube, no floor). Tests are POV-Ray's \"Bounding Box\", \"Sphere\" and \"Plane\" rows against our \`box_tests\` plus \`intersection_tests\`, over the rays: POV-Ray's camera rays plus its shadow ray tests, which are our rays (the \"rays\" column says so). The goal: no scene needs more tests than POV-Ray's hierarchy."
  echo
  echo "| scene | objects | rays | POV-Ray box + object tests / ray | ours box + object tests / ray | ours vs POV-Ray |"
  echo "|---|---:|---:|---:|---:|---:|"
  for s in $scenes; do
    n=$(basename "$s" .pov)
    "$bin/rtaccel" render "$s" --preset bvh --format f64 --allow-unfit --fidelity untimed --size 320x240 \
      --stats "$work/$n.json" --out "$work/$n.png" --error-map "$work/$n-e.png" >/dev/null 2>&1
    povray +W320 +H240 -D +WT1 "+I$s" "+O$work/$n-pov.png" >"$work/$n-pov.log" 2>&1
    pov=$(awk '/^Plane |^Sphere |^Bounding Box /{ if ($1=="Bounding") v=$3; else v=$2; gsub(",","",v); t+=v } END { print t+0 }' "$work/$n-pov.log")
    povrays=$(awk '/^Shadow Ray Tests:/{ v=$4; gsub(",","",v); print 320*240+v }' "$work/$n-pov.log")
    python3 - "$work/$n.json" "$n" "$pov" "$povrays" <<'EOF'
import json, sys
d = json.load(open(sys.argv[1]))
name, p, pr = sys.argv[2], int(sys.argv[3]), int(sys.argv[4])
o, r = d['box_tests'] + d['intersection_tests'], d['rays']
rays = f"{r:,}" if r == pr else f"{r:,} (POV-Ray {pr:,})"
print(f"| `{name}` | {d['objects']:,} | {rays} | {p / pr:.2f} | {o / r:.2f} | {100 * (o / r - p / pr) / (p / pr):+.1f}% |")
EOF
  done
  echo
  echo "## BVH builder: tests per ray against obvhs, meshes"
  echo
  header "bvh_peer --size 320x240 MODEL... (cargo run --release -p testbenches --example bvh_peer)"
  echo "The same rays (the f64 render's primary and shadow rays) through our tree and through trees the \`obvhs\` crate (0.4) builds over the same boxes with its \`medium_build\` and \`slow_build\` parameters (PLOC, reinsertion, leaf collapsing; leaves of at most 4 objects as ours), each laid out and walked by our traversal (\`Bvh::from_topology\`), so only the builders differ; the answers are checked to agree. \`bumpy-N\` is \`gen_mesh\`'s bumpy sphere of N triangles (\`gen_mesh 80 20\`, \`250 60\`, and the default), \`mesh.pov\` the scene of \`scenes/\` (its accelerator's triangles and its plane), the OBJ models Debian's assimp-testmodels package's. \"vs ours\": the peer's tests per ray against ours, so a positive figure is the peer needing more."
  echo
  "$bin/examples/gen_mesh" 80 20 >"$work/bumpy-3200.ply"
  "$bin/examples/gen_mesh" 250 60 >"$work/bumpy-30000.ply"
  "$bin/examples/gen_mesh" >"$work/bumpy-320000.ply"
  models="$work/bumpy-3200.ply $work/bumpy-30000.ply $work/bumpy-320000.ply scenes/mesh.pov"
  for m in /usr/share/assimp/models/OBJ/spider.obj /usr/share/assimp/models/OBJ/WusonOBJ.obj; do
    if [ -f "$m" ]; then models="$models $m"; fi
  done
  # shellcheck disable=SC2086
  "$bin/examples/bvh_peer" --size 320x240 $models
} >"$work/tables.md"
cat "$work/tables.md"
if [ "$write" = 1 ]; then
  . benches/block.sh
  write_block benches/builder.sh "$work/tables.md"
fi
