#!/usr/bin/env python3
"""Smoke test of bench/bench_vectors_zfp.cpp (CTest vectors_zfp_smoke).

Runs the benchmark at a tiny size and reads back what it wrote: every row
(field x budget x method) is in both the CSV and the Markdown table, each
normpack row's measured errors are within the certified bounds printed
beside them (and nothing non-zero decoded to zero, nor zero to non-zero),
normpack stays within its budget and zfp's fixed rate spends it.

usage: check_vectors_zfp.py BENCH MESH WORKDIR   (exit 77: skipped)
"""
import csv
import os
import subprocess
import sys

BUDGETS = [24, 40]
FIELDS = ["ABC flow", "turbulence", "bunny normals x area"]
METHODS = [
    ("normpack", "log: angle + rel magnitude"),
    ("normpack", "linear: abs error"),
    ("normpack", "log: rel error"),
    ("zfp", "fixed-rate"),
    ("zfp", "fixed-accuracy"),
]
# (measured column, bound column) pairs that normpack certifies.
BOUNDED = [
    ("max_angle_deg", "bound_angle_deg"),
    ("max_abs_error", "bound_abs_error"),
    ("max_rel_magnitude", "bound_rel_magnitude"),
    ("max_rel_error", "bound_rel_error"),
]


def main():
    if len(sys.argv) != 4:
        print(__doc__)
        return 1
    bench, mesh, work = sys.argv[1:]
    if not os.path.isfile(mesh):
        print(f"SKIPPED: the bunny mesh {mesh} is missing (the shared data folder ../shared/data)")
        return 77
    os.makedirs(work, exist_ok=True)
    out_csv = os.path.join(work, "vectors_zfp.csv")
    if os.path.exists(out_csv):
        os.remove(out_csv)
    cmd = [bench, "--n", "8", "--modes", "20", "--reps", "1", "--table-free", "--mesh", mesh, "--csv", out_csv,
           "--budgets", ",".join(map(str, BUDGETS))]
    run = subprocess.run(cmd, capture_output=True, text=True)
    sys.stderr.write(run.stderr)
    if run.returncode != 0:
        print(f"FAIL: {' '.join(cmd)} exited {run.returncode}")
        return 1
    failures = []
    with open(out_csv, newline="") as f:
        rows = list(csv.DictReader(f))
    table = [line for line in run.stdout.splitlines() if line.startswith("| ") and not line.startswith("| field")]
    want = [(fld, b, m, mode) for fld in FIELDS for b in BUDGETS for m, mode in METHODS]
    got = [(r["field"], int(r["budget"]), r["method"], r["mode"]) for r in rows]
    for w in want:
        if got.count(w) != 1:
            failures.append(f"CSV: {got.count(w)} rows for {w}, want 1")
    for fld in FIELDS:
        for m, mode in METHODS:
            md = [line for line in table if line.startswith(f"| {fld} | {m} {mode} |")]
            if len(md) != len(BUDGETS):
                failures.append(f"table: {len(md)} rows for {fld} / {m} {mode}, want {len(BUDGETS)}")
    if len(rows) != len(want) or len(table) != len(want):
        failures.append(f"{len(rows)} CSV rows and {len(table)} table rows, want {len(want)} each")
    for r in rows:
        where = f"{r['field']} / {r['method']} {r['mode']} at {r['budget']} bits"
        bits, budget = float(r["bits_per_vector"]), int(r["budget"])
        if r["method"] == "normpack":
            if bits > budget:
                failures.append(f"{where}: {bits} bits over the budget")
            for measured, bound in BOUNDED:
                if r[bound] == "":
                    if bound in ("bound_angle_deg", "bound_abs_error"):
                        failures.append(f"{where}: no {bound}")
                    continue
                if not float(r[measured]) <= float(r[bound]):
                    failures.append(f"{where}: {measured} {r[measured]} exceeds its certified {bound} {r[bound]}")
            if r["zeroed"] != "0" or r["zeros_not_kept"] != "0":
                failures.append(f"{where}: {r['zeroed']} vectors decoded to zero, "
                                f"{r['zeros_not_kept']} zero vectors decoded to non-zero")
        elif r["mode"] == "fixed-rate" and abs(bits - budget) > 1:
            failures.append(f"{where}: zfp fixed rate spent {bits} bits per vector")
        for speed in ("encode_mvps", "decode_mvps"):
            if not float(r[speed]) > 0:
                failures.append(f"{where}: {speed} {r[speed]}")
    if failures:
        print("FAIL:\n  " + "\n  ".join(failures))
        return 1
    print(f"OK: {len(rows)} rows; every normpack measurement within its certified bound")
    return 0


if __name__ == "__main__":
    sys.exit(main())
