"""Kinematics from tracked midline points: DeepLabCut, SLEAP and plain CSV / NumPy files.

A tracker gives keypoints along the midline per frame, in pixels, often from one top camera,
with gaps, jitter, low-confidence points and a length that varies from frame to frame. This
module turns them into a ``kinematics.nc`` (:mod:`fishbeam.body.kinematics`):

1. **read** (:func:`read_tracks`): DeepLabCut ``.h5``/``.csv`` and SLEAP analysis ``.h5``
   through ``movement`` (the field's loader of pose tracks; the optional extra
   ``pip install -e .[trackers]``, imported only here, when such a file is read); a plain CSV
   with a ``time`` (s) or ``frame`` column and ``<keypoint>_x``, ``<keypoint>_y`` (``_z``,
   ``_likelihood``) columns; a NumPy array (frames, keypoints, 2 or 3);
2. **select** the individual and the keypoints in head-to-tail order, refusing names that are
   not in the file;
3. **scale and orient**: metres per pixel, image y pointing down flipped to a right-handed frame;
4. **clean** (:func:`clean`): points below a likelihood threshold become gaps; gaps of at most
   ``max_gap`` frames are filled (cubic in time, from the frames around them); longer gaps, or
   gaps at the start or end of the record (filling them would extrapolate), are refused with the
   keypoint and frames named;
5. **midline** (:func:`resample`): per frame a cubic spline through the keypoints (chord-length
   parameter), measured by its arc length, sampled at equal arc length ``s = 0 ... l`` from the
   snout with a body length ``l`` fixed over the trial (the median frame's, or given): a frame
   shorter than ``l`` is continued straight along its tail tangent, a longer one is cut; how much
   the raw length varied is reported, and frames off by more than ``length_tolerance`` refused;
6. optional smoothing in time (a Gaussian of ``smoothing`` seconds, on the keypoints);
7. 2-D tracks become planar 3-D (z = 0; the head frame's plane is then the image plane).
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd
import xarray as xr
from scipy.interpolate import CubicSpline, make_interp_spline
from scipy.ndimage import gaussian_filter1d

from fishbeam.body.signals import warn_smoothing
from fishbeam.io import InputError, attrs

FORMATS = ("dlc", "sleap", "csv", "npy")
_MOVEMENT_SOFTWARE = {"dlc": "DeepLabCut", "sleap": "SLEAP"}


@dataclass
class Tracks:
    """Keypoint tracks as read: times [s], points (frame, keypoint, d) in the file's units,
    confidence (frame, keypoint) or None, keypoint names, and where they came from."""

    time: np.ndarray
    points: np.ndarray
    confidence: np.ndarray | None
    keypoints: list
    source: str
    individual: str | None = None
    notes: dict = field(default_factory=dict)


@dataclass(frozen=True)
class ImportSettings:
    """How tracks become kinematics (see the module docstring).

    Attributes
    ----------
    fps : frames per second (required unless the file has a ``time`` column) [Hz]
    scale : metres per file unit (pixel) [m]
    y_down : the file's y axis points down (image coordinates): flip it
    keypoints : head-to-tail keypoint names (None: the file's order)
    individual : the animal to take (None: the only one)
    n_nodes : centreline nodes of the output
    length : body length [m] (None: the median frame's midline length)
    length_tolerance : largest accepted ``|frame length / l - 1|``
    min_likelihood : points below it become gaps (0: keep all; 0.6 as in the workflow's config)
    max_gap : longest gap filled [frames]
    smoothing : Gaussian standard deviation in time [s] (0: none)
    frames : (first, last) frames kept, inclusive (None: all)
    min_keypoints : fewest keypoints per frame accepted (a midline through 3 keypoints put the
        curvature peak at 5.8 times the true one, the bending moment 28 % off)
    check_order : refuse keypoints listed tail first (the tail swings more than the snout)
    length_range : (low, high) body lengths accepted [m] (a scale left out makes pixels metres)
    """

    fps: float | None = None
    scale: float = 1.0
    y_down: bool = True
    keypoints: tuple | None = None
    individual: str | None = None
    n_nodes: int = 41
    length: float | None = None
    length_tolerance: float = 0.1
    min_likelihood: float = 0.6
    max_gap: int = 5
    smoothing: float = 0.0
    frames: tuple | None = None
    min_keypoints: int = 6
    check_order: bool = True
    length_range: tuple = (1e-4, 10.0)

    def __post_init__(self):
        if self.fps is not None and not (np.isfinite(self.fps) and self.fps > 0):
            raise InputError(f"import settings: fps must be a positive number of frames per second, got {self.fps!r}")
        if not (np.isfinite(self.scale) and self.scale > 0):
            raise InputError(f"import settings: scale must be positive (metres per pixel), got {self.scale!r}")
        if self.n_nodes < 5:
            raise InputError(f"import settings: n_nodes must be at least 5, got {self.n_nodes}")
        if self.length is not None and not (np.isfinite(self.length) and self.length > 0):
            raise InputError(f"import settings: length must be positive (m), got {self.length!r}")
        if self.max_gap < 0 or self.smoothing < 0 or not (0 <= self.min_likelihood <= 1):
            raise InputError("import settings: max_gap and smoothing must be >= 0, min_likelihood in [0, 1]")
        if self.min_keypoints < 3:
            raise InputError(f"import settings: min_keypoints must be at least 3, got {self.min_keypoints}")
        if len(self.length_range) != 2 or not (0 < self.length_range[0] < self.length_range[1]):
            raise InputError(
                f"import settings: length_range must be (low, high) with 0 < low < high m, got {self.length_range!r}"
            )


# -- reading ---------------------------------------------------------------------------------
def read_tracks(path, fmt: str, settings: ImportSettings) -> Tracks:
    """Keypoint tracks of one individual from a tracker file (see the module docstring)."""
    path = Path(path)
    if fmt not in FORMATS:
        raise InputError(f"{path}: unknown tracker format {fmt!r}; choose one of {', '.join(FORMATS)}")
    if not path.exists():
        raise InputError(f"{path}: file does not exist")
    if fmt in _MOVEMENT_SOFTWARE:
        tracks = _read_movement(path, fmt, settings)
    elif fmt == "csv":
        tracks = _read_csv(path, settings)
    else:
        tracks = _read_npy(path, settings)
    return _select_keypoints(tracks, settings.keypoints, path)


def _frame_times(n, fps, path):
    if fps is None:
        raise InputError(f"{path}: the file has frame numbers, not times: give the frame rate (fps)")
    return np.arange(n) / float(fps)


def _read_movement(path, fmt, settings):
    try:
        from movement.io import load_dataset
    except ImportError as exc:
        raise InputError(
            f"{path}: reading {_MOVEMENT_SOFTWARE[fmt]} files needs the optional 'movement' package: "
            "pip install -e .[trackers]"
        ) from exc
    if settings.fps is None:
        raise InputError(f"{path}: {_MOVEMENT_SOFTWARE[fmt]} files hold frame numbers: give the frame rate (fps)")
    try:
        ds = load_dataset(path, source_software=_MOVEMENT_SOFTWARE[fmt], fps=settings.fps)
    except Exception as exc:  # movement raises ValueError, OSError, KeyError ... for files it cannot read
        raise InputError(
            f"{path}: not a readable {_MOVEMENT_SOFTWARE[fmt]} file ({type(exc).__name__}: {exc})"
        ) from exc
    individuals = [str(v) for v in ds.individuals.values]
    who = settings.individual
    if who is None:
        if len(individuals) > 1:
            raise InputError(f"{path}: {len(individuals)} individuals ({', '.join(individuals)}): say which to take")
        who = individuals[0]
    elif who not in individuals:
        raise InputError(f"{path}: individual '{who}' is not in the file (has: {', '.join(individuals)})")
    one = ds.sel(individuals=who)
    pts = _as_numbers(one.position.transpose("time", "keypoints", "space"), path, "position")
    conf = (
        _as_numbers(one.confidence.transpose("time", "keypoints"), path, "likelihood") if "confidence" in one else None
    )
    if conf is not None and np.all(np.isnan(conf)):
        conf = None
    times = one.time.values.astype(float)
    if fmt == "dlc":  # movement numbers the rows; DeepLabCut's own frame index says which frame each is
        frames = _dlc_frames(path, len(times))
        times, pts, conf = _on_frame_grid(frames, pts, conf, settings.fps, path)
    return Tracks(
        times,
        pts,
        conf,
        [str(k) for k in one.keypoints.values],
        f"{_MOVEMENT_SOFTWARE[fmt]} ({path.name}, read by movement)",
        who,
    )


def _as_numbers(da, path, what):
    """A tracker's array as floats; a cell that is not a number (movement keeps a column with
    text as text) is an error naming the file, the keypoint and the data row."""
    values = da.values
    try:
        return values.astype(float)
    except (TypeError, ValueError):
        pass
    flat = values.reshape(values.shape[0], values.shape[1], -1)
    for row, k, c in np.ndindex(flat.shape):
        try:
            float(flat[row, k, c])
        except (TypeError, ValueError):
            keypoint = str(da.keypoints.values[k])
            raise InputError(
                f"{path}: keypoint '{keypoint}', data row {row + 1}: {what} '{flat[row, k, c]}' is not a number"
            ) from None
    return values.astype(float)


def _dlc_frames(path, n_rows):
    """The frame number of every row of a DeepLabCut file, from its index: frame numbers, or
    image paths ending in a number (``labeled-data/.../img0042.png``)."""
    try:
        if path.suffix.lower() == ".csv":
            first = pd.read_csv(path, header=None, usecols=[0], dtype=str, keep_default_na=False).iloc[:, 0]
            header = 0
            while header < len(first) and first.iloc[header].strip().lower() in (
                "scorer",
                "individuals",
                "bodyparts",
                "coords",
            ):
                header += 1
            index = list(first.iloc[header:])
        else:
            index = list(pd.read_hdf(path).index)
    except Exception as exc:  # pandas raises many kinds for a file it cannot read
        raise InputError(f"{path}: the DeepLabCut frame index cannot be read ({type(exc).__name__}: {exc})") from exc
    if len(index) != n_rows:
        raise InputError(f"{path}: {len(index)} index entries for {n_rows} rows of keypoints")
    frames = []
    for row, v in enumerate(index):
        digits = re.search(r"(\d+)(?!.*\d)", str(v))
        if digits is None:
            raise InputError(f"{path}: data row {row + 1}: index '{v}' holds no frame number")
        frames.append(int(digits.group(1)))
    return np.array(frames)


def _on_frame_grid(frames, pts, conf, fps, path):
    """Rows put on their frames: a repeated or out-of-order frame is refused, naming it; missing
    frames become gaps (NaN points), filled within ``max_gap`` or refused by :func:`clean`."""
    step = np.diff(frames)
    if np.any(step == 0):
        k = int(np.flatnonzero(step == 0)[0])
        raise InputError(f"{path}: frame {frames[k]} appears twice (data rows {k + 1} and {k + 2})")
    if np.any(step < 0):
        k = int(np.flatnonzero(step < 0)[0])
        raise InputError(f"{path}: frames out of order: frame {frames[k + 1]} (data row {k + 2}) follows {frames[k]}")
    full = np.arange(frames[0], frames[-1] + 1)
    at = frames - frames[0]
    grid = np.full((full.size,) + pts.shape[1:], np.nan)
    grid[at] = pts
    if conf is not None:
        c = np.full((full.size,) + conf.shape[1:], np.nan)
        c[at] = conf
        conf = c
    return full / float(fps), grid, conf


def _numeric_column(df, col, path):
    """Column ``col`` of a tracker table as floats: empty cells are gaps (NaN); any other cell
    that is not a number is an error naming the file, the column, the row and the cell."""
    raw = df[col]
    values = pd.to_numeric(raw, errors="coerce").to_numpy(float)
    bad = np.flatnonzero(np.isnan(values) & raw.notna().to_numpy() & (raw.astype(str).str.strip() != "").to_numpy())
    bad = [i for i in bad if str(raw.iloc[i]).strip().lower() not in ("nan", "na")]
    if bad:
        i = bad[0]
        raise InputError(
            f"{path}: column '{col}', data row {i + 1}: '{raw.iloc[i]}' is not a number"
            + (f" ({len(bad)} such cells)" if len(bad) > 1 else "")
        )
    return values


def _read_csv(path, settings):
    try:
        df = pd.read_csv(path, comment="#")
    except (pd.errors.ParserError, UnicodeDecodeError, pd.errors.EmptyDataError) as exc:
        raise InputError(f"{path}: not a comma-separated table ({exc})") from exc
    cols = list(df.columns)
    if "time" in cols:
        t = _numeric_column(df, "time", path)
    elif "frame" in cols:
        if settings.fps is None:
            raise InputError(f"{path}: the file has a 'frame' column, not 'time': give the frame rate (fps)")
        t = _numeric_column(df, "frame", path) / float(settings.fps)
    else:
        raise InputError(f"{path}: needs a 'time' (s) or 'frame' column; has {', '.join(map(str, cols[:6]))} ...")
    names = []
    for c in cols:
        if c.endswith("_x") and c[:-2] not in names:
            names.append(c[:-2])
    if not names:
        raise InputError(f"{path}: no '<keypoint>_x', '<keypoint>_y' columns")
    dim = 3 if all(f"{k}_z" in cols for k in names) else 2
    pts = np.empty((len(df), len(names), dim))
    for j, k in enumerate(names):
        for d, ax in enumerate("xyz"[:dim]):
            col = f"{k}_{ax}"
            if col not in cols:
                raise InputError(f"{path}: keypoint '{k}' has no column '{col}'")
            pts[:, j, d] = _numeric_column(df, col, path)
    conf = None
    if any(f"{k}_likelihood" in cols for k in names):
        conf = np.stack(
            [
                _numeric_column(df, f"{k}_likelihood", path) if f"{k}_likelihood" in cols else np.ones(len(df))
                for k in names
            ],
            1,
        )
    return Tracks(t, pts, conf, names, f"plain CSV ({path.name})")


def _read_npy(path, settings):
    try:
        arr = np.load(path, allow_pickle=False)
    except (ValueError, OSError) as exc:
        raise InputError(f"{path}: not a NumPy .npy array ({exc})") from exc
    if arr.ndim != 3 or arr.shape[2] not in (2, 3):
        raise InputError(f"{path}: needs shape (frames, keypoints, 2 or 3), got {arr.shape}")
    t = _frame_times(arr.shape[0], settings.fps, path)
    names = [str(k) for k in range(arr.shape[1])]
    return Tracks(t, arr.astype(float), None, names, f"NumPy array ({path.name})")


def _select_keypoints(tr: Tracks, wanted, path) -> Tracks:
    if wanted is None:
        return tr
    wanted = [str(k) for k in wanted]
    missing = [k for k in wanted if k not in tr.keypoints]
    if missing:
        raise InputError(f"{path}: keypoint(s) {', '.join(missing)} not in the file (has: {', '.join(tr.keypoints)})")
    idx = [tr.keypoints.index(k) for k in wanted]
    conf = tr.confidence[:, idx] if tr.confidence is not None else None
    return Tracks(tr.time, tr.points[:, idx], conf, wanted, tr.source, tr.individual, dict(tr.notes))


# -- cleaning --------------------------------------------------------------------------------
def _runs(mask):
    """(start, stop) of the runs of True in a 1-D boolean array (stop exclusive)."""
    m = np.concatenate([[False], mask, [False]]).astype(int)
    d = np.diff(m)
    return list(zip(np.flatnonzero(d == 1), np.flatnonzero(d == -1)))


def clean(tr: Tracks, settings: ImportSettings, path="tracks", *, max_smoothing_fraction=0.1) -> Tracks:
    """Frames kept, times checked, scale and orientation applied, low-likelihood points dropped
    and gaps filled (see the module docstring). Returns new tracks in metres. A smoothing that
    damps the tail's swing as one longer than ``max_smoothing_fraction`` of a beat does is warned
    about (:func:`fishbeam.body.signals.warn_smoothing`), on records of any length."""
    t, pts = tr.time.copy(), tr.points.copy()
    conf = tr.confidence.copy() if tr.confidence is not None else None
    if settings.frames is not None:
        a, b = settings.frames
        if not (0 <= a <= b < t.size):
            raise InputError(f"{path}: frames {a}-{b} are outside the record's frames 0-{t.size - 1}")
        t, pts = t[a : b + 1], pts[a : b + 1]
        conf = conf[a : b + 1] if conf is not None else None
    first = settings.frames[0] if settings.frames is not None else 0
    if t.size < 4:
        raise InputError(f"{path}: {t.size} frames; at least 4 are needed for time derivatives")
    bad = np.flatnonzero(~(np.diff(t) > 0))
    if bad.size:
        raise InputError(
            f"{path}: times must increase from frame to frame; frame {first + bad[0] + 1} "
            f"(t = {t[bad[0] + 1]:.6g} s) does not follow frame {first + bad[0]} (t = {t[bad[0]]:.6g} s)"
        )
    pts = pts * settings.scale
    if settings.y_down:
        pts[..., 1] = -pts[..., 1]
    missing = ~np.all(np.isfinite(pts), axis=-1)
    dropped = 0
    if conf is not None and settings.min_likelihood > 0:
        low = np.isfinite(conf) & (conf < settings.min_likelihood) & ~missing
        dropped = int(low.sum())
        missing |= low
    filled, longest = 0, 0
    for j, name in enumerate(tr.keypoints):
        for a, b in _runs(missing[:, j]):
            frames = f"frames {first + a}-{first + b - 1}" if b - a > 1 else f"frame {first + a}"
            if a == 0 or b == t.size:
                raise InputError(
                    f"{path}: keypoint '{name}' is missing or below the likelihood threshold in {frames}, at the "
                    "record's edge (filling it would extrapolate): keep fewer frames (frames: [first, last])"
                )
            if b - a > settings.max_gap:
                raise InputError(
                    f"{path}: keypoint '{name}' is missing or below the likelihood threshold in {frames} "
                    f"({b - a} frames, more than max_gap = {settings.max_gap})"
                )
        if missing[:, j].any():
            ok = ~missing[:, j]
            spline = CubicSpline(t[ok], pts[ok, j], axis=0)
            pts[~ok, j] = spline(t[~ok])
            filled += int((~ok).sum())
            longest = max([longest] + [b - a for a, b in _runs(missing[:, j])])
    if settings.smoothing > 0:
        dt = float(np.median(np.diff(t)))
        smoothed = gaussian_filter1d(pts, settings.smoothing / dt, axis=0, mode="nearest")
        warn_smoothing(
            t,
            pts[:, -1, :2] - pts[:, 0, :2],  # tail about the snout
            smoothed[:, -1, :2] - smoothed[:, 0, :2],
            max_smoothing_fraction,
            f"{path}: smoothing {settings.smoothing:.4g} s (import setting 'smoothing')",
        )
        pts = smoothed
    notes = dict(tr.notes)
    notes.update(
        {
            "points_below_likelihood": dropped,
            "points_filled": filled,
            "longest_gap_filled_frames": longest,
            "first_frame": first,
        }
    )
    return Tracks(t, pts, None, tr.keypoints, tr.source, tr.individual, notes)


# -- midline ---------------------------------------------------------------------------------
def _check_order(pts, keypoints, first, path, max_turn_deg=120.0):
    """Refuse an order that folds back: consecutive keypoint segments turning by more than
    ``max_turn_deg`` in any frame."""
    seg = np.diff(pts, axis=1)
    norm = np.linalg.norm(seg, axis=-1)
    if np.any(norm == 0):
        f, j = np.argwhere(norm == 0)[0]
        raise InputError(f"{path}: keypoints '{keypoints[j]}' and '{keypoints[j + 1]}' coincide in frame {first + f}")
    u = seg / norm[..., None]
    cos = np.sum(u[:, 1:] * u[:, :-1], axis=-1)
    worst = np.argwhere(cos < np.cos(np.radians(max_turn_deg)))
    if worst.size:
        frames = np.unique(worst[:, 0])
        j = int(worst[0, 1])
        raise InputError(
            f"{path}: the midline folds back on itself at keypoint '{keypoints[j + 1]}' (between '{keypoints[j]}' and "
            f"'{keypoints[j + 2]}') in {frames.size} frame(s), first frame {first + frames[0]}: are the keypoints "
            "in head-to-tail order?"
        )


def _check_snout_first(pts, keypoints, path, ratio=1.5):
    """Refuse keypoints listed tail first: a swimming fish's tail swings about its body's mean
    axis more than its snout does (the amplitude envelope grows towards the tail). The lateral
    excursion of the first and last keypoint about each frame's principal axis through the
    keypoints' centre, over time; refused when the first's is ``ratio`` times the last's."""
    rel = pts - pts.mean(axis=1, keepdims=True)
    lateral = np.empty(pts.shape[:2])
    for f in range(pts.shape[0]):
        _, _, vt = np.linalg.svd(rel[f], full_matrices=False)
        axis = vt[0]
        lateral[f] = np.linalg.norm(rel[f] - np.outer(rel[f] @ axis, axis), axis=-1)
    swing = lateral.std(axis=0) + lateral.mean(axis=0)
    if swing[0] > ratio * swing[-1]:
        raise InputError(
            f"{path}: keypoint '{keypoints[0]}' swings {swing[0] / swing[-1]:.2g} times as far from the body's axis "
            f"as '{keypoints[-1]}': the keypoints look listed tail first. List them snout first (keypoints: "
            f"{', '.join(reversed(keypoints))}), or set the import setting check_order: false if this is right"
        )


def _frame_curve(p):
    """Cubic spline through one frame's keypoints (chord-length parameter) and its arc length."""
    chord = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(p, axis=0), axis=1))])
    k = 3 if len(p) >= 4 else 1
    spl = make_interp_spline(chord, p, k=k)
    u = np.linspace(0.0, chord[-1], 40 * len(p))
    d = spl.derivative()(u)
    speed = np.linalg.norm(d, axis=1)
    arc = np.concatenate([[0.0], np.cumsum(0.5 * (speed[1:] + speed[:-1]) * np.diff(u))])
    return spl, u, arc


