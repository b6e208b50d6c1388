# Sourced by the benchmark scripts: `write_block NAME TABLES` replaces the lines between
# BENCHMARKS.md's "<!-- NAME output -->" and "<!-- end NAME output -->" markers with the file
# TABLES (the markers are appended when BENCHMARKS.md has none yet).
write_block() {
  local begin="<!-- $1 output -->" end="<!-- end $1 output -->" tables=$2 tmp
  grep -qF "$begin" BENCHMARKS.md && grep -qF "$end" BENCHMARKS.md || {
    printf '\n%s\n%s\n' "$begin" "$end" >>BENCHMARKS.md
  }
  tmp=$(mktemp)
  awk -v b="$begin" -v e="$end" -v f="$tables" '
    $0 == b { print; while ((getline l < f) > 0) print l; skip = 1; next }
    $0 == e { skip = 0 }
    !skip { print }' BENCHMARKS.md >"$tmp"
  cp "$tmp" BENCHMARKS.md
  rm -f "$tmp"
  echo "wrote BENCHMARKS.md" >&2
}
