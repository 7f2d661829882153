"""Kinematics from tracker files: DeepLabCut (CSV, HDF5) and SLEAP analysis files written here
as their documentation describes, plain CSV and NumPy arrays, round-tripping a known motion."""

from pathlib import Path

import h5py
import numpy as np
import pandas as pd
import pytest

from fishbeam.io import InputError
from fishbeam.body.kinematics import check_arc_length
from fishbeam.adapters.trackers import ImportSettings, Tracks, clean, import_kinematics, resample

L = 4e-3  # body length [m]
FPS = 500.0
SCALE = 1e-5  # m per pixel
KEYS = [f"k{j}" for j in range(10)]
SCORER = "DLC_resnet50_larvaDec13shuffle1_100000"


def midline(s, t):
    """A travelling bending wave, exactly arc-length parametrised: (len(t), len(s), 2) [m]."""
    ss = np.linspace(0.0, L, 801)
    theta = 0.6 * (0.2 + ss / L)[None, :] * np.sin(2 * np.pi * (8.0 * t[:, None] - ss[None, :] / (0.9 * L)))
    d = np.stack([np.cos(theta), np.sin(theta)], -1)
    xy = np.concatenate(
        [np.zeros((t.size, 1, 2)), np.cumsum(0.5 * (d[:, 1:] + d[:, :-1]) * (ss[1] - ss[0]), axis=1)], 1
    )
    xy += np.array([1e-3, 2e-3]) + 5e-3 * t[:, None, None] * np.array([1.0, 0.3])  # swims across the image
    return np.stack([np.stack([np.interp(s, ss, xy[f, :, c]) for c in range(2)], -1) for f in range(t.size)])


@pytest.fixture(scope="module")
def motion():
    t = np.arange(60) / FPS
    keys = midline(np.linspace(0.0, L, len(KEYS)), t)
    pixels = keys / SCALE
    pixels[..., 1] = 600.0 - pixels[..., 1]  # image y points down
    likelihood = np.full(pixels.shape[:2], 0.98)
    return t, keys, pixels, likelihood


def settings(**kw):
    base = dict(fps=FPS, scale=SCALE, y_down=True, keypoints=tuple(KEYS), n_nodes=41, min_likelihood=0.6, max_gap=4)
    base.update(kw)
    return ImportSettings(**base)


def flip(keys_m):
    """Where the importer puts image points: y flipped (the 600 px offset stays as -600 px)."""
    out = keys_m.copy()
    out[..., 1] -= 600.0 * SCALE
    return out


def write_dlc_csv(path, pixels, likelihood, individual=None):
    """DeepLabCut's CSV: header rows scorer, (individuals,) bodyparts, coords; one row per frame."""
    levels = [(SCORER, *((individual,) if individual else ()), k, c) for k in KEYS for c in ("x", "y", "likelihood")]
    names = ["scorer", *(["individuals"] if individual else []), "bodyparts", "coords"]
    data = np.concatenate([pixels, likelihood[..., None]], -1).reshape(len(pixels), -1)
    df = pd.DataFrame(data, columns=pd.MultiIndex.from_tuples(levels, names=names))
    df.to_csv(path)
    return df


def write_sleap_analysis(path, pixels, likelihood, track="larva"):
    """SLEAP's analysis HDF5: tracks (n_tracks, 2, n_nodes, n_frames), point_scores
    (n_tracks, n_nodes, n_frames), node_names, track_names, track_occupancy (frames, tracks)."""
    with h5py.File(path, "w") as f:
        f["tracks"] = pixels.transpose(2, 1, 0)[None]
        f["point_scores"] = likelihood.T[None]
        f["node_names"] = np.array([k.encode() for k in KEYS])
        f["track_names"] = np.array([track.encode()])
        f["track_occupancy"] = np.ones((len(pixels), 1), np.uint8)
        f["instance_scores"] = np.ones((1, len(pixels)))


def reference(keys_m, t, **kw):
    """The same cleaning and resampling applied directly to the known keypoints (metres, y up)."""
    tr = Tracks(t, flip(keys_m), None, list(KEYS), "known")
    return resample(clean(tr, settings(scale=1.0, y_down=False, **kw)), settings(**kw))


