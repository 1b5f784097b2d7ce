"""The reproduction report: phase diagrams, change vs critical Re, snapshots, IS series, table.

Figures are PNG files under results/figures/; report.html embeds them (base64)
so the page is one self-contained file a colleague can open anywhere.
"""
from __future__ import annotations

import base64
import csv
import html
import json
import math
from pathlib import Path

import numpy as np

from . import dump, flow, mixing, pipeline
from .records import write_csv
from .config import Config
from .pipeline import DUMP, sim_dir as sim_folder, unjudged_change

COMPONENT_COLOURS = ("#d95f02", "#1b9e77")      # component 1, component 2
VERDICT_STYLE = {"agree": ("o", "#1a9850"), "disagree": ("X", "#d73027"),
                 "inconclusive": ("s", "#878787"), "regime_mismatch": ("D", "#fdae61"),
                 "not_stationary": ("v", "#807dba"), "unresolved": ("P", "#d9d9d9"),
                 None: ("^", "#4575b4")}       # None: no check.json (not run)


def figure(nrows=1, ncols=1, **kw):
    """A figure and its axes, without pyplot: pyplot's current-figure state is one per process
    and the workflow's jobs run as threads of one process (pipeline._ThreadStreams)."""
    from matplotlib.figure import Figure
    fig = Figure(figsize=kw.pop("figsize", None))
    return fig, fig.subplots(nrows, ncols, **kw)


def _read(path: Path) -> dict:
    return json.loads(path.read_text())


def phase_grid(alpha: float, n: int = 300, lam_range=(0.1, 10.0)):
    """max(Re1, Re2) and the M mask on a (beta, lambda) grid, lambda log-spaced."""
    beta = np.linspace(0.02, 1.0, n)
    lam = np.geomspace(*lam_range, n)
    B, L = np.meshgrid(beta, lam)
    ab3 = alpha * B ** 3
    re1 = (B + 1) / 2 * L / np.minimum(L, 1) * np.minimum(ab3, 1) / ab3
    re2 = (B + 1) / (2 * B) / np.minimum(L, 1) * np.minimum(ab3, 1)
    return B, L, np.maximum(re1, re2), (re1 < 1) & (re2 < 1)


def case_points(cfg: Config, results: Path, rejudge: bool = False) -> list[dict]:
    """Each wet case's classifier numbers and its verdict: its check.json's, or with rejudge
    this code's from the kept case is.json (pipeline.check_result, in memory)."""
    pts = []
    for case in cfg.wet_cases():
        ph = _read(results / case / "phase.json")
        ck = results / case / "check.json"
        if rejudge:
            verdict = pipeline.check_result(cfg, case, _read(results / case / "is.json"),
                                            _read(results / cfg.cases[case].dry_partner / "is.json"), ph["phase"])
        else:
            verdict = _read(ck) if ck.exists() else {}
        unjudged, unjudged_sem = unjudged_change(verdict, cfg.analysis.verdict_measure)
        pts.append({"case": case, "alpha": ph["alpha"], "beta": ph["beta"], "lambda": ph["lambda"],
                    "Re1": ph["Re1"], "Re2": ph["Re2"], "phase": ph["phase"],
                    "critical": ph["critical_Re"], "verdict": verdict.get("verdict"),
                    "change": verdict.get("change_pct"), "change_sem": verdict.get("change_sem"),
                    "unjudged": unjudged, "unjudged_sem": unjudged_sem,
                    "difference": verdict.get("difference"), "difference_sem": verdict.get("difference_sem")})
    return pts


def series_shown(cfg: Config) -> list[str]:
    """The IS series a case's panel shows: every raw measure of the registry (mixing.MEASURES)
    and the verdict's measure."""
    raw = [n for n, m in mixing.MEASURES.items() if m.kind == "raw"]
    return list(dict.fromkeys(raw + [cfg.analysis.verdict_measure]))


