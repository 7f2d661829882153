"""The scalable AMR sampler and the enclosed-volume rule: the same answers as the whole-field
algorithm on real IBAMR output, bounded memory on many patches and points, each patch read once."""

import tracemalloc
from pathlib import Path

import numpy as np
import pytest

from fishbeam.fluid.ibamr import bricks
from fishbeam.fluid.ibamr import sampler as amr
from fishbeam.fluid.ibamr import controlvolume as cv
from fishbeam.fluid.ibamr.sampler import Sampler, WholeFieldSampler
from fishbeam.fluid.ibamr.reader import VisItDump
from fishbeam.body.morphology import larva_morphology
from fishbeam.validation.reference.dumps import tiled_hierarchy, write_visit_dump
from fishbeam.fluid.ibamr.surface import body_surface

REAL = Path(__file__).parents[2] / "data" / "ibamr-eel3d" / "viz_eel3d"


@pytest.mark.parametrize("dump", ["visit_dump.00120", "visit_dump.00200"])
@pytest.mark.parametrize("variable", ["U", "P"])
def test_brick_sampler_equals_the_whole_field_algorithm_on_real_ibamr_output(dump, variable):
    """Values, gradients and levels bit for bit, at points over every level of IBAMR's own dump
    (node- and cell-centred data, anisotropic cells, patch boundaries, coarse-level fallbacks)."""
    d = VisItDump.open(REAL / dump)
    info = d.describe()
    rng = np.random.default_rng(7)
    fine = info["levels"][-1]
    pts = np.concatenate(
        [
            rng.uniform(fine["box_lower"], fine["box_upper"], (4000, 3)),
            rng.uniform(np.array(info["domain_lower"]) + 1e-6, np.array(info["domain_upper"]) - 1e-6, (2000, 3)),
        ]
    )
    for gradient in (False, True):
        a = Sampler(d, variable).sample(pts, gradient=gradient)
        b = WholeFieldSampler(d, variable).sample(pts, gradient=gradient)
        np.testing.assert_array_equal(a[0], b[0])
        np.testing.assert_array_equal(a[2], b[2])
        if gradient:
            np.testing.assert_array_equal(a[1], b[1])
    assert len(np.unique(a[2])) == 3  # every level was used


def test_brick_sampler_reads_only_touched_patches_once_and_splits_blocks(monkeypatch):
    """Across calls and blocks (BLOCK made small), every patch is read once, and a point set that
    touches one corner of the finest level reads fewer patches than the dump holds."""
    monkeypatch.setattr(amr, "BLOCK", 97)
    d = VisItDump.open(REAL / "visit_dump.00160")
    reads = []
    s = Sampler(d, "U")
    original = s._read

    def counting(patch):
        if patch.index not in s._cache:
            reads.append(patch.index)
        return original(patch)

    s._read = counting
    fine = d.describe()["levels"][-1]
    lo, hi = np.array(fine["box_lower"]), np.array(fine["box_upper"])
    pts = np.random.default_rng(1).uniform(lo, lo + 0.2 * (hi - lo), (1000, 3))
    v1, g1, _ = s.sample(pts, gradient=True)
    v2, _, _ = s.sample(pts[::-1], gradient=False)
    assert len(reads) == len(set(reads)) < len(d.patches)
    np.testing.assert_array_equal(v1[::-1], v2)
    ref = WholeFieldSampler(d, "U").sample(pts, gradient=True)
    np.testing.assert_array_equal(g1, ref[1])


