#!/usr/bin/env python3
"""Writes the small mesh fixtures of tests/mesh/test_mesh_*.cpp (run once; the
outputs are committed). Ascii files are in the canonical layout that
normpack's writer produces, so that read-then-write gives identical bytes."""
import struct

cube_v = [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0),
          (0, 0, 1), (1, 0, 1), (1, 1, 1), (0, 1, 1)]
cube_f = [(0, 3, 2, 1), (4, 5, 6, 7), (0, 1, 5, 4),
          (1, 2, 6, 5), (2, 3, 7, 6), (3, 0, 4, 7)]

# Ascii PLY: comments in three places, extra vertex and face properties.
conf = ["0.5", "1e-05", "0.1", "123456", "-0.25", "3.5e+10", "0.333333", "-0"]
lines = ["ply", "format ascii 1.0", "comment made by make_fixtures.py", "obj_info cube with extras",
         "element vertex 8", "property float x", "property float y", "property float z",
         "comment confidence follows z", "property float confidence",
         "property uchar red", "property uchar green", "property uchar blue", "property int flags",
         "element face 6", "property list uchar int vertex_indices", "property ushort material",
         "comment last comment", "end_header"]
for i, (x, y, z) in enumerate(cube_v):
    lines.append(f"{x} {y} {z} {conf[i]} {i * 30} {255 - i} 7 {-i * 1000}")
for i, f in enumerate(cube_f):
    lines.append(f"{len(f)} " + " ".join(map(str, f)) + f" {i}")
open("cube_ascii.ply", "w", newline="\n").write("\n".join(lines) + "\n")

# Tetrahedron, binary little endian: normals, a double, an int16, a face list.
tv = [(0.0, 0.0, 0.0), (1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0)]
tn = [(-0.57735026, -0.57735026, -0.57735026), (1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0)]
tf = [(0, 2, 1), (0, 1, 3), (0, 3, 2), (1, 2, 3)]
hdr = ("ply\nformat binary_little_endian 1.0\ncomment tetrahedron, little endian\n"
       "element vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
       "property float nx\nproperty float ny\nproperty float nz\nproperty double quality\n"
       "property short label\nelement face 4\nproperty list uchar int vertex_indices\nend_header\n")
data = b""
for i in range(4):
    data += struct.pack("<6fdh", *tv[i], *tn[i], 0.1 * (i + 1), -i)
for f in tf:
    data += struct.pack("<B3i", 3, *f)
open("tetra_le.ply", "wb").write(hdr.encode() + data)

# The same shape, binary big endian, new type spellings, double positions,
# a quad split as a uint8/uint32 list, and an extra element.
hdr = ("ply\nformat binary_big_endian 1.0\ncomment big endian\n"
       "element vertex 5\nproperty float64 x\nproperty float64 y\nproperty float64 z\n"
       "property uint16 id\nelement face 3\nproperty list uint8 uint32 vertex_indices\n"
       "element edge 2\nproperty int32 vertex1\nproperty int32 vertex2\nproperty int8 crease\n"
       "end_header\n")
bv = [(0.0, 0.0, 0.0), (1.0, 0.0, 0.0), (1.0, 1.0, 0.0), (0.0, 1.0, 0.0), (0.5, 0.5, 0.7071067811865476)]
data = b""
for i, v in enumerate(bv):
    data += struct.pack(">3dH", *v, 1000 + i)
for f in [(0, 1, 2, 3), (0, 1, 4), (1, 2, 4)]:
    data += struct.pack(">B%dI" % len(f), len(f), *f)
for e in [(0, 1, -3), (1, 2, 5)]:
    data += struct.pack(">iib", *e)
open("quad_be.ply", "wb").write(hdr.encode() + data)

# Triangle strips with a restart.
lines = ["ply", "format ascii 1.0", "element vertex 6", "property float x", "property float y",
         "property float z", "element tristrips 1", "property list int int vertex_indices", "end_header"]
for v in [(0, 0, 0), (0, 1, 0), (1, 0, 0), (1, 1, 0), (2, 0, 0), (2, 1, 0)]:
    lines.append(" ".join(map(str, v)))
lines.append("9 0 1 2 3 -1 2 3 4 5")
open("strips.ply", "w", newline="\n").write("\n".join(lines) + "\n")

# OFF: comments, the counts on the OFF line, a pentagon and a triangle.
off = ["# a house: a square with a roof", "OFF 6 3 0", "", "0 0 0", "1 0 0  # comment after a vertex",
       "1 1 0", "0 1 0", "0.5 1.5 0", "0.5 0.5 1e-3",
       "5 0 1 2 4 3", "# between faces", "3 0 1 5", "3 1 2 5"]
open("house.off", "w", newline="\n").write("\n".join(off) + "\n")

# COFF with integer RGBA vertex colours and NOFF-style normals (CNOFF), and face colours.
off = ["CNOFF", "4 2 0",
       "0 0 0  0 0 1  255 0 0 255", "1 0 0  0 0 1  0 255 0 255",
       "1 1 0  0 0 1  0 0 255 128", "0 1 0  0 0 1  10 20 30 40",
       "3 0 1 2 0.5 0.5 0.5", "3 0 2 3 1 0 0"]
open("square_cnoff.off", "w", newline="\n").write("\n".join(off) + "\n")

# OBJ: a cube with one vn per face, per-corner normal indices, texcoords, quads.
obj = ["# cube with face normals", "v 0 0 0", "v 1 0 0", "v 1 1 0", "v 0 1 0",
       "v 0 0 1", "v 1 0 1", "v 1 1 1", "v 0 1 1",
       "vt 0 0", "vt 1 0", "vt 1 1", "vt 0 1",
       "vn 0 0 -1", "vn 0 0 1", "vn 0 -1 0", "vn 1 0 0", "vn 0 1 0", "vn -1 0 0"]
for i, f in enumerate(cube_f):
    obj.append("f " + " ".join(f"{v + 1}/{k + 1}/{i + 1}" for k, v in enumerate(f)))
obj.append("f 1//1 4//1 3//1")  # a triangle with normals and no texcoords
open("cube.obj", "w", newline="\n").write("\n".join(obj) + "\n")

# Broken files (more broken inputs are built in the tests themselves).
open("broken_index.off", "w").write("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n")
open("broken_index.obj", "w").write("v 0 0 0\nv 1 0 0\nv 0 1 0\n# comment\nf 1 2 3\nf 1 2 9\n")
le = open("tetra_le.ply", "rb").read()
open("broken_truncated_le.ply", "wb").write(le[:-7])
open("broken_count.ply", "w").write("ply\nformat ascii 1.0\nelement vertex 1000000000\n"
                                     "property float x\nproperty float y\nproperty float z\nend_header\n0 0 0\n")
