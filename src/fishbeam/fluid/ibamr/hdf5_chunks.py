"""A dataset read by its stored chunks: h5py's ``read_direct_chunk`` hands over each chunk's
bytes as the file holds them, and the two filters IBAMR's HDF5 files use are undone here: deflate
by libdeflate (the ``deflate`` package, environment.txt) and the byte shuffle by a compiled loop
(:mod:`fishbeam.fluid.ibamr._shuffle_kernel`) that writes the values straight into their array.

Inflating is most of a patch's read, and libdeflate inflates about twice as fast as the zlib in
HDF5's filter pipeline (``benchmarks/fluid_scale.py`` prints both reads; measured figures in
``docs/benchmarks.md``). The values are the same bit for bit (tested on IBAMR's own dumps):
deflate is lossless and the shuffle a permutation of bytes. Whatever else a dataset holds (a
contiguous or compact layout, another filter such as a checksum, a chunk whose filters the writer
skipped, chunks never written), and every dataset where libdeflate is not installed, is read by
HDF5 itself.
"""

from __future__ import annotations

import functools
import sys

import h5py
import numpy as np

try:
    import deflate
except ImportError:  # HDF5 reads every dataset
    deflate = None

# the pipelines decoded here, in the writer's order: shuffle (if any) before deflate
_SHUFFLE, _DEFLATE = h5py.h5z.FILTER_SHUFFLE, h5py.h5z.FILTER_DEFLATE
_DECODED = {(), (_DEFLATE,), (_SHUFFLE,), (_SHUFFLE, _DEFLATE)}


def read_into(dataset: h5py.h5d.DatasetID, out: np.ndarray) -> None:
    """Read all of ``dataset`` (h5py's low-level dataset) into ``out`` (1-D, of the dataset's
    size, any numeric dtype: the values are converted as HDF5 would; a dataset of several
    dimensions in C order). Chunks of a 1-D dataset filtered by shuffle and deflate only are
    decoded here; anything else goes through HDF5's read.

    Raises OSError where a chunk's bytes do not decode (a damaged file), as HDF5's read does.
    """
    layout = _chunk_layout(dataset) if deflate is not None else None
    if layout is None:
        _hdf5_read(dataset, out)
        return
    chunk, filters = layout
    n, dtype = out.size, dataset.dtype
    width = dtype.itemsize
    # shuffled values put back in one compiled pass, their bytes straight into out (out in the
    # stored type, machine order); otherwise numpy transposes and converts
    direct = _SHUFFLE in filters and width > 1 and out.dtype == dtype.newbyteorder("=") and out.flags.c_contiguous
    if direct:
        from fishbeam.fluid.ibamr._shuffle_kernel import unshuffle

        out_bytes, place = out.view(np.uint8), _byte_places(width, not dtype.isnative)
    for k in range(-(-n // chunk)):
        try:
            mask, stored = dataset.read_direct_chunk((k * chunk,))
        except RuntimeError:  # a chunk never written ("chunk storage is not allocated"): HDF5 gives its fill value
            mask = -1
        if mask:  # or the writer skipped a filter for this chunk
            _hdf5_read(dataset, out)
            return
        raw = _inflate(stored, k, chunk * width) if _DEFLATE in filters else stored
        if len(raw) != chunk * width:
            raise OSError(f"chunk {k} decodes to {len(raw)} bytes, not the {chunk * width} of {chunk} values")
        stop = min(n, (k + 1) * chunk)
        if direct:
            unshuffle(np.frombuffer(raw, np.uint8), chunk, place, out_bytes, k * chunk, stop)
            continue
        if _SHUFFLE in filters:  # the writer stored byte 0 of every value, then byte 1, ...
            raw = np.ascontiguousarray(np.frombuffer(raw, np.uint8).reshape(width, chunk).T)
        out[k * chunk : stop] = np.frombuffer(raw, dtype)[: stop - k * chunk]


def _hdf5_read(dataset, out):
    """HDF5's own read of the whole dataset into ``out`` (1-D, its values in C order)."""
    dataset.read(h5py.h5s.create_simple((out.size,)), h5py.h5s.ALL, out)


@functools.lru_cache(maxsize=None)
def _byte_places(width, swap):
    """Where byte ``j`` of a stored value goes in the machine's value: its index, or for four-byte
    values its shift in bits (see :func:`fishbeam.fluid.ibamr._shuffle_kernel.unshuffle`)."""
    index = np.arange(width, dtype=np.int64)[::-1] if swap else np.arange(width, dtype=np.int64)
    if width == 4:
        index = 8 * (index if sys.byteorder == "little" else width - 1 - index)
    places = np.ascontiguousarray(index)
    places.flags.writeable = False  # shared by every call (cached)
    return places


def _chunk_layout(dataset: h5py.h5d.DatasetID):
    """``(chunk length, filter ids)`` of a chunked 1-D dataset of numbers whose filter pipeline is
    one decoded here, else None."""
    plist = dataset.get_create_plist()
    if plist.get_layout() != h5py.h5d.CHUNKED or len(dataset.shape) != 1:
        return None
    if dataset.dtype.kind not in "fiu":
        return None
    filters = tuple(plist.get_filter(i)[0] for i in range(plist.get_nfilters()))
    if filters not in _DECODED:
        return None
    return int(plist.get_chunk()[0]), filters


def _inflate(stored, k, size):
    """The zlib stream of chunk ``k`` inflated (``size`` bytes expected: a longer stream fails)."""
    try:
        return deflate.zlib_decompress(stored, size)
    except deflate.DeflateError as exc:
        raise OSError(f"chunk {k} does not inflate to {size} bytes ({exc})") from exc
