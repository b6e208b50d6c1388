#!/usr/bin/env bash
# The mesh figures in BENCHMARKS.md: a generated 320,000-triangle model (the `gen_mesh`
# example's bumpy sphere, a binary PLY) rendered at 160x120 through `--preset bvh` at `lt`
# fidelity, with its wall time and peak memory (/usr/bin/time), the bytes a triangle takes
# (`rtaccel check`), the modeled throughput per MHz beside published ray-tracing hardware, and
# lt's cycles against at's on it, on smaller models and on a sphere field.
# Prints the tables; with --write, also replaces them in BENCHMARKS.md (between the
# "benches/mesh.sh" marker comments).
#
#   benches/mesh.sh [--write]
set -euo pipefail
cd "$(dirname "$0")/.."
write=0
if [ "${1:-}" = "--write" ]; then write=1; fi
[ -x /usr/bin/time ] || { echo "benches/mesh.sh needs /usr/bin/time (Debian's time package)" >&2; exit 2; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cargo build --release -q -p testbenches --bin rtaccel --example gen_mesh
bin=${CARGO_TARGET_DIR:-target}/release
size=160x120
model="$work/bumpy.ply"
"$bin/examples/gen_mesh" >"$model"
json() { python3 -c "import json,sys; d=json.load(open(sys.argv[1])); print(eval(sys.argv[2]))" "$@"; }
commit=$(git rev-parse --short HEAD)
cpu=$(lscpu | sed -n 's/^Model name: *//p' | head -1)
cores=$(nproc)
date=$(date -u +%Y-%m-%d)
# The unit's own rate, as benches/bvh.sh measures it: the same design with a host link that
# cannot bind (rays read from host memory by DMA at 4 GB/s, no host time per ray).
sed -e 's/^name = "bvh"/name = "bvh-unit"/' -e 's/^preset = "pcie"/bytes_per_s = 4000000000\nlatency_ns = 500\nhost_per_ray_ns = 0/' designs/bvh.toml >"$work/bvh-unit.toml"
for f in lt at untimed; do
  /usr/bin/time -f "%e %M" -o "$work/time-$f" "$bin/rtaccel" render "$model" --preset bvh --fidelity $f --size $size \
    --stats "$work/bvh-$f.json" --out "$work/bvh-$f.png" --error-map "$work/e.png" >/dev/null 2>&1
done
for f in lt at; do
  "$bin/rtaccel" render "$model" --design "$work/bvh-unit.toml" --rays-in-flight 1024 --fidelity $f --size 640x480 \
    --stats "$work/unit-$f.json" --out "$work/unit-$f.png" --error-map "$work/e.png" >/dev/null 2>&1
done
# lt against at on smaller models of the same generator and on a sphere field, through the unit.
"$bin/examples/gen_mesh" 80 20 >"$work/bumpy-3200.ply"
"$bin/examples/gen_mesh" 250 60 >"$work/bumpy-30000.ply"
cp "$model" "$work/bumpy-320000.ply"
small="bumpy-3200.ply bumpy-30000.ply bumpy-320000.ply many-10k.pov"
cp scenes/many-10k.pov "$work/"
for s in $small; do
  for f in lt at; do
    "$bin/rtaccel" render "$work/$s" --design "$work/bvh-unit.toml" --rays-in-flight 1024 --fidelity $f --size $size \
      --stats "$work/small-$s-$f.json" --out "$work/small-$s-$f.png" --error-map "$work/e.png" >/dev/null 2>&1
  done
done
"$bin/rtaccel" check "$model" --preset bvh >"$work/check.txt" 2>&1
host=$(sed -n 's/^bytes per triangle on the host: \([0-9.]*\) .*/\1/p' "$work/check.txt")
record=$(sed -n 's/^bytes per triangle in the modeled memory: \([0-9.]*\) .*/\1/p' "$work/check.txt")
image=$(sed -n "s/^bytes per triangle in the traversal unit's memory image: \([0-9.]*\) .*/\1/p" "$work/check.txt")
header() {
  echo "Commit \`$commit\`, CPU \`$cpu\` (\`lscpu\`, $cores cores), $date. Command: \`$1\`."
  echo
}
{
  echo "## Meshes: a 320,000-triangle model, simulation speed and memory"
  echo
  header "gen_mesh > bumpy.ply; rtaccel render bumpy.ply --preset bvh --size $size --fidelity F (/usr/bin/time -f \"%e %M\" for the wall time and the peak)"
  echo "\`gen_mesh\` is \`cargo run --release -p testbenches --example gen_mesh\`: a bumpy sphere, a binary PLY. Goal: \`lt\` within 120 s and 2 GB of peak memory on the 2-core machine. The peak is the whole process's (the model, the scene, both renders' passes, the hierarchy built for each); \`rtaccel check bumpy.ply --preset bvh\` gives the bytes per triangle of the host's mesh store, $host (vertices once, three indices a triangle), of the triangle record in the modeled memory, $record (q16.16, textbook), and of the traversal unit's memory image (nodes and records), $image."
  echo
  echo "| fidelity | triangles | rays | sim_wall_s | whole run, s | peak MB | peak bytes / triangle | image |"
  echo "|---|---:|---:|---:|---:|---:|---:|---|"
  for f in lt at untimed; do
    read -r wall kb <"$work/time-$f"
    same=$(cmp -s "$work/bvh-untimed.png" "$work/bvh-$f.png" && echo "the untimed image, byte for byte" || echo "differs from the untimed image")
    json "$work/bvh-$f.json" "'| $f | {:,} | {:,} | {:.3f} | $wall | {:.0f} | {:,.0f} | $same |'.format(d['objects'], d['rays'], d['sim_wall_s'], $kb / 1024, $kb * 1024 / d['objects'])"
  done
  echo
  echo "## Meshes: modeled throughput at 200 MHz"
  echo
  header "rtaccel render bumpy.ply --preset bvh --size $size --fidelity F; rtaccel render bumpy.ply --design bvh-unit.toml --rays-in-flight 1024 --size 640x480 --fidelity F (bvh.toml with its link replaced by bytes_per_s = 4000000000, latency_ns = 500, host_per_ray_ns = 0)"
  echo "As in the BVH tables: \`bvh\` is the shipped design behind its PCIe x1 link, \`unit\` the traversal unit's own pace behind a link that cannot bind. Mrays/s = 1000 / \`ns_per_ray\`. \`at\` is the reference timing (a process per ray slot); \`lt\` runs the slots' steps in time order from one queue in the host process, without an event per step (the next table gives its cycles against \`at\`'s). Published figures per MHz and per unit: PowerVR GR6500, 300 Mrays/s at 600 MHz: 0.50 Mrays/s/MHz; RayCore, 760 Mrays/s ideal on 16 cores at 190 MHz: 0.25 Mrays/s/MHz per core."
  echo
  echo "| run | fidelity | rays | ns / ray | Mrays/s | Mrays/s/MHz | box + object tests / ray | node cache hit rate | DRAM bytes / ray |"
  echo "|---|---|---:|---:|---:|---:|---:|---:|---:|"
  for r in bvh unit; do
    for f in at lt; do
      json "$work/$r-$f.json" "'| \`$r\` | $f | {:,} | {:.1f} | {:.2f} | {:.4f} | {:.2f} | {:.3f} | {:.0f} |'.format(d['rays'], d['ns_per_ray'], 1000 / d['ns_per_ray'], 1000 / d['ns_per_ray'] / d['clock_mhz'], (d['box_tests'] + d['intersection_tests']) / d['rays'], d['node_cache_hit_rate'], d['dram_bytes'] / d['rays'])"
    done
  done
  echo
  echo "## Meshes: lt's cycles against at's"
  echo
  header "rtaccel render MODEL --design bvh-unit.toml --rays-in-flight 1024 --size $size --fidelity F, and the runs above"
  echo "\`bumpy-N\` is \`gen_mesh\`'s model of N triangles (\`gen_mesh 80 20\`, \`250 60\`, and the default); \`many-10k.pov\` a sphere field through the same unit. \`cycles\` is the stats' busy cycles (a ray inside); the images of both fidelities are compared byte for byte."
  echo
  echo "| scene | run | size | at cycles | lt cycles | lt cycle error | images |"
  echo "|---|---|---|---:|---:|---:|---|"
  row() { # scene run size at.json lt.json at.png lt.png
    same=$(cmp -s "$6" "$7" && echo "identical" || echo "differ")
    python3 -c "
import json, sys
a, l = (json.load(open(f))['cycles'] for f in sys.argv[1:3])
print(f'| \`$1\` | \`$2\` | $3 | {a:,} | {l:,} | {100 * (l - a) / a:+.3f}% | $same |')" "$4" "$5"
  }
  for s in $small; do
    row "$s" unit $size "$work/small-$s-at.json" "$work/small-$s-lt.json" "$work/small-$s-at.png" "$work/small-$s-lt.png"
  done
  row bumpy-320000.ply bvh $size "$work/bvh-at.json" "$work/bvh-lt.json" "$work/bvh-at.png" "$work/bvh-lt.png"
  row bumpy-320000.ply unit 640x480 "$work/unit-at.json" "$work/unit-lt.json" "$work/unit-at.png" "$work/unit-lt.png"
} >"$work/tables.md"
cat "$work/tables.md"
if [ "$write" = 1 ]; then
  . benches/block.sh
  write_block benches/mesh.sh "$work/tables.md"
fi
