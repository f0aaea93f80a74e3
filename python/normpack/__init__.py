"""normpack: unit vectors to b-bit codes with a certified maximum angular error, and back.

A codec maps every direction to an integer below ``2**bits`` and back; its
``error_bound`` (radians; ``error_bound_deg`` in degrees) is the certified
largest angle between any unit input and the direction of its code, computed
by the library over every face of its code set, not estimated. A float32 round
trip adds at most ``float_allowance``::

    import numpy as np, normpack
    c = normpack.for_max_error(0.1)          # fewest bits certified to 0.1 degrees
    codes = c.encode(normals)                 # (..., 3) float32/float64 -> (...) uint16/uint32
    back = c.decode(codes)                    # (..., 3) float32
    # every angle(normals, back) <= c.error_bound + c.float_allowance

Vectors need not be unit length (each is normalised in double precision
first). A vector with no direction (zero, NaN or infinite) is never guessed:
``encode`` raises :class:`InvalidVectorError` naming how many and the first,
or, with ``report=True``, gives it code 0 and returns a :class:`Report` that
counts them. Wrong shapes and dtypes raise ``ValueError`` naming what was
expected. Every batch runs with the GIL released, on the library's threads
(:func:`set_batch_threads`). Codecs are immutable and thread-safe.

Arbitrary vectors (a direction and a magnitude, certified bounds on both):
:class:`VectorCodec`, :func:`for_vector_targets` (:mod:`normpack.vectors`).

Modules: :mod:`normpack.numcodecs` (the zarr filters ``NormPack`` and
``NormPackVectors``). Meshes and
files: :func:`read_mesh`, :func:`save_npk`, :func:`load_npk`,
:func:`inspect_npk`. The guide is docs/python.md.
"""

import math as _math
import os as _os
import tempfile as _tempfile

import numpy as _np

from . import _normpack

__version__ = _normpack.version

__all__ = [
    "Codec", "Report", "InvalidVectorError", "InvalidCodeError", "best", "for_max_error", "methods",
    "set_batch_threads", "batch_threads", "Mesh", "read_mesh", "NpkFile", "save_npk", "load_npk",
    "inspect_npk", "VectorCodec", "for_vector_targets", "magnitude_range", "__version__",
]


class Report:
    """What a batch found: ``invalid_count`` items without a direction (encode:
    zero, NaN or infinite vectors, given code 0; decode: codes the codec cannot
    produce, decoded to (0, 0, 0)); ``first_invalid`` the flat (C-order) index of
    the first, or None; ``first_invalid_index`` the same as an index tuple into
    the batch's leading shape. ``ok`` is True when there are none."""

    __slots__ = ("invalid_count", "first_invalid", "first_invalid_index")

    def __init__(self, invalid_count, first_invalid, shape):
        self.invalid_count = int(invalid_count)
        self.first_invalid = first_invalid
        self.first_invalid_index = (
            None if first_invalid is None else tuple(int(i) for i in _np.unravel_index(first_invalid, shape))
        )

    @property
    def ok(self):
        return self.invalid_count == 0

    def __repr__(self):
        return "Report(invalid_count=%d, first_invalid=%r)" % (self.invalid_count, self.first_invalid_index)


class InvalidVectorError(ValueError):
    """Raised by :meth:`Codec.encode` for vectors with no direction (zero, NaN,
    infinite). ``report`` says how many and where the first is."""

    def __init__(self, report, advice=None):
        self.report = report
        super().__init__(
            "encode: %d input vector%s without a direction (zero, NaN or infinite), the first at index %r; "
            "normpack never guesses one: %s" % (
                report.invalid_count, "" if report.invalid_count == 1 else "s", report.first_invalid_index,
                advice or "fix the input, or pass report=True to give them code 0 and get their count"))


class InvalidCodeError(ValueError):
    """Raised by :meth:`Codec.decode` for codes the codec cannot produce (out of
    range, or not one of its codes: corrupt data or another codec's codes).
    ``report`` says how many and where the first is; ``out`` holds the decode,
    with (0, 0, 0) at each invalid code."""

    def __init__(self, report, codec_name, out):
        self.report = report
        self.out = out
        super().__init__(
            "decode: %d code%s that %s cannot produce, the first at index %r (decoded to (0, 0, 0)); "
            "pass report=True to accept them and get their count"
            % (report.invalid_count, "" if report.invalid_count == 1 else "s", codec_name,
               report.first_invalid_index))