def test_sampling_memory_does_not_grow_with_points_times_patches(tmp_path):
    """A level cut into 1728 patches of 4^3 cells and 300 000 points: the old patch test alone
    would allocate points x patches x 3 booleans (1.6 GB); the sampler stays under 150 MB and
    interpolates a linear field exactly."""
    n = 48
    xlo, levels = tiled_hierarchy([0.0, 0.0, 0.0], [1.0, 1.0, 1.0], [n, n, n], [], max_patch=4)
    assert len(levels[0].boxes) == 1728

    def field(x):
        return np.stack([1 + 2 * x[:, 0] - x[:, 1], 3 * x[:, 2], x[:, 0] + x[:, 1] + x[:, 2]], 1)

    folder = write_visit_dump(tmp_path / "visit_dump.00000", 0.0, 0, xlo, levels, {"U": (field, False)}, n_clusters=4)
    pts = np.random.default_rng(3).uniform(0.01, 0.99, (300_000, 3))
    with VisItDump.open(folder) as d:
        tracemalloc.start()
        v, _, _ = Sampler(d, "U").sample(pts)
        peak = tracemalloc.get_traced_memory()[1]
        tracemalloc.stop()
    assert peak < 150e6, peak
    np.testing.assert_allclose(v, field(pts), rtol=0, atol=2e-6)  # float32 data


def test_cell_centred_data_across_levels_and_patches(tmp_path):
    """Cell-centred data on a 2-level tiled hierarchy: a linear field is interpolated exactly and
    its gradient is exact, the same as the whole-field algorithm, on both levels."""
    box = ([0.5, 0.25, 0.25], [1.5, 0.75, 0.75])
    xlo, levels = tiled_hierarchy([0, 0, 0], [2.0, 1.0, 1.0], [16, 8, 8], [box], 2, 5)

    def field(x):
        return (3 * x[:, 0] - x[:, 1] + 0.5 * x[:, 2])[:, None]

    folder = write_visit_dump(tmp_path / "visit_dump.00000", 0.0, 0, xlo, levels, {"C": (field, True)})
    pts = np.random.default_rng(5).uniform([0.1, 0.1, 0.1], [1.9, 0.9, 0.9], (3000, 3))
    with VisItDump.open(folder) as d:
        v, g, lev = Sampler(d, "C").sample(pts, gradient=True)
        ref = WholeFieldSampler(d, "C").sample(pts, gradient=True)
    assert set(np.unique(lev)) == {0, 1}
    np.testing.assert_allclose(v, field(pts), atol=2e-6)
    np.testing.assert_allclose(g[:, 0], np.tile([3.0, -1.0, 0.5], (len(pts), 1)), atol=2e-5)
    for a, b in zip((v, g, lev), ref):
        np.testing.assert_array_equal(a, b)


