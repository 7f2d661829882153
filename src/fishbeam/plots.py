"""Figures from datasets (never computes physics). Every figure is saved as PNG and PDF."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from fishbeam.io import atomic_path, replace  # noqa: E402


def save(fig, path_png, path_pdf=None):
    """Save a figure as PNG (and PDF: same stem if not given), each written to a temporary file
    and moved into place (a reader never sees a half-written figure), then close it.

    The figure functions lay themselves out (``tight_layout``); no ``bbox_inches="tight"`` here,
    which draws every figure once more to measure it (15-25 % of each save, measured)."""
    path_png = Path(path_png)
    path_pdf = Path(path_pdf) if path_pdf else path_png.with_suffix(".pdf")
    try:
        for path, kw in ((path_png, {"dpi": 150}), (path_pdf, {"metadata": {"CreationDate": None}})):
            tmp = atomic_path(path)
            try:
                fig.savefig(tmp, format=path.suffix[1:], **kw)
                replace(tmp, path)
            except BaseException:
                Path(tmp).unlink(missing_ok=True)
                raise
    finally:
        plt.close(fig)


def _uniform(a):
    a = np.asarray(a, float)
    if a.size < 2:
        return False
    d = np.diff(a)
    return bool(np.all(d > 0) and np.allclose(d, d[0], rtol=1e-6, atol=0.0))


def _map(ax, t, s, values, title, unit, *, period, length, cmap="RdBu_r", symmetric=True, vmax=None):
    v = np.asarray(values)
    vmax = vmax if vmax is not None else (np.nanmax(np.abs(v)) or 1.0)
    kw = dict(vmin=-vmax, vmax=vmax) if symmetric else {}
    tt = np.asarray(t) - t[0]
    x, y = np.asarray(s) / length, tt / period if period else tt
    if _uniform(x) and _uniform(y):
        # a regular grid is an image: drawn at once, where 10^5 quads of pcolormesh take seconds
        # per draw (and a figure is drawn four times: tight bounding box and image, PNG and PDF)
        dx, dy = (x[-1] - x[0]) / (x.size - 1) / 2, (y[-1] - y[0]) / (y.size - 1) / 2
        extent = (x[0] - dx, x[-1] + dx, y[0] - dy, y[-1] + dy)
        im = ax.imshow(v, origin="lower", aspect="auto", extent=extent, interpolation="nearest", cmap=cmap, **kw)
    else:
        # rasterized: a map of 10^5 cells as vector quads makes a 10 MB PDF and takes minutes to write
        im = ax.pcolormesh(x, y, v, shading="auto", cmap=cmap, rasterized=True, **kw)
    ax.set_title(title)
    ax.set_xlabel("s / l")
    ax.set_ylabel("t / T" if period else "t - t0 (less than one beat recorded)")
    plt.colorbar(im, ax=ax, label=unit)
    return im


def cantilever_figure(sim, summary):
    """Method Fig. S2A: the simulated beam over the static elastica (A) and the tip error of
    both discretisations against their grids, with the observed orders (B)."""
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(11, 4), gridspec_kw={"width_ratios": [1.5, 1]})
    el = sim.elastica.values
    ax.plot(el[:, 0] * 1e3, el[:, 1] * 1e3, color="k", lw=3, alpha=0.3, label="static elastica (solve_bvp)")
    c = sim.centreline.values[-1]
    ax.plot(c[:, 0] * 1e3, c[:, 1] * 1e3, "-", color="0.4", lw=1.5, label=f"simulated, n = {summary['n']}")
    ax.plot(*(np.array(summary["elastica_tip"]) * 1e3), "o", mfc="none", color="g", label="elastica tip")
    ax.annotate(
        "",
        xy=(c[-1, 0] * 1e3, c[-1, 1] * 1e3 - 25),
        xytext=(c[-1, 0] * 1e3, c[-1, 1] * 1e3),
        arrowprops=dict(arrowstyle="->", color="g", lw=2),
    )
    for x, y in c[::8]:
        ax.annotate(
            "", xy=(x * 1e3, y * 1e3 - 10), xytext=(x * 1e3, y * 1e3), arrowprops=dict(arrowstyle="->", color="r")
        )
    ax.set_aspect("equal")
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("y [mm]")
    ax.set_title(f"A: cantilever, tip error {100 * summary['error_fraction_of_length']:.4f} % of l")
    ax.legend(loc="lower left", fontsize=8)
    fv = summary["refinement"]
    he = summary.get("hermite", {}).get("refinement", [])
    bx.loglog(
        [r["n"] - 1 for r in fv],
        [100 * r["error_fraction_of_length"] for r in fv],
        "o-",
        color="0.4",
        label=f"finite volumes (segments), order {summary['observed_order']:.2f}",
    )
    if he:
        bx.loglog(
            [r["n_elements"] for r in he],
            [100 * r["error_fraction_of_length"] for r in he],
            "s-",
            color="C0",
            label=f"Hermite elements, order {summary['hermite']['observed_order']:.2f}",
        )
    bx.axhline(1e-3, color="r", lw=0.8, ls="--", label="0.001 % of l")
    ticks = [2, 4, 8, 16, 32, 64, 128]
    bx.set_xticks(ticks, [str(t) for t in ticks])
    bx.xaxis.set_minor_formatter(plt.NullFormatter())
    bx.set_xlabel("segments / elements along the ruler")
    bx.set_ylabel("tip error [% of l]")
    bx.set_title("B: convergence to the elastica")
    lowest = min(100 * r["error_fraction_of_length"] for r in [*fv, *he])
    bx.set_ylim(bottom=min(lowest, 1e-3) / 50)  # room for the legend below the curves
    bx.legend(fontsize=8, loc="lower right")
    fig.tight_layout()
    return fig


def swimmer_figures(ref):
    """Method Figs. S2B-E: motion, selected cycle by phase, elastic and muscle moment."""
    T = 1.0 / ref.attrs["frequency"]
    L = float(ref.s[-1])
    c = ref.centreline.values * 1e3
    t = ref.time.values
    mask = (t >= ref.attrs["cycle_start"] - 1e-12) & (t <= ref.attrs["cycle_end"] + 1e-12)
    fig, axs = plt.subplots(2, 2, figsize=(11, 8))
    ax = axs[0, 0]
    for i in range(0, t.size, max(1, t.size // 25)):
        ax.plot(c[i, :, 0], c[i, :, 1], color="0.6", lw=0.7)
    ax.plot(c[:, 0, 0], c[:, 0, 1], color="g", label="head")
    ax.plot(c[:, -1, 0], c[:, -1, 1], color="purple", label="tail")
    ax.set_aspect("equal")
    ax.set_title("B: motion")
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("y [mm]")
    ax.legend()
    ax = axs[0, 1]
    idx = np.flatnonzero(mask)
    cmap = plt.get_cmap("twilight")
    for j in idx[:: max(1, idx.size // 30)]:
        phase = (t[j] - t[idx[0]]) / T
        ax.plot(c[j, :, 0], c[j, :, 1], color=cmap(phase), lw=1)
    ax.plot(c[idx, 0, 0], c[idx, 0, 1], "k", lw=1)
    ax.set_aspect("equal")
    ax.set_title("C: selected cycle, coloured by phase")
    ax.set_xlabel("x [mm]")
    _map(
        axs[1, 0],
        t[mask],
        ref.s.values,
        ref.elastic_moment.values[mask] * 1e9,
        "D: elastic moment",
        "nN m",
        period=T,
        length=L,
    )
    _map(
        axs[1, 1],
        t[mask],
        ref.s.values,
        ref.muscle_moment.values[mask] * 1e9,
        "E: muscle moment",
        "nN m",
        period=T,
        length=L,
    )
    fig.tight_layout()
    return fig


def reconstruction_figure(out, summary):
    """Method Fig. S3: reference, reconstruction and difference for N, Q, M."""
    T = 1.0 / summary["parameters"]["frequency"]
    L = float(out.s[-1])
    t = out.time.values
    mask = (t >= out.attrs["cycle_start"] - 1e-12) & (t <= out.attrs["cycle_end"] + 1e-12)
    fig, axs = plt.subplots(3, 3, figsize=(13, 10))
    for col, (q, label, unit, k) in enumerate(
        (("normal_force", "N", "uN", 1e6), ("shear_force", "Q", "uN", 1e6), ("bending_moment", "M", "nN m", 1e9))
    ):
        ref = out[f"reference_{q}"].values[mask] * k
        rec = out[f"reconstructed_{q}"].values[mask] * k
        vmax = np.abs(ref).max()
        _map(axs[0, col], t[mask], out.s.values, ref, f"reference {label}", unit, period=T, length=L, vmax=vmax)
        _map(axs[1, col], t[mask], out.s.values, rec, f"reconstructed {label}", unit, period=T, length=L, vmax=vmax)
        e = summary[q]["max_error_percent_of_peak"]
        _map(
            axs[2, col],
            t[mask],
            out.s.values,
            ref - rec,
            f"difference {label} (max {e:.2f} % of peak)",
            unit,
            period=T,
            length=L,
        )
    fig.tight_layout()
    return fig


def trial_maps(kin_frame, internal, power, period, length, nondimensional=False):
    """Per-trial colour maps over s/l and t/T: curvature, bending moment, power, fluid force.

    ``nondimensional``: the trial's numbers are in CFD units, shown unscaled and labelled so."""
    fig, axs = plt.subplots(2, 2, figsize=(12, 8))
    t = internal.time.values
    scale = (lambda k, unit: (1.0, "nondimensional")) if nondimensional else (lambda k, unit: (k, unit))
    _map(
        axs[0, 0],
        t,
        internal.s.values,
        kin_frame.curvature.sel(time=internal.time).values * length,
        "curvature",
        "kappa l [-]",
        period=period,
        length=length,
    )
    k, u = scale(1e9, "nN m")
    _map(
        axs[0, 1],
        t,
        internal.s.values,
        internal.bending_moment.values * k,
        "bending moment M",
        u,
        period=period,
        length=length,
    )
    k, u = scale(1e6, "uW m-1")
    _map(
        axs[1, 0],
        power.time.values,
        power.s.values,
        power.fluid_power.values * k,
        "power to the fluid (S17)",
        u,
        period=period,
        length=length,
    )
    k, u = scale(1e3, "mN m-1")
    _map(
        axs[1, 1],
        t,
        internal.s.values,
        internal.fluid_force.sel(component="y").values * k,
        "lateral fluid force (head frame)",
        u,
        period=period,
        length=length,
    )
    if nondimensional:
        fig.suptitle("nondimensional CFD units")
    fig.tight_layout()
    return fig


