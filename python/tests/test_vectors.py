"""normpack.VectorCodec and NormPackVectors: arbitrary vectors within their
certified bounds, through NumPy, .npk files and zarr."""

import math
import pickle

import numpy as np
import pytest

import normpack
from normpack.numcodecs import NormPackVectors


def field(n=20000, seed=1):
    rng = np.random.default_rng(seed)
    v = rng.normal(size=(n, 3)).astype(np.float32) * np.float32(5)
    v[3] = 0
    return v


def measured(a, b):
    a = a.astype(np.float64)
    b = b.astype(np.float64)
    m = np.linalg.norm(a, axis=1)
    mb = np.linalg.norm(b, axis=1)
    nz = m > 0
    cos = np.einsum("ij,ij->i", a[nz], b[nz]) / (m[nz] * mb[nz])
    cross = np.linalg.norm(np.cross(a[nz], b[nz]), axis=1) / (m[nz] * mb[nz])
    angle = np.degrees(np.arctan2(cross, cos))
    err = np.linalg.norm(a - b, axis=1)
    return {"max_angle_deg": angle.max(), "max_abs_error": err.max(),
            "max_rel_magnitude": (np.abs(mb[nz] - m[nz]) / m[nz]).max(), "max_rel_error": (err[nz] / m[nz]).max(),
            "max_abs_magnitude": np.abs(mb - m).max()}


@pytest.mark.parametrize("targets", [dict(max_angle_deg=0.5, max_rel_magnitude=1e-3), dict(max_abs_error=1e-3),
                                     dict(max_rel_error=1e-3)])
def test_round_trip_is_within_every_certified_bound(targets):
    v = field()
    vc = normpack.for_vector_targets(magnitude_range=normpack.magnitude_range(v), **targets)
    back = vc.decode(vc.encode(v))
    assert back.shape == v.shape and back.dtype == np.float32
    assert np.all(back[3] == 0)
    got = measured(v, back)
    for key, bound in vc.bounds.items():
        assert got[key] <= bound, (key, got[key], bound, vc.name)
    for key, target in targets.items():
        assert vc.bounds[key] <= target
    # The magnitude bound is reached, to float rounding: a loosened bound fails.
    # (to 20 float ulps of the magnitude, as tests/vectors checks it).
    key = "max_rel_magnitude" if "max_rel_magnitude" in vc.bounds else "max_abs_magnitude"
    slack = 20 * 2.0 ** -24 * (1.0 if key == "max_rel_magnitude" else vc.spec["max_magnitude"])
    assert got[key] > vc.bounds[key] - slack


def test_nan_and_out_of_range_are_errors_naming_the_vector():
    v = field(100)
    vc = normpack.for_vector_targets(max_rel_error=1e-2, magnitude_range=normpack.magnitude_range(v))
    bad = v.copy()
    bad[7] = [np.nan, 0, 0]
    with pytest.raises(ValueError, match="first is at flat index 7"):
        vc.encode(bad)
    bad = v.copy()
    bad[9] *= 100
    with pytest.raises(ValueError, match="outside.*flat index 9.*never clamped"):
        vc.encode(bad)
    with pytest.raises(ValueError, match="magnitude target"):
        normpack.for_vector_targets(max_angle_deg=1, magnitude_range=(1, 2))


def test_npk_file_of_vectors_round_trips_and_names_its_codec(tmp_path):
    v = field(5000)
    v[11] = [np.inf, 1, 1]
    vc = normpack.for_vector_targets(max_angle_deg=1, max_rel_magnitude=1e-2,
                                     magnitude_range=normpack.magnitude_range(v))
    normpack.save_npk(tmp_path / "v.npk", vc, v)
    f = normpack.load_npk(tmp_path / "v.npk")
    assert f.info["version"] == 3
    assert f.codec == vc
    assert list(f.invalid) == [11]
    assert np.isinf(f.normals[11, 0])
    ok = np.ones(len(v), bool)
    ok[11] = False
    np.testing.assert_array_equal(f.normals[ok], vc.decode(vc.encode(v[ok])))


def test_pickles_by_spec():
    vc = normpack.VectorCodec("dense-barycentric:covering-34:14", "linear", 8, 0.0, 3.0)
    again = pickle.loads(pickle.dumps(vc))
    assert again == vc and again.bounds == vc.bounds


def test_zarr_store_reads_back_with_the_stored_codec(tmp_path):
    zarr = pytest.importorskip("zarr")
    v = field(10000)
    filt = NormPackVectors(max_abs_error=1e-2, magnitude_range=(0.0, normpack.magnitude_range(v)[1]))
    z = zarr.open(str(tmp_path / "v.zarr"), mode="w", shape=v.shape, chunks=(3000, 3), dtype="f4",
                  filters=[filt], compressor=None)
    z[:] = v
    back = zarr.open(str(tmp_path / "v.zarr"), mode="r")[:]
    assert measured(v, back)["max_abs_error"] <= filt.bounds["max_abs_error"]
    assert NormPackVectors.from_config(filt.get_config()).codec == filt.codec
    config = filt.get_config()
    config["bounds"]["max_abs_error"] *= 0.5
    with pytest.raises(ValueError, match="not"):
        NormPackVectors.from_config(config)
