#!/usr/bin/env python3
"""embreex (Embree through Python) on raw peer inputs: DIR/tris.f32 (F x 9 f32) and
DIR/inc.f32 (N x 6 f32). Prints one JSON line: build, closest hit (median of the repeats,
Mrays/s) and e2e_s = reading both files + build + cast, as a Python user with the arrays at
hand would run it (no glTF, no rays text: in embreex's favour).

    python embreex_raw.py DIR --threads 1|2 [--repeats 5]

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
    print('{"engine": "embreex", "threads": %d, "triangles": %d, "rays": %d, "read_s": %.4f, "build_s": %.4f, '
          '"inc_median_s": %.4f, "inc_mrays_per_s": %.4f, "e2e_s": %.4f}'
          % (threads, len(F), len(o), t1 - t0, t2 - t1, med, len(o) / med / 1e6, t3 - t0))


main()