def test_dlc_csv_and_hdf5_round_trip_a_known_midline(motion, tmp_path):
    pytest.importorskip("movement")
    t, keys, pixels, lik = motion
    write_dlc_csv(tmp_path / "a.csv", pixels, lik)
    write_dlc_csv(tmp_path / "b.csv", pixels, lik).to_hdf(tmp_path / "b.h5", key="df_with_missing", mode="w")
    centre, s, raw, length = reference(keys, t)
    for name in ("a.csv", "b.h5"):
        kin = import_kinematics(tmp_path / name, "dlc", settings())
        assert "DeepLabCut" in kin.attrs["source"] and kin.attrs["planar"] == 1
        np.testing.assert_allclose(kin.centreline.values, centre, rtol=0, atol=1e-9 * L)
        assert np.all(kin.centreline.values[..., 2] == 0.0)
        check_arc_length(kin, 0.02, name)
    # against the truth: the resampling error of a cubic spline through 10 keypoints
    truth = midline(s, t)
    err = np.abs(centre[..., :2] - flip(truth)).max() / L
    assert err < 2e-3, err
    assert abs(length / L - 1) < 1e-3


def test_sleap_analysis_file_round_trips_and_picks_the_individual(motion, tmp_path):
    pytest.importorskip("movement")
    t, keys, pixels, lik = motion
    write_sleap_analysis(tmp_path / "s.h5", pixels, lik)
    centre, *_ = reference(keys, t)
    kin = import_kinematics(tmp_path / "s.h5", "sleap", settings(individual="larva"))
    assert kin.attrs["individual"] == "larva" and "SLEAP" in kin.attrs["source"]
    np.testing.assert_allclose(kin.centreline.values, centre, rtol=0, atol=1e-6 * L)  # SLEAP stores float32
    with pytest.raises(InputError, match="individual 'fish' is not in the file"):
        import_kinematics(tmp_path / "s.h5", "sleap", settings(individual="fish"))


def test_gaps_and_low_likelihood_are_filled_and_counted(motion, tmp_path):
    pytest.importorskip("movement")
    t, keys, pixels, lik = motion
    px, lk = pixels.copy(), lik.copy()
    px[20:23, 4] = np.nan  # a 3-frame gap (DeepLabCut writes empty cells)
    lk[30:32, 7] = 0.1  # two frames below the threshold
    write_dlc_csv(tmp_path / "g.csv", px, lk)
    kin = import_kinematics(tmp_path / "g.csv", "dlc", settings())
    clean_kin = reference(keys, t)[0]
    assert kin.attrs["points_filled"] == 5 and kin.attrs["points_below_likelihood"] == 2
    assert kin.attrs["longest_gap_filled_frames"] == 3
    diff = np.abs(kin.centreline.values - clean_kin).max() / L
    assert 0 < diff < 1e-3, diff  # filled in time (cubic), close to the tracked motion
    px[40:46, 2] = np.nan  # 6 frames > max_gap 4
    write_dlc_csv(tmp_path / "long.csv", px, lk)
    with pytest.raises(InputError, match=r"keypoint 'k2' .* frames 40-45 \(6 frames, more than max_gap = 4\)"):
        import_kinematics(tmp_path / "long.csv", "dlc", settings())
    px2 = pixels.copy()
    px2[:2, 0] = np.nan
    write_dlc_csv(tmp_path / "edge.csv", px2, lik)
    with pytest.raises(InputError, match=r"'k0' .* frames 0-1, at the record's edge"):
        import_kinematics(tmp_path / "edge.csv", "dlc", settings())
    kin = import_kinematics(tmp_path / "edge.csv", "dlc", settings(frames=(2, 59)))
    assert kin.sizes["time"] == 58 and kin.attrs["first_frame"] == 2


def test_length_variation_is_reported_and_large_changes_refused(motion, tmp_path):
    t, keys, _, lik = motion
    rng = np.random.default_rng(4)
    jitter = keys + rng.normal(0.0, 5e-6, keys.shape)  # tracking noise: the raw length varies
    np.save(tmp_path / "k.npy", jitter)
    kin = import_kinematics(tmp_path / "k.npy", "npy", settings(scale=1.0, y_down=False, keypoints=None))
    rel = kin.raw_length.values / kin.attrs["body_length"] - 1
    assert 1e-4 < np.std(rel) < 1e-2 and kin.attrs["raw_length_relative_sd"] == pytest.approx(np.std(rel))
    assert abs(kin.attrs["body_length"] / np.median(kin.raw_length.values) - 1) < 1e-12
    np.testing.assert_allclose(np.diff(kin.s.values), L / 40 * kin.attrs["body_length"] / L)
    stretched = keys.copy()
    stretched[17] = keys[17, :1] + 1.2 * (keys[17] - keys[17, :1])  # frame 17 20 % too long
    np.save(tmp_path / "long.npy", stretched)
    with pytest.raises(InputError, match=r"more than 10 % in 1 frame\(s\), first frame 17"):
        import_kinematics(tmp_path / "long.npy", "npy", settings(scale=1.0, y_down=False, keypoints=None))


