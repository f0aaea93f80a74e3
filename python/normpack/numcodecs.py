"""normpack as a numcodecs codec, for zarr: ``NormPack``, an array-to-array filter.

Chunks of whole 3-vectors go in (float32 or float64, last axis 3), codes come
out (uint16 up to 16 bits, else uint32), so that a byte compressor after it
packs the codes::

    import zarr, numcodecs
    from normpack.numcodecs import NormPack
    z = zarr.open("normals.zarr", mode="w", shape=(n, 3), chunks=(1 << 20, 3), dtype="f4",
                  filters=[NormPack(max_error_deg=0.1)], compressor=numcodecs.Zstd(level=3),
                  fill_value=1.0)

Every decoded vector is within ``error_bound_deg`` (+ the float allowance) of
the vector written. The config names the codec itself (``codec``, e.g.
"dense-barycentric:covering-130:20") and its certified bound, so a store reads
back with the same codec whatever a later normpack would choose for the same
target. Registered with numcodecs on import, and through the
``numcodecs.codecs`` entry point of the package's metadata.

zarr pads a chunk at the array's edge with the array's ``fill_value``; the
default 0 pads with zero vectors, which have no direction and which this
codec refuses. Give float arrays ``fill_value=1.0`` (padding (1, 1, 1), a
direction) or chunks that divide the array's shape.
"""

import math

import numpy as np
from numcodecs.abc import Codec as _NumcodecsCodec
from numcodecs.compat import ensure_contiguous_ndarray, ensure_ndarray
from numcodecs.registry import register_codec

import normpack as _np_

__all__ = ["NormPack", "NormPackVectors"]


class NormPack(_NumcodecsCodec):
    """Unit vectors to normpack codes with a certified maximum angular error.

    Give either ``max_error_deg`` (the fewest bits certified to it, by
    :func:`normpack.for_max_error`; ``table_free=True`` keeps to codecs without a
    table) or ``codec`` (a full name, "method:base:bits", or a
    :class:`normpack.Codec`). ``dtype``: the array's float dtype, float32
    (default) or float64, which decode gives back.

    ``encode(buf)``: an array whose last axis is 3, to an array of codes of its
    leading shape; a chunk that splits a vector, or of another dtype, raises
    ``ValueError`` saying so; vectors without a direction (zero, NaN,
    infinite) raise :class:`normpack.InvalidVectorError`. ``decode(buf,
    out=None)``: codes (any buffer) to an (n, 3) array, into ``out`` when given
    (a buffer of n * 3 items of ``dtype``, written in place); codes that the
    codec cannot produce raise :class:`normpack.InvalidCodeError`.
    """

    codec_id = "normpack"

    def __init__(self, max_error_deg=None, codec=None, dtype="<f4", table_free=False, error_bound_deg=None):
        if (max_error_deg is None) == (codec is None):
            raise ValueError("NormPack: give exactly one of max_error_deg (degrees) or codec ('method:base:bits')")
        self.dtype = np.dtype(dtype)
        if self.dtype not in (np.float32, np.float64):
            raise ValueError("NormPack: dtype must be float32 or float64, got %s" % self.dtype)
        self.max_error_deg = None if max_error_deg is None else float(max_error_deg)
        self.table_free = bool(table_free)
        if codec is not None:
            self._codec = codec if isinstance(codec, _np_.Codec) else _np_.Codec(codec)
        else:
            self._codec = _np_.for_max_error(self.max_error_deg, table_free=self.table_free)
        self.codec = self._codec.name
        self.error_bound_deg = self._codec.error_bound_deg
        # A config read back names its bound: the codec built from its name
        # must certify the same one, else the data is not what it says.
        if error_bound_deg is not None and not math.isclose(float(error_bound_deg), self.error_bound_deg,
                                                            rel_tol=1e-9, abs_tol=0.0):
            raise ValueError("NormPack: the config says codec %s has a certified bound of %r degrees, but this "
                             "normpack certifies %r" % (self.codec, error_bound_deg, self.error_bound_deg))

    def get_config(self):
        config = {"id": self.codec_id, "codec": self.codec, "error_bound_deg": self.error_bound_deg,
                  "dtype": self.dtype.str}
        if self.max_error_deg is not None:
            config["max_error_deg"] = self.max_error_deg
        return config

    @classmethod
    def from_config(cls, config):
        config = dict(config)
        config.pop("id", None)
        # The stored codec, never a new choice for max_error_deg: a later
        # normpack may pick another codec for the same target.
        max_error_deg = config.pop("max_error_deg", None)
        codec = cls(codec=config.pop("codec"), **config)
        codec.max_error_deg = max_error_deg
        return codec

    def encode(self, buf):
        a = ensure_ndarray(buf)
        if a.ndim == 0 or a.shape[-1] != 3:
            raise ValueError("NormPack.encode: a chunk must hold whole 3-vectors (last axis 3), got a chunk of "
                             "shape %r: chunk the array as (..., 3)" % (a.shape,))
        if a.dtype != self.dtype:
            raise ValueError("NormPack.encode: this filter is for %s arrays (dtype=%r), got a %s chunk"
                             % (self.dtype, self.dtype.str, a.dtype))
        try:
            return self._codec.encode(a)
        except _np_.InvalidVectorError as e:
            raise _np_.InvalidVectorError(
                e.report, "zarr pads a chunk at the array's edge with its fill_value, and the default 0 pads "
                "with zero vectors: create the array with fill_value=1.0, or chunks that divide its shape; "
                "else fix the input") from None

    def decode(self, buf, out=None):
        codes = ensure_contiguous_ndarray(buf).view(self._codec.code_dtype)
        if out is None:
            return self._codec.decode(codes, dtype=self.dtype)
        target = ensure_contiguous_ndarray(out)
        if target.nbytes != codes.size * 3 * self.dtype.itemsize:
            raise ValueError("NormPack.decode: out holds %d bytes, expected %d (%d vectors of 3 %s)"
                             % (target.nbytes, codes.size * 3 * self.dtype.itemsize, codes.size, self.dtype))
        self._codec.decode(codes, out=target.view(self.dtype).reshape(codes.size, 3))
        return out

    def __repr__(self):
        return "NormPack(codec=%r, error_bound_deg=%.6g, dtype=%r)" % (self.codec, self.error_bound_deg,
                                                                      self.dtype.str)


