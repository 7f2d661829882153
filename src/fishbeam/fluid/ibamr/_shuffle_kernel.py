"""The compiled loop (numba) of :mod:`fishbeam.fluid.ibamr.hdf5_chunks`: a shuffled chunk's bytes
put back together, in the machine's byte order, straight into the destination (in numpy the
transpose and the byte swap are two copies, as long as the inflating itself). Compiled once per
checkout and cached next to this file (``cache=True``)."""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def unshuffle(raw, chunk, place, dest, start, stop):
    """Write the first ``stop - start`` values of a shuffled chunk into values ``start`` to
    ``stop`` of ``dest`` (their bytes, uint8).

    ``raw`` (uint8, ``width * chunk``) holds byte 0 of each of the chunk's ``chunk`` values, then
    byte 1 of each, and so on (HDF5's shuffle filter); ``place`` (``width``,) says where byte ``j``
    of a stored value goes in the machine's value (its bytes reversed where the file's byte order
    is not the machine's). Four-byte values (IBAMR's float32) are assembled as words, ``place``
    then giving each byte's shift in bits; other widths go byte by byte."""
    width = place.size
    count = stop - start
    if width == 4:
        words = dest.view(np.uint32)
        s0, s1, s2, s3 = place[0], place[1], place[2], place[3]
        for i in range(count):
            words[start + i] = (
                (np.uint32(raw[i]) << s0)
                | (np.uint32(raw[chunk + i]) << s1)
                | (np.uint32(raw[2 * chunk + i]) << s2)
                | (np.uint32(raw[3 * chunk + i]) << s3)
            )
        return
    for j in range(width):
        k = place[j]
        row = j * chunk
        for i in range(count):
            dest[(start + i) * width + k] = raw[row + i]
