#!/usr/bin/env python3
"""embreex (Embree through Python) on raw peer inputs: DIR/tris.f32 (F x 9 f32) and
DIR/inc.f32 (N x 6 f32). Prints one JSON line: build, closest hit (median of the repeats,
Mrays/s), raw_e2e_s = reading both raw files + build + cast (the arrays at hand), and, given
--scene and --rays-text, e2e_s = what a Python user would run on trisect's inputs: the glTF
through trimesh (world triangles, as peer_bench.py loads them), the rays text through
numpy.loadtxt, build, cast.

    python embreex_raw.py DIR --threads 1|2 [--repeats 5] [--scene F.glb --rays-text R.txt]

Run with the peers' venv; --threads 1 pins the process before Embree starts (as peer_bench.py
does, whose EmbreexRaw engine this reuses).
"""
import os
import sys
import time

peers = os.environ.get("PEERS_DIR", os.path.join(os.path.dirname(sys.executable), "..", ".."))
sys.path.insert(0, os.path.abspath(peers))
import peer_bench  # noqa: E402  (sets the affinity from --threads at import)
import numpy as np  # noqa: E402


def main():
    d = sys.argv[1]
    threads = int(sys.argv[sys.argv.index("--threads") + 1])
    repeats = int(sys.argv[sys.argv.index("--repeats") + 1]) if "--repeats" in sys.argv else 5
    t0 = time.perf_counter()
    tri = np.fromfile(os.path.join(d, "tris.f32"), np.float32).reshape(-1, 3, 3)
    inc = np.fromfile(os.path.join(d, "inc.f32"), np.float32).reshape(-1, 6)
    o, dirs = np.ascontiguousarray(inc[:, :3]), np.ascontiguousarray(inc[:, 3:])
    V = tri.reshape(-1, 3)
    F = np.arange(len(V), dtype=np.int32).reshape(-1, 3)
    t1 = time.perf_counter()
    eng = peer_bench.EmbreexRaw(V, F)
    eng.commit()
    t2 = time.perf_counter()
    eng.cast(o, dirs, threads)
    t3 = time.perf_counter()
    runs = []
    for _ in range(repeats):
        a = time.perf_counter()
        eng.cast(o, dirs, threads)
        runs.append(time.perf_counter() - a)
    med = sorted(runs)[len(runs) // 2]
    e2e = None
    if "--scene" in sys.argv:
        a = time.perf_counter()
        V2, F2, _ = peer_bench.load_trimesh(sys.argv[sys.argv.index("--scene") + 1])
        r = np.loadtxt(sys.argv[sys.argv.index("--rays-text") + 1], dtype=np.float32, ndmin=2)
        e = peer_bench.EmbreexRaw(V2, F2)
        e.commit()
        e.cast(np.ascontiguousarray(r[:, :3]), np.ascontiguousarray(r[:, 3:]), threads)
        e2e = time.perf_counter() - a
    print('{"engine": "embreex", "threads": %d, "triangles": %d, "rays": %d, "read_s": %.4f, "build_s": %.4f, '
          '"inc_median_s": %.4f, "inc_mrays_per_s": %.4f, "raw_e2e_s": %.4f, "e2e_s": %s}'
          % (threads, len(F), len(o), t1 - t0, t2 - t1, med, len(o) / med / 1e6, t3 - t0,
             "null" if e2e is None else "%.4f" % e2e))


main()