def fig_phase_diagrams(cfg: Config, results: Path, out: Path, rejudge: bool = False) -> None:
    pts = case_points(cfg, results, rejudge)
    alphas = sorted({1.0} | {round(p["alpha"], 3) for p in pts})
    fig, axes = figure(1, len(alphas), figsize=(5.2 * len(alphas), 4.6), squeeze=False)
    for ax, alpha in zip(axes[0], alphas):
        B, L, remax, m_mask = phase_grid(alpha)
        cs = ax.contour(B, L, remax, levels=[1.0, 1.25, 1.5, 2, 3, 5], colors="k", linewidths=0.7)
        ax.clabel(cs, fmt="%g", fontsize=7)
        ax.contourf(B, L, m_mask.astype(float), levels=[0.5, 1.5], colors=["#c6dbef"])
        if abs(alpha - 1.0) < 1e-9:
            for a, ls in ((0.56, "--"), (1.78, ":")):
                _, _, _, mk = phase_grid(a)
                ax.contour(B, L, mk.astype(float), levels=[0.5], colors="#08519c", linestyles=ls,
                           linewidths=1.2)
                ax.plot([], [], ls, color="#08519c", label=f"M region, alpha = {a}")
        for p in pts:
            if abs(p["alpha"] - alpha) > 1e-3:
                continue
            mk, col = VERDICT_STYLE.get(p["verdict"], VERDICT_STYLE[None])
            ax.plot(p["beta"], p["lambda"], mk, color=col, ms=9, mec="k")
            ax.annotate(p["case"], (p["beta"], p["lambda"]), xytext=(5, 4), textcoords="offset points",
                        fontsize=8)
        for v, (mk, col) in VERDICT_STYLE.items():
            ax.plot([], [], mk, color=col, mec="k", label=v or "not run")
        ax.set_yscale("log")
        ax.set_xlabel(r"$\beta = R_1/R_2$")
        ax.set_ylabel(r"$\lambda = \cos\theta_1/\cos\theta_2$")
        ax.set_title(f"alpha = {alpha:g}: M shaded, contours of max(Re1, Re2)", fontsize=9)
        ax.legend(fontsize=7, loc="lower left", framealpha=0.8)
    fig.tight_layout()
    fig.savefig(out, dpi=110)


def fig_change_vs_re(cfg: Config, results: Path, out: Path, rejudge: bool = False) -> None:
    every = case_points(cfg, results, rejudge)
    pts = [p for p in every if p["change"] is not None or p["unjudged"] is not None]
    fig, ax = figure(figsize=(6.4, 4.6))
    shown = {}
    for p in pts:
        judged = p["change"] is not None
        mk, col = VERDICT_STYLE.get(p["verdict"], VERDICT_STYLE[None])
        change, sem = (p["change"], p["change_sem"]) if judged else (p["unjudged"], p["unjudged_sem"])
        crit = p["critical"]
        other = p["Re2"] if math.isclose(crit, p["Re1"]) else p["Re1"]
        bars = ax.errorbar(crit, change, yerr=sem or 0, fmt=mk, color=col, mec="k", ms=8, capsize=3,
                           alpha=1.0 if judged else 0.75)
        if not judged:
            bars[-1][0].set_linestyle("--")                 # an unjudged change: dashed error bar
        shown.setdefault(p["verdict"] if judged else f"{p['verdict']}: unjudged change, no verdict", (mk, col))
        ax.plot(other, change, "o", mfc="none", mec=col, ms=8)
        ax.plot([crit, other], [change] * 2, color=col, lw=0.6, alpha=0.6)
        ax.annotate(p["case"], (crit, change), xytext=(5, 4), textcoords="offset points", fontsize=8)
    for label, (mk, col) in shown.items():
        ax.plot([], [], mk, color=col, mec="k", label=label)
    if shown:
        ax.legend(fontsize=7, loc="best", framealpha=0.8)
    else:
        ax.text(0.5, 0.5, "no wet case has a measured change", ha="center", va="center", transform=ax.transAxes)
    by_difference = [p for p in every if p["difference"] is not None]
    if by_difference:             # judged on IS_dry - IS_wet (a mixed dry bed): no % to plot
        ax.text(0.01, 0.01, "judged on IS dry - wet, not shown: " + "; ".join(
            f"{p['case']} {p['difference']:+.3f} +- {p['difference_sem'] or 0:.3f} ({p['verdict']})"
            for p in by_difference), transform=ax.transAxes, fontsize=6, va="bottom")
    ax.axvline(1.0, color="k", lw=0.8)
    ax.axhline(0.0, color="k", lw=0.8)
    ax.set_xscale("log")
    ax.set_xlabel("Re (filled: critical, max for E and min for M; open: the other)")
    ax.set_ylabel("IS change dry -> wet (%)   (+ = more mixed)")
    ax.set_title("Expected: E pairs below zero, M pairs above (as in the paper's Fig. 6)", fontsize=9)
    fig.tight_layout()
    fig.savefig(out, dpi=110)


