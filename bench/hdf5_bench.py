"""The paper's use case through HDF5: a time-dependent normal field read as a
viewer reads it, one whole time step, and one spatial subset across every step.

Writes T steps of N unit normals (float32, chunks of one step and C vectors)
three ways: uncompressed, through the normpack filter (max_error_deg), and
through ZFP in fixed-rate mode at the same bits per vector. Reports, for each,
the bytes stored, the bytes each read touches (the stored sizes of the chunks
it reads; of an uncompressed file, the bytes selected, which HDF5 reads
alone), the median time of the read (HDF5's chunk cache off; the file in
the page cache, so the time is HDF5's and the decoder's, not the disk's), and
the largest angle between a normal written and the direction read back.

ZFP goes through H5Z-ZFP (hdf5plugin.Zfp) when that filter is available to
h5py (Debian: hdf5-filter-plugin-zfp-serial). Without it, the same chunks,
shaped as H5Z-ZFP shapes them ((C, 3), padded by zfp to blocks of 4 x 4), go
through zfpy in memory: bytes are zfp's, time is decompression only. A second
zfp row gives the fewest bits a vector at which zfp's largest angle on this
field is within normpack's certified bound.

    PYTHONPATH=build/python /usr/bin/python3 bench/hdf5_bench.py [--steps 32] [--normals 200000]
        [--chunk 16384] [--max-error-deg 0.1] [--repeat 7] [--markdown]
"""

import argparse
import os
import statistics
import sys
import tempfile
import time

import h5py
import numpy as np

import normpack
import normpack.h5 as nh5

ZFP_ID = 32013


def field(steps, n):
    """A sphere's normals turning and rippling in time, along a spiral whose
    consecutive points are neighbours, as a mesh's vertex order mostly keeps
    them (examples/hdf5_time_series.c's field)."""
    i = np.arange(n, dtype=np.float64)
    z = 1 - 2 * (i + 0.5) / n
    r = np.sqrt(1 - z * z)
    out = np.empty((steps, n, 3), np.float32)
    for t in range(steps):
        phi = 1.8 * np.sqrt(n) * np.arccos(z) + 0.05 * t
        x, y = r * np.cos(phi), r * np.sin(phi)
        w = z + 0.1 * np.sin(0.3 * t + 4 * x)
        v = np.stack([x, y, w], axis=1)
        out[t] = v / np.linalg.norm(v, axis=1, keepdims=True)
    return out


def max_angle_deg(a, b):
    a = np.asarray(a, np.float64).reshape(-1, 3)
    b = np.asarray(b, np.float64).reshape(-1, 3)
    return float(np.degrees(np.arctan2(np.linalg.norm(np.cross(a, b), axis=1), np.einsum("ij,ij->i", a, b)).max()))


def median_time(fn, repeat):
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def hdf5_row(label, path, data, chunk, step_sel, subset_sel, repeat, filtered=True):
    steps, n, _ = data.shape
    with h5py.File(path, "r", rdcc_nbytes=0) as f:
        d = f["n"]
        stored = d.id.get_storage_size()
        sizes = {}
        for k in range(d.id.get_num_chunks()):
            info = d.id.get_chunk_info(k)
            sizes[info.chunk_offset] = info.size

        def touched(t_range, i_range):
            total = 0
            for t in t_range:
                for c0 in range(0, n, chunk):
                    if c0 < i_range.stop and c0 + chunk > i_range.start:
                        total += sizes[(t, c0, 0)]
            return total

        t0 = step_sel
        i0, i1 = subset_sel
        if filtered:
            step_bytes = touched(range(t0, t0 + 1), range(0, n))
            subset_bytes = touched(range(steps), range(i0, i1))
        else:  # HDF5 reads an unfiltered chunk's selected bytes only
            step_bytes = n * 3 * data.itemsize
            subset_bytes = steps * (i1 - i0) * 3 * data.itemsize
        step_time = median_time(lambda: d[t0], repeat)
        subset_time = median_time(lambda: d[:, i0:i1], repeat)
        back = d[...]
    return dict(label=label, stored=stored, step_bytes=step_bytes, step_time=step_time, subset_bytes=subset_bytes,
                subset_time=subset_time, angle=max_angle_deg(data, back))