def resample(tr: Tracks, settings: ImportSettings, path="tracks"):
    """Centreline (frame, node, 3) at equal arc length over a fixed body length, with the
    per-frame raw lengths and the length used."""
    pts = tr.points
    first = tr.notes.get("first_frame", 0)
    if len(tr.keypoints) < settings.min_keypoints:
        raise InputError(
            f"{path}: {len(tr.keypoints)} keypoints per frame; a midline needs at least {settings.min_keypoints} "
            "(import setting min_keypoints) to carry the curvature the inverse's spline basis resolves "
            "(through 3 keypoints the curvature peak came out 5.8 times the true one)"
        )
    _check_order(pts, tr.keypoints, first, path)
    if settings.check_order:
        _check_snout_first(pts, tr.keypoints, path)
    curves = [_frame_curve(p) for p in pts]
    raw = np.array([arc[-1] for _, _, arc in curves])
    length = settings.length if settings.length is not None else float(np.median(raw))
    lo, hi = settings.length_range
    if not (lo <= length <= hi):
        raise InputError(
            f"{path}: the body is {length:.4g} m long ({'given' if settings.length is not None else 'median frame'}; "
            f"scale {settings.scale:g} m per file unit): a fish is {lo:g}-{hi:g} m (import setting length_range); "
            "is the scale (metres per pixel, --scale) given?"
        )
    off = np.abs(raw / length - 1.0)
    bad = np.flatnonzero(off > settings.length_tolerance)
    if bad.size:
        raise InputError(
            f"{path}: the midline length differs from the body length {length:.6g} m by more than "
            f"{100 * settings.length_tolerance:g} % in {bad.size} frame(s), first frame {first + bad[0]} "
            f"({raw[bad[0]]:.6g} m): check the scale, the keypoints and the tracking there"
        )
    s = np.linspace(0.0, length, settings.n_nodes)
    dim = pts.shape[-1]
    out = np.zeros((pts.shape[0], s.size, 3))
    for f, (spl, u, arc) in enumerate(curves):
        inside = s <= arc[-1]
        q = np.interp(s[inside], arc, u)
        out[f, inside, :dim] = spl(q)
        if (~inside).any():  # continue straight along the tail tangent
            tip = spl(u[-1])
            tangent = spl.derivative()(u[-1])
            tangent = tangent / np.linalg.norm(tangent)
            out[f, ~inside, :dim] = tip + (s[~inside] - arc[-1])[:, None] * tangent
    return out, s, raw, length


