"""normpack as an HDF5 filter for h5py: ``NormPack``, in the style of hdf5plugin.

Importing this module makes the filter available to h5py (it loads the
plugin shipped in the package, ``normpack/plugins/libh5z_normpack.so``, and
registers it with the HDF5 library h5py runs on); nothing needs setting::

    import h5py, normpack.h5
    with h5py.File("normals.h5", "w") as f:
        f.create_dataset("n", data=normals, chunks=(1, 4096, 3),
                         **normpack.h5.NormPack(max_error_deg=0.1))

Datasets: float32 or float64 whose chunks hold whole 3-vectors (the last
chunk dimension is 3). Every vector reads back within the dataset's certified
bound (``stored_parameters(dset)["bound_deg"]``) of the direction written;
only directions are kept; vectors without a direction (zero, NaN, infinite)
read back bit for bit. Other programs read the file with the plugin's folder
(``PLUGIN_DIR``) on ``HDF5_PLUGIN_PATH``. docs/hdf5.md has the details.
"""

import ctypes
import glob
import math
import os
import struct

import h5py
import numpy as np
from h5py.filters import FilterRefBase as _FilterRefBase

__all__ = ["NormPack", "FILTER_ID", "PLUGIN_DIR", "PLUGIN_FILE", "stored_parameters", "chunks_decoded"]

FILTER_ID = 421
"""The filter's id: provisional, from HDF5's testing range (docs/hdf5.md)."""

PLUGIN_DIR = os.path.join(os.path.dirname(os.path.abspath(__file__)), "plugins")
"""The folder holding the plugin: what to put on HDF5_PLUGIN_PATH for other programs."""

_MODE_UNIT, _MODE_VECTOR = 0, 1
_BY_MAX_ERROR, _BY_BITS, _BY_CODEC, _BY_VECTOR_TARGETS, _BY_VECTOR_SPEC = 0, 1, 2, 3, 4


def _find_plugin():
    found = sorted(glob.glob(os.path.join(PLUGIN_DIR, "libh5z_normpack*.so")))
    if not found:
        raise ImportError(
            f"normpack.h5: the HDF5 filter plugin is not in {PLUGIN_DIR} (CMake builds it where it finds "
            "HDF5's C library, Debian libhdf5-dev; NORMPACK_BUILD_HDF5=OFF leaves it out)")
    return found[0]


PLUGIN_FILE = _find_plugin()
"""The plugin's path."""

_lib = ctypes.CDLL(PLUGIN_FILE)
_lib.H5Z_normpack_register.restype = ctypes.c_int
_lib.H5Z_normpack_chunks_decoded.restype = ctypes.c_ulonglong
_lib.H5Z_normpack_method_name.restype = ctypes.c_char_p
_lib.H5Z_normpack_method_name.argtypes = [ctypes.c_uint]
_lib.H5Z_normpack_base_name.restype = ctypes.c_char_p
_lib.H5Z_normpack_base_name.argtypes = [ctypes.c_uint]
_lib.H5Z_normpack_codec_numbers.restype = ctypes.c_int
_lib.H5Z_normpack_codec_numbers.argtypes = [ctypes.c_char_p] + [ctypes.POINTER(ctypes.c_uint)] * 3


def _register():
    if h5py.h5z.filter_avail(FILTER_ID):
        return
    # The plugin registers itself with the HDF5 library it links; that is
    # h5py's when both use the system's libhdf5 (Debian's python3-h5py).
    if _lib.H5Z_normpack_register() < 0 or not h5py.h5z.filter_avail(FILTER_ID):
        raise ImportError(
            f"normpack.h5: {PLUGIN_FILE} could not register filter {FILTER_ID} with h5py's HDF5 library "
            f"{h5py.version.hdf5_version} (an h5py built with its own copy of HDF5 needs HDF5_PLUGIN_PATH={PLUGIN_DIR} "
            "set before it starts)")


_register()


def chunks_decoded():
    """How many chunks this process has decoded through the filter (reads of a
    hyperslab decode only the chunks they touch; h5py's chunk cache keeps some)."""
    return int(_lib.H5Z_normpack_chunks_decoded())


def _double_words(x):
    return struct.unpack("<II", struct.pack("<d", float(x)))


def _words_double(lo, hi):
    return struct.unpack("<d", struct.pack("<II", lo, hi))[0]