def _parse_name(name):
    parts = name.split(":")
    try:
        if len(parts) == 3:
            return parts[0], parts[1], int(parts[2])
        if len(parts) == 2:
            return parts[0], "", int(parts[1])
    except ValueError:
        pass
    raise ValueError("codec name must be 'method:base:bits' or 'method:bits' (e.g. 'barycentric:covering-34:24', "
                     "'octahedral:16'), got %r" % (name,))


class Codec:
    """A normpack codec: ``Codec(method, base, bits)`` or ``Codec("method:base:bits")``
    (``Codec(method, bits)`` and ``"method:bits"`` for methods without a base polyhedron). :func:`methods`
    lists the methods; :func:`best` and :func:`for_max_error` choose one.
    Unknown names and bits out of range raise ``ValueError`` naming what is
    wrong. Table codecs build a table of ``2**bits`` directions on construction
    (seconds and hundreds of MB at 24 bits; table-free ones build in milliseconds).

    Attributes (read-only): ``method``, ``base``, ``name`` ("method:base:bits"),
    ``bits`` (codes are below ``2**bits``), ``unique_normals`` (distinct
    directions it encodes to), ``error_bound`` (the certified maximum angle in
    radians between a unit input and its code's exact direction),
    ``error_bound_deg`` (the same in degrees), ``float_allowance`` (radians a
    float32 round trip may add), ``code_dtype`` (uint16 up to 16 bits, else
    uint32), ``encodes_nearest``, ``bound_covers_encoder`` (False for the
    published comparison encoders that are not nearest: their own encoder may
    exceed ``error_bound``). Immutable and thread-safe; picklable (by name).
    """

    def __init__(self, method, base=None, bits=None):
        if base is None and bits is None:
            if not isinstance(method, str):
                raise TypeError("Codec(name) takes a str such as 'barycentric:covering-34:24'")
            method, base, bits = _parse_name(method)
        elif bits is None:
            if not isinstance(base, int):
                raise TypeError("Codec takes (name), (method, bits) for methods without a base, or "
                                "(method, base, bits); got (%r, %r)" % (method, base))
            base, bits = "", base
        if not isinstance(bits, int) or isinstance(bits, bool) or bits < 0:
            raise ValueError("bits must be a non-negative int, got %r" % (bits,))
        self._c = _normpack._Codec(str(method), "" if base is None else str(base), bits)
        self.code_dtype = _np.dtype(_np.uint16 if self._c.bits <= 16 else _np.uint32)

    method = property(lambda self: self._c.method)
    base = property(lambda self: self._c.base)
    name = property(lambda self: self._c.name)
    bits = property(lambda self: self._c.bits)
    unique_normals = property(lambda self: self._c.unique_normals)
    error_bound = property(lambda self: self._c.error_bound)
    error_bound_deg = property(lambda self: _math.degrees(self._c.error_bound))
    float_allowance = property(lambda self: self._c.float_allowance)
    encodes_nearest = property(lambda self: self._c.encodes_nearest)
    bound_covers_encoder = property(lambda self: self._c.bound_covers_encoder)

    def is_valid(self, code):
        """Whether ``code`` (an int below 2**32) is one this codec can decode."""
        return self._c.is_valid(int(code))

    def encode(self, vectors, out=None, *, report=False):
        """Codes of ``vectors``: an array of shape ``(..., 3)``, float32 or float64,
        C-ordered or strided in any way (a field of an interleaved vertex buffer is
        read in place). Returns an array of the leading shape ``(...)`` of
        ``code_dtype``, or writes into ``out`` (a writeable C-contiguous array of
        that shape, uint32 or, up to 16 bits, uint16: no copy is made; uint32 at
        16 bits and below skips the narrowing) and returns it. Each vector is
        normalised in double precision first; the
        code's direction is within ``error_bound`` of it. float64 input is
        encoded in double precision (never rounded to float first).

        Vectors with no direction (zero, NaN, infinite) raise
        :class:`InvalidVectorError` (count and first index). With
        ``report=True`` they get code 0 instead and ``(codes, Report)`` is
        returned. Raises ``ValueError`` for another shape or dtype.
        O(n); the GIL is released throughout."""
        a = vectors if isinstance(vectors, _np.ndarray) else _np.asarray(vectors)
        if out is not None and not isinstance(out, _np.ndarray):
            raise ValueError("encode: out must be a NumPy array of shape %r, got %s" % (a.shape[:-1], type(out).__name__))
        codes, count, first = self._c.encode(a, out)
        rep = Report(count, first, codes.shape)
        if report:
            return codes, rep
        if count:
            raise InvalidVectorError(rep)
        return codes

    def decode(self, codes, out=None, dtype=None, *, report=False):
        """Directions of ``codes`` (an integer array of any shape ``(...)``, uint16
        or uint32 as :meth:`encode` gives, any strides): an array ``(..., 3)``.

        ``dtype``: float32 (the default) gives the library's float decode,
        within ``error_bound + float_allowance`` of every input; float64 gives
        each code's exact direction. ``out``: a preallocated writeable array of
        shape ``codes.shape + (3,)`` and that dtype (any strides, e.g. the
        normal field of an interleaved vertex buffer), written in place and
        returned: no copy is made. ``ValueError`` names the expected shape and
        dtype when it does not fit.

        Codes the codec cannot produce raise :class:`InvalidCodeError` (count,
        first index; they decode to (0, 0, 0)); with ``report=True`` they are
        accepted and ``(out, Report)`` is returned. O(n); GIL released."""
        c = codes if isinstance(codes, _np.ndarray) else _np.asarray(codes)
        if dtype is not None:
            dtype = _np.dtype(dtype)
            if dtype not in (_np.float32, _np.float64):
                raise ValueError("decode: dtype must be float32 or float64, got %s" % dtype)
        if out is None:
            out = _np.empty(c.shape + (3,), dtype=dtype or _np.float32)
        elif not isinstance(out, _np.ndarray):
            raise ValueError("decode: out must be a NumPy array of shape %r, got %s"
                             % (c.shape + (3,), type(out).__name__))
        elif dtype is not None and out.dtype != dtype:
            raise ValueError("decode: out is %s but dtype=%s was asked for" % (out.dtype, dtype))
        count, first = self._c.decode(c, out)
        rep = Report(count, first, c.shape)
        if report:
            return out, rep
        if count:
            raise InvalidCodeError(rep, self.name, out)
        return out

    def __reduce__(self):
        return (Codec, (self.name,))

    def __eq__(self, other):
        return isinstance(other, Codec) and other.name == self.name

    def __hash__(self):
        return hash(self.name)

    def __repr__(self):
        return "normpack.Codec(%r)  # certified bound %.6g degrees" % (self.name, self.error_bound_deg)


