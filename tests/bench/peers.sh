#!/usr/bin/env bash
# trisect against the peers in one run, on two scenes: the 1,310,720-triangle icosphere with the
# peers' 1M incoherent rays, and FlightHelmet (94,722 triangles) with 1M rays from inside its box
# in random directions (seeded). Engines: trisect, tinybvh's BVH8_CPU (../shared/peers/tinybvh),
# native Embree 3 (C), and embreex (Embree through Python).
#
#   bash tests/bench/peers.sh [PEERS_DIR]      (default: a writable copy of ../shared/peers)
#   CALLGRIND=1 bash tests/bench/peers.sh      (also instructions per ray, 100k rays: slow)
#
# Needs: python3 with venv, a C++20 compiler, hyperfine, GNU time (/usr/bin/time);
# libembree-dev for the native Embree column (left empty without it). Writes everything under
# target/peers-run/ and prints the README's table of medians. About 15 minutes on two cores.
set -euo pipefail
cd "$(dirname "$0")/../.."
repo=$PWD
out=$repo/target/peers-run
mkdir -p "$out"
peers=${1:-$repo/target/peers}
if [ ! -f "$peers/peer_bench.py" ]; then
  cp -r "$repo/../shared/peers" "$peers"
fi
fh_gltf=$repo/../shared/gltf-samples/FlightHelmet/glTF/FlightHelmet.gltf
cd "$peers"
[ -x .venv/bin/python ] || { python3 -m venv .venv && .venv/bin/pip install -q -r requirements.txt; }
PY=$peers/.venv/bin/python
[ -f data/ico_1m3.glb ] || $PY genmesh.py
[ -f data/native/ico_1m3/inc.f32 ] || $PY dump_inputs.py data/ico_1m3.glb

echo "== building trisect, the tinybvh peer and native Embree"
(cd "$repo" && cargo build --release --quiet)
(cd tinybvh && cargo build --release --quiet)
tb=$peers/tinybvh/target/release/peer-tinybvh
bin=$repo/target/release/trisect
native=""
if [ -f /usr/include/embree3/rtcore.h ]; then
  cc -O3 -march=native -o native/embree_bench native/embree_bench.c -lembree3 -lpthread -lm
  native=$peers/native/embree_bench
fi

# FlightHelmet's triangles in trisect's order, and its rays (raw f32 and text).
mkdir -p data/native/flighthelmet
[ -f data/native/flighthelmet/tris.f32 ] || $tb dump "$fh_gltf" data/native/flighthelmet >/dev/null
if [ ! -f data/flighthelmet.inc.rays ]; then
  $PY - <<'EOF'
import numpy as np
t = np.fromfile("data/native/flighthelmet/tris.f32", np.float32).reshape(-1, 3)
lo, hi = t.min(0), t.max(0)
rng = np.random.default_rng(20261224)
n = 1_000_000
o = lo + (hi - lo) * rng.random((n, 3))
d = rng.normal(size=(n, 3))
d /= np.linalg.norm(d, axis=1, keepdims=True)
r = np.hstack([o, d]).astype(np.float32)
r.tofile("data/native/flighthelmet/inc.f32")
np.savetxt("data/flighthelmet.inc.rays", r, fmt="%.9g")
EOF
fi
if [ ! -f data/native/flighthelmet/cam.f32 ]; then
  # 200×100 pinhole rays from in front of the helmet at its centre (native Embree reads them).
  $PY - <<'EOF'
import numpy as np
t = np.fromfile("data/native/flighthelmet/tris.f32", np.float32).reshape(-1, 3)
lo, hi = t.min(0), t.max(0)
c = (lo + hi) / 2
eye = c + np.array([0.0, 0.0, 2.5]) * (hi - lo).max()
f = (c - eye) / np.linalg.norm(c - eye)
r = np.cross(f, [0.0, 1.0, 0.0]); r /= np.linalg.norm(r)
u = np.cross(r, f)
ys, xs = np.mgrid[0:100, 0:200]
k = np.tan(np.radians(22.5))
d = f + ((xs + 0.5) / 100 - 1)[..., None] * k * r + (1 - (ys + 0.5) / 50)[..., None] * k * u
d = d.reshape(-1, 3) / np.linalg.norm(d.reshape(-1, 3), axis=1, keepdims=True)
np.hstack([np.broadcast_to(eye, d.shape), d]).astype(np.float32).tofile("data/native/flighthelmet/cam.f32")
EOF
fi
if [ ! -f data/native/flighthelmet/cam.embreex.i32 ]; then
  # embreex's hits, which native Embree's program compares its own with.
  PEERS_DIR=$peers $PY - <<'EOF'
