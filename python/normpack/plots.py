"""Plots of normpack's codecs that a person can read: every figure has axes with
units, tick labels, a legend and a title, and is drawn by matplotlib on its Agg
canvas (headless; pyplot and its global state are never used).

Each ``*_figure`` function returns a :class:`matplotlib.figure.Figure` (and,
given ``path``, also writes it as PNG, or in the format the suffix names). The
command line makes the same figures::

    python3 -m normpack.plots frontier -o frontier.png       # certified bound over the floor, 8 to 32 bits
    python3 -m normpack.plots codes --codec barycentric --base octahedron --bits 6,8,10 -o codes.png
    python3 -m normpack.plots errormap --bits 12 -o errormap.png   # worst error per direction, per method
    python3 -m normpack.plots histogram --bits 12 -o histogram.png # the distribution of the error, per method

The frontier's comparison lines (the paper's two methods, spherical Fibonacci,
plain and precise octahedral) are certified offline and committed as data in
:mod:`normpack._frontier_lines` (``python3 -m normpack.plots recompute-lines``
writes it again; docs/bounds.md says how each line is certified and why the
octahedral lines need no hull). Nothing here runs a certification unless asked.
Not thread-safe (matplotlib figures are not); figures are independent.
"""

import argparse
import math
import os
import sys

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

import normpack

from . import _frontier_lines, _normpack

__all__ = [
    "fejes_toth_floor", "frontier_data", "frontier_figure", "code_points", "codes_figure", "error_map",
    "error_map_figure", "angular_errors", "histogram_figure", "recompute_lines", "COMPARISON_LINES",
]

#: The frontier's lines beside normpack's own two, in drawing order: key in
#: ``frontier_data()["lines"]`` -> legend label.
COMPARISON_LINES = {
    "barycentric": "paper: barycentric (best base tried)",
    "subdivision": "paper: subdivision (best base tried; the method stops at 24 bits)",
    "fibonacci": "spherical Fibonacci (code set's bound*)",
    "octahedral": "octahedral (meshoptimizer, Draco; code set's bound*)",
    "octahedral-precise": "octahedral, precise encoder (dashed: the same codes, so the same bound*)",
}
_OWN_LINES = {"table-free": "normpack, table-free", "table": "normpack, with a table"}
_COLOURS = {
    "table-free": "#1f4fd8", "table": "#1a9850", "barycentric": "#8c510a", "subdivision": "#d8b365",
    "fibonacci": "#d62728", "octahedral-precise": "#ff8c00", "octahedral": "#7b3294",
}
_MARKERS = {"table-free": "o", "table": "s", "barycentric": "^", "subdivision": "v", "fibonacci": "D",
            "octahedral-precise": "P", "octahedral": "X"}


def _colour(codec):
    """A codec's colour in every figure: its family's frontier line's."""
    own = {"dense-barycentric": "table-free", "geodesic": "table", "table": "table"}
    return _COLOURS.get(own.get(codec.method, codec.method), "#444444")


def fejes_toth_floor(bits):
    """Fejes Toth's lower bound (radians) on the covering radius of any 2**bits
    directions: no codec of that many codes can certify less. The same formula
    as the library's fejes_toth_bound (src/geometry/covering.cpp)."""
    n = float(2 ** int(bits))
    w = n * math.pi / (6.0 * (n - 2.0))
    return math.acos(max(-1.0, min(1.0, math.cos(w) / math.sin(w) / math.sqrt(3.0))))