def _from_choice(choice):
    return Codec(choice["method"], choice["base"], choice["bits"])


def best(bits, table_free=False):
    """The codec with the smallest certified bound at exactly ``bits`` bits (8 to
    32), among the table-free ones (no table of codes to build or hold) when
    ``table_free``. Reads the library's compiled frontier (microseconds), then
    builds the codec. ``ValueError`` outside 8..32."""
    choice = _normpack.best_codec(int(bits), bool(table_free))
    if choice is None:
        raise ValueError("best: bits must be in [%d, %d], got %r"
                         % (_normpack.frontier_min_bits, _normpack.frontier_max_bits, bits))
    return _from_choice(choice)


def for_max_error(degrees, table_free=False):
    """The codec of the fewest bits whose certified bound is at most ``degrees``
    (ties: the smaller bound), among table-free ones when ``table_free``.
    ``ValueError`` when ``degrees`` is not a positive finite number, or when even
    32 bits cannot reach it."""
    d = float(degrees)
    if not (d > 0 and _math.isfinite(d)):
        raise ValueError("for_max_error: degrees must be a positive finite number, got %r" % (degrees,))
    choice = _normpack.fewest_bits_for_error(_math.radians(d), bool(table_free))
    if choice is None:
        raise ValueError("for_max_error: no codec of up to %d bits is certified to %r degrees"
                         % (_normpack.frontier_max_bits, degrees))
    return _from_choice(choice)


def methods():
    """Every method :class:`Codec` knows, as (name, takes_base, summary) tuples."""
    return list(_normpack.codec_methods())


def set_batch_threads(threads):
    """Threads for large batches (tens of thousands of items and more): 0 (the
    default) every core, 1 the calling thread only, n at most n. Results are
    identical whatever the setting. Process-wide; applies to calls that start
    after it; thread-safe."""
    threads = int(threads)
    if threads < 0:
        raise ValueError("set_batch_threads: threads must be >= 0, got %d" % threads)
    _normpack.set_batch_threads(threads)


