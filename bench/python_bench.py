#!/usr/bin/env python3
"""Encode and decode through the Python package beside `normpack bench`'s C++
figures, in one run, on the same number of random unit normals, with the same
thread count and the best of the same repetitions (a benchmark: it measures,
it asserts nothing).

    PYTHONPATH=build/python /usr/bin/python3 bench/python_bench.py \\
        --normpack build/cli/normpack --counts 1000000 10000000 --bits 16 24

For each budget the C++ bench runs first (its figures in the `normpack bench`
columns, its own random normals); then, on this process's random normals of
the same distribution and count, each of its codecs (the paper's two,
normpack's best at these bits, octahedral) is timed both ways, rep by rep: the
library's span call on the buffers (`C++ call`, timed in C++) and the Python
call (float32 (N, 3) in, codes out, float32 (N, 3) out). `overhead` is the
Python call's time over the C++ call's, minus one. Codes of 16 bits and fewer
are uint16 in Python: their rows compare with the library's uint16 calls (the
ones the binding makes); a second row gives them with uint32 codes (encode's
out=), against the library's uint32 calls. Prints a Markdown table (docs/python.md keeps one).
"""

import argparse
import json
import platform
import subprocess
import time

import numpy as np

import normpack
from normpack import _normpack


def cpu_name():
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def best_time(reps, f):
    best = float("inf")
    for _ in range(reps):
        t0 = time.perf_counter()
        f()
        best = min(best, time.perf_counter() - t0)
    return best


def random_unit(n, seed=42):
    rng = np.random.default_rng(seed)
    v = rng.standard_normal((n, 3))
    v /= np.linalg.norm(v, axis=1, keepdims=True)
    return v.astype(np.float32)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--normpack", default="build/cli/normpack", help="the normpack tool (for `normpack bench`)")
    ap.add_argument("--counts", type=int, nargs="+", default=[1_000_000, 10_000_000])
    ap.add_argument("--bits", type=int, nargs="+", default=[16, 24])
    ap.add_argument("--threads", type=int, default=1, help="0: every core")
    ap.add_argument("--reps", type=int, default=5)
    ap.add_argument("--rounds", type=int, default=1,
                    help="whole runs (C++ then Python) to repeat, keeping each figure's best: on a shared "
                         "machine, a burst of another load then hits one round, not the table")
    args = ap.parse_args()

    normpack.set_batch_threads(args.threads)
    print("CPU: %s; %s threads; best of %d reps x %d rounds; Python %s, NumPy %s, normpack %s\n" % (
        cpu_name(), args.threads or "all", args.reps, args.rounds, platform.python_version(), np.__version__,
        normpack.__version__))
    print("| normals | codec | encode: `normpack bench` | C++ call | Python | overhead | "
          "decode: `normpack bench` | C++ call | Python | overhead |")
    print("|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|")
    for count in args.counts:
        v = random_unit(count)
        for bits in args.bits:
            best = {}  # row name -> its M/s figures, best of rounds
            for _ in range(args.rounds):
                for name, cells in measure(args, v, bits):
                    old = best.setdefault(name, cells)
                    best[name] = [max(a, b) for a, b in zip(old, cells)]
            for name, (be, ce, pe, bd, cd, pd) in best.items():
                print("| %d | %s | %.1f | %.1f | %.1f | %+.1f%% | %.1f | %.1f | %.1f | %+.1f%% |" % (
                    count, name, be, ce, pe, 100 * (ce / pe - 1), bd, cd, pd, 100 * (cd / pd - 1)), flush=True)


def pair(library, python, best, library_key, python_key):
    """Times the library's call (in C++) and the Python call, in the order
    library, Python, Python, library, keeping each one's best."""
    for key in (library_key, python_key, python_key, library_key):
        t = library() if key == library_key else python()
        best[key] = min(best[key], t)


def measure(args, v, bits):
    """One round: `normpack bench`, then each of its codecs in this process: the
    library's own span call on these buffers (timed in C++) and the Python call
    that wraps it, alternated rep by rep on one codec object, so that noise and
    the library's adaptive paths (some codecs switch to a nearest-point grid
    after 2^22 batch-encoded normals) fall on both alike."""
    count = len(v)
    out = subprocess.run([args.normpack, "bench", "--bits", str(bits), "--count", str(count), "--threads",
                          str(args.threads), "--reps", str(args.reps), "--json"],
                         check=True, capture_output=True, text=True).stdout
    for row in json.loads(out):
        name = row["codec"]
        if name.startswith(("meshoptimizer", "draco")):
            continue
        c = normpack.Codec(name)
        c.encode(v[:1024])  # lazy tables, as the C++ bench builds them before timing
        wide = np.empty(count, np.uint32)
        back = np.empty_like(v)
        best = {k: float("inf") for k in ("ce", "ce16", "cd", "cd16", "pe", "pd", "we", "wd")}
        narrow = np.empty(count, np.uint16) if bits <= 16 else None
        for _ in range(args.reps):
            # Each pair in the order C++, Python, Python, C++: the first call
            # after another runs on that one's cache and memory state, and the
            # pattern gives that to neither side alone.
            held = {}

            def encode():
                held["codes"] = c.encode(v)

            pair(lambda: _normpack._time_library_encode(c._c, v, narrow if bits <= 16 else wide),
                 lambda: best_time(1, encode), best, "ce16" if bits <= 16 else "ce", "pe")
            codes = held["codes"]
            pair(lambda: _normpack._time_library_decode(c._c, codes, back),
                 lambda: best_time(1, lambda: c.decode(codes, out=back)), best,
                 "cd16" if codes.dtype == np.uint16 else "cd", "pd")
            if bits <= 16:
                # uint32 codes (encode's out=): the library's call unstaged.
                pair(lambda: _normpack._time_library_encode(c._c, v, wide),
                     lambda: best_time(1, lambda: c.encode(v, out=wide)), best, "ce", "we")
                pair(lambda: _normpack._time_library_decode(c._c, wide, back),
                     lambda: best_time(1, lambda: c.decode(wide, out=back)), best, "cd", "wd")
        mps = {k: count / t / 1e6 for k, t in best.items()}
        # uint16 codes go through the library's uint16 calls: those, not the
        # uint32 ones, are the C++ calls the binding wraps.
        ce, cd = (mps["ce16"], mps["cd16"]) if bits <= 16 else (mps["ce"], mps["cd"])
        yield name, [row["encode_mps"], ce, mps["pe"], row["decode_mps"], cd, mps["pd"]]
        if bits <= 16:
            yield name + " (uint32 codes)", [row["encode_mps"], mps["ce"], mps["we"], row["decode_mps"], mps["cd"],
                                             mps["wd"]]


if __name__ == "__main__":
    main()