def _last_frame(sim_dir: Path):
    return dump.last_frame(sim_dir / DUMP)


def _draw_bed(ax, frame, drum_radius: float, title: str) -> None:
    from matplotlib.collections import PatchCollection
    from matplotlib.patches import Circle
    order = np.argsort(frame["z"])                       # back to front along the axis
    circles = [Circle((frame["x"][k], frame["y"][k]), frame["radius"][k]) for k in order]
    cols = [COMPONENT_COLOURS[int(frame["type"][k]) - 1] for k in order]
    ax.add_collection(PatchCollection(circles, facecolors=cols, edgecolors="k", linewidths=0.1))
    ax.add_patch(Circle((0, 0), drum_radius, fill=False, lw=1.2))
    ax.set_xlim(-drum_radius * 1.03, drum_radius * 1.03)
    ax.set_ylim(-drum_radius * 1.03, drum_radius * 1.03)
    ax.set_aspect("equal")
    ax.set_axis_off()
    ax.set_title(title, fontsize=9)
    # which colour is which component (radius in mm), and the drum's size
    radii = {t: 1e3 * float(np.median(frame["radius"][frame["type"] == t])) for t in (1, 2) if (frame["type"] == t).any()}
    handles = [Circle((0, 0), 1, facecolor=COMPONENT_COLOURS[t - 1], edgecolor="k", lw=0.3,
                      label=f"component {t} (R {r:.2g} mm)") for t, r in radii.items()]
    ax.legend(handles=handles, loc="lower center", bbox_to_anchor=(0.5, -0.16), ncol=2, fontsize=6,
              frameon=False, handlelength=1)
    ax.text(1.0, 0.0, f"D = {2e3 * drum_radius:.0f} mm", transform=ax.transAxes, ha="right", va="bottom", fontsize=6)


