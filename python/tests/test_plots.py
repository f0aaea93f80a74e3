# normpack.plots: every figure is written and readable (axes labels, legend,
# title: read from the matplotlib Figure objects, not from pixels), and the
# frontier's data is what it claims: every comparison line over its whole range,
# every value at or above Fejes Toth's floor, and equal to the certified bound
# of the codec it names where the tests can afford to certify it again.
import math
import os
import subprocess
import sys

import pytest

pytest.importorskip("matplotlib", reason="matplotlib is missing: install Debian's python3-matplotlib "
                                         "(scripts/setup.sh) to test normpack.plots")

import normpack  # noqa: E402
from normpack import plots  # noqa: E402
from normpack import _frontier_lines  # noqa: E402

# The budgets each comparison line must cover. Subdivision stops at 24 bits
# because the method does (its codec refuses more: a table of every vertex).
RANGES = {"barycentric": (8, 32), "subdivision": (8, 24), "fibonacci": (8, 32), "octahedral-precise": (8, 32),
          "octahedral": (8, 32)}
PNG = b"\x89PNG\r\n\x1a\n"


def png_size(path):
    with open(path, "rb") as f:
        head = f.read(24)
    assert head[:8] == PNG, path
    return int.from_bytes(head[16:20], "big"), int.from_bytes(head[20:24], "big")


def texts(fig):
    """Every label, title and legend entry of a figure."""
    out = [t.get_text() for t in fig.texts]
    if fig._suptitle is not None:
        out.append(fig._suptitle.get_text())
    for ax in fig.axes:
        out += [ax.get_title(), ax.get_xlabel(), ax.get_ylabel()]
        if ax.get_legend():
            out += [t.get_text() for t in ax.get_legend().get_texts()]
    return out


def assert_readable(ax, legend=True):
    assert ax.get_xlabel() and ax.get_ylabel() and ax.get_title(), (ax.get_xlabel(), ax.get_ylabel(), ax.get_title())
    assert ax.get_xticks().size >= 2 and ax.get_yticks().size >= 2
    if legend:
        assert ax.get_legend() is not None and ax.get_legend().get_texts()


# ---- the frontier's data ---------------------------------------------------------


def test_every_comparison_line_covers_its_whole_range():
    # Fails if any line stopped at 12 bits, or anywhere short of its range.
    assert set(_frontier_lines.LINES) == set(plots.COMPARISON_LINES)
    for key, (lo, hi) in RANGES.items():
        bits = [r[0] for r in _frontier_lines.LINES[key]]
        assert bits == list(range(lo, hi + 1)), (key, bits)
    data = plots.frontier_data()
    assert data["bits"] == list(range(8, 33))
    for key in ("table-free", "table"):
        assert [r[0] for r in data["lines"][key]] == data["bits"]


def test_every_value_is_at_or_above_the_floor():
    data = plots.frontier_data()
    for key, rows in data["lines"].items():
        for b, base, e in rows:
            assert math.isfinite(e) and e >= plots.fejes_toth_floor(b), (key, b, base, e)
    # the library's floor (docs/bounds.md's table: 0.492225 degrees at 16 bits, 0.030764 at 24)
    assert math.degrees(plots.fejes_toth_floor(16)) == pytest.approx(0.492225, abs=1e-6)
    assert math.degrees(plots.fejes_toth_floor(24)) == pytest.approx(0.030764, abs=1e-6)


def test_normpack_lines_are_the_compiled_frontier():
    data = plots.frontier_data()
    for key, free in (("table-free", True), ("table", False)):
        for b, name, e in data["lines"][key]:
            if b in (8, 13, 16, 21):  # building a codec costs seconds at 32 bits
                c = normpack.best(b, table_free=free)
                assert e == c.error_bound and name == "%s %s" % (c.method, c.base)


def row(key, b):
    (r,) = [r for r in _frontier_lines.LINES[key] if r[0] == b]
    return r


@pytest.mark.parametrize("b", range(8, 17))
def test_octahedral_rows_are_their_code_sets_hull_bound(b):
    # Up to 16 bits the hull of every octahedral code (Qhull, Theorem 1) is
    # cheap: the committed value, from the octahedron's dense lattice, must be
    # that very bound, for both encoders (they share the code set).
    hull = normpack.Codec("octahedral", "", b).error_bound
    assert normpack.Codec("octahedral-precise", "", b).error_bound == hull
    for key in ("octahedral", "octahedral-precise"):
        assert row(key, b)[2] == pytest.approx(hull, rel=1e-12), (key, b)


