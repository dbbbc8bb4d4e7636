"""The HDF5 file operations of the results file: open for reading (also a file being written
or left by a killed run), publish a complete file in one step, open for SWMR appending, and
the layout of a time series."""

import ctypes
import errno
import os
import resource
import shutil
from functools import cache
from pathlib import Path

import h5py
import numpy as np

FORMAT = "flexsat-results"
"""The ``format`` attribute of a results file's root."""
FORMAT_VERSION = 1
"""The ``format_version`` attribute: the version of the layout (docs/results.md)."""
# gzip rather than lzf: every HDF5 reader has it; the byte shuffle makes floats compress
FILTERS = {"compression": "gzip", "compression_opts": 1, "shuffle": True, "fletcher32": True}
CHUNK_BYTES = 2**19  # a chunk at most this large (HDF5 caches chunks up to 1 MiB per dataset)
REPACK_BYTES = 2**16  # a chunk this large compresses as well as a longer one: kept in a repack
# A SWMR reader re-reads metadata whose checksum fails (a writer may be half-way through it),
# sleeping twice as long each time: HDF5's default of 100 attempts never ends on a damaged
# file. 24 attempts wait at most ~30 ms in all, far longer than a writer's flush of metadata.
READ_ATTEMPTS = 24


class DamagedResults(OSError):
    """A results file whose data fails flexsat's checks (or HDF5's checksums)."""


@cache
def _libhdf5():
    """The HDF5 library h5py runs on, for the one setting h5py does not wrap; None if it cannot
    be found (then SWMR reads keep HDF5's default attempts)."""
    try:
        with open("/proc/self/maps", encoding="utf-8") as maps:
            paths = {line.split()[-1] for line in maps if "/libhdf5" in line}
    except OSError:
        return None
    paths = [p for p in paths if Path(p).name.startswith("libhdf5") and "_hl" not in p]
    return ctypes.CDLL(paths[0]) if len(paths) == 1 else None


def _latest_access():
    """File access properties with the latest file format (SWMR needs it)."""
    fapl = h5py.h5p.create(h5py.h5p.FILE_ACCESS)
    fapl.set_libver_bounds(h5py.h5f.LIBVER_LATEST, h5py.h5f.LIBVER_LATEST)
    return fapl


def _swmr_read_access():
    """File access properties of a SWMR reader with bounded metadata read attempts."""
    fapl = _latest_access()
    lib = _libhdf5()
    if lib is not None:
        lib.H5Pset_metadata_read_attempts(ctypes.c_int64(fapl.id), ctypes.c_uint(READ_ATTEMPTS))
    return fapl


def open_results(path):
    """Open a results file for reading, also one being written or left by a killed run (still
    flagged as open for SWMR writing, or shorter than its metadata says: only a SWMR reader
    accepts those; here with bounded retries). Raises OSError."""
    try:
        return h5py.File(path, "r")
    except OSError as first:
        error = first
    try:
        fid = h5py.h5f.open(os.fsencode(path), h5py.h5f.ACC_RDONLY | h5py.h5f.ACC_SWMR_READ,
                            _swmr_read_access())
    except (OSError, RuntimeError):
        raise error from None
    return h5py.File(fid)


# bytes kept for the texts that a run rewrites at its end: rewritten in place, they leave the
# root group's header where it is (a grown one would move to the end of the file, where any cut
# of a complete file would take it)
TEXT_ROOM = {"status": 16, "message": 4096}


def set_attrs(f, attrs):
    """Root attributes; text as fixed-length UTF-8, kept in the object header under its
    checksum (variable-length text lives in HDF5's global heap, which has no checksum and on
    whose zeroed bytes, e.g. of a file cut short, HDF5 loops forever). A value that fits the
    attribute already there is written into it in place."""
    for key, value in attrs.items():
        size = None
        if isinstance(value, str):
            size = len(value.encode())
            value = np.array(value.encode(), dtype=h5py.string_dtype(
                "utf-8", max(1, size, TEXT_ROOM.get(key, 0))))
        value = np.asarray(value)
        if key in f.attrs:
            old = f.attrs.get_id(key)
            fits = old.dtype == value.dtype or (size is not None and old.dtype.kind == "S"
                                                 and size <= old.dtype.itemsize)
            if old.shape == value.shape and fits:
                f.attrs.modify(key, value)
                continue
        f.attrs[key] = value


def get_attrs(f):
    """The root attributes, text as str (fixed-length text reads as bytes); DamagedResults if
    a text is not UTF-8."""
    attrs = {}
    for key, value in f.attrs.items():
        try:
            attrs[key] = value.decode() if isinstance(value, bytes) else value
            if isinstance(attrs[key], str):
                attrs[key].encode()  # text of earlier versions: undecodable bytes as surrogates
        except UnicodeError:
            raise DamagedResults(f"its '/' attribute {key} is damaged (not UTF-8 "
                                 "text)") from None
    return attrs


