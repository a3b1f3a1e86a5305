#!/usr/bin/env bash
# trisect against the peers (embreex through Python, native Embree 3, the numpy GLB reader)
# on the 1,310,720-triangle icosphere and the peers' 1M incoherent rays, in one run.
#
#   bash tests/bench/peers.sh [PEERS_DIR]     (default: a writable copy of ../shared/peers)
#
# Needs: python3 with venv, hyperfine, GNU time (/usr/bin/time); libembree-dev for the
# native Embree row (skipped without it). Writes everything under target/peers-run/ and
# prints a markdown table of medians. Takes about 10 minutes on two cores.
set -euo pipefail
cd "$(dirname "$0")/../.."
repo=$PWD
out=$repo/target/peers-run
mkdir -p "$out"
peers=${1:-$repo/target/peers}
if [ ! -f "$peers/peer_bench.py" ]; then
  cp -r "$repo/../shared/peers" "$peers"
fi
cd "$peers"
[ -x .venv/bin/python ] || { python3 -m venv .venv && .venv/bin/pip install -q -r requirements.txt; }
PY=$peers/.venv/bin/python
[ -f data/ico_1m3.glb ] || $PY genmesh.py
[ -f data/native/ico_1m3/inc.f32 ] || $PY dump_inputs.py data/ico_1m3.glb
rays=data/ico_1m3.inc.rays
if [ ! -f "$rays" ]; then
  $PY - "$rays" <<'EOF'
import sys, numpy as np
r = np.fromfile("data/native/ico_1m3/inc.f32", np.float32).reshape(-1, 6)
np.savetxt(sys.argv[1], r, fmt="%.9g")
EOF
fi

echo "== peers (embreex, trimesh, the numpy loader): one core, then all"
$PY peer_bench.py data/ico_1m3.glb --threads 1 --engines embreex,trimesh_embree --loaders numpy,trimesh --out "$out/peer.st.json" >/dev/null
$PY peer_bench.py data/ico_1m3.glb --threads all --engines embreex,trimesh_embree --loaders numpy,trimesh --out "$out/peer.mt.json" >/dev/null
if [ -f /usr/include/embree3/rtcore.h ]; then
  echo "== native Embree 3"
  cc -O3 -march=native -o native/embree_bench native/embree_bench.c -lembree3 -lpthread -lm
  { taskset -c 0 native/embree_bench data/native/ico_1m3 1 3 medium
    native/embree_bench data/native/ico_1m3 "$(nproc)" 3 medium; } > "$out/native.jsonl"
fi

echo "== trisect"
cd "$repo"
cargo build --release --quiet
bin=$repo/target/release/trisect
glb=$peers/data/ico_1m3.glb
# One core is one core: the rays reader's thread is pinned with the rest.
for t in 1 "$(nproc)"; do
  pin=""
  [ "$t" = 1 ] && pin="taskset -c 0"
  hyperfine --warmup 1 --runs 5 --export-json "$out/trisect.cast.t$t.json" \
    "$pin $bin cast $glb --rays $peers/$rays --threads $t --format jsonl > /dev/null" >/dev/null
  $pin "$bin" cast "$glb" --rays "$peers/$rays" --threads "$t" --format summary > "$out/trisect.summary.t$t.txt" 2>/dev/null
done
# Loading alone (no rays file parsed beside it), as the numpy reader is timed: five runs
# with a thousand rays, the median load_ms.
head -n 1000 "$peers/$rays" > "$out/rays.1k"
for i in 1 2 3 4 5; do
  "$bin" cast "$glb" --rays "$out/rays.1k" --format summary 2>/dev/null | awk '/^load_ms/ {print $2}'
done | sort -n | sed -n 3p > "$out/trisect.load_ms.txt"
# And loading as the peer's reader is timed: repeated in one warm process (divan's median).
cargo bench --quiet --bench engine -- load_glb > "$out/divan-load.txt" 2>/dev/null
/usr/bin/time -v "$bin" cast "$glb" --rays "$peers/$rays" --format summary 2> "$out/trisect.time-v.txt" >/dev/null
hyperfine -N --warmup 1 --runs 10 --export-json "$out/read-bytes.json" "cat $glb" >/dev/null

python3 - "$out" <<'EOF'
import json, os, re, sys
d = sys.argv[1]
st, mt = (json.load(open(f"{d}/peer.{k}.json")) for k in ("st", "mt"))
def summ(t):
    s = open(f"{d}/trisect.summary.t{t}.txt").read()
    g = lambda k: float(re.search(rf"^{k}\s+([\d.]+)", s, re.M).group(1))
    return {k: g(k) for k in ("read_ms", "load_ms", "build_ms", "cast_ms")}