import numpy as np, peer_bench
d = "data/native/flighthelmet/"
t = np.fromfile(d + "tris.f32", np.float32).reshape(-1, 3)
e = peer_bench.EmbreexRaw(t, np.arange(len(t), dtype=np.int32).reshape(-1, 3))
for name in ("inc", "cam"):
    r = np.fromfile(d + name + ".f32", np.float32).reshape(-1, 6)
    e.cast(np.ascontiguousarray(r[:, :3]), np.ascontiguousarray(r[:, 3:]), 1)[0].astype(np.int32).tofile(d + name + ".embreex.i32")
EOF
fi
if [ ! -f data/ico_1m3.inc.rays ]; then
  $PY - <<'EOF'
import numpy as np
r = np.fromfile("data/native/ico_1m3/inc.f32", np.float32).reshape(-1, 6)
np.savetxt("data/ico_1m3.inc.rays", r, fmt="%.9g")
EOF
fi

declare -A scene=([ico]=$peers/data/ico_1m3.glb [fh]=$fh_gltf)
declare -A rays=([ico]=$peers/data/ico_1m3.inc.rays [fh]=$peers/data/flighthelmet.inc.rays)
declare -A raw=([ico]=$peers/data/native/ico_1m3 [fh]=$peers/data/native/flighthelmet)
median() { sort -n | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}'; }

for s in ico fh; do
  echo "== $s"
  # Closest hit: trisect's cast phase (median of 5), one core and both.
  for t in 1 2; do
    pin=""; [ "$t" = 1 ] && pin="taskset -c 0"
    for i in 1 2 3 4 5; do
      $pin "$bin" cast "${scene[$s]}" --rays "${rays[$s]}" --threads $t --format summary 2>/dev/null |
        awk '/^cast_ms/ {print $2}'
    done | median > "$out/trisect.$s.cast.t$t"
    $pin "$tb" bench "${raw[$s]}" --variants cpp-bvh8 --threads $t --repeats 5 > "$out/tinybvh.$s.t$t.json"
    [ -n "$native" ] && $pin "$native" "${raw[$s]}" $t 5 medium > "$out/native.$s.t$t.json"
    e2e=""; [ "$t" = 2 ] && e2e="--scene ${scene[$s]} --rays-text ${rays[$s]}"
    PEERS_DIR=$peers $PY "$repo/tests/bench/embreex_raw.py" "${raw[$s]}" --threads $t --repeats 5 $e2e > "$out/embreex.$s.t$t.json"
  done
  # End to end, both cores: trisect reads the rays text, loads, builds, casts and writes JSONL;
  # tinybvh's e2e loads the same file, parses the same text, builds and casts (no output).
  hyperfine -N --warmup 1 --runs 5 --export-json "$out/e2e.$s.json" \
    -n trisect "$bin cast ${scene[$s]} --rays ${rays[$s]} --threads 2 --format jsonl" \
    -n tinybvh "$tb e2e ${scene[$s]} ${rays[$s]} --variant cpp-bvh8 --threads 2" >/dev/null
  /usr/bin/time -v "$bin" cast "${scene[$s]}" --rays "${rays[$s]}" --threads 2 --format jsonl \
    2> "$out/trisect.$s.time-v" >/dev/null
  /usr/bin/time -v "$tb" e2e "${scene[$s]}" "${rays[$s]}" --variant cpp-bvh8 --threads 2 \
    2> "$out/tinybvh.$s.time-v" >/dev/null
  if [ "${CALLGRIND:-}" = 1 ]; then
    mkdir -p "$out/cg.$s"
    head -n 100000 "${rays[$s]}" > "$out/cg.$s/rays.txt"
    cp "${raw[$s]}/tris.f32" "$out/cg.$s/"
    head -c $((100000 * 24)) "${raw[$s]}/inc.f32" > "$out/cg.$s/inc.f32"
    valgrind --tool=callgrind --callgrind-out-file="$out/cg.$s/trisect.out" --toggle-collect='*closest_group*' \
      "$bin" cast "${scene[$s]}" --rays "$out/cg.$s/rays.txt" --threads 1 --format summary >/dev/null 2>"$out/cg.$s/trisect.log"
    valgrind --tool=callgrind --callgrind-out-file="$out/cg.$s/tinybvh.out" --toggle-collect='*tbp_bvh8_intersect*' \
      "$tb" bench "$out/cg.$s" --variants cpp-bvh8 --threads 1 --repeats 1 >/dev/null 2>"$out/cg.$s/tinybvh.log"
  fi
