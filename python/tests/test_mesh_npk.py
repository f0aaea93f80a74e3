import os
import stat

import numpy as np
import pytest

import normpack
from helpers import angles, random_unit


@pytest.fixture
def bunny(root):
    return os.path.join(root, "examples", "bun_zipper_res4.ply")


def test_read_mesh_to_numpy(bunny):
    m = normpack.read_mesh(bunny)
    p, t = m.positions, m.triangles
    assert p.dtype == np.float64 and p.shape == (m.vertex_count, 3) and m.vertex_count > 400
    assert t.dtype == np.uint32 and t.shape[1] == 3 and t.max() < m.vertex_count
    n = m.computed_normals()
    assert n.shape == (m.vertex_count, 3) and n.dtype == np.float32
    assert "vertex" in [e[0] for e in m.elements]


def test_obj_and_off_read(tmp_path):
    obj = tmp_path / "t.obj"
    obj.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2//1 3//1\n")
    m = normpack.read_mesh(obj)
    assert m.vertex_count == 3 and m.has_normals and np.array_equal(m.normals, [[0, 0, 1]])
    off = tmp_path / "t.off"
    off.write_text("OFF\n4 1 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n")
    m = normpack.read_mesh(off)
    assert m.triangles.tolist() == [[0, 1, 2], [0, 2, 3]] and m.normals is None


def test_malformed_mesh_names_file_and_line(tmp_path):
    bad = tmp_path / "bad.off"
    bad.write_text("OFF\n3 1 0\n0 0 0\n1 0 zz\n0 1 0\n3 0 1 2\n")
    with pytest.raises(ValueError, match=r"bad\.off:4"):
        normpack.read_mesh(bad)
    with pytest.raises(OSError):
        normpack.read_mesh(tmp_path / "missing.ply")


def test_npk_normals_round_trip(tmp_path):
    c = normpack.for_max_error(0.5)
    v = random_unit(5000, seed=2)
    v[17] = [0, 0, 0]
    v[40] = [np.nan, 0, 1]
    path = tmp_path / "n.npk"
    size = normpack.save_npk(path, c, v, zstd=True)
    assert size == path.stat().st_size
    f = normpack.load_npk(path)
    assert f.info["codec"] == c.name and f.info["normal_count"] == 5000 and f.info["invalid_count"] == 2
    assert f.info["error_bound"] == c.error_bound and f.mesh is None and f.codec == c
    assert f.invalid.tolist() == [17, 40]
    good = np.delete(np.arange(5000), [17, 40])
    assert angles(v[good], f.normals[good]).max() <= c.error_bound + c.float_allowance
    # Invalid normals are kept as they were, bit for bit.
    assert np.array_equal(f.normals[17], v[17]) and np.isnan(f.normals[40, 0])
    info = normpack.inspect_npk(path)
    assert info["codec"] == c.name and info["error_bound_deg"] <= 0.5


def test_npk_mesh_round_trip(tmp_path, bunny):
    m = normpack.read_mesh(bunny)
    c = normpack.Codec("barycentric:covering-34:16")
    path = tmp_path / "b.npk"
    normpack.save_npk(path, c, m)
    f = normpack.load_npk(path)
    assert f.mesh is not None and f.mesh.vertex_count == m.vertex_count
    assert np.array_equal(f.mesh.positions, m.positions)
    assert np.array_equal(f.mesh.triangles, m.triangles)
    ref = m.normals if m.has_normals else m.computed_normals()
    assert f.info["normals_computed"] == (not m.has_normals)
    nz = np.linalg.norm(ref, axis=1) > 0
    assert angles(ref[nz], f.mesh.normals[nz]).max() <= c.error_bound + c.float_allowance
    out = tmp_path / "back.ply"
    f.mesh.write(out)
    assert normpack.read_mesh(out).vertex_count == m.vertex_count
    normpack.save_npk(tmp_path / "only.npk", c, m, with_mesh=False)
    assert normpack.load_npk(tmp_path / "only.npk").mesh is None


def test_npk_write_is_atomic_and_keeps_mode(tmp_path):
    c = normpack.Codec("octahedral:16")
    path = tmp_path / "x.npk"
    path.write_bytes(b"old")
    os.chmod(path, 0o640)
    normpack.save_npk(path, c, random_unit(10))
    assert stat.S_IMODE(path.stat().st_mode) == 0o640
    assert normpack.load_npk(path).info["normal_count"] == 10
    # A symlink is replaced, as by mv, never followed.
    target = tmp_path / "target"
    target.write_bytes(b"keep")
    link = tmp_path / "link.npk"
    link.symlink_to(target)
    normpack.save_npk(link, c, random_unit(3))
    assert not link.is_symlink() and target.read_bytes() == b"keep"
    # A failed write leaves neither a file nor a temporary one.
    with pytest.raises(ValueError):
        normpack.save_npk(tmp_path / "bad.npk", c, np.zeros((4, 2), np.float32))
    with pytest.raises(ValueError, match="zstd"):
        normpack.save_npk(tmp_path / "bad.npk", c, random_unit(3), zstd=True, zstd_level=99)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["link.npk", "target", "x.npk"]


def test_npk_reader_refuses_damaged_files_naming_the_byte(tmp_path):
    c = normpack.Codec("octahedral:16")
    path = tmp_path / "x.npk"
    normpack.save_npk(path, c, random_unit(100))
    data = bytearray(path.read_bytes())
    data[60] ^= 0xFF
    path.write_bytes(bytes(data))
    with pytest.raises(ValueError, match=r"byte \d+"):
        normpack.load_npk(path)
    path.write_bytes(bytes(data[:30]))
    with pytest.raises(ValueError, match=r"byte \d+"):
        normpack.load_npk(path)
    normpack.save_npk(path, c, random_unit(100000))
    with pytest.raises(ValueError, match="memory"):
        normpack.load_npk(path, max_memory=1000)