n = os.cpu_count()
a, b = summ(1), summ(n)
wall = lambda t: json.load(open(f"{d}/trisect.cast.t{t}.json"))["results"][0]["median"]
rss = re.search(r"Maximum resident set size \(kbytes\): (\d+)", open(f"{d}/trisect.time-v.txt").read()).group(1)
tris = st["triangles"]
e_load = st["load"]["numpy"]["median_s"] * 1e3
e_st, e_mt = st["rays"]["embreex"]["incoherent"]["rays_per_s"] / 1e6, mt["rays"]["embreex"]["incoherent"]["rays_per_s"] / 1e6
e_build = mt["build"]["embreex"]["median_s"] * 1e3
e2e = lambda r: r["load"]["numpy"]["median_s"] + r["build"]["embreex"]["median_s"] + r["rays"]["embreex"]["incoherent"]["median_s"]
print(f"| what (1,310,720 triangles, 1M incoherent rays) | trisect | peer | ratio |")
print("|---|---:|---:|---:|")
load = float(open(f"{d}/trisect.load_ms.txt").read())
def divan_ms(name):
    for line in open(f"{d}/divan-load.txt"):
        cols = [c.strip() for c in line.split("│")]
        head = cols[0].replace("├─", "").replace("╰─", "").split()
        if head and head[0] == name:
            value, unit = cols[2].split()
            return float(value) * {"ns": 1e-6, "µs": 1e-3, "ms": 1.0, "s": 1e3}[unit]
    raise SystemExit(f"no {name} in divan's output")
warm = divan_ms("load_glb")
print(f"| load .glb → world triangles, repeated in one process as the peer is timed (ms, divan median) | {warm:.0f} | numpy reader {e_load:.0f} (median of 3 in one process) | {e_load / warm:.1f}× faster |")
print(f"| load .glb → world triangles, a fresh process each time (ms, median of 5) | {load:.0f} | | {e_load / load:.1f}× faster |")
rb = json.load(open(f"{d}/read-bytes.json"))["results"][0]["median"] * 1e3
print(f"| reading the file's bytes once, page cache (ms) | {rb:.1f} | | load is {load / rb:.0f}× a read |")
print(f"| BVH build, all cores (ms) | {b['build_ms']:.0f} | embreex {e_build:.0f} (setup + commit) | {e_build / b['build_ms']:.2f} |")
print(f"| closest hit, one core (Mrays/s) | {1e3 / a['cast_ms']:.2f} | embreex {e_st:.2f} | {1e3 / a['cast_ms'] / e_st:.2f} |")
print(f"| closest hit, {n} cores (Mrays/s) | {1e3 / b['cast_ms']:.2f} | embreex {e_mt:.2f} | {1e3 / b['cast_ms'] / e_mt:.2f} |")
print(f"| end to end, {n} cores (s): trisect reads rays text + writes JSONL | {wall(n):.2f} | embreex load+build+cast {e2e(mt):.2f} | {e2e(mt) / wall(n):.2f} |")
print(f"| end to end, one core (s, taskset -c 0) | {wall(1):.2f} | embreex {e2e(st):.2f} | {e2e(st) / wall(1):.2f} |")
t2e = lambda r: r["load"]["trimesh"]["median_s"] + r["build"]["trimesh_embree"]["median_s"] + r["rays"]["trimesh_embree"]["incoherent"]["median_s"]
t_mt = mt["rays"]["trimesh_embree"]["incoherent"]["rays_per_s"] / 1e6
print(f"| closest hit, {n} cores, vs Embree through trimesh (Mrays/s) | {1e3 / b['cast_ms']:.2f} | trimesh {t_mt:.2f} | {1e3 / b['cast_ms'] / t_mt:.2f} |")
print(f"| end to end, {n} cores, vs trimesh load+build+cast (s) | {wall(n):.2f} | trimesh {t2e(mt):.2f} | {t2e(mt) / wall(n):.2f} |")
print(f"| peak RSS of a {n}-core cast (MiB, /usr/bin/time -v) | {int(rss) / 1024:.0f} ({int(rss) * 1024 / tris:.0f} B/tri) | | |")
p = f"{d}/native.jsonl"
if os.path.exists(p):
    for line in open(p):
        r = json.loads(line)
        t = r["threads"]
        ours = 1e3 / (a if t == 1 else b)["cast_ms"]
        print(f"| closest hit vs native Embree 3, {t} thread(s) (Mrays/s) | {ours:.2f} | {r['inc_mrays_per_s']:.2f} (commit {r['commit_median_s'] * 1e3:.0f} ms) | {ours / r['inc_mrays_per_s']:.2f} |")
EOF
