#!/usr/bin/env bash
# The scale table of the README (issue 14): generated floors of furnished
# offices at 1k, 10k and 100k quads, M2, L = 4, on every thread, at the
# scaled eps (1e-3 · 7 / rooms: each room keeps its budget) and at the fixed
# eps 1e-3. One CSV row per run on stdout; the floors and outputs go to
# $WORK (default: a new temporary directory). About 13 minutes on 2 cores.
#
#   bash docs/scale.sh > docs/scale_$(date +%F).csv
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --quiet
bin=target/release/wavrad
work=${WORK:-$(mktemp -d)}
echo "tag,scene,eps,wall_seconds,max_rss_bytes,links,cluster_cluster,cluster_surface,surface_cluster,surface_surface,refine_seconds,solve_seconds,refine_passes,iterations,peak_resident_bytes"
run() { # tag quads eps
    local tag=$1 quads=$2 eps=$3 scene="$work/f$2.json" out="$work/out_$1"
    [ -f "$scene" ] || "$bin" scene generate --quads "$quads" --out "$scene" >/dev/null
    /usr/bin/time -f "%e %M" -o "$work/time_$tag" \
        "$bin" solve --quiet --scene "$scene" --basis m2 --max-level 4 --eps "$eps" --out "$out" --force
    read -r wall rss_kb <"$work/time_$tag"
    python3 - "$tag" "$(basename "$scene")" "$eps" "$wall" "$((rss_kb * 1024))" "$out/stats.json" <<'PY'
import json, sys
tag, scene, eps, wall, rss, path = sys.argv[1:]
s = json.load(open(path))
k = s["links_by_kind"]
print(",".join(str(v) for v in [tag, scene, eps, wall, rss, s["links"], k["cluster_cluster"],
      k["cluster_surface"], k["surface_cluster"], k["surface_surface"], s["refine_seconds"],
      s["solve_seconds"], s["refine_passes"], s["iterations"], s["peak_resident_bytes"]]))
PY
}
run 1k 1000 1e-3
run 10k_scaled 10000 1.0448e-4
run 100k_scaled 100000 1.0495e-5
run 10k_fixed 10000 1e-3
run 100k_fixed 100000 1e-3
