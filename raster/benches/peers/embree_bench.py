#!/usr/bin/env python3
"""Times embreex (Embree through Python) on exactly the rays of `benches/rays.rs`.

Run the Rust bench first: it writes the dragon's triangles, the rays and its own answers as
.npy files to $TMPDIR/shlight-rays/ (or pass that directory as the first argument). This
script builds an Embree scene from the same triangles, runs the same rays as occlusion and
closest-hit queries (median of repeats, single thread: embreex traces one ray at a time from
one Python call), prints rays/s, and compares the answers with ours.

    pip install embreex numpy
    python3 raster/benches/peers/embree_bench.py [DIR] [--repeats N]
"""

import argparse
import os
import sys
import tempfile
import time

import numpy as np
from peer_timing import timed
from embreex import rtcore_scene as rtcs
from embreex.mesh_construction import TriangleMesh


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("dir", nargs="?", default=os.path.join(tempfile.gettempdir(), "shlight-rays"))
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args()
    load = lambda name: np.load(os.path.join(args.dir, name))
    try:
        tris = load("triangles.npy")
        origins = np.ascontiguousarray(load("origins.npy"), dtype=np.float32)
        dirs = np.ascontiguousarray(load("dirs.npy"), dtype=np.float32)
        ours_occ = load("occluded.npy").astype(bool)
        ours_t = load("hit_t.npy")
        ours_tri = load("hit_tri.npy")
    except FileNotFoundError as e:
        sys.exit(f"{e}: run `cargo bench -p shlight-raster --bench rays` first")
    n = len(origins)
    print(f"{len(tris)} triangles, {n} rays from {args.dir}")

    t0 = time.perf_counter()
    scene = rtcs.EmbreeScene()
    TriangleMesh(scene, tris)
    # Embree builds lazily on the first query: trace one ray so the build is not timed below.
    scene.run(origins[:1], dirs[:1], query="OCCLUDED")
    print(f"embree scene built in {(time.perf_counter() - t0) * 1e3:.1f} ms")

    t_occ, occ = timed(lambda: scene.run(origins, dirs, query="OCCLUDED"), args.repeats)
    # embreex returns the geometry id (0) for an occluded ray and -1 otherwise.
    occ = np.asarray(occ) != -1
    t_hit, hit = timed(lambda: scene.run(origins, dirs, output=1), args.repeats)
    prim = np.asarray(hit["primID"])
    tfar = np.asarray(hit["tfar"])

    print(f"embreex occluded:    {n / t_occ / 1e6:7.3f} M rays/s (median of {args.repeats}: {t_occ * 1e3:.1f} ms)")
    print(f"embreex closest hit: {n / t_hit / 1e6:7.3f} M rays/s (median of {args.repeats}: {t_hit * 1e3:.1f} ms)")

    agree_occ = np.mean(occ == ours_occ) * 100
    print(f"occlusion agreement: {agree_occ:.4f} % ({np.sum(occ != ours_occ)} of {n} differ; "
          f"embree {occ.mean() * 100:.2f} % occluded, ours {ours_occ.mean() * 100:.2f} %)")
    e_hit = prim >= 0
    o_hit = ours_tri >= 0
    both = e_hit & o_hit
    same_tri = np.sum(prim[both] == ours_tri[both])
    rel = np.abs(tfar[both] - ours_t[both]) / np.maximum(np.abs(ours_t[both]), 1e-30)
    print(f"closest-hit agreement: hit/miss {np.mean(e_hit == o_hit) * 100:.4f} %, "
          f"same triangle {same_tri / max(both.sum(), 1) * 100:.4f} % of {both.sum()} common hits, "
          f"t within 1e-4 relative {np.mean(rel <= 1e-4) * 100:.4f} %")


if __name__ == "__main__":
    main()