def to_kinematics(tr: Tracks, settings: ImportSettings, path="tracks") -> xr.Dataset:
    """``kinematics.nc`` from cleaned tracks (metres, seconds)."""
    centre, s, raw, length = resample(tr, settings, path)
    planar = tr.points.shape[-1] == 2
    ds = xr.Dataset(
        {
            "centreline": (
                ("time", "s", "component"),
                centre,
                attrs("m", "centreline position", frame="world"),
            ),
            "raw_length": (("time",), raw, attrs("m", "length of each frame's midline through the keypoints")),
        },
        coords={
            "time": ("time", tr.time, attrs("s", "time")),
            "s": ("s", s, attrs("m", "arc length from the snout")),
            "component": ["x", "y", "z"],
        },
    )
    rel = raw / length - 1.0
    ds.attrs.update(
        {
            "source": tr.source,
            "individual": tr.individual or "",
            "keypoints": ", ".join(tr.keypoints),
            "body_length": length,
            "body_length_source": "given" if settings.length is not None else "median of the frames' midline lengths",
            "raw_length_relative_range": f"{100 * rel.min():.3g} % to {100 * rel.max():.3g} %",
            "raw_length_relative_sd": float(np.std(rel)),
            "resampling": "per frame a cubic spline through the keypoints (chord-length parameter), sampled at equal "
            "arc length from the snout over the fixed body length; a shorter frame continued along its tail tangent",
            "planar": int(planar),
            "plane": "2-D tracks: z = 0, the head frame's plane is the image plane" if planar else "3-D tracks",
            "scale_m_per_unit": settings.scale,
            "y_axis_flipped": int(settings.y_down),
            "min_likelihood": settings.min_likelihood,
            "max_gap_frames": settings.max_gap,
            "smoothing_s": settings.smoothing,
            **{k: v for k, v in tr.notes.items()},
        }
    )
    return ds


