import concurrent.futures
import math
import pickle

import numpy as np
import pytest

import normpack
from helpers import adversarial, angles, random_unit


def test_codec_by_parts_and_by_name():
    a = normpack.Codec("dense-barycentric", "covering-130", 24)
    b = normpack.Codec("dense-barycentric:covering-130:24")
    assert a.name == b.name == "dense-barycentric:covering-130:24"
    assert (a.method, a.base, a.bits) == ("dense-barycentric", "covering-130", 24)
    assert a == b and hash(a) == hash(b)
    assert a.error_bound == b.error_bound > 0
    assert a.error_bound_deg == pytest.approx(math.degrees(a.error_bound), rel=1e-15)
    assert 0 < a.float_allowance < 1e-5
    assert 1 << 23 < a.unique_normals <= 1 << 24
    assert a.code_dtype == np.uint32
    o = normpack.Codec("octahedral:16")
    assert (o.method, o.base, o.bits, o.code_dtype) == ("octahedral", "", 16, np.uint16)
    assert normpack.Codec("octahedral", "", 16) == o == normpack.Codec("octahedral", 16)


@pytest.mark.parametrize("args, words", [
    (("no-such-method", "covering-34", 16), "no-such-method"),
    (("barycentric", "no-such-base", 16), "no-such-base"),
    (("barycentric", "covering-34", 99), "99"),
    (("barycentric:covering-34",), "method:base:bits"),
    (("barycentric:covering-34:x",), "method:base:bits"),
])
def test_bad_codec_names_raise_value_error_naming_them(args, words):
    with pytest.raises(ValueError, match=words):
        normpack.Codec(*args)


def test_best_and_for_max_error():
    c = normpack.for_max_error(0.1)
    assert c.error_bound_deg <= 0.1
    # The fewest bits: one bit fewer cannot reach 0.1 degrees.
    assert normpack.best(c.bits - 1).error_bound_deg > 0.1
    assert normpack.best(c.bits).error_bound <= c.error_bound
    t = normpack.best(16, table_free=True)
    assert t.bits == 16 and t.error_bound >= normpack.best(16).error_bound
    assert normpack.for_max_error(1.0, table_free=True).error_bound_deg <= 1.0
    with pytest.raises(ValueError, match=r"\[8, 32\]"):
        normpack.best(7)
    with pytest.raises(ValueError, match="positive"):
        normpack.for_max_error(0)
    with pytest.raises(ValueError, match="32 bits"):
        normpack.for_max_error(1e-9)


def test_methods_listed():
    names = [m[0] for m in normpack.methods()]
    assert "barycentric" in names and "subdivision" in names and "octahedral" in names


def every_codec():
    """One codec of every registered method at 16 bits: on the icosahedron for
    methods that take a base polyhedron (as `normpack bench --all` does), the
    stored table on its one base."""
    bases = {"table": "lattice-115"}
    return [normpack.Codec(name, bases.get(name, "icosahedron") if takes_base else "", 16)
            for name, takes_base, _ in normpack.methods()]


@pytest.mark.parametrize("codec", every_codec(), ids=lambda c: c.name)
def test_every_codec_round_trips_within_bound(codec):
    v = np.concatenate([random_unit(20000, seed=3), adversarial()])
    codes = codec.encode(v)
    assert codes.dtype == codec.code_dtype and codes.shape == (len(v),)
    # The batch call gives the one-vector call's codes (the float64 path runs
    # one vector at a time, in double, on the same float32 values).
    assert np.array_equal(codec.encode(v.astype(np.float64)), codes)
    back = codec.decode(codes)
    assert back.dtype == np.float32 and back.shape == v.shape
    exact = codec.decode(codes, dtype=np.float64)
    # The float decode is the exact direction rounded: within the allowance.
    assert angles(back, exact).max() <= codec.float_allowance
    err = angles(v, back).max()
    if codec.bound_covers_encoder:
        assert err <= codec.error_bound + codec.float_allowance
        assert angles(v, exact).max() <= codec.error_bound + 1e-12
    else:
        # A published encoder that is not nearest (docs/methods.md): its
        # error_bound is its code set's, which its own encoder may exceed
        # (`normpack table3` measures by how much); only sanity here.
        assert err < 4 * codec.error_bound