def batch_threads():
    """The thread setting as last set (0: every core)."""
    return _normpack.batch_threads()


# ---- meshes and files ------------------------------------------------------------


class Mesh:
    """A mesh as the library reads it (PLY, OFF, OBJ), kept whole and lossless, with
    NumPy views of its numbers: ``positions`` (V, 3) float64, ``normals`` (V, 3)
    float32 or None (OBJ per-corner normals: one row per ``vn``),
    ``triangles`` (F, 3) uint32 (polygons fanned, strips converted). Each is a
    copy made on access. ``set_normals`` replaces the normals in the mesh's own
    types; ``write`` writes it (.ply or .obj) atomically."""

    def __init__(self, impl):
        self._m = impl

    source_name = property(lambda self: self._m.source_name)
    vertex_count = property(lambda self: self._m.vertex_count)
    has_normals = property(lambda self: self._m.has_normals)
    positions = property(lambda self: self._m.positions())
    normals = property(lambda self: self._m.normals())
    triangles = property(lambda self: self._m.triangles())
    not_kept = property(lambda self: list(self._m.not_kept))
    elements = property(lambda self: list(self._m.elements))

    def set_normals(self, normals):
        """Replaces the normals with an (N, 3) array (N: the normal element's count,
        or the vertex count when the mesh has none yet: nx ny nz float32 are
        then added). ``ValueError`` on a count mismatch."""
        self._m.set_normals(_np.asarray(normals))

    def computed_normals(self, weighting="area"):
        """Vertex normals from positions and faces ((V, 3) float32; (0, 0, 0) for
        a vertex no face gives a direction), weighted by ``"area"`` or ``"angle"``."""
        normals, _, _ = self._m.computed_normals(weighting)
        return normals

    def write(self, path):
        """Writes the mesh by extension (.ply in its own encoding, or .obj),
        replacing ``path`` atomically (exclusive temporary file, fsync, rename).
        ``ValueError`` for another extension or a mesh that would not read back
        as itself; OSError when the file cannot be written."""
        try:
            self._m.write(_os.fspath(path))
        except RuntimeError as e:  # the library's "cannot write" errors
            raise OSError(str(e)) from None

    def __repr__(self):
        return "normpack.Mesh(%r, %d vertices%s)" % (
            self.source_name, self.vertex_count, ", normals" if self.has_normals else "")


def read_mesh(path, format="auto"):
    """Reads a PLY (ascii or binary), OFF or OBJ file into a :class:`Mesh`; the
    format from the content, else the extension, unless ``format`` is "ply",
    "off" or "obj". Malformed input raises ``ValueError`` naming the file, the
    line or byte offset and what is wrong; an unreadable file raises OSError."""
    try:
        return Mesh(_normpack.read_mesh(_os.fspath(path), format))
    except RuntimeError as e:  # the library's "cannot open/read" errors
        raise OSError(str(e)) from None


class NpkFile:
    """A decoded .npk file: ``info`` (dict: codec, method, base, bits,
    error_bound in radians, normal_count, invalid_count, has_mesh, sections,
    ...), ``codec`` (a :class:`Codec` that decodes it), ``normals`` (N, 3)
    float32 (the decoded directions; invalid normals as they were stored),
    ``invalid`` (int64 indices of the normals stored as they were: zero, NaN,
    infinite) and ``mesh`` (a :class:`Mesh`, or None when the file holds the
    normals only)."""

    def __init__(self, info, normals, invalid, mesh):
        self.info = info
        self.info["error_bound_deg"] = _math.degrees(info["error_bound"])
        self.normals = normals
        self.invalid = invalid
        self.mesh = None if mesh is None else Mesh(mesh)

    @property
    def codec(self):
        """The file's :class:`Codec`, or for a file of vectors its :class:`VectorCodec`."""
        if "vectors" in self.info:
            v = dict(self.info["vectors"])
            v.update(method=self.info["method"], base=self.info["base"], bits=self.info["bits"])
            return VectorCodec._from_spec(v)
        return Codec(self.info["method"], self.info["base"], self.info["bits"])

    def __repr__(self):
        return "normpack.NpkFile(%s, %d normals%s)" % (
            self.info["codec"], self.info["normal_count"], ", mesh" if self.mesh is not None else "")