def test_plain_csv_three_d_and_bad_files(motion, tmp_path):
    t, keys, pixels, lik = motion
    cols = {"time": t}
    for j, k in enumerate(KEYS):
        cols[f"{k}_x"], cols[f"{k}_y"], cols[f"{k}_z"] = keys[:, j, 0], keys[:, j, 1], 1e-3 + 0 * t
    pd.DataFrame(cols).to_csv(tmp_path / "p.csv", index=False)
    kin = import_kinematics(tmp_path / "p.csv", "csv", settings(scale=1.0, y_down=False, fps=None))
    assert kin.attrs["planar"] == 0 and np.allclose(kin.centreline.values[..., 2], 1e-3)
    # an order that folds back
    with pytest.raises(InputError, match="folds back"):
        import_kinematics(
            tmp_path / "p.csv",
            "csv",
            settings(scale=1.0, fps=None, keypoints=("k0", "k5", "k2", "k9"), min_keypoints=4),
        )
    with pytest.raises(InputError, match=r"keypoint\(s\) fin not in the file"):
        import_kinematics(tmp_path / "p.csv", "csv", settings(fps=None, keypoints=("k0", "fin")))
    bad = dict(cols)
    bad["time"] = t.copy()
    bad["time"][10] = bad["time"][9]
    pd.DataFrame(bad).to_csv(tmp_path / "t.csv", index=False)
    with pytest.raises(InputError, match="times must increase from frame to frame; frame 10"):
        import_kinematics(tmp_path / "t.csv", "csv", settings(scale=1.0, fps=None))
    (tmp_path / "junk.csv").write_text("just some text\nwith no columns we know\n")
    with pytest.raises(InputError, match="junk.csv: needs a 'time'"):
        import_kinematics(tmp_path / "junk.csv", "csv", settings(fps=None))
    with pytest.raises(InputError, match="unknown tracker format"):
        import_kinematics(tmp_path / "p.csv", "anipose", settings())


def test_a_file_that_is_not_what_it_claims(tmp_path):
    pytest.importorskip("movement")
    (tmp_path / "x.h5").write_bytes(b"not hdf5 at all")
    with pytest.raises(InputError, match="x.h5: not a readable DeepLabCut file"):
        import_kinematics(tmp_path / "x.h5", "dlc", settings())
    with pytest.raises(InputError, match="x.h5: not a readable SLEAP file"):
        import_kinematics(tmp_path / "x.h5", "sleap", settings())


def test_multi_animal_dlc_csv_names_its_individual(motion, tmp_path):
    pytest.importorskip("movement")
    t, keys, pixels, lik = motion
    write_dlc_csv(tmp_path / "ma.csv", pixels, lik, individual="larva1")
    kin = import_kinematics(tmp_path / "ma.csv", "dlc", settings(individual="larva1"))
    assert kin.attrs["individual"] == "larva1"
    np.testing.assert_allclose(kin.centreline.values, reference(keys, t)[0], rtol=0, atol=1e-9 * L)


def test_command_line_import(motion, tmp_path):
    from fishbeam.cli import main
    from fishbeam.body.kinematics import open_kinematics

    t, keys, pixels, lik = motion
    np.save(tmp_path / "k.npy", pixels)

    def run(settings_text, out):
        (tmp_path / "imp.yaml").write_text(settings_text)
        args = [
            "import-kinematics",
            str(tmp_path / "k.npy"),
            "--format",
            "npy",
            "--settings",
            str(tmp_path / "imp.yaml"),
        ]
        return main(args + ["-o", str(out)])

    assert run(f"fps: {FPS}\nscale: {SCALE}\nn_nodes: 21\n", tmp_path / "kin.nc") == 0
    kin = open_kinematics(tmp_path / "kin.nc")
    assert kin.sizes["s"] == 21 and kin.sizes["time"] == len(t)
    assert run("fps: 100\nscael: 1e-5\n", tmp_path / "x.nc") == 2  # a misspelt key is refused
    assert not (tmp_path / "x.nc").exists()