def _draw_polar_map(ax, frame, drum_radius: float, cfg: Config) -> None:
    from matplotlib.patches import Wedge
    a = cfg.analysis
    ring, sector = mixing.polar_cells(frame["x"], frame["y"], drum_radius, a.radial_bins, a.sector_bins)
    cell = ring * a.sector_bins + sector
    n = a.radial_bins * a.sector_bins
    vol = frame["radius"] ** 3
    count = np.bincount(cell, minlength=n)
    c1 = np.bincount(cell, weights=vol * (frame["type"] == 1), minlength=n) / \
        np.maximum(np.bincount(cell, weights=vol, minlength=n), 1e-300)
    # from component 2's colour (fraction 0) through white (mixed) to component 1's (fraction 1):
    # the map speaks the colours of the bed beside it
    from matplotlib.colors import LinearSegmentedColormap
    cmap = LinearSegmentedColormap.from_list("c2_to_c1", [COMPONENT_COLOURS[1], "#f7f7f7", COMPONENT_COLOURS[0]])
    edges = drum_radius * np.sqrt(np.arange(a.radial_bins + 1) / a.radial_bins)
    for k in range(n):
        rg, sc = divmod(k, a.sector_bins)
        th0, th1 = 360 * sc / a.sector_bins, 360 * (sc + 1) / a.sector_bins
        useful = count[k] >= a.min_cell_particles
        ax.add_patch(Wedge((0, 0), edges[rg + 1], th0, th1, width=edges[rg + 1] - edges[rg],
                           facecolor=cmap(c1[k]) if useful else "white", hatch=None if useful else "////",
                           edgecolor="0.7", lw=0.3))
    ax.set_xlim(-drum_radius, drum_radius)
    ax.set_ylim(-drum_radius, drum_radius)
    ax.set_aspect("equal")
    ax.set_axis_off()
    ax.set_title("C1 by cell (hatched: < %d particles)" % a.min_cell_particles, fontsize=8)
    from matplotlib.cm import ScalarMappable
    from matplotlib.colors import Normalize
    bar = ax.figure.colorbar(ScalarMappable(Normalize(0, 1), cmap), ax=ax, fraction=0.046, pad=0.02)
    bar.set_label("solid-volume fraction of component 1", fontsize=6)
    bar.ax.tick_params(labelsize=6)


def fig_snapshots(cfg: Config, results: Path, out: Path, rejudge: bool = False) -> None:
    """Final state, dry and wet side by side, each with its polar-grid concentration map."""
    pairs = [(c.dry_partner, n) for n, c in cfg.cases.items() if c.wet]
    fig, axes = figure(len(pairs), 4, figsize=(11, 2.9 * len(pairs)), squeeze=False)
    for row, (dry, wet) in zip(axes, pairs):
        for k, case in enumerate((dry, wet)):
            sim_dir = sim_folder(results, cfg, cfg.sim_of[case])
            isj = _read(results / case / "is.json")
            if not isj.get("replicates"):                  # below the resolution floor: not simulated
                for ax in row[2 * k: 2 * k + 2]:
                    ax.set_axis_off()
                row[2 * k].text(0.5, 0.5, f"{case}: unresolved\n{isj.get('unresolved', '')}", ha="center",
                                va="center", fontsize=7, wrap=True, transform=row[2 * k].transAxes)
                continue
            if not (sim_dir / DUMP).is_file():       # a results tree of kept JSON, no frames
                for ax in row[2 * k: 2 * k + 2]:
                    ax.set_axis_off()
                row[2 * k].text(0.5, 0.5, f"{case}: final frame not kept\n(results without dumps)", ha="center",
                                va="center", fontsize=7, transform=row[2 * k].transAxes)
                continue
            scene = _read(sim_dir / "scene.json")
            f = _last_frame(sim_dir)
            m = isj[cfg.analysis.verdict_measure]
            title = (f"{case} ({'wet' if cfg.cases[case].wet else 'dry'}), {isj['revolutions']:.1f} rev, "
                     f"{flow.regime_of(isj['flow'])['regime']}\nIS {m['mean']:.3f} +- {m['sem'] or 0:.3f}")
            _draw_bed(row[2 * k], f, scene["drum_radius"], title)
            _draw_polar_map(row[2 * k + 1], f, scene["drum_radius"], cfg)
    fig.tight_layout()
    fig.savefig(out, dpi=90)