class NormPack(_FilterRefBase):
    """``h5py.Group.create_dataset``'s compression arguments for the normpack filter.

    Unit normals (directions): give exactly one of

    - ``max_error_deg``: the fewest bits whose certified bound, float rounding
      included, is at most this many degrees (codecs without a table);
    - ``bits``: the codec with the smallest certified bound at this many bits,
      8 to 32 (codecs without a table);
    - ``codec``: a codec by name, "method:base:bits" or "method:bits"
      (``normpack.Codec(...).name``); table codecs build their table on first use.

    Vectors with length (float32; normpack.VectorCodec): give the declared
    magnitude range ``min_magnitude``, ``max_magnitude`` and at least one of
    ``max_angle_deg``, ``max_rel_magnitude``, ``max_abs_error``,
    ``max_rel_error`` (the fewest bits meeting them all over the range; a
    relative target needs ``min_magnitude > 0``). Vectors outside the range,
    NaN and infinite ones read back bit for bit.

    The codec is resolved when the dataset is created and stored with it
    (``stored_parameters``). Bad values raise ``ValueError`` here; a target that
    no codec reaches, or a dataset the filter cannot code, fails
    ``create_dataset`` with HDF5's error naming why.
    """

    filter_name = "normpack"
    filter_id = FILTER_ID

    def __init__(self, max_error_deg=None, bits=None, codec=None, *, max_angle_deg=None, max_rel_magnitude=None,
                 max_abs_error=None, max_rel_error=None, min_magnitude=None, max_magnitude=None):
        vector = {k: v for k, v in (("max_angle_deg", max_angle_deg), ("max_rel_magnitude", max_rel_magnitude),
                                    ("max_abs_error", max_abs_error), ("max_rel_error", max_rel_error))
                  if v is not None}
        given = [k for k, v in (("max_error_deg", max_error_deg), ("bits", bits), ("codec", codec)) if v is not None]
        if vector or min_magnitude is not None or max_magnitude is not None:
            if given:
                raise ValueError(f"NormPack: vector targets ({', '.join(vector) or 'a magnitude range'}) and "
                                 f"{', '.join(given)} (unit normals) do not go together")
            self.filter_options = self._vector_words(vector, min_magnitude, max_magnitude)
            return
        if len(given) != 1:
            raise ValueError("NormPack: give exactly one of max_error_deg (degrees), bits (8 to 32) or codec "
                             f"('method:base:bits'); got {', '.join(given) or 'none'}")
        words = [1, _MODE_UNIT, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0]
        if max_error_deg is not None:
            try:
                target = float(max_error_deg)
            except (TypeError, ValueError):
                raise ValueError(f"NormPack: max_error_deg={max_error_deg!r} is not a number of degrees") from None
            if not (target > 0 and math.isfinite(target)):
                raise ValueError(f"NormPack: max_error_deg={max_error_deg!r}; want a positive finite number of degrees")
            words[2] = _BY_MAX_ERROR
            words[10], words[11] = _double_words(target)
        elif bits is not None:
            if isinstance(bits, bool) or not isinstance(bits, int) or not 8 <= bits <= 32:
                raise ValueError(f"NormPack: bits={bits!r}; want an integer from 8 to 32")
            words[2] = _BY_BITS
            words[5] = bits
        else:
            if not isinstance(codec, str):
                codec = getattr(codec, "name", codec)
            m, b, n = ctypes.c_uint(), ctypes.c_uint(), ctypes.c_uint()
            if (not isinstance(codec, str) or not codec.isascii()
                    or _lib.H5Z_normpack_codec_numbers(codec.encode("ascii"), m, b, n) < 0):
                raise ValueError(f"NormPack: codec={codec!r}; want a name 'method:base:bits' or 'method:bits' "
                                 "with a method and base the filter knows (normpack.codec_methods())")
            words[2] = _BY_CODEC
            words[5], words[6], words[7] = n.value, m.value, b.value
        self.filter_options = tuple(words)


    @staticmethod
    def _vector_words(vector, lo, hi):
        if not vector:
            raise ValueError("NormPack: vector mode needs at least one of max_angle_deg, max_rel_magnitude, "
                             "max_abs_error, max_rel_error")
        if lo is None or hi is None:
            raise ValueError("NormPack: vector mode needs the declared magnitude range, min_magnitude and max_magnitude")
        try:
            lo, hi = float(lo), float(hi)
        except (TypeError, ValueError):
            raise ValueError(f"NormPack: min_magnitude={lo!r}, max_magnitude={hi!r} are not numbers") from None
        if not (math.isfinite(lo) and math.isfinite(hi) and 0 <= lo <= hi):
            raise ValueError(f"NormPack: magnitude range [{lo}, {hi}]; want finite 0 <= min_magnitude <= max_magnitude")
        words = [1, _MODE_VECTOR, _BY_VECTOR_TARGETS, 0, 0, 0, *_double_words(lo), *_double_words(hi), 0, 0, 0, 0]
        for bit, key in enumerate(("max_angle_deg", "max_rel_magnitude", "max_abs_error", "max_rel_error")):
            if key not in vector:
                continue
            try:
                x = float(vector[key])
            except (TypeError, ValueError):
                raise ValueError(f"NormPack: {key}={vector[key]!r} is not a number") from None
            if not (x > 0 and math.isfinite(x)):
                raise ValueError(f"NormPack: {key}={vector[key]!r}; want a positive finite number")
            f = struct.unpack("<f", struct.pack("<f", x))[0]
            if f > x:  # float32 rounded down: never a looser target than asked
                f = float(np.nextafter(np.float32(f), np.float32(0)))
            words[5] |= 1 << bit
            words[10 + bit] = struct.unpack("<I", struct.pack("<f", f))[0]
        return tuple(words)


