#!/usr/bin/python3
"""Plots a CSV of bench/bench_vectors_zfp: per field, the largest angle, the
largest relative error |v - v'| / |v| and the mean angle against bits per
vector, for each method (normpack's certified bounds dotted beside its
measurements).

usage: /usr/bin/python3 bench/plot_vectors_zfp.py CSV [PNG]
       (PNG defaults to docs/figures/vectors_zfp.png; needs Debian's python3-matplotlib)
"""
import csv
import os
import sys

try:
    import matplotlib
except ImportError:
    sys.exit("Error: matplotlib is missing (Debian python3-matplotlib; run with /usr/bin/python3)")
matplotlib.use("Agg")  # no display: files only
import matplotlib.pyplot as plt  # noqa: E402

# (measured column, normpack's bound column, axis label)
PANELS = [
    ("max_angle_deg", "bound_angle_deg", "largest angle (degrees)"),
    ("max_rel_error", "bound_rel_error", "largest |v - v'| / |v|"),
    ("mean_angle_deg", None, "mean angle (degrees)"),  # where zfp's spatial model shows
]
STYLE = {
    ("normpack", "log: angle + rel magnitude"): ("tab:blue", "o"),
    ("normpack", "linear: abs error"): ("tab:green", "s"),
    ("normpack", "log: rel error"): ("tab:purple", "^"),
    ("zfp", "fixed-rate"): ("tab:red", "D"),
    ("zfp", "fixed-accuracy"): ("tab:orange", "v"),
}


def main():
    if len(sys.argv) not in (2, 3):
        sys.exit(__doc__)
    src = sys.argv[1]
    dst = sys.argv[2] if len(sys.argv) == 3 else os.path.join(
        os.path.dirname(os.path.abspath(__file__)), "..", "docs", "figures", "vectors_zfp.png")
    try:
        with open(src, newline="") as f:
            rows = list(csv.DictReader(f))
    except OSError as e:
        sys.exit(f"Error: cannot read {src}: {e.strerror}")
    need = {"field", "method", "mode", "bits_per_vector"} | {c for p in PANELS for c in p[:2] if c}
    if not rows or not need <= set(rows[0]):
        sys.exit(f"Error: {src} is not a bench_vectors_zfp CSV (it needs the columns {sorted(need)})")
    fields = list(dict.fromkeys(r["field"] for r in rows))
    fig, axes = plt.subplots(len(PANELS), len(fields), figsize=(4.6 * len(fields), 4.0 * len(PANELS)),
                             squeeze=False, sharex="col")
    for j, field in enumerate(fields):
        for i, (col, bound, label) in enumerate(PANELS):
            ax = axes[i][j]
            for (method, mode), (color, marker) in STYLE.items():
                pts = sorted(((float(r["bits_per_vector"]), r) for r in rows
                              if r["field"] == field and r["method"] == method and r["mode"] == mode),
                             key=lambda p: p[0])
                xy = [(b, float(r[col])) for b, r in pts if float(r[col]) > 0]
                if xy:
                    ax.plot(*zip(*xy), color=color, marker=marker, label=f"{method} {mode}")
                xb = [(b, float(r[bound])) for b, r in pts
                      if bound and r[bound] not in ("", None) and float(r[bound]) > 0]
                if xb:
                    ax.plot(*zip(*xb), color=color, linestyle=":", linewidth=1,
                            label=f"{method} {mode}: certified bound")
            ax.set_yscale("log")
            ax.grid(True, which="both", alpha=0.3)
            ax.set_ylabel(label)
            if i == len(PANELS) - 1:
                ax.set_xlabel("bits per vector")
            if i == 0:
                ax.set_title(field)
    handles, labels = axes[0][0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=4, fontsize="small", frameon=False)
    fig.suptitle("normpack VectorCodec and zfp at equal bits per vector")
    fig.tight_layout(rect=(0, 0.07, 1, 0.96))
    os.makedirs(os.path.dirname(os.path.abspath(dst)), exist_ok=True)
    fig.savefig(dst, dpi=110)
    print(f"wrote {dst}")


if __name__ == "__main__":
    main()
