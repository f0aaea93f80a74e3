import os
import subprocess
import sys

import numpy as np
import pytest

import normpack
from helpers import adversarial, angles, random_unit

h5py = pytest.importorskip("h5py", reason="h5py is missing (Debian: python3-h5py)")
try:
    import normpack.h5 as nh5
except ImportError as e:  # the plugin was not built (no libhdf5-dev at configure time)
    pytest.skip(f"normpack.h5 is not importable: {e}", allow_module_level=True)


def write(path, data, chunks, **filt):
    with h5py.File(path, "w") as f:
        f.create_dataset("n", data=data, chunks=chunks, **filt)


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_round_trip_within_the_certified_bound(tmp_path, dtype):
    data = np.concatenate([random_unit(3000, seed=3, dtype=dtype), adversarial(dtype)])
    data = data[: (len(data) // 10) * 10].reshape(10, -1, 3)
    path = tmp_path / "n.h5"
    write(path, data, (1, data.shape[1], 3), **nh5.NormPack(max_error_deg=0.1))
    with h5py.File(path, "r") as f:
        back = f["n"][...]
        p = nh5.stored_parameters(f["n"])
        stored = f["n"].id.get_storage_size()
    assert back.dtype == dtype and back.shape == data.shape
    c = normpack.Codec(p["codec"])
    assert p["bits"] == c.bits and p["request"] == "max_error_deg" and p["target_deg"] == 0.1
    assert p["elem_size"] == np.dtype(dtype).itemsize and p["chunk_vectors"] == data.shape[1]
    assert p["bound_deg"] == pytest.approx(np.degrees(c.error_bound + c.float_allowance))
    assert p["bound_deg"] <= 0.1
    worst = np.degrees(angles(data, back).max())
    assert 0 < worst <= p["bound_deg"]
    assert stored < data.size * np.dtype(dtype).itemsize * p["bits"] / (3 * 8 * np.dtype(dtype).itemsize) + 4096


def test_bits_and_codec_choose_the_stored_codec(tmp_path):
    data = random_unit(4096, seed=4).reshape(4, 1024, 3)
    for filt, bits in ((nh5.NormPack(bits=12), 12), (nh5.NormPack(codec="dense-barycentric:icosahedron:20"), 20),
                       (nh5.NormPack(codec=normpack.Codec("barycentric:covering-34:24")), 24)):
        path = tmp_path / f"n{bits}.h5"
        write(path, data, (1, 512, 3), **filt)
        with h5py.File(path, "r") as f:
            p = nh5.stored_parameters(f["n"])
            assert p["bits"] == bits
            assert np.degrees(angles(data, f["n"][...]).max()) <= p["bound_deg"]
    assert p["codec"] == "barycentric:covering-34:24"


def test_vectors_without_direction_read_back_bit_for_bit(tmp_path):
    data = random_unit(100, seed=5)
    odd = np.array([[0, 0, 0], [-0.0, 0, 0], [np.nan, 1, 0], [np.inf, 0, 0], [1, -np.inf, 2]], np.float32)
    data[[0, 17, 50, 98, 99]] = odd
    write(tmp_path / "n.h5", data, (25, 3), **nh5.NormPack(bits=16))
    with h5py.File(tmp_path / "n.h5", "r") as f:
        back = f["n"][...]
    assert back[[0, 17, 50, 98, 99]].tobytes() == odd.tobytes()


def test_hyperslabs_decode_only_the_chunks_they_touch(tmp_path):
    steps, n = 8, 2048
    data = random_unit(steps * n, seed=6).reshape(steps, n, 3)
    path = tmp_path / "n.h5"
    write(path, data, (1, 512, 3), **nh5.NormPack(max_error_deg=0.2))
    with h5py.File(path, "r", rdcc_nbytes=0) as f:
        d = f["n"]
        before = nh5.chunks_decoded()
        step = d[3]
        assert nh5.chunks_decoded() - before == 4
        before = nh5.chunks_decoded()
        subset = d[:, 600:700]
        assert nh5.chunks_decoded() - before == steps
        bound = nh5.stored_parameters(d)["bound_deg"]
    assert np.degrees(angles(data[3], step).max()) <= bound
    assert np.degrees(angles(data[:, 600:700], subset).max()) <= bound


@pytest.mark.parametrize("kwargs, message", [
    ({}, "exactly one of"),
    ({"max_error_deg": 0.1, "bits": 12}, "exactly one of"),
    ({"max_error_deg": -1}, "positive finite"),
    ({"max_error_deg": float("nan")}, "positive finite"),
    ({"max_error_deg": "x"}, "not a number"),
    ({"bits": 7}, "8 to 32"),
    ({"bits": 33}, "8 to 32"),
    ({"bits": 12.0}, "8 to 32"),
    ({"codec": ""}, "method:base:bits"),
    ({"codec": "é:3"}, "method:base:bits"),
    ({"codec": "nope:base:12"}, "the filter knows"),
    ({"codec": "barycentric:covering-34:40"}, "method:base:bits"),
])
def test_bad_parameters_raise_value_error(kwargs, message):
    with pytest.raises(ValueError, match=message):
        nh5.NormPack(**kwargs)


@pytest.mark.parametrize("dtype, chunks, filt", [
    (np.int32, (10, 3), nh5.NormPack(max_error_deg=0.1)),      # not floating point
    (np.float16, (10, 3), nh5.NormPack(max_error_deg=0.1)),    # not float32 or float64
    (np.float32, (10, 2), nh5.NormPack(max_error_deg=0.1)),    # chunks split vectors
    (np.float32, (10, 3), nh5.NormPack(max_error_deg=1e-9)),   # no codec reaches it
    (np.float32, (10, 3), nh5.NormPack(codec="barycentric:icosahedron:2")),  # make_codec refuses
    (np.float32, (10, 3), nh5.NormPack(codec="octahedral:20")),  # its bound does not cover its encoder
])
def test_what_the_filter_cannot_code_fails_create_dataset(tmp_path, dtype, chunks, filt):
    shape = (20, 3) if chunks[1] == 3 else (20, 2)
    with h5py.File(tmp_path / "bad.h5", "w") as f:
        with pytest.raises((ValueError, RuntimeError, OSError)):
            f.create_dataset("n", data=np.ones(shape, dtype), chunks=chunks, **filt)
        assert "n" not in f


def test_corrupt_chunk_fails_the_read(tmp_path):
    data = random_unit(256, seed=7)
    path = tmp_path / "n.h5"
    write(path, data, (128, 3), **nh5.NormPack(bits=16))
    with h5py.File(path, "r+") as f:
        d = f["n"]
        _mask, chunk = d.id.read_direct_chunk((0, 0))
        bad = bytearray(chunk)
        bad[len(bad) // 2] ^= 0x01
        d.id.write_direct_chunk((0, 0), bytes(bad))
    with h5py.File(path, "r") as f:
        with pytest.raises(OSError):
            f["n"][:128]
        assert np.degrees(angles(data[128:], f["n"][128:]).max()) <= nh5.stored_parameters(f["n"])["bound_deg"]


def test_another_process_reads_it_with_only_the_plugin_path(tmp_path):
    """As any HDF5 program does: h5py without normpack, the plugin found on HDF5_PLUGIN_PATH."""
    data = random_unit(900, seed=8).reshape(3, 300, 3)
    path = tmp_path / "n.h5"
    write(path, data, (1, 100, 3), **nh5.NormPack(max_error_deg=0.3))
    out = tmp_path / "back.npy"
    code = ("import sys, h5py, numpy; assert 'normpack' not in sys.modules;"
            f"numpy.save({str(out)!r}, h5py.File({str(path)!r}, 'r')['n'][...])")
    env = dict(os.environ, HDF5_PLUGIN_PATH=nh5.PLUGIN_DIR, PYTHONPATH="")
    subprocess.run([sys.executable, "-c", code], check=True, env=env)
    assert np.degrees(angles(data, np.load(out)).max()) <= 0.3


def test_vector_mode_round_trip_within_the_targets(tmp_path):
    rng = np.random.default_rng(9)
    dirs = random_unit(4000, seed=9)
    mags = np.exp(rng.uniform(np.log(0.05), np.log(20), 4000)).astype(np.float32)
    data = (dirs * mags[:, None]).astype(np.float32)
    data[7] = [1000, 0, 0]  # outside the declared range: kept as it is
    data[8] = [0, 0, 0]
    path = tmp_path / "v.h5"
    write(path, data, (1000, 3), **nh5.NormPack(max_angle_deg=0.2, max_rel_magnitude=0.005,
                                                min_magnitude=0.05, max_magnitude=20))
    with h5py.File(path, "r") as f:
        back = f["n"][...]
        p = nh5.stored_parameters(f["n"])
    assert p["mode"] == "vector" and p["scale"] == "log" and p["min_magnitude"] == 0.05 and p["max_magnitude"] == 20
    assert back[7].tolist() == [1000, 0, 0] and back[8].tolist() == [0, 0, 0]
    keep = np.ones(len(data), bool)
    keep[[7, 8]] = False
    assert np.degrees(angles(data[keep], back[keep]).max()) <= 0.2
    rel = np.abs(np.linalg.norm(back[keep].astype(np.float64), axis=1) / np.linalg.norm(data[keep].astype(np.float64), axis=1) - 1)
    assert 0 < rel.max() <= 0.005


@pytest.mark.parametrize("kwargs, message", [
    ({"max_angle_deg": 0.1}, "magnitude range"),
    ({"min_magnitude": 0.1, "max_magnitude": 1}, "at least one of"),
    ({"max_angle_deg": 0.1, "min_magnitude": 2, "max_magnitude": 1}, "min_magnitude <= max_magnitude"),
    ({"max_rel_error": -1, "min_magnitude": 0.1, "max_magnitude": 1}, "positive finite"),
    ({"max_angle_deg": 0.1, "bits": 12, "min_magnitude": 0.1, "max_magnitude": 1}, "do not go together"),
])
def test_bad_vector_parameters_raise_value_error(kwargs, message):
    with pytest.raises(ValueError, match=message):
        nh5.NormPack(**kwargs)
