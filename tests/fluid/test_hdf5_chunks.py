"""The chunk-by-chunk read of fishbeam.fluid.ibamr.hdf5_chunks against HDF5's own read: on every
dataset of a dump IBAMR itself wrote, and on datasets written here with each layout and filter
pipeline it decodes or hands back to HDF5."""

from pathlib import Path

import h5py
import numpy as np
import pytest

from fishbeam.fluid.ibamr import hdf5_chunks
from fishbeam.fluid.ibamr.hdf5_chunks import read_into
from fishbeam.fluid.ibamr.reader import VisItDump
from fishbeam.io import InputError

ROOT = Path(__file__).resolve().parents[2]
EEL_DUMP = ROOT / "data" / "ibamr-eel3d" / "viz_eel3d" / "visit_dump.00040"


def _datasets(path):
    found = []
    with h5py.File(path, "r") as f:
        f.visititems(lambda name, obj: found.append(name) if isinstance(obj, h5py.Dataset) else None)
    return found


def _both_reads(f, name, dtype=None):
    """(read_into's values, HDF5's values) of dataset ``name`` of open file ``f``."""
    ds = h5py.h5d.open(f.id, name.encode())
    out = np.empty(int(np.prod(ds.shape)), dtype or ds.dtype.newbyteorder("="))
    read_into(ds, out)
    return out, f[name][()].astype(out.dtype).ravel()


def test_ibamr_s_own_patches_decode_as_hdf5_reads_them():
    """Every patch dataset of one of IBAMR's own dumps (big-endian float32, shuffle + deflate at
    level 5, chunks of 4096 values): the values HDF5 gives, bit for bit, all of them decoded here."""
    files = sorted(EEL_DUMP.glob("processor_cluster.*.samrai"))
    assert files
    decoded = total = 0
    for path in files:
        with h5py.File(path, "r") as f:
            for name in _datasets(path):
                if "/patch." not in name:
                    continue
                ds = h5py.h5d.open(f.id, name.encode())
                total += 1
                decoded += hdf5_chunks._chunk_layout(ds) is not None
                mine, hdf5 = _both_reads(f, name)
                assert mine.view(np.uint32).tolist() == hdf5.view(np.uint32).tolist(), name
    assert decoded == total > 20  # the path under test, not HDF5's fallback


CASES = {  # name: (h5py create_dataset options, decoded here)
    "shuffle+deflate, partial last chunk": (dict(chunks=(1000,), shuffle=True, compression="gzip"), True),
    "deflate only, level 9": (dict(chunks=(777,), compression="gzip", compression_opts=9), True),
    "shuffle only": (dict(chunks=(512,), shuffle=True), True),
    "chunked, no filter": (dict(chunks=(4096,)), True),
    "contiguous": (dict(), False),
    "fletcher32 checksum": (dict(chunks=(1000,), shuffle=True, compression="gzip", fletcher32=True), False),
    "lzf": (dict(chunks=(1000,), compression="lzf"), False),
    "two dimensions": (dict(chunks=(10, 87), shuffle=True, compression="gzip"), False),
}


@pytest.mark.parametrize("case", CASES)
@pytest.mark.parametrize("dtype", [">f4", "<f4", ">f8", "<i4", ">i2"])
def test_every_layout_reads_as_hdf5_does(tmp_path, case, dtype):
    options, decoded = CASES[case]
    values = (np.random.default_rng(0).normal(size=4321) * 1e3).astype(dtype)
    if case == "two dimensions":
        values = values[:4320].reshape(48, 90)
    with h5py.File(tmp_path / "d.h5", "w") as f:
        f.create_dataset("x", data=values, **options)
    with h5py.File(tmp_path / "d.h5", "r") as f:
        assert (hdf5_chunks._chunk_layout(h5py.h5d.open(f.id, b"x")) is not None) == decoded
        for out_dtype in (None, np.float64):  # as stored, and converted on the way
            mine, hdf5 = _both_reads(f, "x", out_dtype)
            assert np.array_equal(mine, hdf5) and np.array_equal(mine, values.astype(mine.dtype).ravel())


def test_without_libdeflate_hdf5_reads_everything(tmp_path, monkeypatch):
    values = np.arange(3000, dtype=">f4")
    with h5py.File(tmp_path / "d.h5", "w") as f:
        f.create_dataset("x", data=values, chunks=(1000,), shuffle=True, compression="gzip")
    monkeypatch.setattr(hdf5_chunks, "deflate", None)
    with h5py.File(tmp_path / "d.h5", "r") as f:
        mine, _ = _both_reads(f, "x")
    assert np.array_equal(mine, values)


def test_a_chunk_stored_unfiltered_and_an_unwritten_chunk_go_to_hdf5(tmp_path):
    """A writer may store a chunk with its filters skipped (the chunk's filter mask), and leave
    chunks unwritten (HDF5 gives the fill value): both read as HDF5 reads them."""
    with h5py.File(tmp_path / "d.h5", "w") as f:
        ds = f.create_dataset("masked", shape=(2000,), dtype="<f4", chunks=(1000,), shuffle=True, compression="gzip")
        ds[:1000] = np.arange(1000)
        ds.id.write_direct_chunk((1000,), np.full(1000, 7.0, "<f4").tobytes(), filter_mask=0b11)
        sparse = f.create_dataset("sparse", shape=(3000,), dtype="<f4", chunks=(1000,), compression="gzip", fillvalue=9)
        sparse[:1000] = 1.0
    with h5py.File(tmp_path / "d.h5", "r") as f:
        for name in ("masked", "sparse"):
            mine, hdf5 = _both_reads(f, name)
            assert np.array_equal(mine, hdf5), name
        assert np.all(_both_reads(f, "masked")[0][1000:] == 7.0)


def test_a_damaged_chunk_names_the_file_and_dataset(tmp_path):
    """Bytes of a patch's stored chunk overwritten: the reader's InputError names the file and the
    dataset, as for a truncated file."""
    src = EEL_DUMP
    dump = tmp_path / src.name
    dump.mkdir()
    for path in src.iterdir():
        (dump / path.name).write_bytes(path.read_bytes())
    d = VisItDump.open(dump)
    patch = d.patches[0]
    cluster = dump / f"processor_cluster.{patch.cluster:05d}.samrai"
    name = f"processor.{patch.processor:05d}/level.{patch.level:05d}/patch.{patch.number:05d}/P"
    with h5py.File(cluster, "r") as f:
        info = f[name].id.get_chunk_info(0)
    data = bytearray(cluster.read_bytes())
    data[info.byte_offset + 2 : info.byte_offset + info.size] = bytes(info.size - 2)  # the stream after its header
    cluster.write_bytes(bytes(data))
    with pytest.raises(InputError, match=rf"processor_cluster.*{name}.*cannot be read"):
        VisItDump.open(dump).read_stored(patch, "P")