def zfpy_row(label, data, chunk, rate, step_sel, subset_sel, repeat):
    import zfpy
    steps, n, _ = data.shape
    blobs = {}
    for t in range(steps):
        for c0 in range(0, n, chunk):
            block = np.ascontiguousarray(data[t, c0:c0 + chunk])
            blobs[(t, c0)] = zfpy.compress_numpy(block, rate=rate)

    def read(t_range, i_range):
        out = []
        for t in t_range:
            for c0 in range(0, n, chunk):
                if c0 < i_range.stop and c0 + chunk > i_range.start:
                    out.append(zfpy.decompress_numpy(blobs[(t, c0)]))
        return out

    t0 = step_sel
    i0, i1 = subset_sel
    nbytes = lambda keys: sum(len(blobs[k]) for k in keys)  # noqa: E731
    step_keys = [(t0, c0) for c0 in range(0, n, chunk)]
    subset_keys = [(t, c0) for t in range(steps) for c0 in range(0, n, chunk) if c0 < i1 and c0 + chunk > i0]
    back = np.concatenate([zfpy.decompress_numpy(blobs[(t, c0)]).reshape(-1, 3)
                           for t in range(steps) for c0 in range(0, n, chunk)])
    return dict(label=label, stored=sum(len(b) for b in blobs.values()), step_bytes=nbytes(step_keys),
                step_time=median_time(lambda: read(range(t0, t0 + 1), range(0, n)), repeat),
                subset_bytes=nbytes(subset_keys),
                subset_time=median_time(lambda: read(range(steps), range(i0, i1)), repeat),
                angle=max_angle_deg(data, back))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--steps", type=int, default=32)
    ap.add_argument("--normals", type=int, default=200000)
    ap.add_argument("--chunk", type=int, default=16384, help="vectors per chunk (chunks are 1 step x CHUNK x 3)")
    ap.add_argument("--subset", type=int, default=1000, help="vectors in the spatial subset read across all steps")
    ap.add_argument("--max-error-deg", type=float, default=0.1)
    ap.add_argument("--repeat", type=int, default=7)
    ap.add_argument("--markdown", action="store_true")
    ap.add_argument("--no-match", dest="match", action="store_false",
                    help="skip the search for the zfp rate that reaches normpack's bound")
    ap.add_argument("--dir", default=None, help="where to write the files (default: a temporary folder)")
    args = ap.parse_args()

    data = field(args.steps, args.normals)
    chunk = min(args.chunk, args.normals)
    step_sel = args.steps // 2
    i0 = args.normals // 3
    subset_sel = (i0, min(args.normals, i0 + args.subset))
    work = args.dir or tempfile.mkdtemp(prefix="normpack-h5bench-")
    rows = []

    plain = os.path.join(work, "plain.h5")
    with h5py.File(plain, "w") as f:
        f.create_dataset("n", data=data, chunks=(1, chunk, 3))
    rows.append(hdf5_row("uncompressed (chunked)", plain, data, chunk, step_sel, subset_sel, args.repeat,
                         filtered=False))

    packed = os.path.join(work, "normpack.h5")
    with h5py.File(packed, "w") as f:
        f.create_dataset("n", data=data, chunks=(1, chunk, 3), **nh5.NormPack(max_error_deg=args.max_error_deg))
        p = nh5.stored_parameters(f["n"])
    bits = p["bits"]
    rows.append(hdf5_row(f"normpack {p['codec']} (bound {p['bound_deg']:.4f} deg)", packed, data, chunk, step_sel,
                         subset_sel, args.repeat))

    # Equal bits per vector: zfp's (C, 3) chunk is coded in 4 x 4 blocks of 4
    # vectors, 16 values, so rate r costs 4r bits a vector; 1-D, 3r.
    if h5py.h5z.filter_avail(ZFP_ID):
        import hdf5plugin
        zpath = os.path.join(work, "zfp.h5")
        with h5py.File(zpath, "w") as f:
            f.create_dataset("n", data=data, chunks=(1, chunk, 3), **hdf5plugin.Zfp(rate=bits / 4))
        rows.append(hdf5_row(f"H5Z-ZFP fixed rate {bits / 4:g} ({bits} bits/vector)", zpath, data, chunk, step_sel,
                             subset_sel, args.repeat))
    else:
        rows.append(zfpy_row(f"zfp (C, 3) rate {bits / 4:g} ({bits} bits/vector), zfpy in memory*", data, chunk,
                             bits / 4, step_sel, subset_sel, args.repeat))
    # What zfp needs to reach normpack's certified bound on this field: the
    # fewest bits a vector (in steps of 2, rate + 0.5) at which its largest
    # angle over the whole file is within it (measured: zfp certifies none).
    if args.match:
        import zfpy
        target = p["bound_deg"]
        for vbits in range(bits + 1, 129, 2):
            rate = vbits / 4
            worst = 0.0
            for t in range(args.steps):
                for c0 in range(0, args.normals, chunk):
                    block = np.ascontiguousarray(data[t, c0:c0 + chunk])
                    worst = max(worst, max_angle_deg(block, zfpy.decompress_numpy(zfpy.compress_numpy(block, rate=rate))))
                if worst > target:
                    break
            if worst <= target:
                label = f"rate {rate:g} ({vbits} bits/vector: the fewest within normpack's bound)"
                if h5py.h5z.filter_avail(ZFP_ID):
                    import hdf5plugin
                    zpath = os.path.join(work, "zfp-matched.h5")
                    with h5py.File(zpath, "w") as f:
                        f.create_dataset("n", data=data, chunks=(1, chunk, 3), **hdf5plugin.Zfp(rate=rate))
                    rows.append(hdf5_row("H5Z-ZFP fixed " + label, zpath, data, chunk, step_sel, subset_sel,
                                         args.repeat))
                else:
                    rows.append(zfpy_row("zfp (C, 3) " + label + ", zfpy in memory*", data, chunk, rate, step_sel,
                                         subset_sel, args.repeat))
                break

    raw = data.nbytes
    print(f"{args.steps} steps x {args.normals} normals (float32, {raw / 1e6:.1f} MB), chunks 1 x {chunk} x 3; "
          f"one step = step {step_sel}; subset = vectors {subset_sel[0]}..{subset_sel[1] - 1} of every step; "
          f"median of {args.repeat}; normpack {normpack.__version__ if hasattr(normpack, '__version__') else ''}")
    head = ["", "stored MB", "ratio", "step: bytes read", "step: ms", "subset: bytes read", "subset: ms",
            "largest angle (deg)"]
    lines = []
    for r in rows:
        lines.append([r["label"], f"{r['stored'] / 1e6:.2f}", f"{raw / r['stored']:.2f}", f"{r['step_bytes']:,}",
                      f"{r['step_time'] * 1e3:.2f}", f"{r['subset_bytes']:,}", f"{r['subset_time'] * 1e3:.2f}",
                      f"{r['angle']:.4g}"])
    if args.markdown:
        print("| " + " | ".join(head) + " |")
        print("|" + "---|" * len(head))
        for line in lines:
            print("| " + " | ".join(line) + " |")
    else:
        widths = [max(len(str(x)) for x in col) for col in zip(head, *lines)]
        for line in [head] + lines:
            print("  ".join(str(x).ljust(w) for x, w in zip(line, widths)))
    if any("*" in r["label"] for r in rows):
        print("* no H5Z-ZFP filter available to h5py (Debian: hdf5-filter-plugin-zfp-serial): zfp on the same "
              "chunks in memory; its times are decompression only, without HDF5's reads", file=sys.stderr)


if __name__ == "__main__":
    main()