def create_series(f, name, steps, chunk):
    """A time series (resizable along time) holding `steps`, (n, ...): `chunk` steps a chunk
    (fewer for large steps), compressed and checksummed."""
    shape = steps.shape[1:]
    chunk = max(1, min(chunk, CHUNK_BYTES // max(1, steps[0].nbytes)))
    f.create_dataset(name, data=steps, maxshape=(None,) + shape, chunks=(chunk,) + shape,
                     **FILTERS)


def create_constant(f, name, value):
    """A dataset without a time axis, checksummed like the series (fletcher32 needs chunks)."""
    if getattr(value, "size", 1) and getattr(value, "ndim", 0):
        f.create_dataset(name, data=value, chunks=value.shape, fletcher32=True)
    else:
        f[name] = value


def publish(path, build, copy=False):
    """Write a complete file by `build(file)` under a temporary name, a new file or (`copy`) a
    copy of `path`, and move it over `path`: a kill leaves the old file or the new one, never
    one flagged as open for writing outside SWMR mode (which no reader opens). A failure
    (disk full) leaves the old file and no temporary one."""
    tmp = path.with_name(path.name + ".tmp")
    try:
        if copy:
            shutil.copyfile(path, tmp)
        with h5py.File(tmp, "r+" if copy else "w", libver="latest") as f:
            build(f)
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def repack(src, dst, chunk):
    """Copy the open file `src` into the new file `dst`, written once from its first byte:
    without the space of chunks that SWMR appending wrote anew (HDF5 never reuses it there),
    and every time series whose chunks are shorter than `chunk` steps and REPACK_BYTES (a
    slow start's pace set them) chunked anew by `chunk` (:func:`create_series`); the rest,
    the bulk of a large file, copied as it is, chunk by chunk without recompressing (layout,
    filters: the checkpoint's history keeps an entry a chunk). Attributes as they are (text as
    fixed-length UTF-8)."""
    set_attrs(dst, get_attrs(src))
    _repack_group(src, dst, chunk)


def _repack_group(src, dst, chunk):
    for name, obj in src.items():
        if isinstance(obj, h5py.Group):
            group = dst.create_group(name)
            set_attrs(group, get_attrs(obj))
            _repack_group(obj, group, chunk)
        elif obj.maxshape[:1] == (None,) and not obj.name.startswith("/checkpoint/") \
                and _short_chunks(obj, chunk):
            _copy_series(obj, dst, name, chunk)
        else:
            src.copy(obj, dst, name=name)


def _short_chunks(ds, chunk):
    """Whether the time series' chunks hold fewer than `chunk` steps (fewer for large steps,
    as create_series sets them) and fewer than REPACK_BYTES."""
    row = max(1, ds.dtype.itemsize * int(np.prod(ds.shape[1:], dtype=np.int64)))
    steps = ds.chunks[0] if ds.chunks else 0
    return steps < min(chunk, CHUNK_BYTES // row) and steps * row < REPACK_BYTES


def _copy_series(ds, dst, name, chunk):
    """Time series `ds` into `dst` chunked by `chunk` steps, read and written in slices of
    whole chunks of at most CHUNK_BYTES · 16 (the memory it takes)."""
    row = max(1, ds.dtype.itemsize * int(np.prod(ds.shape[1:], dtype=np.int64)))
    steps = max(1, min(chunk, CHUNK_BYTES // row))
    out = dst.create_dataset(name, shape=ds.shape, dtype=ds.dtype, maxshape=ds.maxshape,
                             chunks=(steps,) + ds.shape[1:], **FILTERS)
    part = steps * max(1, 16 * CHUNK_BYTES // (steps * row))
    for start in range(0, ds.shape[0], part):
        out[start:start + part] = ds[start:start + part]
    for key, value in ds.attrs.items():
        out.attrs[key] = value


def open_swmr(path):
    """Open a closed results file for appending, in SWMR mode from its first byte written."""
    flags = h5py.h5f.ACC_RDWR | h5py.h5f.ACC_SWMR_WRITE
    return h5py.File(h5py.h5f.open(os.fsencode(path), flags, _latest_access()))


class DiskFull(OSError):
    """The file system (or the file-size limit) has no room for the next write."""


RESERVE = 2**16  # kept free for the final status (a copy of the file's root attributes)


def check_room(path, nbytes, copy=False):
    """Raise DiskFull unless `nbytes` more (and RESERVE) fit into `path` (`copy`: into a new
    file beside it) and its file system: the file-size limit of the process and the space
    free to it. A write HDF5 could not finish would leave its metadata half-written; this
    check stops before it starts."""
    path = Path(path)
    need = nbytes + RESERVE
    size = path.stat().st_size if path.exists() and not copy else 0
    limit = resource.getrlimit(resource.RLIMIT_FSIZE)[0]
    if limit != resource.RLIM_INFINITY and size + need > limit:
        raise DiskFull(errno.EFBIG, f"the file-size limit ({limit} bytes) leaves no room for "
                       f"the next {nbytes} bytes", str(path))
    fs = os.statvfs(path.parent)
    if fs.f_bavail * fs.f_frsize < need:
        raise DiskFull(errno.ENOSPC, f"the disk has {fs.f_bavail * fs.f_frsize} bytes free, "
                       f"the next write needs {nbytes}", str(path))