def _new_figure(width, height):
    fig = Figure(figsize=(width, height), dpi=100, layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def _save(fig, path):
    if path is not None:
        fig.savefig(path, dpi=fig.dpi, bbox_inches="tight")
    return fig


# ---- the frontier -----------------------------------------------------------------


def frontier_data(lo=8, hi=32):
    """Every line of the frontier plot, budget by budget: ``{"bits": [...],
    "floor_rad": [...], "lines": {key: [(bits, base, bound_rad), ...]}}``, keys
    ``table-free``, ``table`` (normpack's compiled frontier, :func:`normpack.best`)
    and those of :data:`COMPARISON_LINES` (the committed certified data). Every
    bound is certified; a line lacks a budget only where its method has no codec
    there (subdivision above 24 bits). O(bits); builds no codec."""
    lines = {"table-free": [], "table": []}
    for b in range(lo, hi + 1):
        for key, free in (("table-free", True), ("table", False)):
            # The compiled row itself: normpack.best would also build the codec
            # (seconds at 32 bits), which the plot does not need.
            c = _normpack.best_codec(b, free)
            lines[key].append((b, "%s %s" % (c["method"], c["base"]), c["error_bound"]))
    for key in COMPARISON_LINES:
        lines[key] = [row for row in _frontier_lines.LINES[key] if lo <= row[0] <= hi]
    bits = list(range(lo, hi + 1))
    return {"bits": bits, "floor_rad": [fejes_toth_floor(b) for b in bits], "lines": lines}


def frontier_figure(path=None, data=None):
    """The certified bound of each codec family against the code size, 8 to 32
    bits: above, over Fejes Toth's floor (1.0: no set of that many codes can do
    better); below, in degrees (log scale)."""
    data = data or frontier_data()
    floor = dict(zip(data["bits"], data["floor_rad"]))
    fig = _new_figure(11, 10)
    ax, deg = fig.subplots(2, 1, sharex=True, gridspec_kw={"height_ratios": [3, 2]})
    ax.axhline(1.0, color="black", linewidth=1.2, label="Fejes Toth's floor (no codec can go below)")
    deg.plot(data["bits"], [math.degrees(f) for f in data["floor_rad"]], color="black", linewidth=1.2,
             label="Fejes Toth's floor")
    labels = dict(_OWN_LINES, **COMPARISON_LINES)
    for key in list(_OWN_LINES) + list(COMPARISON_LINES):
        rows = data["lines"][key]
        style = dict(color=_COLOURS[key], marker=_MARKERS[key], markersize=5, linewidth=1.6, label=labels[key])
        if key == "octahedral-precise":  # drawn over the plain one, which it equals
            style.update(linestyle=(0, (4, 3)), linewidth=1.4, markersize=3)
        ax.plot([r[0] for r in rows], [r[2] / floor[r[0]] for r in rows], **style)
        deg.plot([r[0] for r in rows], [math.degrees(r[2]) for r in rows], **dict(style, markersize=3))
    ax.set_xlim(data["bits"][0] - 0.5, data["bits"][-1] + 0.5)
    deg.set_xticks(data["bits"])
    ax.set_ylim(0.95, None)
    for a in (ax, deg):
        a.grid(True, color="#dddddd")
        a.tick_params(labelbottom=True)
    deg.set_yscale("log")
    ax.set_xlabel("code size (bits per normal)")
    deg.set_xlabel("code size (bits per normal)")
    ax.set_ylabel("certified maximum error / Fejes Toth's floor (ratio)")
    deg.set_ylabel("certified maximum error (degrees, log scale)")
    ax.set_title("Certified bound over Fejes Toth's floor, %d to %d bits (lower is better)"
                 % (data["bits"][0], data["bits"][-1]))
    deg.set_title("The same bounds in degrees", fontsize=10)
    ax.legend(loc="upper right", fontsize=9, framealpha=0.95)
    deg.legend(loc="upper right", fontsize=7, ncol=2, framealpha=0.95)
    fig.text(0.01, -0.045, "Every point is a certified bound (docs/bounds.md). * The code set's bound, which a nearest "
             "encoder reaches: these methods' own encoders\nare not nearest and err more (plain octahedral rounding, "
             "measured: 0.94 deg at 16 bits against 0.64). Octahedral codes leave the top bit\nof an odd budget "
             "unused, hence their steps.", fontsize=8, color="#444444")
    return _save(fig, path)


# ---- code points (the paper's Figure 13) -----------------------------------------


def _codec(codec, base=None, bits=None):
    """`codec`: a Codec, a method, or "method:base" (the budget from `bits`)."""
    if isinstance(codec, normpack.Codec):
        return codec
    method, _, named_base = codec.partition(":")
    return normpack.Codec(method, named_base or base or "", int(bits))


def code_points(codec):
    """The distinct directions of every valid code of `codec` (float64, (n, 3));
    O(2**bits). Refuses more than 2**20 codes (a plot of them would be a grey
    ball)."""
    if codec.bits > 20:
        raise ValueError("code_points: %s has 2**%d codes; plot 20 bits or fewer" % (codec, codec.bits))
    # Codes the codec cannot produce decode to (0, 0, 0) with report=True.
    back, _ = codec.decode(np.arange(2 ** codec.bits, dtype=np.uint32), dtype=np.float64, report=True)
    return np.unique(back[np.linalg.norm(back, axis=1) > 0.5], axis=0)


def _view_basis(view):
    v = np.asarray(view, dtype=float)
    v /= np.linalg.norm(v)
    up = np.array([0.0, 0.0, 1.0]) if abs(v[2]) < 0.9 else np.array([0.0, 1.0, 0.0])
    e1 = np.cross(up, v)
    e1 /= np.linalg.norm(e1)
    return v, e1, np.cross(v, e1)


def codes_figure(codec, base=None, bits=(6, 8, 10), path=None, view=(1.0, 0.6, 0.45)):
    """The code points of `codec` (a method name, with `base`) at each budget
    of `bits`, on the hemisphere seen from `view` (orthographic projection;
    points on the far side are left out), as the paper's Figure 13."""
    bits = [int(b) for b in bits]
    fig = _new_figure(4.2 * len(bits), 4.8)
    v, e1, e2 = _view_basis(view)
    t = np.linspace(0, 2 * np.pi, 361)
    for k, b in enumerate(bits):
        c = _codec(codec, base, b)
        p = code_points(c)
        front = p @ v > 0
        ax = fig.add_subplot(1, len(bits), k + 1)
        ax.plot(np.cos(t), np.sin(t), color="#888888", linewidth=0.8, label="sphere outline")
        size = max(0.3, min(12.0, 3000.0 / max(1, front.sum())))
        ax.scatter(p[front] @ e1, p[front] @ e2, s=size, color="#1f4fd8", linewidths=0,
                   label="%d code points (front half)" % front.sum())
        ax.set_aspect("equal")
        ax.set_xlim(-1.08, 1.08)
        ax.set_ylim(-1.08, 1.25)
        ax.set_xlabel("x' (orthographic, unit sphere)")
        ax.set_ylabel("y' (orthographic, unit sphere)")
        ax.set_title("%s\n%d bits, bound %.3g deg" % (c.name, b, c.error_bound_deg), fontsize=10)
        ax.legend(loc="upper center", fontsize=7, ncol=2, frameon=False)
    fig.suptitle("Where the codes lie: %s at %s bits (view from (%.2g, %.2g, %.2g))"
                 % (c.method + (" on " + c.base if c.base else ""), ", ".join(map(str, bits)), *view))
    return _save(fig, path)


# ---- error maps and distributions ------------------------------------------------


def _angles(a, b):
    cross = np.linalg.norm(np.cross(a, b), axis=-1)
    return np.degrees(np.arctan2(cross, np.einsum("...i,...i->...", a, b)))


def error_map(codec, width=240, height=120, samples=4, seed=1):
    """The worst measured error (degrees) of `codec`'s own encoder in each cell
    of a grid of `height` x `width` cells of equal area (uniform in longitude
    and in sin(latitude)), from samples x samples jittered directions per cell,
    each encoded and decoded to its exact direction. Returns (lon_edges,
    lat_edges, worst) in radians, radians, degrees. O(width height samples^2)."""
    rng = np.random.default_rng(seed)
    m = samples
    ix, iy = np.meshgrid(np.arange(width * m), np.arange(height * m))
    u = (ix + rng.random(ix.shape)) / (width * m)
    w = (iy + rng.random(iy.shape)) / (height * m)
    lon = -np.pi + 2 * np.pi * u
    z = -1 + 2 * w
    r = np.sqrt(np.maximum(0.0, 1 - z * z))
    d = np.stack([r * np.cos(lon), r * np.sin(lon), z], axis=-1)
    back = codec.decode(codec.encode(d), dtype=np.float64)
    err = _angles(d, back)
    worst = err.reshape(height, m, width, m).max(axis=(1, 3))
    lon_edges = np.linspace(-np.pi, np.pi, width + 1)
    lat_edges = np.arcsin(np.linspace(-1, 1, height + 1))
    return lon_edges, lat_edges, worst


def _method_codecs(bits):
    """One codec per family at `bits`: normpack's best table-free, the paper's
    two methods on the base best for each there, and the comparison codecs."""
    out = [normpack.best(bits, table_free=True)]
    for key in COMPARISON_LINES:
        rows = [r for r in _frontier_lines.LINES[key] if r[0] == bits]
        if rows:
            out.append(normpack.Codec(key, rows[0][1], bits))
    return out


def error_map_figure(bits=12, path=None, codecs=None, width=240, height=120, samples=4):
    """Worst error of each direction over the sphere (Mollweide, equal-area),
    one panel per codec (default: every family at `bits`), one colour scale in
    degrees for all panels (its top: the largest worst error among them)."""
    codecs = codecs or _method_codecs(bits)
    maps = [error_map(c, width, height, samples) for c in codecs]
    vmax = max(float(m[2].max()) for m in maps)
    cols = 2
    rows = (len(codecs) + cols - 1) // cols
    fig = _new_figure(12, 3.9 * rows + 1.0)
    mesh = None
    for k, (c, (lon, lat, worst)) in enumerate(zip(codecs, maps)):
        ax = fig.add_subplot(rows, cols, k + 1, projection="mollweide")
        mesh = ax.pcolormesh(lon, lat, worst, cmap="viridis", vmin=0, vmax=vmax, shading="flat", rasterized=True)
        # A method whose encoder is not nearest has the code set's bound only.
        bound = "certified bound" if c.bound_covers_encoder else "code set's bound (its encoder is not nearest)"
        ax.set_title("%s\nmeasured max %.3g deg, %s %.3g deg" % (c.name, worst.max(), bound, c.error_bound_deg),
                     fontsize=9)
        ax.set_xlabel("longitude (meridians every 30 degrees)", fontsize=8)
        ax.set_ylabel("latitude (degrees)", fontsize=8)
        ax.tick_params(labelsize=6)
        ax.set_xticklabels([])  # the meridians every 30 degrees; their labels would cover the map
        ax.grid(True, color="white", alpha=0.3, linewidth=0.5)
    bar = fig.colorbar(mesh, ax=fig.axes, orientation="horizontal", fraction=0.04, shrink=0.7)
    bar.set_label("worst angular error in the cell (degrees)")
    fig.suptitle("Where each codec errs at %d bits: worst error of each direction (Mollweide equal-area; "
                 "%d x %d samples a cell)" % (bits, samples, samples))
    return _save(fig, path)


def angular_errors(codec, n=200_000, seed=2):
    """Errors (degrees) of `codec`'s own encoder on `n` directions uniform on
    the sphere (seeded), each to its code's exact direction."""
    rng = np.random.default_rng(seed)
    d = rng.normal(size=(n, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    return _angles(d, codec.decode(codec.encode(d), dtype=np.float64))


def histogram_figure(bits=12, path=None, codecs=None, n=200_000):
    """The distribution of the angular error over uniform directions, one
    step histogram per codec (default: every family at `bits`), each with its
    certified bound as a dashed line of its colour."""
    codecs = codecs or _method_codecs(bits)
    errs = [angular_errors(c, n) for c in codecs]
    top = max(max(float(e.max()) for e in errs), max(c.error_bound_deg for c in codecs))
    edges = np.linspace(0, top * 1.02, 120)
    fig = _new_figure(11, 6)
    ax = fig.add_subplot()
    for c, e in zip(codecs, errs):
        col = _colour(c)
        ax.hist(e, bins=edges, histtype="step", linewidth=1.5, color=col, density=True,
                label="%s: mean %.3g, max %.3g deg" % (c.name, e.mean(), e.max()))
        ax.axvline(c.error_bound_deg, color=col, linestyle="--", linewidth=1)
    ax.set_xlabel("angular error (degrees); dashed: each codec's certified bound")
    ax.set_ylabel("probability density (1 / degree)")
    ax.set_title("Angular error of each codec's own encoder at %d bits, %d uniform directions" % (bits, n))
    ax.grid(True, color="#eeeeee")
    ax.legend(fontsize=8)
    return _save(fig, path)


# ---- the committed comparison lines --------------------------------------------------


def _layout_d(faces, bits):
    """The barycentric codec's frequency at `bits` (geometry/refine.cpp's
    barycentric_layout_for_bits): None where the base does not fit."""
    fb = 0 if faces <= 1 else (faces - 1).bit_length()
    return None if bits < fb + 2 or bits > 32 else (1 << ((bits - fb) // 2)) - 1


_SUBDIVISION_MAX_BITS = 24  # make_subdivision_codec's kMaxBits (src/codecs/paper/subdivision_codec.cpp)


def _subdivision_level(faces, bits):
    """The subdivision codec's level at `bits` (geometry/refine.cpp's
    subdivision_level_for_bits): the largest s with 4^s F / 2 + 2 <= 2^bits."""
    if (faces >> 1) + 2 > 2 ** bits:
        return None
    s = 0
    while ((faces << (2 * s + 2)) >> 1) + 2 <= 2 ** bits:
        s += 1
    return s


def recompute_lines(bases, lo=8, hi=32, full_to=22, keep=2, fibonacci_to=22, only=None, log=sys.stderr):
    """Certifies every comparison line again through the library (each value
    a codec's own error_bound; minutes to tens of minutes) and returns the rows
    of :mod:`normpack._frontier_lines`. `bases`: the catalogue's base names
    with their face counts, [(name, faces)]. The paper's methods on every base
    up to `full_to` bits, above it on the `keep` best bases of each of the
    last two budgets to `full_to`;
    Fibonacci through its code set's hull (the library's, Qhull) up to
    `fibonacci_to` bits and by :func:`normpack.fibonacci_bound.certify_fibonacci`
    above; both octahedral methods as the dense barycentric lattice of the
    octahedron (their code set exactly, docs/bounds.md) at every budget.
    `only`: the keys to recompute, at budgets `lo` to `hi` (every other row is
    copied from the committed data)."""
    import time
    from . import fibonacci_bound
    only = set(only or COMPARISON_LINES)
    lines = {k: [r for r in _frontier_lines.LINES[k] if k not in only or not lo <= r[0] <= hi]
             for k in COMPARISON_LINES}
    cache = {}

    def bound(method, base, b, key):
        if key not in cache:
            t0 = time.time()
            try:
                cache[key] = normpack.Codec(method, base, b).error_bound
            except ValueError:
                cache[key] = None
            if time.time() - t0 > 5:
                print("  %s:%s:%d %.1f s" % (method, base, b, time.time() - t0), file=log, flush=True)
        return cache[key]

    faces = dict(bases)
    for method in [m for m in ("barycentric", "subdivision") if m in only]:
        ranked = []
        for b in range(lo, hi + 1):
            names = [n for n, _ in bases] if b <= full_to else ranked
            found = []
            for name in names:
                level = (_layout_d if method == "barycentric" else _subdivision_level)(faces[name], b)
                # The cache is by level, so a budget the codec refuses must be
                # refused here (subdivision holds a table of every vertex: 24 bits at most).
                if level is None or (method == "subdivision" and b > _SUBDIVISION_MAX_BITS):
                    continue
                key = (method, name, level)
                e = bound(method, name, b, key)
                if e is not None:
                    found.append((e, name))
            found.sort()
            if b <= full_to:
                # The best bases alternate between even and odd budgets (each
                # base's frequency steps every other bit): keep the best of the
                # last two full budgets.
                ranked = [n for _, n in found[:keep]] + [n for n in ranked[:keep] if n not in
                                                       [m for _, m in found[:keep]]]
            if found:
                lines[method].append((b, found[0][1], found[0][0]))
            print("%s %d bits: %s" % (method, b, found[0] if found else "-"), file=log, flush=True)
    for b in range(lo, hi + 1):
        if "fibonacci" in only:
            e = (normpack.Codec("fibonacci", "", b).error_bound if b <= fibonacci_to
                 else fibonacci_bound.certify_fibonacci(b)["error_bound"])
            lines["fibonacci"].append((b, "", e))
        even = 2 * (b // 2)
        for key in ("octahedral-precise", "octahedral"):
            if key in only:
                lines[key].append((b, "", bound("dense-barycentric", "octahedron", even, ("oct", even))))
        print("comparison %d bits done" % b, file=log, flush=True)
    return {k: sorted(rows) for k, rows in lines.items()}


def _write_lines(lines, path, command):
    out = ['"""Certified comparison lines of the frontier plot (normpack.plots), generated by\n',
           "``%s``; do not edit by hand.\n" % command,
           "python/tests/test_plots.py re-certifies a sample of these rows. Each row: (bits, base, bound in\n",
           'radians), the bound a codec\'s own error_bound (docs/bounds.md says which codec for each line)."""\n\n',
           "LINES = {\n"]
    for key, rows in lines.items():
        out.append("    %r: [\n" % key)
        out.extend("        (%d, %r, %r),\n" % r for r in rows)
        out.append("    ],\n")
    out.append("}\n")
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        f.write("".join(out))
    os.replace(tmp, path)


# ---- command line ------------------------------------------------------------------


def _bits_list(text):
    try:
        return [int(t) for t in text.split(",") if t]
    except ValueError:
        raise argparse.ArgumentTypeError("--bits: expected comma-separated integers such as 6,8,10, got %r" % text)


def main(argv=None):
    p = argparse.ArgumentParser(prog="python3 -m normpack.plots", description=__doc__.split("\n\n")[0])
    sub = p.add_subparsers(dest="what", required=True)
    f = sub.add_parser("frontier", help="certified bound over Fejes Toth's floor, 8 to 32 bits")
    f.add_argument("--from", dest="lo", type=int, default=8)
    f.add_argument("--to", dest="hi", type=int, default=32)
    c = sub.add_parser("codes", help="a codec's code points on the sphere at a few budgets (Figure 13)")
    c.add_argument("--codec", required=True, help="a method (with --base where it takes one) or method:base")
    c.add_argument("--base", default=None)
    c.add_argument("--bits", type=_bits_list, default=[6, 8, 10])
    for name, what in (("errormap", "worst error of each direction, per method (Mollweide)"),
                       ("histogram", "distribution of the angular error, per method")):
        e = sub.add_parser(name, help=what)
        e.add_argument("--bits", type=int, default=12)
    r = sub.add_parser("recompute-lines", help="certify the frontier's comparison lines again (slow)")
    r.add_argument("--normpack", default="normpack", help="the normpack tool, for its catalogue of bases")
    r.add_argument("--full-to", type=int, default=22)
    r.add_argument("--keep", type=int, default=2)
    r.add_argument("--fibonacci-to", type=int, default=22)
    r.add_argument("--only", default=None, help="comma-separated lines to recompute (default: all)")
    r.add_argument("--from", dest="lo", type=int, default=8, help="first budget to recompute")
    r.add_argument("--to", dest="hi", type=int, default=32, help="last budget to recompute")
    for s in (f, c, sub.choices["errormap"], sub.choices["histogram"]):
        s.add_argument("-o", "--output", required=True, help="image file to write (PNG unless the suffix says)")
    r.add_argument("-o", "--output", default=os.path.join(os.path.dirname(os.path.abspath(__file__)),
                                                          "_frontier_lines.py"))
    a = p.parse_args(argv)
    try:
        if a.what == "frontier":
            frontier_figure(a.output, frontier_data(a.lo, a.hi))
        elif a.what == "codes":
            codes_figure(a.codec, a.base, a.bits, a.output)
        elif a.what == "errormap":
            error_map_figure(a.bits, a.output)
        elif a.what == "histogram":
            histogram_figure(a.bits, a.output)
        else:
            import json
            import subprocess
            cat = json.loads(subprocess.run([a.normpack, "polyhedra", "--json"], check=True, capture_output=True,
                                            text=True).stdout)
            bases = [(e["name"], int(e["F"])) for e in cat]
            only = a.only.split(",") if a.only else None
            lines = recompute_lines(bases, a.lo, a.hi, full_to=a.full_to, keep=a.keep, fibonacci_to=a.fibonacci_to,
                                    only=only)
            _write_lines(lines, a.output, "python3 -m normpack.plots recompute-lines --full-to %d --keep %d "
                         "--fibonacci-to %d --from %d --to %d" % (a.full_to, a.keep, a.fibonacci_to, a.lo, a.hi)
                         + (" --only " + a.only if a.only else ""))
    except (ValueError, OSError) as e:
        print("Error: %s" % e, file=sys.stderr)
        return 2
    print(a.output)
    return 0


if __name__ == "__main__":
    sys.exit(main())
