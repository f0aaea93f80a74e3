import numpy as np


def random_unit(n, seed=1, dtype=np.float32):
    rng = np.random.default_rng(seed)
    v = rng.standard_normal((n, 3))
    v /= np.linalg.norm(v, axis=1, keepdims=True)
    return v.astype(dtype)


def adversarial(dtype=np.float32):
    """Directions where encoders go wrong: axes, diagonals, near-poles, tiny and
    huge lengths, denormals, face and edge directions of the base polyhedra."""
    rows = []
    for s in (1, -1):
        for axis in range(3):
            e = [0.0, 0.0, 0.0]
            e[axis] = s
            rows.append(e)
    for sx in (1, -1):
        for sy in (1, -1):
            for sz in (1, -1):
                rows.append([sx, sy, sz])
                rows.append([sx, sy, 0])
                rows.append([0, sy, sz])
                rows.append([sx, 0, sz])
    rows += [[1e-30, 1e-30, 1], [1, 1e-7, -1e-7], [1e-38, 2e-38, -3e-38], [1e30, -1e30, 1e29],
             [1e-45, 0, 0], [-0.0, -0.0, 1], [0.5, -0.5, 0.70710678], [1, 1.0000001, 1],
             [0.577350269, 0.577350269, 0.577350269], [0.85065081, 0.52573111, 0]]
    g = (1 + 5 ** 0.5) / 2  # icosahedron vertices, and points just beside them
    for a in (1, -1):
        for b in (g, -g):
            for p in ([0, a, b], [a, b, 0], [b, 0, a]):
                rows.append(p)
                rows.append([p[0] + 1e-6, p[1] - 1e-6, p[2] + 1e-7])
    return np.array(rows, dtype=dtype)


def angles(a, b):
    """Angle (radians) between rows of a and b, in float64, stable for tiny angles."""
    a = np.asarray(a, dtype=np.float64).reshape(-1, 3)
    b = np.asarray(b, dtype=np.float64).reshape(-1, 3)
    return np.arctan2(np.linalg.norm(np.cross(a, b), axis=1), np.einsum("ij,ij->i", a, b))