def offset_figure(table, chosen, grid=None):
    """Method Fig. S4: (A) net-force error against surface offset, chosen offset marked;
    (B) with ``grid``, the error against the finest cell size."""
    fig, axs = plt.subplots(1, 2 if grid else 1, figsize=(10 if grid else 5, 3.5), squeeze=False)
    ax = axs[0, 0]
    off = np.array([r["offset"] for r in table]) * 1e6
    err = np.array([r["error_percent"] for r in table])
    ax.plot(off, err, "o-k")
    i = int(np.argmin(np.abs(off - chosen * 1e6)))
    ax.plot(off[i], err[i], "o", ms=14, mfc="none", mec="r", mew=2)
    ax.set_xlabel("surface offset [um]")
    ax.set_ylabel("net force error [% of exact]")
    ax.set_yscale("log")
    ax.set_title("A: surface offset (Stokeslet body, IB-like interior)")
    if grid:
        ax = axs[0, 1]
        h = np.array([r["finest_cell"] for r in grid]) * 1e6
        e = np.array([r["error_percent"] for r in grid])
        ax.loglog(h, e, "o-k")
        ax.set_xlabel("finest cell [um]")
        ax.set_ylabel("net force error [% of exact]")
        ax.set_title("B: grid refinement (smooth interior, fine surface)")
    fig.tight_layout()
    return fig