done
# Open to first frame: the viewer headless at 200×60, from the command line.
hyperfine -N --warmup 1 --runs 10 --export-json "$out/open.json" \
  "$bin script ${scene[ico]} --size 200x60 --keys <dump> --format text" >/dev/null

$PY - "$out" <<'EOF'
import json, os, re, sys
d = sys.argv[1]
tris = {"ico": 1310720, "fh": 94722}
def rd(p):
    return open(os.path.join(d, p)).read()
def js(p):
    p = os.path.join(d, p)
    return json.loads(open(p).read().strip().splitlines()[-1]) if os.path.exists(p) and os.path.getsize(p) else None
def mrays(s, t):
    return {
        "trisect": 1e3 / float(rd(f"trisect.{s}.cast.t{t}")),
        "tinybvh": js(f"tinybvh.{s}.t{t}.json")["inc_mrays_per_s"],
        "native": (js(f"native.{s}.t{t}.json") or {}).get("inc_mrays_per_s"),
        "embreex": js(f"embreex.{s}.t{t}.json")["inc_mrays_per_s"],
    }
def e2e(s):
    r = {x["command"]: x["median"] for x in json.loads(rd(f"e2e.{s}.json"))["results"]}
    e = js(f"embreex.{s}.t2.json")
    return {"trisect": r["trisect"], "tinybvh": r["tinybvh"], "embreex": e["e2e_s"], "raw": e["raw_e2e_s"]}
def rss(p, s):
    kb = int(re.search(r"Maximum resident set size \(kbytes\): (\d+)", rd(p)).group(1))
    return kb * 1024 / tris[s]
f = lambda v, k=2: "–" if v is None else f"{v:.{k}f}"
eng = ["trisect", "native", "tinybvh", "embreex"]
print("| 1M incoherent rays | trisect | native Embree 3 | tinybvh BVH8_CPU | embreex |")
print("|---|---:|---:|---:|---:|")
for s, name in (("ico", "icosphere (1,310,720 triangles)"), ("fh", "FlightHelmet (94,722 triangles)")):
    for t in (1, 2):
        m = mrays(s, t)
        print(f"| {name}, closest hit, {t} thread{'s' if t > 1 else ''} (Mrays/s) | " + " | ".join(f(m[e]) for e in eng) + " |")
    e = e2e(s)
    print(f"| {name}, `cast --rays` end to end, 2 threads (s) | {e['trisect']:.2f} | – | {e['tinybvh']:.2f} | {e['embreex']:.2f} (raw arrays: {e['raw']:.2f}) |")
    print(f"| {name}, peak memory end to end (B/triangle) | {rss(f'trisect.{s}.time-v', s):.0f} | – | {rss(f'tinybvh.{s}.time-v', s):.0f} | – |")
o = json.loads(rd("open.json"))["results"][0]["median"]
print(f"| icosphere, open to first frame at 200×60 from the command line (s) | {o:.2f} | | | |")
for s in ("ico", "fh"):
    p = os.path.join(d, f"cg.{s}")
    if os.path.isdir(p):
        got = lambda n: int(re.search(r"Collected : (\d+)", open(os.path.join(p, n)).read()).group(1)) / 1e5
        print(f"| {s}: instructions per ray (callgrind, 100k rays, one thread) | {got('trisect.log'):.0f} | | {got('tinybvh.log'):.0f} | |")
EOF