register_codec(NormPack)


class NormPackVectors(_NumcodecsCodec):
    """Arbitrary 3-vectors to normpack vector codes (uint64), with certified
    bounds on angle, magnitude and error (:class:`normpack.VectorCodec`).

    Give the targets (``max_angle_deg``, ``max_rel_magnitude``,
    ``max_abs_error``, ``max_rel_error``: at least one magnitude target) and
    the declared ``magnitude_range=(lo, hi)`` that every vector of the array
    must fall in (zero vectors are exact whatever it is); or ``codec``, a
    :class:`normpack.VectorCodec`. The config stores the codec's spec (its
    bins' step included), so a store reads back with the same codec. A chunk
    with a magnitude outside the range raises ``ValueError``: never clamped.
    zarr's default fill value 0 pads with zero vectors, which this codec
    codes exactly."""

    codec_id = "normpack_vectors"

    def __init__(self, max_angle_deg=None, max_rel_magnitude=None, max_abs_error=None, max_rel_error=None,
                 magnitude_range=None, codec=None, spec=None, dtype="<f4", table_free=False):
        self.dtype = np.dtype(dtype)
        if self.dtype not in (np.float32, np.float64):
            raise ValueError("NormPackVectors: dtype must be float32 or float64, got %s" % self.dtype)
        if spec is not None:
            self._codec = _np_.VectorCodec._from_spec(spec)
        elif codec is not None:
            self._codec = codec
        else:
            self._codec = _np_.for_vector_targets(max_angle_deg=max_angle_deg, max_rel_magnitude=max_rel_magnitude,
                                                  max_abs_error=max_abs_error, max_rel_error=max_rel_error,
                                                  magnitude_range=magnitude_range, table_free=table_free)
        self.codec = self._codec.name
        self.bounds = self._codec.bounds

    def get_config(self):
        return {"id": self.codec_id, "spec": dict(self._codec.spec), "bounds": self.bounds, "dtype": self.dtype.str}

    @classmethod
    def from_config(cls, config):
        config = dict(config)
        config.pop("id", None)
        bounds = config.pop("bounds", None)
        c = cls(spec=config.pop("spec"), **config)
        if bounds is not None:
            for k, v in bounds.items():
                if not math.isclose(float(v), c.bounds.get(k, float("nan")), rel_tol=1e-9):
                    raise ValueError("NormPackVectors: the config's %s bound %r is not %r, this normpack's "
                                     "certified bound of %s" % (k, v, c.bounds.get(k), c.codec))
        return c

    def encode(self, buf):
        a = ensure_ndarray(buf)
        if a.ndim == 0 or a.shape[-1] != 3:
            raise ValueError("NormPackVectors.encode: a chunk must hold whole 3-vectors (last axis 3), got shape %r"
                             % (a.shape,))
        if a.dtype != self.dtype:
            raise ValueError("NormPackVectors.encode: this filter is for %s arrays, got a %s chunk"
                             % (self.dtype, a.dtype))
        return self._codec.encode(a)

    def decode(self, buf, out=None):
        codes = ensure_contiguous_ndarray(buf).view(np.uint64)
        v = self._codec.decode(codes).astype(self.dtype, copy=False)
        if out is None:
            return v
        target = ensure_contiguous_ndarray(out)
        if target.nbytes != v.nbytes:
            raise ValueError("NormPackVectors.decode: out holds %d bytes, expected %d" % (target.nbytes, v.nbytes))
        target.view(self.dtype).reshape(v.shape)[...] = v
        return out

    def __repr__(self):
        return "NormPackVectors(codec=%r)" % (self.codec,)


register_codec(NormPackVectors)