def fig_is_series(cfg: Config, results: Path, out: Path, rejudge: bool = False) -> None:
    cases = list(cfg.cases)
    ncol = 4
    nrow = math.ceil(len(cases) / ncol)
    fig, axes = figure(nrow, ncol, figsize=(3.2 * ncol, 2.3 * nrow), sharey=True, squeeze=False)
    for ax, case in zip(axes.flat, cases):
        isj = _read(results / case / "is.json")
        if not isj.get("replicates"):
            ax.set_axis_off()
            ax.set_title(f"{case}: unresolved (not simulated)", fontsize=8)
            continue
        rev = isj["revolution_series"]
        for k, key in enumerate(series_shown(cfg)):
            y = [np.nan if v is None else v for v in isj[key]["series"]]
            ax.plot(rev, y, color=f"C{k}", lw=1, label=key[3:])
        t0 = isj[cfg.analysis.verdict_measure].get("t0") or 0
        start = rev[min(t0, len(rev) - 1)] if rev else 0
        ax.axvspan(start, rev[-1] if rev else 1, color="0.92")
        ax.set_title(f"{case} ({'wet' if cfg.cases[case].wet else 'dry'}, {flow.regime_of(isj['flow'])['regime']})", fontsize=8)
        ax.set_xlabel("revolutions", fontsize=7)
    for ax in axes.flat[len(cases):]:
        ax.set_axis_off()
    axes[0, 0].legend(fontsize=7)
    axes[0, 0].set_ylabel("IS")
    fig.suptitle("IS against revolutions (grey: averaging window)", fontsize=10)
    fig.tight_layout()
    fig.savefig(out, dpi=90)


FIGURES = {
    "phase_diagrams.png": (fig_phase_diagrams, "Phase diagrams (classifier) with every wet case at its "
                           "(beta, lambda), marked by what the simulation found"),
    "change_vs_re.png": (fig_change_vs_re, "IS change from dry to wet against the critical Re"),
    "snapshots.png": (fig_snapshots, "Final state, front view of the slab: dry and wet side by side, "
                      "with the polar-grid concentration of component 1"),
    "is_series.png": (fig_is_series, "Is each run asymptotic? IS against revolutions"),
}


