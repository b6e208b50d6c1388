#!/usr/bin/env bash
# The BVH traversal unit's figures in BENCHMARKS.md: `--preset bvh` on the many-object scenes
# at 160x120 beside POV-Ray 3.7's own bounding statistics and image, the modeled throughput
# beside published ray-tracing hardware, and the simulation's speed and memory on a
# 20,000-sphere scene. Prints the tables; with --write, also replaces them in BENCHMARKS.md
# (between the "benches/bvh.sh" marker comments). Needs `povray` (Debian's povray package).
#
#   benches/bvh.sh [--write]
set -euo pipefail
cd "$(dirname "$0")/.."
write=0
if [ "${1:-}" = "--write" ]; then write=1; fi
command -v povray >/dev/null || { echo "benches/bvh.sh needs povray (apt-get install povray)" >&2; exit 2; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cargo build --release -q -p testbenches --bin rtaccel --example gen_many --example psnr --example parse_bench
bin=${CARGO_TARGET_DIR:-target}/release
size=160x120
w=160
h=120
"$bin/examples/gen_many" 20k >"$work/many-20k.pov"
"$bin/examples/gen_many" 100k >"$work/many-100k.pov"
scenes="scenes/many.pov scenes/many-1k.pov scenes/many-10k.pov $work/many-20k.pov $work/many-100k.pov"
name() { basename "$1" .pov; }
json() { python3 -c "import json,sys; d=json.load(open(sys.argv[1])); print(eval(sys.argv[2]))" "$@"; }
commit=$(git rev-parse --short HEAD)
cpu=$(lscpu | sed -n 's/^Model name: *//p' | head -1)
date=$(date -u +%Y-%m-%d)
header() {
  echo "Commit \`$commit\`, CPU \`$cpu\` (\`lscpu\`), $date. Command: \`$1\`."
  echo
}
{
  echo "## BVH: tests per ray against POV-Ray 3.7"
  echo
  header "rtaccel render SCENE --preset bvh --size 320x240 --fidelity untimed; povray +W320 +H240 -D +WT1"
  echo "Rays are primary plus shadow rays (the same on both sides); POV-Ray's box tests are its \"Bounding Box\" row, its object tests the \"Sphere\" and \"Plane\" rows; ours are \`box_tests\` and \`intersection_tests\` of the stats JSON (q16.16). The goal: ours at or below POV-Ray's total."
  echo
  echo "| scene | objects | rays | POV-Ray box + object tests / ray | ours box + object tests / ray | ours vs POV-Ray |"
  echo "|---|---:|---:|---:|---:|---:|"
  for s in $scenes; do
    n=$(name "$s")
    "$bin/rtaccel" render "$s" --preset bvh --size 320x240 --fidelity untimed --stats "$work/$n-big.json" --out "$work/$n-big.png" --error-map "$work/$n-e.png" >/dev/null
    povray +W320 +H240 -D +WT1 "+I$s" "+O$work/$n-pov-big.png" >"$work/$n-pov-big.log" 2>&1
    pov=$(awk '/^Plane |^Sphere |^Bounding Box /{ if ($1=="Bounding") v=$3; else v=$2; gsub(",","",v); t+=v } END { print t }' "$work/$n-pov-big.log")
    json "$work/$n-big.json" "'%d %d %d' % (d['objects'], d['rays'], d['box_tests'] + d['intersection_tests'])" >"$work/$n-ours"
    read -r objects rays ours <"$work/$n-ours"
    python3 -c "
p, o, r = $pov, $ours, $rays
print(f'| \`$n\` | {$objects:,} | {r:,} | {p / r:.2f} | {o / r:.2f} | {100 * (o - p) / p:+.1f}% |')"
  done
  echo
  echo "## BVH: modeled throughput at 200 MHz"
  echo
  # The unit's own rate: the same design with a host link that cannot bind (rays read from host
  # memory by DMA at 4 GB/s, no host time per ray).
  sed -e 's/^name = "bvh"/name = "bvh-unit"/' -e 's/^preset = "pcie"/bytes_per_s = 4000000000\nlatency_ns = 500\nhost_per_ray_ns = 0/' designs/bvh.toml >"$work/bvh-unit.toml"
  for s in $scenes; do
    n=$(name "$s")
    "$bin/rtaccel" render "$s" --preset bvh --size $size --fidelity at --stats "$work/$n-at.json" --out "$work/$n-at.png" --error-map "$work/$n-e.png" >/dev/null
    "$bin/rtaccel" render "$s" --design "$work/bvh-unit.toml" --rays-in-flight 1024 --size 640x480 --fidelity at --stats "$work/$n-unit.json" --out "$work/$n-unit.png" --error-map "$work/$n-e.png" >/dev/null
    "$bin/rtaccel" render "$s" --preset bvh --format f32 --allow-unfit --size $size --fidelity untimed --stats "$work/$n-f32.json" --out "$work/$n-f32.png" --error-map "$work/$n-e.png" >/dev/null
    povray +W$w +H$h -D +WT1 "+I$s" "+O$work/$n-pov.png" >"$work/$n-pov.log" 2>&1
  done
  header "rtaccel render SCENE --preset bvh --size $size --fidelity at; rtaccel render SCENE --design bvh-unit.toml --rays-in-flight 1024 --size 640x480 --fidelity at (bvh.toml with its link replaced by bytes_per_s = 4000000000, latency_ns = 500, host_per_ray_ns = 0)"
  echo "\`ns_per_ray\` is the accelerator's busy cycles (a ray inside) over its rays, so with the shipped PCIe x1 link (200 MB/s, 0.1 us of host time per ray) it is the link's pace: the \`bvh\` columns. The \`unit\` columns replace the link with one that cannot bind and keep 1,024 rays in flight at 640x480 (rows of 640 rays: less of each batch's fill and drain), so the traversal unit sets the pace: its throughput. Mrays/s = 1000 / \`ns_per_ray\`. Published figures per MHz and per unit: PowerVR GR6500, 300 Mrays/s at 600 MHz: 0.50 Mrays/s/MHz; RayCore, 760 Mrays/s ideal on 16 cores at 190 MHz: 0.25 Mrays/s/MHz per core. PSNR against the f64 render in q16.16 (textbook: \`c = m·m − r²\` overflows far from the origin on these fields) and f32."
  echo
  echo "| scene | bvh ns / ray | bvh Mrays/s | unit ns / ray | unit Mrays/s | unit Mrays/s/MHz | node cache hit rate | DRAM bytes / ray | PSNR q16.16 | PSNR f32 |"
  echo "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|"
  for s in $scenes; do
    n=$(name "$s")
    a=$(json "$work/$n-at.json" "'%.1f | %.2f' % (d['ns_per_ray'], 1000/d['ns_per_ray'])")
    u=$(json "$work/$n-unit.json" "'%.1f | %.2f | %.4f | %.3f | %.0f' % (d['ns_per_ray'], 1000/d['ns_per_ray'], 1000/d['ns_per_ray']/200, d['node_cache_hit_rate'], d['dram_bytes']/d['rays'])")
    p=$(json "$work/$n-at.json" "'identical' if d['psnr_db_vs_f64'] is None else '%.1f dB' % d['psnr_db_vs_f64']")
    f=$(json "$work/$n-f32.json" "'identical' if d['psnr_db_vs_f64'] is None else '%.1f dB' % d['psnr_db_vs_f64']")
    echo "| \`$n\` | $a | $u | $p | $f |"
  done
  echo
  echo "## BVH: f64 image against POV-Ray's"
  echo
  header "rtaccel render SCENE --preset bvh --format f64 --fidelity untimed --size $size; povray +W$w +H$h -D +WT1; psnr"
  echo "| scene | PSNR vs POV-Ray | pixels differing |"
  echo "|---|---:|---:|"
  for s in $scenes; do
    n=$(name "$s")
    "$bin/rtaccel" render "$s" --preset bvh --format f64 --allow-unfit --fidelity untimed --size $size --stats "$work/$n-f.json" --out "$work/$n-f.png" --error-map "$work/$n-e.png" >/dev/null
    r=$("$bin/examples/psnr" "$work/$n-f.png" "$work/$n-pov.png")
    echo "$r" | sed -E "s/psnr_db=([^ ]*) pixels_differing=(.*)/| \`$n\` | \1 dB | \2 |/"
  done
  echo
  echo "## BVH: parsing 100,000 spheres"
  echo
  header "cargo run --release -p testbenches --example parse_bench -- 5"
  echo "Goal: under a second."
  echo
  echo "\`$("$bin/examples/parse_bench" 5)\`"
  echo
  echo "## BVH: simulation speed and memory, 20,000 spheres"
  echo
  header "rtaccel render many-20k.pov --preset bvh --size $size --fidelity F (/usr/bin/time -f %M for the peak)"
  echo "Goals: \`lt\` under 60 s, \`at\` under 5 minutes, peak memory under 2 GB on the 2-core machine."
  echo
  echo "| fidelity | sim_wall_s | whole run, s | peak MB | kernel activations | image |"
  echo "|---|---:|---:|---:|---:|---|"
  for f in untimed lt at; do
    /usr/bin/time -f "%e %M" -o "$work/time" "$bin/rtaccel" render "$work/many-20k.pov" --preset bvh --size $size --fidelity $f --stats "$work/t.json" --out "$work/t-$f.png" --error-map "$work/e.png" >/dev/null
    read -r wall kb <"$work/time"
    same=$(cmp -s "$work/t-untimed.png" "$work/t-$f.png" && echo "the untimed image, byte for byte" || echo "differs from the untimed image")
    json "$work/t.json" "'| $f | %.3f | $wall | %.0f | %s | $same |' % (d['sim_wall_s'], $kb / 1024, format(d['kernel_activations'], ','))"
  done
} >"$work/tables.md"
cat "$work/tables.md"
if [ "$write" = 1 ]; then
  . benches/block.sh
  write_block benches/bvh.sh "$work/tables.md"
fi