def comparison_figure(a, b, label_a, label_b, period, length, *, title):
    """Method Fig. S5: two bending-moment maps side by side, and slices at one time and place."""
    fig, axs = plt.subplots(2, 2, figsize=(12, 8))
    vmax = max(np.abs(a.values).max(), np.abs(b.values).max()) * 1e9
    _map(axs[0, 0], a.time.values, a.s.values, a.values * 1e9, label_a, "nN m", period=period, length=length, vmax=vmax)
    _map(axs[0, 1], b.time.values, b.s.values, b.values * 1e9, label_b, "nN m", period=period, length=length, vmax=vmax)
    i = a.sizes["time"] // 2
    j = a.sizes["s"] // 2
    axs[1, 0].plot(a.s / length, a.values[i] * 1e9, "k", label=label_a)
    axs[1, 0].plot(b.s / length, b.values[i] * 1e9, "r--", label=label_b)
    axs[1, 0].set_xlabel("s / l")
    axs[1, 0].set_ylabel("M [nN m]")
    axs[1, 0].legend()
    axs[1, 0].set_title("one time")
    scale = period or 1.0
    axs[1, 1].plot((a.time - a.time[0]) / scale, a.values[:, j] * 1e9, "k", label=label_a)
    axs[1, 1].plot((b.time - b.time[0]) / scale, b.values[:, j] * 1e9, "r--", label=label_b)
    axs[1, 1].set_xlabel("t / T" if period else "t - t0 [s]")
    axs[1, 1].set_title("s = l/2")
    fig.suptitle(title)
    fig.tight_layout()
    return fig