def build(cfg: Config, results: Path, summary_csv: Path, out_html: Path,
          beside: list[tuple[str, Config, Path]] | None = None, rejudge: bool = False) -> list[Path]:
    """report.html of a results tree: summary table, provenance, figures; with `beside`
    (label, config, tree) the wet cases of this tree and those side by side (beside_rows),
    also as beside.csv (rejudge: their verdicts judged again by this code)."""
    figdir = Path(out_html).parent / "figures"         # beside the page (the tree's own for the DAG)
    figdir.mkdir(parents=True, exist_ok=True)
    made = []
    for name, (fn, _) in FIGURES.items():
        fn(cfg, results, figdir / name, rejudge=rejudge)
        made.append(figdir / name)
    rows = list(csv.DictReader(summary_csv.open()))
    cols = ["case", "alpha", "beta", "lambda", "Re1", "Re2", "predicted_phase", "IS_dry", "IS_dry_sem",
            "IS_mean", "IS_sem", "change_pct", "change_sem", "difference", "difference_sem", "threshold", "verdict",
            "unjudged_change_pct", "unjudged_change_sem", "unjudged_difference", "unjudged_difference_sem", "regime", "regime_each", "rest_fraction_each", "replicates", "revolutions_each",
            "plateau_revolution_each", "cohesion_scale", "youngs_modulus_Pa", "n_particles", "wall_s_all_replicates"]
    head = "".join(f"<th>{html.escape(c)}</th>" for c in cols)
    body = "".join("<tr>" + "".join(f"<td>{html.escape(_fmt(r.get(c, '')))}</td>" for c in cols) + "</tr>"
                   for r in rows)
    profile = rows[0]["profile"] if rows else cfg.fidelity
    parts = [f"<h1>granmix: cohesive mixing in a rotating drum</h1>",
             f"<p>Li &amp; McCarthy, Phys. Rev. E 71, 021305 (2005), reproduced with DEM (LAMMPS, or LIGGGHTS where a profile says so: each run.json names its engine). "
             f"Profile <b>{html.escape(profile)}</b>; verdicts on <b>{cfg.analysis.verdict_measure}</b>, "
             f"agree / disagree only when the change paired by packing seed (or IS dry - wet) exceeds its threshold: "
             f"the coverage of {cfg.analysis.verdict_sigma:g} normal sigmas, a sem from K seeds scaled by Student's t "
             f"with K - 1 degrees of freedom (K = 4: 3.31 x, K = 2: 14.0 x), and {cfg.analysis.verdict_sigma:g} in-run "
             f"sems (threshold column). IS column: the case's own asymptotic IS "
             f"(wet: IS_wet). unjudged_change: the paired change of a case without a verdict (not_stationary, "
             f"regime_mismatch), shown for what it is and never judged. difference: IS_dry - IS_wet, paired as the "
             f"change, on which a case is judged instead when its dry bed does not segregate (its IS within "
             f"{cfg.analysis.verdict_sigma:g} sems of 0, where a change % would be a ratio over noise); unjudged_difference: "
             f"the same for such a case without a verdict. regime: rolling or slumping (resting with the drum in more "
             f"than 5 % of the frames, or the surface-angle test sure it slumps). cohesion_scale: the surface tension's "
             f"factor (1 = the paper's material). youngs_modulus_Pa: the particles' softened E (a profile's "
             f"youngs_modulus_rule bed_load raises it where large particles would press small ones past the "
             f"overlap guard).</p>",
             "<h2>Summary</h2>", f"<table><tr>{head}</tr>{body}</table>",
             "<h2>Provenance</h2>", _provenance_html(cfg, results)]
    page_dir = Path(out_html).parent
    (page_dir / "beside.csv").unlink(missing_ok=True)     # of an earlier call with --beside
    if beside and cfg.wet_cases():
        trees = [(f"{profile} (this page)", cfg, results), *beside]
        side = beside_rows(trees, rejudge)
        write_csv(side, page_dir / "beside.csv", list(side[0]))
        whose = ("judged again by this code from each tree's kept case is.json (the trees' check.json untouched)"
                 if rejudge else "as each tree's own check.json gives them (judged by the code that wrote it)")
        parts[-2:-2] = ["<h2>Side by side: the same wet cases under other protocols</h2>",
                        f"<p>Verdicts {whose}; judged on: the change % or IS dry - wet +- sem the verdict read, "
                        "or in brackets the unjudged number of a case without a verdict; threshold: what it had "
                        "to exceed; regime (rolling or slumping) and rest fraction per seed, a rest fraction of "
                        "- meaning no velocities were kept: the regime is then the surface-angle test's alone "
                        "(indeterminate possible); K: seeds paired; window: where each seed's averaging window "
                        "starts (the detected plateau) of its run length, in revolutions; cohesion: the surface "
                        "tension's factor (1 = the paper's material); runs of: the simulation a case shares "
                        "(7a-7c reuse 4c, 4i, 5a), so its verdict is that case's again.</p>", beside_html(trees, side)]
    if rejudge:
        from . import provenance
        parts.insert(1, "<p><b>Every verdict on this page was judged again by this code</b> (granmix "
                        f"{html.escape(provenance.code_state()['commit'][:12])}) from the kept case is.json; the "
                        "trees' check.json files are the record of the code that wrote them.</p>")
    if profile in cfg.profiles and cfg.profiles[profile].plumbing_only:
        parts.insert(0, f'<p style="background:#fdd;border:2px solid #c00;padding:.6em;font-weight:bold">'
                        f"Profile {html.escape(profile)} checks the plumbing only (config.yaml: plumbing_only): "
                        "scenes below the resolution floor, no physics to read from this page.</p>")
    for name, (_, caption) in FIGURES.items():
        data = base64.b64encode((figdir / name).read_bytes()).decode()
        parts += [f"<h2>{html.escape(caption)}</h2>",
                  f'<img alt="{name}" src="data:image/png;base64,{data}">']
    style = ("body{font-family:sans-serif;max-width:1200px;margin:2em auto;color:#222}"
             "table{border-collapse:collapse;font-size:12px;display:block;overflow-x:auto;max-width:100%}"
             "td,th{border:1px solid #bbb;padding:2px 6px}"
             "img{max-width:100%;border:1px solid #ddd}")
    out_html.write_text(f"<!doctype html><html><head><meta charset='utf-8'><title>granmix report</title>"
                        f"<style>{style}</style></head><body>{''.join(parts)}</body></html>\n")
    return made