def stored_parameters(dataset):
    """What a dataset's stored cd_values say: a dict with ``version``, ``mode``
    ("unit"), ``request`` ("max_error_deg", "bits" or "codec"), ``elem_size``,
    ``chunk_vectors``, ``bits``, ``target_deg`` (0 unless asked by degrees),
    ``bound_deg`` (certified, float rounding included) and ``codec``.
    Raises ``ValueError`` when the dataset does not use the filter."""
    plist = dataset.id.get_create_plist()
    # get_filter(i): h5py's get_filter_by_id asserts on some lists.
    found = [plist.get_filter(i) for i in range(plist.get_nfilters())]
    found = [f for f in found if f[0] == FILTER_ID]
    if not found:
        raise ValueError(f"dataset {dataset.name} does not use the normpack filter ({FILTER_ID})")
    cd = found[0][2]
    if len(cd) == 15 and cd[0] == 1 and cd[1] == _MODE_VECTOR:
        method = _lib.H5Z_normpack_method_name(cd[6])
        base = _lib.H5Z_normpack_base_name(cd[7])
        if method is None or base is None:
            raise ValueError(f"dataset {dataset.name}: method {cd[6]} or base {cd[7]} unknown to this filter")
        return {
            "version": cd[0], "mode": "vector", "elem_size": cd[3], "chunk_vectors": cd[4],
            "direction_codec": method.decode() + (":" + base.decode() if base else "") + f":{cd[5]}",
            "scale": {1: "log", 2: "linear"}.get(cd[8] & 0xff, cd[8] & 0xff), "magnitude_bits": cd[8] >> 8,
            "bits": cd[5] + (cd[8] >> 8), "min_magnitude": _words_double(cd[9], cd[10]),
            "max_magnitude": _words_double(cd[11], cd[12]), "magnitude_step": _words_double(cd[13], cd[14]),
        }
    if len(cd) != 12 or cd[0] != 1:
        raise ValueError(f"dataset {dataset.name}: normpack cd_values of an unknown layout: {cd}")
    method = _lib.H5Z_normpack_method_name(cd[6])
    base = _lib.H5Z_normpack_base_name(cd[7])
    if method is None or base is None:
        raise ValueError(f"dataset {dataset.name}: method {cd[6]} or base {cd[7]} unknown to this filter")
    name = method.decode() + (":" + base.decode() if base else "") + f":{cd[5]}"
    return {
        "version": cd[0],
        "mode": "unit" if cd[1] == _MODE_UNIT else cd[1],
        "request": {_BY_MAX_ERROR: "max_error_deg", _BY_BITS: "bits", _BY_CODEC: "codec"}.get(cd[2], cd[2]),
        "elem_size": cd[3],
        "chunk_vectors": cd[4],
        "bits": cd[5],
        "codec": name,
        "bound_deg": _words_double(cd[8], cd[9]),
        "target_deg": _words_double(cd[10], cd[11]),
    }