def model_comparison_figure(datasets, period, length):
    """Lateral fluid force and bending moment maps of several fluid-force models, side by side,
    with each model's difference from the first."""
    labels = list(datasets)
    ref = datasets[labels[0]]
    fig, axs = plt.subplots(len(labels), 3, figsize=(15, 4 * len(labels)), squeeze=False)
    fmax = max(float(np.abs(d.fluid_force.sel(component="y")).max()) for d in datasets.values()) * 1e3
    mmax = max(float(np.abs(d.bending_moment).max()) for d in datasets.values()) * 1e9
    for i, lab in enumerate(labels):
        d = datasets[lab].sel(time=np.intersect1d(ref.time.values, datasets[lab].time.values))
        r = ref.sel(time=d.time)
        _map(
            axs[i, 0],
            d.time.values,
            d.s.values,
            d.fluid_force.sel(component="y").values * 1e3,
            f"{lab}: lateral fluid force",
            "mN m-1",
            period=period,
            length=length,
            vmax=fmax,
        )
        _map(
            axs[i, 1],
            d.time.values,
            d.s.values,
            d.bending_moment.values * 1e9,
            f"{lab}: bending moment",
            "nN m",
            period=period,
            length=length,
            vmax=mmax,
        )
        if i == 0:
            axs[i, 2].axis("off")
            axs[i, 2].text(0.5, 0.5, f"{lab}: the reference", ha="center", va="center", transform=axs[i, 2].transAxes)
            continue
        _map(
            axs[i, 2],
            d.time.values,
            d.s.values,
            (d.bending_moment - r.bending_moment).values * 1e9,
            f"{lab} - {labels[0]}: bending moment",
            "nN m",
            period=period,
            length=length,
            vmax=mmax,
        )
    fig.tight_layout()
    return fig


def eel3d_internal_figure(summary):
    """N, Q and M along IBAMR's eel at every dump: from the flow (solid), from the inverse on the
    corrected fluid forces (dashed) and on the raw traction (dotted); bottom row: the lateral fluid
    force per bin implied by the flow against fishbeam's, corrected and raw."""
    pr = summary["profiles"]
    s = np.array(pr["s"])
    times = pr["times"]
    fig, axs = plt.subplots(4, 1, figsize=(7, 11), sharex=False)
    colours = plt.cm.viridis(np.linspace(0, 0.9, len(times)))
    labels = {"N": "N", "Q": "Q", "M": "M"}
    for ax, q in zip(axs[:3], ("N", "Q", "M")):
        for k, c in enumerate(colours):
            ax.plot(s, np.array(pr["flow"][q][k]), color=c, lw=1.6, label=f"t = {times[k]:.2f}" if q == "N" else None)
            ax.plot(s, np.array(pr["inverse"][q][k]), color=c, lw=1.2, ls="--")
            ax.plot(s, np.array(pr["inverse_raw_traction"][q][k]), color=c, lw=0.8, ls=":")
        key = f"largest_inverse_{q}_max_over_peak"
        ax.set_ylabel(labels[q])
        ax.set_title(
            f"{q}: flow (solid), inverse (dashed, largest difference {summary[key]:.3f} of the dump's peak), "
            f"raw traction (dotted, {summary['largest_inverse_raw_traction_' + q + '_max_over_peak']:.3f})",
            fontsize=8,
        )
    axs[0].legend(fontsize=7, ncol=3)
    axs[2].set_xlabel("s")
    edges = np.array(pr["bin_edges"])
    mid = 0.5 * (edges[1:] + edges[:-1])
    for k, c in enumerate(colours):
        d = summary["dumps"][k]
        axs[3].plot(mid, np.array(d["bin_force_implied"])[:, 1], color=c, lw=1.6)
        axs[3].plot(mid, np.array(d["bin_force_corrected"])[:, 1], color=c, lw=1.2, ls="--", marker="o", ms=3)
        axs[3].plot(mid, np.array(d["bin_force_raw"])[:, 1], color=c, lw=0.8, ls=":")
    axs[3].set_xlabel("s (bin centres)")
    axs[3].set_ylabel("lateral fluid force per bin")
    axs[3].set_title(
        f"implied by the flow (solid), fishbeam corrected (dashed, largest difference "
        f"{summary['largest_bin_corrected_max_over_peak']:.3f} of peak), raw (dotted, "
        f"{summary['largest_bin_raw_max_over_peak']:.3f})",
        fontsize=8,
    )
    fig.tight_layout()
    return fig


