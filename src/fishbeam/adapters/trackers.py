"""Kinematics from tracked midline points: DeepLabCut, SLEAP and plain CSV / NumPy files.

A tracker gives keypoints along the midline per frame, in pixels, often from one top camera,
with gaps, jitter, low-confidence points and a length that varies from frame to frame. This
module turns them into a ``kinematics.nc`` (:mod:`fishbeam.body.kinematics`):

1. **read** (:func:`fishbeam.adapters.tracker_files.read_tracks`): DeepLabCut ``.h5``/``.csv``
   and SLEAP analysis ``.h5`` through ``movement`` (the field's loader of pose tracks; the
   optional extra ``pip install -e .[trackers]``, imported only when such a file is read); a plain CSV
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

import numpy as np
import xarray as xr
from scipy.interpolate import CubicSpline, make_interp_spline
from scipy.ndimage import gaussian_filter1d

from fishbeam.adapters.tracker_files import FORMATS, ImportSettings, Tracks, read_tracks
from fishbeam.body.signals import MAX_SMOOTHING_FRACTION, warn_smoothing
from fishbeam.io import InputError, attrs

__all__ = [
    "FORMATS",
    "ImportSettings",
    "Tracks",
    "read_tracks",
    "clean",
    "resample",
    "to_kinematics",
    "import_kinematics",
    "settings_from_mapping",
]


# -- cleaning --------------------------------------------------------------------------------
def _runs(mask):
    """(start, stop) of the runs of True in a 1-D boolean array (stop exclusive)."""
    m = np.concatenate([[False], mask, [False]]).astype(int)
    d = np.diff(m)
    return list(zip(np.flatnonzero(d == 1), np.flatnonzero(d == -1)))


def clean(
    tr: Tracks, settings: ImportSettings, path="tracks", *, max_smoothing_fraction=MAX_SMOOTHING_FRACTION
) -> Tracks:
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


def import_kinematics(
    path, fmt: str, settings: ImportSettings, *, max_smoothing_fraction=MAX_SMOOTHING_FRACTION
) -> xr.Dataset:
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