def _write_replacing(path, data):
    """Replaces ``path`` with ``data`` as the CLI does: an exclusive temporary file
    beside it, written, fsync'd, given the old file's mode, renamed into place
    and the folder fsync'd; a symlink at ``path`` is replaced, not followed; no
    temporary file is left behind on any error or KeyboardInterrupt."""
    path = _os.fspath(path)
    folder = _os.path.dirname(_os.path.abspath(path))
    try:
        mode = _os.lstat(path).st_mode & 0o7777 if not _os.path.islink(path) else None
    except FileNotFoundError:
        mode = None
    fd, tmp = _tempfile.mkstemp(prefix="." + _os.path.basename(path) + ".", suffix=".tmp", dir=folder)
    try:
        with _os.fdopen(fd, "wb") as f:
            f.write(data)
            f.flush()
            _os.fsync(f.fileno())
            if mode is None:
                umask = _os.umask(0)
                _os.umask(umask)
                mode = 0o666 & ~umask
            _os.fchmod(f.fileno(), mode)
        _os.replace(tmp, path)
    except BaseException:
        try:
            _os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise
    dfd = _os.open(folder, _os.O_RDONLY | _os.O_DIRECTORY)
    try:
        _os.fsync(dfd)
    finally:
        _os.close(dfd)


def save_npk(path, codec, data, *, zstd=False, zstd_level=19, with_mesh=True):
    """Writes a .npk file (docs/format.md) and returns its size in bytes.

    ``data`` is either an (N, 3) float32/float64 array of normals (the file holds
    them alone) or a :class:`Mesh`: its normals are coded (a mesh without
    normals gets area-weighted vertex normals, marked as computed in the file),
    and with ``with_mesh`` everything else of the mesh is stored losslessly.
    Normals without a direction are stored as they were, bit for bit, and
    listed. ``zstd`` compresses each section that it shrinks (``zstd_level``
    1..22). The file is replaced atomically, as the CLI does."""
    if isinstance(codec, VectorCodec):
        # Arbitrary vectors: format version 3 (NaN and infinite vectors kept as they were).
        blob = _normpack.npk_bytes_from_vectors(codec._v, _np.ascontiguousarray(data, dtype=_np.float32),
                                                bool(zstd), int(zstd_level))
        _write_replacing(path, blob)
        return len(blob)
    if not isinstance(codec, Codec):
        raise ValueError("save_npk: codec must be a normpack.Codec or VectorCodec, got %s" % type(codec).__name__)
    if isinstance(data, Mesh):
        computed = None if data.has_normals else data.computed_normals()
        blob = _normpack.npk_bytes_from_mesh(codec._c, data._m, computed, bool(with_mesh), bool(zstd), int(zstd_level))
    else:
        blob = _normpack.npk_bytes_from_normals(codec._c, _np.asarray(data), bool(zstd), int(zstd_level))
    _write_replacing(path, blob)
    return len(blob)


def _read_bytes(path):
    with open(_os.fspath(path), "rb") as f:
        return f.read()


def load_npk(path, *, max_memory=None, max_bits=32):
    """Reads and decodes a .npk file into an :class:`NpkFile`. Safe on untrusted
    input: anything malformed, truncated or hostile raises ``ValueError``
    reading "byte OFFSET: WHAT"; a file whose decoding would take more than
    ``max_memory`` bytes (default 2 GiB, estimated before anything is
    allocated) or whose codec needs more than ``max_bits`` bits is refused.
    Every code is checked against the codec, and the codec's certified bound
    against the file's."""
    limit = _normpack.npk_default_max_memory if max_memory is None else int(max_memory)
    info, normals, invalid, mesh = _normpack.read_npk(_read_bytes(path), limit, int(max_bits))
    return NpkFile(info, normals, invalid, mesh)


def inspect_npk(path, *, max_memory=None, max_bits=32):
    """The header and section table of a .npk file (checksums checked, nothing
    decoded) as a dict, as ``normpack info`` shows it."""
    limit = _normpack.npk_default_max_memory if max_memory is None else int(max_memory)
    info = _normpack.inspect_npk(_read_bytes(path), limit, int(max_bits))
    info["error_bound_deg"] = _math.degrees(info["error_bound"])
    return info


from .vectors import VectorCodec, for_vector_targets, magnitude_range  # noqa: E402  (uses _parse_name above)
