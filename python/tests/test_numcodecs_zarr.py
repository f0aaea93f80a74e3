import json

import numpy as np
import pytest

import normpack
from helpers import angles, random_unit

numcodecs = pytest.importorskip("numcodecs", reason="numcodecs is missing (Debian: python3-numcodecs)")
zarr = pytest.importorskip("zarr", reason="zarr is missing (Debian: python3-zarr)")

from normpack.numcodecs import NormPack  # noqa: E402


def test_config_round_trips_and_names_codec_and_bound():
    f = NormPack(max_error_deg=0.1)
    c = normpack.for_max_error(0.1)
    cfg = f.get_config()
    assert cfg["id"] == "normpack" and cfg["codec"] == c.name
    assert cfg["error_bound_deg"] == c.error_bound_deg <= 0.1 and cfg["max_error_deg"] == 0.1
    json.dumps(cfg)
    g = NormPack.from_config(json.loads(json.dumps(cfg)))
    assert g.get_config() == cfg and g == f
    # Registered on import: numcodecs builds it from its config.
    assert numcodecs.get_codec(cfg).get_config() == cfg
    by_name = NormPack(codec="barycentric:covering-34:16", dtype="<f8")
    assert by_name.get_config()["dtype"] == "<f8" and "max_error_deg" not in by_name.get_config()
    with pytest.raises(ValueError, match="exactly one"):
        NormPack()
    with pytest.raises(ValueError, match="certified bound"):
        NormPack.from_config(dict(cfg, error_bound_deg=0.05))


def test_entry_point_in_package_metadata():
    entrypoints = pytest.importorskip("entrypoints", reason="entrypoints is missing (Debian: python3-entrypoints)")
    group = entrypoints.get_group_named("numcodecs.codecs")
    assert "normpack" in group, "no numcodecs.codecs entry point named normpack on sys.path"
    assert group["normpack"].load() is NormPack


def test_encode_decode_buffers():
    f = NormPack(max_error_deg=0.5)
    v = random_unit(1000)
    codes = f.encode(v)
    assert codes.dtype == f._codec.code_dtype and codes.shape == (1000,)
    back = f.decode(codes.tobytes())
    assert back.shape == (1000, 3) and angles(v, back).max() <= f._codec.error_bound + f._codec.float_allowance
    out = np.empty(3000, np.float32)
    assert f.decode(codes, out=out) is out and np.array_equal(out.reshape(-1, 3), back)
    with pytest.raises(ValueError, match="out holds"):
        f.decode(codes, out=np.empty(10, np.float32))


@pytest.mark.parametrize("shape", [(1000, 2), (3000,), (10, 3, 2)])
def test_chunk_that_splits_a_vector_is_refused(shape):
    with pytest.raises(ValueError, match="whole 3-vectors"):
        NormPack(max_error_deg=1).encode(np.ones(shape, np.float32))


def test_wrong_dtype_chunk_is_refused():
    with pytest.raises(ValueError, match="float32 arrays"):
        NormPack(max_error_deg=1).encode(np.ones((4, 3), np.float64))


@pytest.mark.parametrize("dtype", ["<f4", "<f8"])
def test_zarr2_array_with_filter_and_compressor(tmp_path, dtype):
    v = random_unit(100000, seed=4, dtype=np.dtype(dtype))
    f = NormPack(max_error_deg=0.1, dtype=dtype)
    z = zarr.open(str(tmp_path / "n.zarr"), mode="w", shape=v.shape, chunks=(30000, 3), dtype=dtype,
                  filters=[f], compressor=numcodecs.Zstd(level=3), fill_value=1.0)
    z[:] = v  # 100000 is no multiple of 30000: the edge chunk is padded with (1, 1, 1)
    r = zarr.open(str(tmp_path / "n.zarr"), mode="r")
    assert r.filters[0].get_config() == f.get_config()
    back = r[:]
    assert back.dtype == np.dtype(dtype)
    assert angles(v, back).max() <= f._codec.error_bound + f._codec.float_allowance
    # The stored bytes are the codes (then zstd), smaller than the floats.
    assert r.nbytes_stored < v.nbytes / 2


def test_zarr_padding_with_zero_vectors_says_what_to_do(tmp_path):
    z = zarr.open(str(tmp_path / "z.zarr"), mode="w", shape=(10, 3), chunks=(4, 3), dtype="f4",
                  filters=[NormPack(max_error_deg=1)])
    with pytest.raises(normpack.InvalidVectorError, match="without a direction.*fill_value=1.0"):
        z[:] = random_unit(10)