@pytest.mark.parametrize("b", [18, 20, 21, 24])
def test_octahedral_rows_are_the_octahedron_lattice(b):
    # docs/bounds.md: the octahedral codes are the lattice points of the
    # octahedron at frequency s = 2^(floor(b/2)-1) - 1, the dense-barycentric
    # codec's at the even budget, and the paper's barycentric codec's at 2 floor(b/2) + 1.
    e = row("octahedral", b)[2]
    assert e == normpack.Codec("dense-barycentric", "octahedron", 2 * (b // 2)).error_bound
    assert e == normpack.Codec("barycentric", "octahedron", 2 * (b // 2) + 1).error_bound
    assert normpack.Codec("dense-barycentric", "octahedron", 2 * (b // 2)).unique_normals == \
        normpack.Codec("octahedral", "", b).unique_normals


@pytest.mark.parametrize("b", range(8, 15))
def test_fibonacci_rows_are_the_hull_bound(b):
    assert row("fibonacci", b)[2] == normpack.Codec("fibonacci", "", b).error_bound


@pytest.mark.parametrize("key", ["barycentric", "subdivision"])
@pytest.mark.parametrize("b", [9, 12])
def test_paper_rows_are_the_best_base(key, b):
    # The row names the best base at that budget: its codec gives the row's
    # bound, and no catalogue base does better.
    bits, base, e = row(key, b)
    assert normpack.Codec(key, base, b).error_bound == e
    for other in ("tetrahedron", "octahedron", "icosahedron", "dodecahedron", "covering-34", "covering-65"):
        try:
            assert normpack.Codec(key, other, b).error_bound >= e, (key, other, b)
        except ValueError:
            pass  # that base does not fit the budget


@pytest.mark.parametrize("key", ["barycentric", "subdivision"])
def test_paper_rows_above_the_fast_range(key):
    # One row from the top of each paper line, re-certified (a second or so).
    b = 22 if key == "subdivision" else 26
    bits, base, e = row(key, b)
    assert normpack.Codec(key, base, b).error_bound == e


# ---- the figures -------------------------------------------------------------------


def test_frontier_figure_is_readable_and_draws_every_line_to_32(tmp_path):
    path = tmp_path / "frontier.png"
    fig = plots.frontier_figure(str(path))
    w, h = png_size(path)
    assert w >= 800 and h >= 400
    ax, deg = fig.axes
    assert_readable(ax)
    assert_readable(deg)
    assert "bits" in ax.get_xlabel() and "floor" in ax.get_ylabel() and "degrees" in deg.get_ylabel()
    legend = [t.get_text() for t in ax.get_legend().get_texts()]
    drawn = {line.get_label(): line for line in ax.get_lines()}
    labels = dict(plots.COMPARISON_LINES, **{"table-free": "normpack, table-free", "table": "normpack, with a table"})
    for key, label in labels.items():
        assert label in legend, label
        x = list(drawn[label].get_xdata())
        lo, hi = RANGES.get(key, (8, 32))
        assert x == list(range(lo, hi + 1)), (key, x)
        assert min(drawn[label].get_ydata()) >= 1.0


def test_codes_figure(tmp_path):
    path = tmp_path / "codes.png"
    fig = plots.codes_figure("barycentric", "octahedron", [6, 8, 10], str(path))
    assert png_size(path)[0] >= 800
    assert len(fig.axes) == 3
    for ax, b in zip(fig.axes, (6, 8, 10)):
        assert_readable(ax)
        assert "%d bits" % b in ax.get_title()
    n = len(plots.code_points(normpack.Codec("barycentric", "octahedron", 8)))
    assert n == normpack.Codec("barycentric", "octahedron", 8).unique_normals


def test_codes_figure_by_full_name():
    fig = plots.codes_figure("dense-barycentric:covering-34", bits=[10])
    assert "dense-barycentric:covering-34:10" in fig.axes[0].get_title()


def test_error_map_figure(tmp_path):
    path = tmp_path / "errormap.png"
    fig = plots.error_map_figure(10, str(path), width=48, height=24, samples=2)
    assert png_size(path)[0] >= 800
    maps = [ax for ax in fig.axes if ax.name == "mollweide"]
    assert len(maps) == len(plots._method_codecs(10)) >= 5
    for ax in maps:
        assert_readable(ax, legend=False)
    bar = [ax for ax in fig.axes if ax.name != "mollweide"]
    assert len(bar) == 1 and "degrees" in bar[0].get_xlabel()


def test_error_map_finds_the_worst_error_and_stays_under_the_bound():
    c = normpack.Codec("dense-barycentric", "octahedron", 10)
    lon, lat, worst = plots.error_map(c, 40, 20, 3)
    assert worst.shape == (20, 40) and len(lon) == 41 and len(lat) == 21
    # nearest-point encoder: within the bound; and the sampling sees most of it
    assert worst.max() <= c.error_bound_deg + 1e-9
    assert worst.max() >= 0.8 * c.error_bound_deg
    assert worst.min() >= 0


def test_histogram_figure(tmp_path):
    path = tmp_path / "hist.png"
    fig = plots.histogram_figure(10, str(path), n=20_000)
    (ax,) = fig.axes
    assert_readable(ax)
    assert "degrees" in ax.get_xlabel()
    assert len(ax.get_legend().get_texts()) == len(plots._method_codecs(10))


def test_command_line(tmp_path):
    env = dict(os.environ, PYTHONDONTWRITEBYTECODE="1")
    out = tmp_path / "f.png"
    r = subprocess.run([sys.executable, "-m", "normpack.plots", "frontier", "-o", str(out)], capture_output=True,
                       text=True, env=env)
    assert r.returncode == 0, r.stderr
    assert png_size(out)[0] >= 800
    r = subprocess.run([sys.executable, "-m", "normpack.plots", "codes", "--codec", "nope", "--bits", "8", "-o",
                        str(tmp_path / "c.png")], capture_output=True, text=True, env=env)
    assert r.returncode == 2 and r.stderr.startswith("Error: ") and "nope" in r.stderr, r.stderr


# ---- the Fibonacci certificate past the hull's reach ---------------------------------


def fibonacci_bound():
    pytest.importorskip("scipy.spatial", reason="scipy is missing: install Debian's python3-scipy "
                                                "(scripts/setup.sh) to test normpack.fibonacci_bound")
    from normpack import fibonacci_bound as fb
    return fb


@pytest.mark.parametrize("b", [14, 16, 18])
def test_fibonacci_certificate_is_the_hull_bound(b):
    # Where the polar caps hold the worst facet, the certificate finds the
    # very facet the hull of every code does, and rounds it up the same way.
    fb = fibonacci_bound()
    r = fb.certify_fibonacci(b)
    hull = normpack.Codec("fibonacci", "", b).error_bound
    assert r["error_bound"] == pytest.approx(hull, rel=1e-13)
    assert r["band"] < r["north"]


@pytest.mark.parametrize("b", [10, 12])
def test_fibonacci_certificate_is_never_below_the_hull_bound(b):
    fb = fibonacci_bound()
    assert fb.certify_fibonacci(b)["error_bound"] >= normpack.Codec("fibonacci", "", b).error_bound * (1 - 1e-13)


def test_fibonacci_rows_past_the_hull_are_the_certificate():
    fb = fibonacci_bound()
    for b in (23, 32):
        assert row("fibonacci", b)[2] == fb.certify_fibonacci(b)["error_bound"], b
    # and they fall as the hull rows do: about half every two bits
    for b in range(16, 31):
        ratio = row("fibonacci", b)[2] / row("fibonacci", b + 2)[2]
        assert 1.99 < ratio < 2.01, (b, ratio)


def test_fibonacci_band_is_a_lattice_covering_radius():
    # At the equator of a large budget the frozen metric is the sphere's own:
    # the band's bound sits between the hexagonal lattice's covering radius
    # for the codes' density (no lattice covers better) and 1.3 times it.
    fb = fibonacci_bound()
    n = 2 ** 24
    band, _ = fb.band_bound(24, 0.9, eps=1e-4)
    hexagonal = math.sqrt(2 * (4 * math.pi / n) / (3 * math.sqrt(3)))
    assert hexagonal <= band <= 1.3 * hexagonal


def test_fibonacci_cap_refuses_a_window_too_small():
    # The rim check: a window that does not reach below z_c cannot certify the cap.
    fb = fibonacci_bound()
    import numpy as np
    c = normpack.Codec("fibonacci", "", 12)
    pts = c.decode(np.arange(200, dtype=np.uint32), dtype=np.float64)
    z_c = float(pts[-1, 2])  # the window's last row is at z_c itself
    with pytest.raises(ValueError, match="rim"):
        fb.cap_bound(pts, z_c)
