#!/usr/bin/env python3
"""Times Embree 4 (inside Open3D's RaycastingScene) on exactly the rays of `benches/rays.rs`.

A second Embree peer beside `embree_bench.py` (embreex, Embree 2.17): Open3D 0.20 bundles an
Embree 4 (its library names a SYCL device) and traces a tensor of rays with
`RaycastingScene.test_occlusions` / `cast_rays`, with a thread count per call. Run the Rust bench
first: it writes the dragon's triangles, the rays and its own answers as .npy files to
$TMPDIR/shlight-rays/ (or pass that directory as the first argument). The script builds the
scene from the same triangles, runs the same rays as occlusion and closest-hit queries with 1
and 2 threads (median of repeats), prints rays/s and compares the answers with ours.

    pip install open3d numpy
    python3 raster/benches/peers/open3d_bench.py [DIR] [--repeats N] [--threads 1,2]
"""

import argparse
import os
import sys
import tempfile
import time

import numpy as np
from peer_timing import timed

try:
    import open3d as o3d
except ImportError as e:
    sys.exit(f"{e}: pip install open3d")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("dir", nargs="?", default=os.path.join(tempfile.gettempdir(), "shlight-rays"))
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--threads", default="1,2")
    args = ap.parse_args()
    load = lambda name: np.load(os.path.join(args.dir, name))
    try:
        tris = np.ascontiguousarray(load("triangles.npy"), dtype=np.float32)
        origins = np.ascontiguousarray(load("origins.npy"), dtype=np.float32)
        dirs = np.ascontiguousarray(load("dirs.npy"), dtype=np.float32)
        ours_occ = load("occluded.npy").astype(bool)
        ours_tri = load("hit_tri.npy")
    except FileNotFoundError as e:
        sys.exit(f"{e}: run `cargo bench -p shlight-raster --bench rays` first")
    n = len(origins)
    print(f"open3d {o3d.__version__}: {len(tris)} triangles, {n} rays from {args.dir}")
    # One vertex per triangle corner, as the triangles were written: no welding, the same
    # triangles in the same order (so primitive ids are our triangle indices).
    vertices = o3d.core.Tensor(tris.reshape(-1, 3))
    faces = o3d.core.Tensor(np.arange(3 * len(tris), dtype=np.uint32).reshape(-1, 3))
    rays = o3d.core.Tensor(np.hstack([origins, dirs]))

    for threads in [int(t) for t in args.threads.split(",")]:
        t0 = time.perf_counter()
        scene = o3d.t.geometry.RaycastingScene(nthreads=threads)
        scene.add_triangles(vertices, faces)
        # The scene is committed on the first query: trace one ray so the build is not timed.
        scene.test_occlusions(rays[:1], nthreads=threads)
        print(f"{threads} thread(s): scene built in {(time.perf_counter() - t0) * 1e3:.1f} ms")
        t_occ, occ = timed(lambda: scene.test_occlusions(rays, nthreads=threads), args.repeats)
        t_hit, hit = timed(lambda: scene.cast_rays(rays, nthreads=threads), args.repeats)
        occ = occ.numpy().astype(bool)
        prim = hit["primitive_ids"].numpy().astype(np.int64)
        prim[prim == np.iinfo(np.uint32).max] = -1
        print(f"  occluded:    {n / t_occ / 1e6:7.3f} M rays/s (median of {args.repeats}: "
              f"{t_occ * 1e3:.1f} ms)")
        print(f"  closest hit: {n / t_hit / 1e6:7.3f} M rays/s (median of {args.repeats}: "
              f"{t_hit * 1e3:.1f} ms)")
        print(f"  occlusion agreement: {np.mean(occ == ours_occ) * 100:.4f} % "
              f"({np.sum(occ != ours_occ)} of {n} differ)")
        e_hit, o_hit = prim >= 0, ours_tri >= 0
        both = e_hit & o_hit
        print(f"  closest-hit agreement: hit/miss {np.mean(e_hit == o_hit) * 100:.4f} %, same "
              f"triangle {np.sum(prim[both] == ours_tri[both]) / max(both.sum(), 1) * 100:.4f} %")


if __name__ == "__main__":
    main()