def import_kinematics(path, fmt: str, settings: ImportSettings, *, max_smoothing_fraction=0.1) -> xr.Dataset:
    """A tracker file to ``kinematics.nc``: read, clean, resample (see the module docstring)."""
    tr = read_tracks(path, fmt, settings)
    return to_kinematics(clean(tr, settings, path, max_smoothing_fraction=max_smoothing_fraction), settings, path)


def settings_from_mapping(values: dict, source="import settings") -> ImportSettings:
    """:class:`ImportSettings` from a mapping (a YAML file, config keys); an unknown key or a
    value of the wrong kind is an error naming it."""
    known = set(ImportSettings.__dataclass_fields__)
    unknown = sorted(set(values) - known)
    if unknown:
        raise InputError(f"{source}: unknown key(s) {', '.join(unknown)} (known: {', '.join(sorted(known))})")
    kw = dict(values)
    for key in ("keypoints", "frames"):
        if kw.get(key) is not None:
            if isinstance(kw[key], str):
                kw[key] = [v.strip() for v in kw[key].split(",") if v.strip()]
            elif not isinstance(kw[key], (list, tuple)):
                kw[key] = [kw[key]]
            kw[key] = tuple(str(v) for v in kw[key])
    if kw.get("frames") is not None:
        frames = kw["frames"]
        try:
            kw["frames"] = tuple(int(v) for v in frames)
        except ValueError:
            kw["frames"] = None
        if kw["frames"] is None or len(frames) != 2 or not (0 <= kw["frames"][0] <= kw["frames"][1]):
            raise InputError(
                f"{source}: frames must be two frame numbers 'first,last' with 0 <= first <= last, "
                f"got {','.join(frames)!r}"
            )
    if kw.get("length_range") is not None:
        try:
            kw["length_range"] = tuple(float(v) for v in kw["length_range"])
        except (TypeError, ValueError) as exc:
            raise InputError(f"{source}: length_range must be two lengths [low, high] in m ({exc})") from None
    for key in ("y_down", "check_order"):
        if key in kw and not isinstance(kw[key], bool):
            raise InputError(f"{source}: {key} must be true or false (a YAML boolean, unquoted), got {kw[key]!r}")
    if "y_down" in kw and not isinstance(kw["y_down"], bool):
        raise InputError(f"{source}: y_down must be true or false (a YAML boolean, unquoted), got {kw['y_down']!r}")
    try:
        for key in ("fps", "scale", "length", "length_tolerance", "min_likelihood", "smoothing"):
            if kw.get(key) is not None:
                kw[key] = float(kw[key])
        for key in ("n_nodes", "max_gap", "min_keypoints"):
            if kw.get(key) is not None:
                kw[key] = int(kw[key])
    except (TypeError, ValueError) as exc:
        raise InputError(f"{source}: {exc}") from exc
    return ImportSettings(**kw)