@pytest.mark.parametrize("name", ["subdivision:covering-17:16", "barycentric:covering-34:16"])
def test_paper_methods_exhaustive_at_16_bits(name):
    c = normpack.Codec(name)
    all_codes = np.arange(1 << 16, dtype=np.uint32)
    valid = np.array([c.is_valid(k) for k in range(1 << 16)])
    codes = all_codes[valid].astype(np.uint16)
    exact = c.decode(codes, dtype=np.float64)
    back = c.decode(codes)
    assert np.allclose(np.linalg.norm(exact, axis=1), 1, atol=1e-12)
    assert angles(back, exact).max() <= c.float_allowance
    # Every code's own direction, and its float decode, encode to that
    # direction again (duplicated directions may take another code).
    for v in (exact, back):
        again = c.decode(c.encode(v), dtype=np.float64)
        assert angles(again, exact).max() <= 1e-6
        assert angles(v, again).max() <= c.error_bound + c.float_allowance
    if not valid.all():
        with pytest.raises(normpack.InvalidCodeError):
            c.decode(all_codes[~valid][:10])


def test_acceptance_for_max_error_round_trip():
    c = normpack.for_max_error(0.1)
    v = np.concatenate([random_unit(200000, seed=9), adversarial()])
    back = c.decode(c.encode(v))
    assert angles(v, back).max() <= c.error_bound + c.float_allowance
    assert np.degrees(angles(v, back).max()) <= 0.1 + math.degrees(c.float_allowance)


@pytest.mark.parametrize("name", ["barycentric:covering-34:24", "dense-barycentric:covering-34:16"])
def test_strided_and_float64_inputs_give_the_contiguous_codes(name):
    c = normpack.Codec(name)
    v = random_unit(100001, seed=5)
    ref = c.encode(v)
    # A field of an interleaved vertex buffer, read in place.
    buf = np.zeros((len(v), 8), dtype=np.float32)
    buf[:, 3:6] = v
    assert np.array_equal(c.encode(buf[:, 3:6]), ref)
    # Reversed, Fortran-ordered, and leading axes that do not collapse.
    assert np.array_equal(c.encode(v[::-1]), ref[::-1])
    assert np.array_equal(c.encode(np.asfortranarray(v)), ref)
    grid = v[:100000].reshape(200, 500, 3)
    assert np.array_equal(c.encode(grid[::2, ::3]), ref[:100000].reshape(200, 500)[::2, ::3])
    assert c.encode(grid).shape == (200, 500)
    # Misaligned (offset by one byte) float32 data.
    raw = np.zeros(len(v) * 12 + 1, dtype=np.uint8)
    mis = np.ndarray((len(v), 3), dtype=np.float32, buffer=raw.data, offset=1)
    mis[:] = v
    assert np.array_equal(c.encode(mis), ref)
    # float64 is encoded in double precision: each code the one-vector call's,
    # and its direction within the bound of the double input.
    d = random_unit(50000, seed=6, dtype=np.float64)
    codes = c.encode(d)
    assert angles(d, c.decode(codes, dtype=np.float64)).max() <= c.error_bound + 1e-12
    assert np.array_equal(c.encode(np.ascontiguousarray(d[::-1])), codes[::-1])
    # A 0-d leading shape: one vector.
    assert c.encode(v[0]).shape == () and c.encode(v[0]) == ref[0]
    assert c.encode(np.zeros((0, 3), np.float32)).shape == (0,)


def test_encode_out_is_written_in_place():
    c = normpack.Codec("dense-barycentric:covering-34:16")
    v = random_unit(100000, seed=8)
    ref = c.encode(v)
    out16 = np.empty(len(v), np.uint16)
    assert c.encode(v, out=out16) is out16 and np.array_equal(out16, ref)
    out32 = np.empty(len(v), np.uint32)
    assert c.encode(v[::-1], out=out32) is out32 and np.array_equal(out32, ref[::-1])
    with pytest.raises(ValueError, match=r"shape \(100000,\) of uint16 or uint32, got shape \(5,\)"):
        c.encode(v, out=np.empty(5, np.uint16))
    with pytest.raises(ValueError, match=r"of uint32, got shape \(100000,\) of uint16"):
        normpack.Codec("barycentric:covering-34:24").encode(v, out=out16)
    with pytest.raises(ValueError, match="C-contiguous"):
        c.encode(v[:50000], out=out32[::2])