def test_command_line_refuses_bad_values_with_a_message(motion, tmp_path, capsys):
    """No traceback reaches the user: a non-numeric cell, bad --frames, a quoted y_down and a
    negative number argparse takes for an option each get a message naming what is wrong."""
    from fishbeam.cli import main

    t, keys, pixels, lik = motion
    cols = {"time": t}
    for j, k in enumerate(KEYS):
        cols[f"{k}_x"], cols[f"{k}_y"] = pixels[:, j, 0], pixels[:, j, 1]
    df = pd.DataFrame(cols)
    df[f"{KEYS[2]}_y"] = df[f"{KEYS[2]}_y"].astype(object)
    df.loc[7, f"{KEYS[2]}_y"] = "abc"
    df.to_csv(tmp_path / "bad.csv", index=False)
    base = ["--format", "csv", "--scale", str(SCALE), "-o", str(tmp_path / "o.nc")]
    assert main(["import-kinematics", str(tmp_path / "bad.csv"), *base]) == 2
    err = capsys.readouterr().err
    assert f"bad.csv: column '{KEYS[2]}_y', data row 8: 'abc' is not a number" in err, err
    np.save(tmp_path / "k.npy", pixels)
    npy = [str(tmp_path / "k.npy"), "--format", "npy", "--fps", str(FPS), "-o", str(tmp_path / "o.nc")]
    for frames in ("a,b", "10", "5,2", "1,2,3"):
        assert main(["import-kinematics", *npy, "--frames", frames]) == 2
        assert "frames must be two frame numbers 'first,last'" in capsys.readouterr().err
    (tmp_path / "s.yaml").write_text('y_down: "false"\n')
    assert main(["import-kinematics", *npy, "--settings", str(tmp_path / "s.yaml")]) == 2
    assert "y_down must be true or false" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main(["import-kinematics", *npy, "--scale", "-1e-5"])
    assert "--option=-1e-5" in capsys.readouterr().err
    assert main(["import-kinematics", *npy, "--scale=-1e-5"]) == 2
    assert "scale must be positive" in capsys.readouterr().err
    assert not (tmp_path / "o.nc").exists()


def test_library_and_workflow_share_the_import_defaults():
    """ImportSettings' defaults are the config's import_kinematics values (one default each)."""
    import yaml

    cfg = yaml.safe_load((Path(__file__).parents[2] / "config/config.yaml").read_text())["import_kinematics"]
    defaults = ImportSettings()
    for key, value in cfg.items():
        got = getattr(defaults, key)
        assert (list(got) if isinstance(got, tuple) else got) == value, key


@pytest.mark.parametrize("frames", [200, 30])  # 3.2 beats, and less than half a beat (no period in it)
def test_smoothing_longer_than_a_tenth_of_the_beat_warns_on_records_of_any_length(frames):
    t = np.arange(frames) / FPS
    pixels = midline(np.linspace(0.0, L, len(KEYS)), t) / SCALE
    tr = Tracks(t, pixels, np.full(pixels.shape[:2], 0.98), list(KEYS), "test")
    period = 1.0 / 8.0  # the midline's beat frequency [Hz]
    with pytest.warns(UserWarning, match=r"damps the tail's swing to \d+.* % of its range"):
        clean(tr, settings(smoothing=0.2 * period))
    import warnings as _w

    with _w.catch_warnings():
        _w.simplefilter("error")
        clean(tr, settings(smoothing=0.05 * period))


def test_deeplabcut_frame_index_is_used(motion, tmp_path):
    """DeepLabCut's own frame index, not the row number, gives the times: a repeated frame and
    rows out of order are refused naming the frames; skipped frames become gaps, filled like any
    other (up to max_gap), so the import equals the complete record to the filling's accuracy."""
    pytest.importorskip("movement")
    t, keys, pixels, lik = motion
    whole = write_dlc_csv(tmp_path / "whole.csv", pixels, lik)
    ref = import_kinematics(tmp_path / "whole.csv", "dlc", settings())
    skipped = whole.drop(index=[20, 21])  # two frames the tracker skipped: the index says 19, 22
    skipped.to_csv(tmp_path / "skipped.csv")
    kin = import_kinematics(tmp_path / "skipped.csv", "dlc", settings())
    assert kin.sizes["time"] == len(t) and kin.attrs["points_filled"] == 2 * len(KEYS)
    np.testing.assert_array_equal(kin.time.values, ref.time.values)
    err = np.abs(kin.centreline.values - ref.centreline.values).max() / L
    assert 0 < err < 1e-3, err
    with pytest.raises(InputError, match="skipped.csv: keypoint 'k0' is missing .* frames 20-21 .*more than max_gap"):
        import_kinematics(tmp_path / "skipped.csv", "dlc", settings(max_gap=1))
    repeated = pd.concat([whole.iloc[:31], whole.iloc[30:]])
    repeated.to_csv(tmp_path / "repeated.csv")
    with pytest.raises(InputError, match=r"repeated.csv: frame 30 appears twice \(data rows 31 and 32\)"):
        import_kinematics(tmp_path / "repeated.csv", "dlc", settings())
    swapped = whole.iloc[[*range(10), 11, 10, *range(12, len(t))]]
    swapped.to_csv(tmp_path / "swapped.csv")
    with pytest.raises(InputError, match=r"swapped.csv: frames out of order: frame 10 \(data row 12\) follows 11"):
        import_kinematics(tmp_path / "swapped.csv", "dlc", settings())
    skipped.to_hdf(tmp_path / "skipped.h5", key="df_with_missing", mode="w")
    h5 = import_kinematics(tmp_path / "skipped.h5", "dlc", settings())
    np.testing.assert_array_equal(h5.centreline.values, kin.centreline.values)