BESIDE_FIELDS = ("verdict", "judged on", "threshold", "regime dry/wet", "rest fraction dry/wet", "K",
                 "window from (rev) of run length, dry/wet", "cohesion")


def beside_rows(trees: list[tuple[str, Config, Path]], rejudge: bool = False) -> list[dict]:
    """The wet cases of several results trees side by side (the same cases under other
    protocols, e.g. full cohesion beside the cohesion rule the flow picked): per tree, its
    verdict; the number it was judged on (change % or IS dry - wet, +- sem) or, in brackets, the
    unjudged change; the bed regime and rest fraction of each seed, dry/wet; K; the revolution of
    each seed's plateau; the surface tension's factor. A case a tree has not run reads "not run".
    rejudge: every verdict judged again by this code (pipeline.summary_row), in memory."""
    from .records import ResultError
    rows = []
    cases = trees[0][1].wet_cases()
    for case in cases:
        row = {"case": case, "runs of": trees[0][1].sim_of[case] if trees[0][1].sim_of[case] != case else ""}
        for label, cfg, res in trees:
            try:
                wet = pipeline.summary_row(cfg, res, case, rejudge)
                dry = pipeline.summary_row(cfg, res, cfg.cases[case].dry_partner)
            except ResultError:
                row |= {f"{label}: {k}": "" for k in BESIDE_FIELDS} | {f"{label}: verdict": "not run"}
                continue
            row.setdefault("predicted_phase", wet.get("predicted_phase"))
            row |= {f"{label}: verdict": wet["verdict"], f"{label}: judged on": _judged_on(wet),
                    f"{label}: threshold": "" if wet.get("threshold") is None else f"{wet['threshold']:.3g}",
                    f"{label}: regime dry/wet": _dry_wet(dry, wet, "regime_each"),
                    f"{label}: rest fraction dry/wet": _dry_wet(dry, wet, "rest_fraction_each"),
                    f"{label}: K": min(wet["replicates"], dry["replicates"]),
                    f"{label}: window from (rev) of run length, dry/wet": "/".join(
                        _window_of_length(r) for r in (dry, wet)) if wet["replicates"] else "",
                    f"{label}: cohesion": "" if wet["cohesion_scale"] is None else f"{wet['cohesion_scale']:.3g}"}
        rows.append(row)
    return rows


def _window_of_length(r: dict) -> str:
    """Each seed's window start "of" its run length (a summary row's ;-joined columns)."""
    starts, lengths = r["plateau_revolution_each"].split(";"), r["revolutions_each"].split(";")
    return ";".join(f"{a} of {b}" for a, b in zip(starts, lengths))


def _dry_wet(dry: dict, wet: dict, key: str) -> str:
    """dry/wet of one per-seed column ("" for a case that was not simulated)."""
    return f"{dry[key]}/{wet[key]}" if dry[key] or wet[key] else ""


def _judged_on(r: dict) -> str:
    """A summary row's number: the change % or IS dry - wet it was judged on, or the unjudged
    change in brackets (never a verdict's)."""
    if r.get("change_pct") is not None:
        return f"{r['change_pct']:+.1f} +- {r['change_sem'] or 0:.1f} %"
    if r.get("difference") is not None:
        return f"IS dry-wet {r['difference']:+.3f} +- {r['difference_sem'] or 0:.3f}"
    if r.get("unjudged_change_pct") is not None:
        return f"({r['unjudged_change_pct']:+.1f} +- {r['unjudged_change_sem'] or 0:.1f} %)"
    if r.get("unjudged_difference") is not None:
        return f"(IS dry-wet {r['unjudged_difference']:+.3f} +- {r['unjudged_difference_sem'] or 0:.3f})"
    return "-"