def test_decode_out_is_honoured_without_a_copy():
    c = normpack.Codec("barycentric:covering-34:24")
    v = random_unit(70000, seed=7)
    codes = c.encode(v)
    ref = c.decode(codes)
    out = np.empty_like(v)
    got = c.decode(codes, out=out)
    assert got is out and np.array_equal(out, ref)
    # Into the normal field of an interleaved vertex buffer, in place.
    vb = np.zeros((len(v), 8), dtype=np.float32)
    view = vb[:, 3:6]
    assert c.decode(codes, out=view) is view
    assert np.array_equal(vb[:, 3:6], ref) and not vb[:, :3].any() and not vb[:, 6:].any()
    # Fortran-ordered out, uint16 and strided codes, float64 out.
    f = np.asfortranarray(np.empty_like(v))
    assert np.array_equal(c.decode(codes, out=f), ref)
    assert np.array_equal(c.decode(codes[::-1]), ref[::-1])
    o = normpack.Codec("octahedral:16")
    c16 = o.encode(v)
    assert np.array_equal(o.decode(c16.astype(np.uint32)), o.decode(c16))
    assert np.array_equal(o.decode(c16.astype(np.int64)), o.decode(c16))
    out64 = np.empty(v.shape, np.float64)
    assert c.decode(codes, out=out64) is out64
    assert angles(out64, ref).max() <= c.float_allowance


@pytest.mark.parametrize("bad, words", [
    (np.empty((10, 4), np.float32), r"shape \(10, 3\), got shape \(10, 4\)"),
    (np.empty((9, 3), np.float32), r"shape \(10, 3\), got shape \(9, 3\)"),
    (np.empty((10, 3), np.float16), r"float32 or float64 array of shape \(10, 3\)"),
    ([[0.0] * 3] * 10, r"NumPy array of shape \(10, 3\)"),
])
def test_decode_bad_out_names_what_was_expected(bad, words):
    with pytest.raises(ValueError, match=words):
        normpack.Codec("octahedral:16").decode(np.zeros(10, np.uint16), out=bad)


def test_decode_out_of_another_dtype_than_asked_raises():
    with pytest.raises(ValueError, match="float64 but dtype=float32"):
        normpack.Codec("octahedral:16").decode(np.zeros(10, np.uint16), out=np.empty((10, 3)), dtype=np.float32)


def test_decode_read_only_out_raises():
    c = normpack.Codec("octahedral:16")
    out = np.empty((4, 3), np.float32)
    out.setflags(write=False)
    with pytest.raises(ValueError, match="read-only"):
        c.decode(np.zeros(4, np.uint16), out=out)


@pytest.mark.parametrize("bad", [np.zeros((5, 2), np.float32), np.zeros((5,), np.float32),
                                 np.zeros((5, 3), np.int32), np.zeros((5, 3), np.float16),
                                 np.zeros((5, 3), np.complex64)])
def test_encode_wrong_shape_or_dtype_names_what_was_expected(bad):
    with pytest.raises(ValueError, match=r"shape \(\.\.\., 3\) of float32 or float64, got shape"):
        normpack.Codec("octahedral:16").encode(bad)