def test_too_few_keypoints_for_the_basis_are_refused(motion, tmp_path):
    """Three keypoints per frame: the midline through them put the curvature peak at 5.8 times the
    true one (issue 34); refused below import_kinematics.min_keypoints."""
    t, keys, _, _ = motion
    np.save(tmp_path / "three.npy", keys[:, [0, 4, 9]])
    with pytest.raises(InputError, match="3 keypoints per frame; a midline needs at least 6"):
        import_kinematics(tmp_path / "three.npy", "npy", settings(scale=1.0, y_down=False, keypoints=None))
    np.save(tmp_path / "six.npy", keys[:, [0, 2, 4, 6, 8, 9]])
    import_kinematics(tmp_path / "six.npy", "npy", settings(scale=1.0, y_down=False, keypoints=None))


def test_keypoints_listed_tail_first_are_refused(motion, tmp_path):
    t, keys, _, _ = motion
    np.save(tmp_path / "k.npy", keys)
    ok = settings(scale=1.0, y_down=False, keypoints=None)
    import_kinematics(tmp_path / "k.npy", "npy", ok)
    np.save(tmp_path / "rev.npy", keys[:, ::-1])
    with pytest.raises(InputError, match="look listed tail first. List them snout first"):
        import_kinematics(tmp_path / "rev.npy", "npy", ok)
    import_kinematics(tmp_path / "rev.npy", "npy", settings(scale=1.0, y_down=False, keypoints=None, check_order=False))


def test_a_body_length_no_fish_has_is_refused(motion, tmp_path):
    """--scale left out: pixels taken for metres, a 400 m long body (issue 34)."""
    t, _, pixels, _ = motion
    np.save(tmp_path / "px.npy", pixels)
    with pytest.raises(InputError, match=r"the body is 400 m long .* is the scale .* given\?"):
        import_kinematics(tmp_path / "px.npy", "npy", settings(scale=1.0, keypoints=None))
    import_kinematics(tmp_path / "px.npy", "npy", settings(keypoints=None))  # with the scale: 4 mm


def test_a_non_numeric_cell_of_a_deeplabcut_csv_is_named(motion, tmp_path):
    pytest.importorskip("movement")
    t, keys, pixels, lik = motion
    write_dlc_csv(tmp_path / "a.csv", pixels, lik)
    lines = (tmp_path / "a.csv").read_text().splitlines()
    cells = lines[10].split(",")
    cells[4] = "abc"  # keypoint k1's x in data row 8
    lines[10] = ",".join(cells)
    (tmp_path / "bad.csv").write_text("\n".join(lines) + "\n")
    with pytest.raises(InputError, match=r"bad.csv: keypoint 'k1', data row 8: position 'abc' is not a number"):
        import_kinematics(tmp_path / "bad.csv", "dlc", settings())


def test_the_head_frames_smoothing_spline_that_damps_the_motion_warns():
    """frames.smoothing 1e3 with the spline scheme took the tail's angle swing from 0.163 to 0.0023
    rad (issue 34); a penalty that keeps it does not warn."""
    import warnings as _w

    from fishbeam.stages.frames import fictitious
    from fishbeam.validation.reference.larva import LarvaTrial

    larva = LarvaTrial(n_s=41, cycles=0.5)  # less than a beat: no period to compare with
    kin, morph = larva.kinematics(), larva.morphology()
    with pytest.warns(UserWarning, match=r"frames.smoothing 1000 .* damps the tail's swing to \d"):
        fictitious(kin, morph, derivative_scheme="spline", smoothing=1e3)
    with _w.catch_warnings():
        _w.simplefilter("error")
        fictitious(kin, morph, derivative_scheme="spline", smoothing=1e-12)
