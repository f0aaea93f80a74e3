"""Arbitrary vectors (velocities, forces, fields): a direction code and a
magnitude code in one integer per vector, with certified bounds on the angle,
the magnitude and the vector itself (docs/vectors.md)::

    import normpack
    vc = normpack.for_vector_targets(max_angle_deg=0.5, max_rel_magnitude=1e-3,
                                     magnitude_range=normpack.magnitude_range(field))
    codes = vc.encode(field)          # (..., 3) float -> (...) uint64
    back = vc.decode(codes)           # (..., 3) float32
    vc.bounds                         # {"max_angle_deg": ..., "max_rel_magnitude": ..., ...}

Zero vectors decode to exactly zero. NaN and infinite vectors, and finite
ones whose magnitude is outside the declared range, raise ``ValueError``
naming how many and the first: a magnitude is never clamped.
"""

import math as _math

import numpy as _np

from . import _normpack

__all__ = ["VectorCodec", "for_vector_targets", "magnitude_range"]


class VectorCodec:
    """``VectorCodec(direction, scale, magnitude_bits, min_magnitude, max_magnitude, magnitude_step=0)``:
    ``direction`` a codec name ("method:base:bits", whose bound covers its own
    encoder), ``scale`` "log" (relative bounds; min_magnitude > 0) or
    "linear" (absolute bounds). :func:`for_vector_targets` chooses one.

    Attributes: ``name``, ``bits`` (codes are below 2**bits), ``direction_bits``,
    ``magnitude_bits``, ``spec`` (dict, with the ``magnitude_step`` a file
    stores), ``bounds`` (dict of certified bounds for a float32 round trip:
    ``max_angle_deg``, ``max_abs_error``, and ``max_rel_magnitude`` and
    ``max_rel_error`` (log scale) or ``max_abs_magnitude`` (linear)).
    Immutable, thread-safe, picklable (by spec)."""

    def __init__(self, direction, scale, magnitude_bits, min_magnitude, max_magnitude, magnitude_step=0.0):
        from . import _parse_name
        method, base, bits = _parse_name(direction)
        self._v = _normpack._VectorCodec(method, base, bits, str(scale), int(magnitude_bits), float(min_magnitude),
                                         float(max_magnitude), float(magnitude_step))

    @classmethod
    def _from_spec(cls, s):
        direction = "%s:%s:%d" % (s["method"], s["base"], s["bits"]) if s["base"] else "%s:%d" % (s["method"], s["bits"])
        return cls(direction, s["scale"], s["magnitude_bits"], s["min_magnitude"], s["max_magnitude"],
                   s["magnitude_step"])

    name = property(lambda self: self._v.name)
    bits = property(lambda self: self._v.bits)
    direction_bits = property(lambda self: self._v.direction_bits)
    magnitude_bits = property(lambda self: self._v.magnitude_bits)
    spec = property(lambda self: self._v.spec)

    @property
    def bounds(self):
        b = dict(self._v.bounds)
        b["max_angle_deg"] = _math.degrees(b.pop("max_angle"))
        return b

    def encode(self, vectors):
        """Codes (uint64, the leading shape) of ``vectors`` (..., 3), float32 or
        float64 (rounded to float32 first, as the CLI reads them: the bounds
        hold against the float32 values, and against float64 ones up to that
        rounding, 2**-24 relative). Raises
        ``ValueError`` for NaN or infinite vectors and for magnitudes outside
        the range (count and first index). O(n); GIL released."""
        a = _np.asarray(vectors)
        if a.ndim == 0 or a.shape[-1] != 3 or a.dtype not in (_np.float32, _np.float64):
            raise ValueError("VectorCodec.encode: expected float32 or float64 of shape (..., 3), got %s of shape %r"
                             % (a.dtype, a.shape))
        codes, invalid, first_invalid, outside, first_outside = self._v.encode(a)
        if invalid:
            raise ValueError("VectorCodec.encode: %d vector(s) are NaN or infinite; the first is at flat index %d"
                             % (invalid, first_invalid))
        if outside:
            flat = a.reshape(-1, 3)[first_outside].astype(_np.float64)
            raise ValueError("VectorCodec.encode: %d vector(s) have a magnitude outside [%r, %r]; the first is at "
                             "flat index %d (magnitude %r): never clamped" % (
                                 outside, self.spec["min_magnitude"], self.spec["max_magnitude"], first_outside,
                                 float(_np.linalg.norm(flat))))
        return codes

    def decode(self, codes):
        """Vectors (..., 3) float32 of ``codes`` (uint64, any shape). Codes the
        codec cannot produce raise ``ValueError`` (count, first index)."""
        c = _np.asarray(codes)
        if c.dtype.kind not in "ui":
            raise ValueError("VectorCodec.decode: expected integer codes, got %s" % c.dtype)
        out, invalid, first = self._v.decode(c.astype(_np.uint64, copy=False))
        if invalid:
            raise ValueError("VectorCodec.decode: %d code(s) that %s cannot produce; the first is at flat index %d"
                             % (invalid, self.name, first))
        return out

    def __reduce__(self):
        s = self.spec
        return (VectorCodec._from_spec, (s,))

    def __eq__(self, other):
        return isinstance(other, VectorCodec) and other.spec == self.spec

    def __hash__(self):
        return hash(self.name)

    def __repr__(self):
        return "normpack.VectorCodec(%r)  # %d bits, %r" % (self.name, self.bits, self.bounds)


def magnitude_range(vectors):
    """(smallest, largest) non-zero magnitude of the finite vectors, or None."""
    a = _np.ascontiguousarray(vectors, dtype=_np.float32)
    return _normpack.magnitude_range(a)


def for_vector_targets(*, max_angle_deg=None, max_rel_magnitude=None, max_abs_error=None, max_rel_error=None,
                       magnitude_range=None, table_free=False):
    """The vector codec of fewest bits whose certified bounds meet every target
    given (at least one magnitude target) over ``magnitude_range`` = (lo, hi)
    (a relative target needs lo > 0). Raises ``ValueError`` for bad targets
    or when no code of at most 64 bits meets them."""
    if magnitude_range is None:
        raise ValueError("for_vector_targets: give magnitude_range=(lo, hi) (normpack.magnitude_range(data) finds "
                         "the data's)")
    lo, hi = magnitude_range
    rel = max_rel_magnitude is not None or max_rel_error is not None
    if lo is None:
        if rel:
            raise ValueError("for_vector_targets: a relative target needs magnitude_range=(lo, hi) with lo > 0")
        lo = 0.0
    if hi is None:
        raise ValueError("for_vector_targets: magnitude_range needs its largest magnitude")
    spec = _normpack.fewest_bits_for_vectors(max_angle_deg, max_rel_magnitude, max_abs_error, max_rel_error,
                                             float(lo), float(hi), bool(table_free))
    if spec is None:
        raise ValueError("for_vector_targets: no vector code of at most 64 bits meets these targets")
    return VectorCodec._from_spec(spec)
