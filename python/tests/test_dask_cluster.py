import os

import numpy as np
import pytest

import normpack
from helpers import angles, random_unit

distributed = pytest.importorskip("distributed", reason="dask.distributed is missing (Debian: python3-distributed)")
da = pytest.importorskip("dask.array", reason="dask.array is missing (Debian: python3-dask)")
zarr = pytest.importorskip("zarr", reason="zarr is missing (Debian: python3-zarr)")
numcodecs = pytest.importorskip("numcodecs", reason="numcodecs is missing (Debian: python3-numcodecs)")

from normpack.numcodecs import NormPack  # noqa: E402


def test_zarr_on_a_local_cluster_of_two_worker_processes(tmp_path):
    v = random_unit(400_000, seed=21)
    v[123_456] = [3, -4, 12]  # not unit length: normalised first, like any input
    codec = normpack.for_max_error(0.1)
    ref = codec.encode(v)  # one process, for comparison
    chunk = 50_000
    url = str(tmp_path / "normals.zarr")
    with distributed.LocalCluster(n_workers=2, processes=True, threads_per_worker=1, dashboard_address=None,
                                  silence_logs=40) as cluster, distributed.Client(cluster) as client:
        pids = set(client.run(os.getpid).values())
        assert len(pids) == 2 and os.getpid() not in pids
        x = da.from_array(v, chunks=(chunk, 3))
        # Codes computed chunk by chunk on the workers equal one process's.
        codes = x.map_blocks(codec.encode, drop_axis=1, dtype=codec.code_dtype).compute()
        assert np.array_equal(codes, ref)
        # Into a zarr store with the filter, and back out, on the cluster.
        da.to_zarr(x, url, filters=[NormPack(max_error_deg=0.1)], compressor=numcodecs.Zstd(level=3),
                   fill_value=1.0)
        back = da.from_zarr(url).compute()
    z = zarr.open(url, mode="r")
    cfg = z.filters[0].get_config()
    assert cfg["codec"] == codec.name and cfg["error_bound_deg"] == codec.error_bound_deg <= 0.1
    assert back.shape == v.shape and back.dtype == np.float32
    assert angles(v, back).max() <= codec.error_bound + codec.float_allowance
    # The stored chunks hold exactly the single-process codes.
    zstd = numcodecs.Zstd()
    for i in range(len(v) // chunk):
        stored = np.frombuffer(zstd.decode(z.store["%d.0" % i]), dtype=codec.code_dtype)
        assert np.array_equal(stored, ref[i * chunk:(i + 1) * chunk])