def ibamr_force_figure(summary):
    """Net fluid force on IBAMR's eel: IBAMR's own force, the raw offset-surface traction and the
    control-volume force, x and y, at every dump, one column per offset."""
    rows = summary["offsets"]
    fig, axs = plt.subplots(2, len(rows), figsize=(4 * len(rows), 6), squeeze=False, sharex=True)
    for j, r in enumerate(rows):
        t = np.array(r["times"])
        for k, comp in enumerate("xy"):
            ax = axs[k, j]
            ax.plot(t, np.array(r["ibamr_force"])[:, k], "k-o", label="IBAMR (inertia force)")
            ax.plot(t, np.array(r["raw_traction"])[:, k], "C3--s", label="raw traction (S1-S3)")
            ax.plot(t, np.array(r["corrected_force"])[:, k], "C0-^", label="control volume")
            ax.axhline(0, color="0.8", lw=0.8)
            ax.set_title(
                f"F_{comp}, offset {r['offset_cells']:g} cells (max error {r['max_corrected_error_over_peak']:.2f})"
                if k == 0
                else f"F_{comp}"
            )
            ax.set_ylabel(f"F_{comp} (nondimensional)")
            if k == 1:
                ax.set_xlabel("t (nondimensional)")
    axs[0, 0].legend(fontsize=8)
    fig.tight_layout()
    return fig


def uncertainty_figure(unc, period, length, nondimensional=False, positions=(0.25, 0.5, 0.75)):
    """The bending moment at a few body positions over time with its bands (combined, and each
    source), and the map of the combined band width relative to the peak ``|M|``."""
    fig, axs = plt.subplots(1, 2, figsize=(13, 4.8), gridspec_kw={"width_ratios": [1.4, 1]})
    t = unc.time.values
    tt = (t - t[0]) / period if period else t - t[0]
    k, unit = (1.0, "nondimensional") if nondimensional else (1e9, "nN m")
    sources = [s.strip() for s in unc.attrs.get("sources", "").split(",") if s.strip()]
    ax = axs[0]
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for j, frac in enumerate(positions):
        sel = dict(s=frac * length, method="nearest")
        c = colours[j % len(colours)]
        m = unc.bending_moment.sel(**sel).values * k
        lo = unc.bending_moment_combined_lower.sel(**sel).values * k
        hi = unc.bending_moment_combined_upper.sel(**sel).values * k
        ax.fill_between(tt, lo, hi, color=c, alpha=0.25, lw=0)
        if "tracking" in sources:
            ax.plot(tt, unc.bending_moment_tracking_lower.sel(**sel).values * k, color=c, lw=0.6, ls=":")
            ax.plot(tt, unc.bending_moment_tracking_upper.sel(**sel).values * k, color=c, lw=0.6, ls=":")
        ax.plot(tt, m, color=c, lw=1.2, label=f"s / l = {float(unc.s.sel(**sel)) / length:.2f}")
    level = 100 * float(unc.attrs.get("interval_level", 0.9))
    ax.set_title(f"bending moment with its {level:g} % bands (shaded: combined; dotted: tracking)")
    ax.set_xlabel("t / T" if period else "t - t0 (less than one beat recorded)")
    ax.set_ylabel(f"M [{unit}]")
    ax.legend(fontsize=8)
    peak = float(np.abs(unc.bending_moment.values).max()) or 1.0
    width = (unc.bending_moment_combined_upper - unc.bending_moment_combined_lower).values / peak
    _map(
        axs[1],
        t,
        unc.s.values,
        width,
        f"combined band width / peak |M| ({', '.join(sources)})",
        "[-]",
        period=period,
        length=length,
        cmap="magma",
        symmetric=False,
    )
    if nondimensional:
        fig.suptitle("nondimensional CFD units")
    fig.tight_layout()
    return fig