def test_decode_non_integer_codes_raise():
    with pytest.raises(ValueError, match="integer codes"):
        normpack.Codec("octahedral:16").decode(np.zeros(4, np.float32))


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_invalid_vectors_are_reported_never_guessed(dtype):
    c = normpack.Codec("barycentric:covering-34:20")
    v = random_unit(100000, seed=11, dtype=dtype)
    bad = {70001: [0, 0, 0], 70002: [np.nan, 1, 0], 99999: [np.inf, 0, 0], 80000: [1, -np.inf, 0]}
    for i, row in bad.items():
        v[i] = row
    with pytest.raises(normpack.InvalidVectorError, match=r"4 input vectors .* index \(70001,\)") as e:
        c.encode(v)
    assert e.value.report.invalid_count == 4 and e.value.report.first_invalid == 70001
    codes, rep = c.encode(v, report=True)
    assert (rep.invalid_count, rep.first_invalid, rep.first_invalid_index, rep.ok) == (4, 70001, (70001,), False)
    assert all(codes[i] == 0 for i in bad)
    good = np.delete(np.arange(len(v)), list(bad))
    assert np.array_equal(codes[good], c.encode(v[good]))
    # In a 2-d batch, the first index is a tuple.
    grid = random_unit(12).reshape(2, 6, 3)
    grid[1, 2] = 0
    with pytest.raises(normpack.InvalidVectorError, match=r"index \(1, 2\)"):
        c.encode(grid)
    _, ok = c.encode(random_unit(10), report=True)
    assert ok.ok and ok.first_invalid is None


def test_invalid_codes_are_reported():
    c = normpack.Codec("barycentric:covering-34:20")
    codes = c.encode(random_unit(1000)).astype(np.int64)
    codes[10] = 1 << 20        # past 2^bits
    codes[500] = -1            # no code of any codec
    codes[999] = 1 << 40
    with pytest.raises(normpack.InvalidCodeError, match=r"3 codes .* index \(10,\)") as e:
        c.decode(codes)
    out, rep = c.decode(codes, report=True)
    assert (rep.invalid_count, rep.first_invalid) == (3, 10)
    assert not out[[10, 500, 999]].any()
    out64, rep64 = c.decode(codes, dtype=np.float64, report=True)
    assert (rep64.invalid_count, rep64.first_invalid) == (3, 10) and not out64[[10, 500, 999]].any()


def test_threads_give_the_same_codes_as_one_thread():
    c = normpack.Codec("dense-barycentric:covering-130:22")
    v = random_unit(400000, seed=13)
    normpack.set_batch_threads(1)
    assert normpack.batch_threads() == 1
    one = c.encode(v)
    one_back = c.decode(one)
    one16 = normpack.Codec("octahedral:16").encode(v[::-1])
    for n in (0, 2, 3):
        normpack.set_batch_threads(n)
        assert normpack.batch_threads() == n
        assert np.array_equal(c.encode(v), one)
        assert np.array_equal(c.decode(one), one_back)
        assert np.array_equal(normpack.Codec("octahedral:16").encode(v[::-1]), one16)
    with pytest.raises(ValueError):
        normpack.set_batch_threads(-1)
    # Python threads at once on one codec (the GIL is released in every
    # batch): each gets its own slice's codes.
    parts = np.array_split(v, 8)
    with concurrent.futures.ThreadPoolExecutor(4) as pool:
        got = list(pool.map(c.encode, parts))
    assert np.array_equal(np.concatenate(got), one)


def test_codec_pickles_by_name():
    c = normpack.Codec("barycentric:covering-34:24")
    d = pickle.loads(pickle.dumps(c))
    assert d == c and d.error_bound == c.error_bound
    assert "barycentric:covering-34:24" in repr(c)


@pytest.mark.parametrize("name", ["subdivision:covering-17:16", "octahedral:16"])
def test_large_uint16_decode_equals_uint32_decode(name):
    # 6 M codes: outputs past the library's streaming size, decoded in pieces.
    c = normpack.Codec(name)
    codes = (np.arange(6_000_000, dtype=np.uint32) * 40503 % 65536).astype(np.uint16)
    out16, rep16 = c.decode(codes, report=True)
    out32, rep32 = c.decode(codes.astype(np.uint32), report=True)
    assert np.array_equal(out16, out32)
    assert (rep16.invalid_count, rep16.first_invalid) == (rep32.invalid_count, rep32.first_invalid)
    vb = np.zeros((len(codes), 4), np.float32)  # strided out, same pieces
    c.decode(codes, out=vb[:, :3], report=True)
    assert np.array_equal(vb[:, :3], out32) and not vb[:, 3].any()