def test_tiled_hierarchy_nests_and_covers():
    xlo, levels = tiled_hierarchy([0, 0, 0], [8.0, 4.0, 4.0], [16, 8, 8], [([2, 1, 1], [6, 3, 3])], 2, 5)
    for L, lev in enumerate(levels):
        cells = np.zeros(tuple(np.max([u for _, u in lev.boxes], axis=0) + 1), int)
        for lo, hi in lev.boxes:
            assert np.all(hi - lo + 1 <= 5)
            cells[tuple(slice(a, b + 1) for a, b in zip(lo, hi))] += 1
        assert cells.max() == 1  # disjoint
    lo1 = np.min([lo for lo, _ in levels[1].boxes], axis=0)
    hi1 = np.max([hi for _, hi in levels[1].boxes], axis=0)
    assert np.all(lo1 % 2 == 0) and np.all((hi1 + 1) % 2 == 0)  # aligned to the coarser cells
    assert np.all(lo1 // 2 >= 1) and np.all(hi1 // 2 <= np.array([16, 8, 8]) - 2)  # nested inside level 0


def _larva_surface(offset):
    m = larva_morphology()
    s = m.s.values
    cl = np.stack([s, 2e-4 * np.sin(2 * np.pi * s / s[-1]), 0 * s], 1)
    return body_surface(
        cl,
        s,
        m.width.values,
        m.height.values,
        np.array([0.0, 0, 1]),
        40,
        rings_per_segment=6,
        points_per_ring=48,
        offset=offset,
    )


def test_zoned_quadrature_is_exact_for_volume_and_linear_fields():
    """The band and core rule with per-cell counts integrates 1 and x exactly (the blend's
    Jacobian is exact): the mesh's volume and centroid, whatever the counts."""
    surf = _larva_surface(5e-5)
    sizes = cv.station_cell_sizes(surf)
    for ppc, core, band in ((1.5, 0.5, 8e-5), (1.0, None, 0.0), (2.5, 0.25, 4e-5)):
        counts = cv.quadrature_counts(sizes, ppc, 1.5e-5, band, core)
        blocks = list(cv.quadrature_blocks(surf, counts, max_points=20_000))
        assert len(blocks) > 1
        w = np.concatenate([b["weights"] for b in blocks])
        x = np.concatenate([b["points"] for b in blocks])
        assert w.sum() == pytest.approx(surf.mesh.volume, rel=1e-9)
        # the rule spans bilinear quads, the mesh their two triangles: equal to ~1e-9 of the length
        np.testing.assert_allclose((x * w[:, None]).sum(0)[:2] / w.sum(), surf.mesh.center_mass[:2], rtol=0, atol=4e-12)
        for b in blocks:  # every point's station and segment
            assert b["s_values"][b["s_index"]].shape == b["weights"].shape
            np.testing.assert_array_equal(b["s_segment"][b["s_index"]], b["segment"])


def test_compiled_enclosed_rule_equals_the_vectorised_blend():
    """The blocks' points and weights (compiled, point by point) are those of the blend written
    with numpy broadcasting (``_cell_rule``), cell group by cell group, to round-off; the
    stations' arc lengths and segments follow."""
    from fishbeam.fluid.ibamr import quadrature as qd

    surf = _larva_surface(5e-5)
    counts = cv.quadrature_counts(cv.station_cell_sizes(surf), 1.5, 1.5e-5, 8e-5, 0.5)
    (block,) = cv.quadrature_blocks(surf, counts, max_points=np.inf)
    V, C, st, cell_seg = qd._station_cells(surf)
    zones = qd._zones(counts, V.shape[0] - 1)
    ends = np.concatenate([zones[:, 1:, 0], np.ones((zones.shape[0], 1))], axis=1)
    _, J1, _, _ = qd._cell_rule(V, C, st, np.arange(zones.shape[0]), (1, 1, 1))
    sign = np.sign(np.median(J1[J1 != 0]))
    pts, wts, jac, sv = [], [], [], []
    cells = np.arange(zones.shape[0])
    for z in range(zones.shape[1]):
        zc = zones[:, z, 1:].astype(int)
        for c in np.unique(zc[zc.min(axis=1) > 0], axis=0):
            k = cells[np.all(zc == c, axis=1)]
            X, J, W, s_axial = qd._cell_rule(V, C, st, k, tuple(c), zones[k, z, 0], r1=ends[k, z])
            pts.append(X.reshape(-1, 3))
            wts.append((sign * J * W).ravel())
            jac.append((sign * J).ravel())
            sv.append(s_axial.ravel())
    scale = np.abs(block["points"]).max()
    np.testing.assert_allclose(block["points"], np.concatenate(pts), rtol=0, atol=1e-15 * scale)
    np.testing.assert_allclose(
        block["weights"], np.concatenate(wts), rtol=0, atol=1e-14 * np.abs(block["weights"]).max()
    )
    np.testing.assert_allclose(block["s_values"], np.concatenate(sv), rtol=0, atol=1e-15 * st.max())
    jac = np.concatenate(jac)
    np.testing.assert_allclose(block["jacobian_range"], (jac.min(), jac.max()), rtol=0, atol=1e-14 * jac.max())


def test_mesh_volume_is_trimesh_s():
    """The offset surface's own enclosed volume (the divergence theorem over its faces) is
    trimesh's, and positive: the faces wind outward."""
    for offset in (0.0, 5e-5):
        surf = _larva_surface(offset)
        assert surf.volume > 0
        assert surf.volume == pytest.approx(surf.mesh.volume, rel=1e-12)


def test_quadrature_counts_follow_the_cells():
    """Counts per cell from its own size: more points where the volume is thick, a core of few
    points inside the band, at least one point, and one more only past 5 % of a whole cell."""
    surf = _larva_surface(5e-5)
    sizes = cv.station_cell_sizes(surf)
    counts = cv.quadrature_counts(sizes, 2.0, 1.5e-5, 8e-5, 0.5)
    band, core = counts[:, 1, 1:], counts[:, 0, 1:]
    assert band.min() >= 1
    thick, thin = np.argmax(sizes[:, 1]), np.argmin(sizes[6:-7, 1]) + 6  # body cells (not the caps)
    assert band[thick].prod() + core[thick].prod() > band[thin].prod() + core[thin].prod()
    assert np.all(core[counts[:, 1, 0] == 0] == 0)  # no core where the band fills the section
    assert np.all(counts[:, 1, 0] < 1)
    one = cv.quadrature_counts(np.array([[1.02e-5, 1e-5, 1e-5, 2.05e-5]]), 1.0, 1e-5)
    np.testing.assert_array_equal(one[0, 1, 1:], [2, 2, 2])  # 2.05 cells: within 5 % of 2
    two = cv.quadrature_counts(np.array([[3.02e-5, 1e-5, 1e-5, 4.2e-5]]), 1.0, 1e-5)
    np.testing.assert_array_equal(two[0, 1, 1:], [3, 2, 5])


def test_memory_error_names_the_dump_and_the_point_set(monkeypatch):
    """Out of memory while sampling: the message names the dump folder, the variable, what was being
    sampled and what to change."""
    from fishbeam.fluid.ibamr.interior import sample_named

    d = VisItDump.open(REAL / "visit_dump.00040")
    s = Sampler(d, "U")

    def exhausted(points, gradient=False, bounds=None):
        raise MemoryError("Unable to allocate 14.9 GiB")

    monkeypatch.setattr(s, "sample", exhausted)
    with pytest.raises(MemoryError) as err:
        sample_named(s, np.zeros((3, 3)), False, "the enclosed-volume quadrature (3 points of a block)")
    msg = str(err.value)
    assert "visit_dump.00040" in msg and "'U'" in msg and "enclosed-volume quadrature" in msg and "mem_mb" in msg


def test_each_brick_is_allocated_once_across_calls():
    """Point sets that overlap earlier ones (stencils crossing into bricks already looked at) add
    only the bricks not held yet: every allocated brick has exactly one slot."""
    d = VisItDump.open(REAL / "visit_dump.00160")
    s = Sampler(d, "U")
    fine = d.describe()["levels"][-1]
    lo, hi = np.array(fine["box_lower"]), np.array(fine["box_upper"])
    rng = np.random.default_rng(2)
    for shift in (0.0, 0.05, 0.1):
        s.sample(rng.uniform(lo + shift * (hi - lo), lo + (shift + 0.3) * (hi - lo), (3000, 3)), gradient=True)
    b = s._bricks[d.n_levels - 1]
    assert b.n == np.count_nonzero(b.table) and len(set(b.table[b.table > 0])) == b.n


@pytest.mark.parametrize("variable", ["U", "P"])
def test_the_bricks_room_past_the_allocated_ones_is_never_read(monkeypatch, variable):
    """The bricks' room past the allocated ones is left as the system gives it: filled here with
    finite garbage and marked inside a patch at every growth (growing from a room of two bricks,
    call after call), the answers are still the whole-field algorithm's bit for bit, because each
    brick is cleared as it is taken."""
    monkeypatch.setattr(bricks, "RESERVE", 1)  # the first room: two bricks, then doubling
    grown = []
    reserve = bricks.Bricks._reserve

    def dirty_reserve(self, slots):
        reserve(self, slots)
        self._data[self.n + 1 :] = 7.0
        self._cells[self.n + 1 :] = True
        grown.append(self._data.shape[0])

    monkeypatch.setattr(bricks.Bricks, "_reserve", dirty_reserve)
    d = VisItDump.open(REAL / "visit_dump.00200")
    info = d.describe()
    rng = np.random.default_rng(11)
    lo, hi = np.array(info["domain_lower"]) + 1e-6, np.array(info["domain_upper"]) - 1e-6
    s, ref = Sampler(d, variable), WholeFieldSampler(d, variable)
    for part in range(3):  # bricks added over three calls
        pts = rng.uniform(lo + part / 3 * (hi - lo), lo + (part + 1) / 3 * (hi - lo), (2000, 3))
        for x, y in zip(s.sample(pts, gradient=True), ref.sample(pts, gradient=True)):
            np.testing.assert_array_equal(x, y)
    assert len(set(grown)) > 3  # the room grew several times


@pytest.mark.parametrize("variable", ["U", "P"])
def test_sparse_brick_index_equals_the_dense_one(monkeypatch, variable):
    """Levels too large for a dense table of bricks are searched by sorted ids: the same answers."""
    monkeypatch.setattr(bricks, "DENSE_TABLE", 0)
    d = VisItDump.open(REAL / "visit_dump.00200")
    info = d.describe()
    rng = np.random.default_rng(4)
    pts = rng.uniform(np.array(info["domain_lower"]) + 1e-6, np.array(info["domain_upper"]) - 1e-6, (3000, 3))
    s = Sampler(d, variable)
    a = s.sample(pts, gradient=True)
    a2 = s.sample(pts[::-1], gradient=False)  # bricks added over two calls
    assert s._bricks[d.n_levels - 1].table is None
    ref = WholeFieldSampler(d, variable).sample(pts, gradient=True)
    for x, y in zip(a, ref):
        np.testing.assert_array_equal(x, y)
    np.testing.assert_array_equal(a2[0], a[0][::-1])


def test_the_quadrature_s_cell_boxes_hold_its_points():
    """Every Gauss point of a block lies in one of the boxes the block gives for its cells (what
    lets the sampler skip the per-point search for new bricks)."""
    surf = _larva_surface(5e-5)
    counts = cv.quadrature_counts(cv.station_cell_sizes(surf), 1.5, 1.5e-5, 8e-5, 0.5)
    blocks = list(cv.quadrature_blocks(surf, counts, max_points=20000))
    assert len(blocks) > 3
    rng = np.random.default_rng(5)
    for block in blocks:
        lo, hi = block["cell_bounds"]
        pts = block["points"][rng.choice(len(block["points"]), 2000)]
        inside = np.all((pts[:, None] >= lo[None]) & (pts[:, None] <= hi[None]), axis=2)
        assert inside.any(axis=1).all()
        assert len(lo) < 0.2 * len(block["points"])  # a box a cell, far fewer than the points


def test_bricks_found_from_boxes_around_the_points_sample_the_same(monkeypatch):
    """With boxes around the points (the enclosed volume's cells), the bricks are found from the
    boxes, without the per-point search: the answers are those without the boxes bit for bit
    (levels included), from the bricks the points need and a few more."""
    from fishbeam.fluid.ibamr import _brick_kernels

    calls = []
    search = _brick_kernels.fresh_bricks
    monkeypatch.setattr(_brick_kernels, "fresh_bricks", lambda *a: calls.append(1) or search(*a))
    d = VisItDump.open(REAL / "visit_dump.00160")
    fine = d.describe()["levels"][-1]
    lo, hi = np.array(fine["box_lower"]), np.array(fine["box_upper"])
    rng = np.random.default_rng(3)
    with_boxes, plain = Sampler(d, "U"), Sampler(d, "U")
    for a, b in ((0.0, 0.5), (0.1, 0.4), (0.3, 1.0)):  # the second inside the first, the third beyond
        pts = rng.uniform(lo + a * (hi - lo), lo + b * (hi - lo), (3000, 3))
        boxes = [np.array([p.min(axis=0), p.max(axis=0)]) for p in np.array_split(pts[np.argsort(pts[:, 0])], 7)]
        calls.clear()
        got = with_boxes.sample(pts, bounds=(np.array([b[0] for b in boxes]), np.array([b[1] for b in boxes])))
        assert not calls
        for x, y in zip(got, plain.sample(pts)):
            np.testing.assert_array_equal(x, y)
    L = d.n_levels - 1
    n_box, n_plain = with_boxes._bricks[L].n, plain._bricks[L].n
    assert n_plain <= n_box <= 1.5 * n_plain
