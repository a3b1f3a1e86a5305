#!/usr/bin/env python3
"""Fills the (gitignored) tests/fuzz/corpus/<target>/ folders with seeds.

glb: the .glb files of ../shared/gltf-samples and scenes/ (up to 256 KiB each).
gltf: their .gltf files, with external buffers folded in as data: URIs so that the
      bytes alone (no folder) reach the triangles.
script, rays: small hand-written inputs.
"""

import base64
import json
import pathlib
import urllib.parse

HERE = pathlib.Path(__file__).resolve().parent
REPO = HERE.parent.parent
SOURCES = [REPO.parent / "shared" / "gltf-samples", REPO / "scenes", REPO / "tests" / "fixtures"]
LIMIT = 256 << 10


def out(target):
    d = HERE / "corpus" / target
    d.mkdir(parents=True, exist_ok=True)
    return d


def embed(path):
    doc = json.loads(path.read_bytes())
    for buf in doc.get("buffers", []):
        uri = buf.get("uri")
        if not uri or uri.startswith("data:"):
            continue
        src = path.parent / urllib.parse.unquote(uri)
        if src.is_file() and src.stat().st_size <= LIMIT:
            buf["uri"] = "data:application/octet-stream;base64," + base64.b64encode(src.read_bytes()).decode()
    return json.dumps(doc).encode()


def main():
    n = {"glb": 0, "gltf": 0}
    for root in SOURCES:
        if not root.is_dir():
            continue
        for p in sorted(root.rglob("*")):
            if p.suffix == ".glb" and p.stat().st_size <= LIMIT:
                (out("glb") / f"{n['glb']:04}-{p.name}").write_bytes(p.read_bytes())
                n["glb"] += 1
            elif p.suffix == ".gltf":
                try:
                    data = embed(p)
                except (ValueError, UnicodeDecodeError):
                    data = p.read_bytes()
                if len(data) <= LIMIT:
                    (out("gltf") / f"{n['gltf']:04}-{p.name}").write_bytes(data)
                    n["gltf"] += 1
    scripts = [
        ":ray 0,-3,2 4,4,1<Enter><dump>",
        "# comment\nmm<S-Up><C-c><A-x><F5><lt><gt><minus><C-->",
        "<tick><tick:30><resize:80x24><Space><BackTab><S-Tab>w....<Esc>",
        ":tri 0/0/0/0<Enter>:cam 0,0,10 0,0,0 60<Enter>",
    ]
    for i, s in enumerate(scripts):
        (out("script") / f"{i}.txt").write_text(s)
    rays = [
        "0 -3 2 4 4 1\n",
        "# header\n0,0,5, 0,0,-1 # note\n\n1e-20 1e20 -0 0 0 -1e-300\n",
        "0.5 0.5 3 -0 -0 -1\n3 0.25 0.25 -1 0 0\n0 0 0 1 1 1\n",
        "0.5 0.5 0.5 1e308 1e308 1e308\n-0.5 -0.5 -0.5 5e-324 0 0\n",
    ]
    for i, r in enumerate(rays):
        (out("rays") / f"{i}.txt").write_text(r)
    print(f"seeds: {n['glb']} glb, {n['gltf']} gltf, {len(scripts)} scripts, {len(rays)} rays files")


if __name__ == "__main__":
    main()
