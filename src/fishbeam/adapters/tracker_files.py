"""Tracker files as they are written: DeepLabCut ``.h5``/``.csv`` and SLEAP analysis ``.h5``
(through ``movement``, the field's loader of pose tracks: the optional extra
``pip install -e .[trackers]``, imported only when such a file is read), plain CSV with a
``time`` (s) or ``frame`` column and ``<keypoint>_x``, ``<keypoint>_y`` (``_z``,
``_likelihood``) columns, and NumPy arrays (frames, keypoints, 2 or 3), read into
:class:`Tracks` with the individual and the keypoints selected (steps 1 and 2 of
:mod:`fishbeam.adapters.trackers`, which makes kinematics of them)."""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd
from fishbeam.io import InputError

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