def beside_html(trees: list[tuple[str, Config, Path]], rows: list[dict]) -> str:
    """beside_rows as a table whose column groups are the trees, with each tree's verdict counts."""
    from collections import Counter
    from .verdict import VERDICTS
    labels = [t[0] for t in trees]
    top = "<th rowspan=2>case</th><th rowspan=2>runs of</th><th rowspan=2>predicted</th>" + "".join(
        f"<th colspan={len(BESIDE_FIELDS)}>{html.escape(lb)}</th>" for lb in labels)
    sub_head = "".join(f"<th>{html.escape(k)}</th>" for _ in labels for k in BESIDE_FIELDS)
    body = "".join("<tr>" + f"<td>{html.escape(r['case'])}</td><td>{html.escape(r['runs of'])}</td>"
                   f"<td>{html.escape(str(r.get('predicted_phase') or ''))}</td>"
                   + "".join(f"<td>{html.escape(str(r[f'{lb}: {k}']))}</td>" for lb in labels for k in BESIDE_FIELDS)
                   + "</tr>" for r in rows)
    counts = []
    for lb in labels:
        c = Counter(r[f"{lb}: verdict"] for r in rows)
        counts.append(f"<li>{html.escape(lb)}: " + ", ".join(f"{c.get(v, 0)} {v}" for v in (*VERDICTS, "not run")
                                                           if c.get(v, 0) or v in VERDICTS) + "</li>")
    src = "".join(f"<li>{html.escape(lb)}: {html.escape(str(res))} (profile {html.escape(cfg.fidelity)})</li>"
                  for lb, cfg, res in trees)
    return (f"<table><tr>{top}</tr><tr>{sub_head}</tr>{body}</table><ul>{''.join(counts)}</ul>"
            f"<p>Trees:</p><ul>{src}</ul>")


def _provenance_html(cfg: Config, results: Path) -> str:
    """What made the numbers of this page: each distinct code state and engine build of the
    cases' runs (is.json: provenance), with the cases they made."""
    made: dict[tuple, list[str]] = {}
    never = []
    for case in cfg.cases:
        isj = _read(results / case / "is.json")
        if isj.get("unresolved") and not isj.get("replicates"):
            never.append(case)                 # below the resolution floor: no run made it
            continue
        pv = isj.get("provenance") or {}
        key = tuple(str(pv.get(k, "?")) for k in ("granmix_commit", "granmix_dirty", "engine", "engine_version",
                                                 "engine_build", "analysis_commit", "analysis_digest"))
        made.setdefault(key, []).append(case)
    cols = ("simulated by commit", "tree changed", "engine", "version", "build", "analysed by commit",
            "analysis settings", "cases")
    head = "".join(f"<th>{c}</th>" for c in cols)
    body = "".join("<tr>" + "".join(f"<td>{html.escape(v[:12] if k in (0, 5) else v)}</td>" for k, v in enumerate(key))
                   + f"<td>{html.escape(' '.join(cases))}</td></tr>" for key, cases in made.items())
    note = ("<p>? = not recorded: these runs were made before granmix recorded provenance (is.json "
            "without it).</p>" if any("?" in key for key in made) else "")
    if never:
        note += f"<p>Not simulated (unresolved: below the resolution floor): {html.escape(' '.join(never))}.</p>"
    return f"<table><tr>{head}</tr>{body}</table>{note}"


def _fmt(v: str) -> str:
    try:
        f = float(v)
    except ValueError:
        return v
    if f != f:
        return ""
    return f"{f:.3g}" if abs(f) < 1e4 else f"{f:.0f}"
