"""Size study: stresses, microstructure and shear bands over a ladder of cell sizes L/d.

``size_study(nu, e, L=[...], seeds=...)`` runs every (nu, e, L, seed) through
:func:`granshear.sweep` (so a Dask cluster can take it) with the stresses, the concentration
spectrum and the strip profile measured, and returns a :class:`SizeStudy`: one row per run,
mean ± standard error over the seeds per (nu, e, L), the band amplitude of every period, and the
size at which uniform shear stops being steady.

Criterion (stated in the report): a run is **not uniform** when it is not steady -- no two
successive periods agreed, or it drifts (:mod:`granshear.bands`: a trend of the kinetic T11
against the imposed profile or of a band amplitude over the last periods beyond 5% and three
standard errors) -- or when it has a **band**: the largest of the first Fourier amplitudes
(k = 1, 2, 3) of u(y) - u_imposed(y) or of nu(y) over ``BAND_THRESHOLD`` times the random level
of strip means of independent disks, carrying at least ``BAND_SHARE`` of the kinetic T11 (or of
nu). Uniform shear stops being steady at the smallest L/d from which on at least half of the
runs of every size are not uniform.
"""

from __future__ import annotations

import math
import os
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .bands import (
    BAND_SHARE,
    BAND_THRESHOLD,
    DRIFT_NSIGMA,
    DRIFT_PERIODS,
    DRIFT_RTOL,
    MODES,
    band_share,
)
from .checks import bool_option, path_option, real_option
from .errors import KeywordError, ParameterError
from .run import BATCHES
from .store import STATE_COLUMNS
from .sweep import _check_keywords, _seeds, _values, sweep

__all__ = ["size_study", "SizeStudy", "LADDER", "AGGREGATED", "ONSET_FRACTION"]

#: The ladder of the study in the issue: the paper's four cells, then up to L/d = 2000.
LADDER = (20.82, 41.63, 83.27, 166.53, 333.0, 666.0, 1000.0, 2000.0)
#: A size is past the onset when at least this share of its runs is not uniform.
ONSET_FRACTION = 0.5
#: Columns averaged over the seeds (mean and standard error) in ``SizeStudy.table``.
AGGREGATED = ("n_disks", "total_T11", "total_T22", "total_T21", "kinetic_T11",
              "profile_kinetic_T11", "profile_mean_flow_T11", "kinetic_T22",
              "collisional_T11", "collisional_T22", "collisional_T21", "temperature",
              "spectrum_lambda_d", "spectrum_F2max", "spectrum_PF025", "band_u", "band_nu",
              "band_u_noise", "band_nu_noise", "band_ratio", "collisions_per_disk", "periods",
              "wall_time")
#: The per-period series carried by every row (``period<i>_<name>``).
_SERIES = ("kinetic_T11_imposed", "kinetic_T11", "band_u", "band_nu", "band_ratio")
_GROUP = ["nu_requested", "e", "L"]


def _criterion() -> str:
    return (
        f"A run is *not uniform* when it is not steady, or when it has a band. Not steady: no "
        f"two successive periods agreed (within 5% or 3 standard errors), or the run drifts: "
        f"a straight line through the per-batch values ({BATCHES} batches per period) over "
        f"its last {DRIFT_PERIODS} periods (the first period excepted) changes by more than "
        f"{100 * DRIFT_RTOL:g}% of the mean and {DRIFT_NSIGMA:g} standard errors, for the "
        f"total T11, T22 or -T21 (from the third period on), the kinetic T11 against the "
        f"imposed profile or a band amplitude (which must also "
        f"change by more than its random level). A band: the largest amplitude A_k "
        f"(k = {', '.join(map(str, MODES))}) of the strip profile u(y) - u_imposed(y) or "
        f"nu(y) exceeds {BAND_THRESHOLD:g} times the random level of strip means of "
        f"independent disks, 2 sqrt(<C_x^2>/J)/gamma for u and 2 nu/sqrt(J) for nu (the strip "
        f"means scatter like 1/sqrt(disks per strip)), and the band matters: its mean flow "
        f"carries at least {100 * BAND_SHARE:g}% of the kinetic T11 against the imposed "
        f"profile, or its concentration amplitude is at least {100 * BAND_SHARE:g}% of nu. "
        f"Uniform shear stops being steady at the smallest L/d from which on at least "
        f"{100 * ONSET_FRACTION:g}% of the runs of every size are not uniform.")


@dataclass(frozen=True)
class SizeStudy:
    """The outcome of :func:`size_study`.

    - ``runs``: one row per run, the sweep's columns (``Result.to_dict``) with ``not_uniform``
      (bool) and the per-period series ``period<i>_{kinetic_T11_imposed, kinetic_T11, band_u,
      band_nu, band_ratio}``.
    - ``table``: one row per (nu_requested, e, L): ``runs``, ``failed``, ``not_steady``,
      ``drifting``, ``band``, ``not_uniform`` (counts) and ``<q>_mean``, ``<q>_sem`` (standard
      error over the seeds; NaN for one seed) for each column of ``AGGREGATED``.
    - ``history``: long format, one row per (run, period): ``period`` and the series above.
    - ``onset``: one row per (nu, e): ``L_onset`` (NaN when uniform shear held at every size),
      ``L_first_drifting``, ``L_first_band``, ``L_max``.
    - ``snapshots``: final states kept, ``{(nu, e, L, seed): {"positions", "velocities"}}``.
    - ``criterion``: the onset criterion, in words; ``settings``: the study's arguments.
    """

    runs: Any
    table: Any
    history: Any
    onset: Any
    snapshots: dict = field(repr=False)
    criterion: str = field(repr=False)
    settings: dict = field(default_factory=dict)

    def __str__(self) -> str:
        return self.report()

    @classmethod
    def combine(cls, *studies: SizeStudy) -> SizeStudy:
        """One study from several (for example small cells on many seeds and the largest cells
        on two threads, each with its own protocol): their runs together, tables, onset and
        report made anew; ``settings["parts"]`` lists each part's settings."""
        import pandas as pd

        if not studies:
            raise ValueError("combine() needs at least one SizeStudy")
        runs = pd.concat([s.runs for s in studies], ignore_index=True)
        runs = _flag(runs.sort_values(["nu_requested", "e", "L", "seed"], kind="stable",
                                      ignore_index=True))
        snapshots = {k: v for s in studies for k, v in s.snapshots.items()}
        settings = dict(studies[0].settings, parts=[s.settings for s in studies])
        return cls(runs=runs, table=_aggregate(runs), history=_history(runs),
                   onset=_onset(runs), snapshots=snapshots, criterion=_criterion(),
                   settings=settings)

    @classmethod
    def load(cls, directory) -> SizeStudy:
        """The study that :meth:`save` wrote into ``directory`` (its ``study.pkl``)."""
        import pickle

        with open(Path(path_option("directory", directory)) / "study.pkl", "rb") as f:
            study = pickle.load(f)
        if not isinstance(study, cls):
            raise ParameterError(f"directory = {directory!r}: its study.pkl holds a "
                                 f"{type(study).__name__}, not a SizeStudy")
        return study

    @classmethod
    def combine_saved(cls, directories) -> SizeStudy | None:
        """:meth:`combine` of the studies saved in those of ``directories`` that hold one
        (parts of a study run at different times); None if none does."""
        if isinstance(directories, (str, os.PathLike)):  # not its characters, one by one
            raise ParameterError(f"directories = {directories!r}: give a list of folders")
        paths = [Path(path_option(f"directories[{i}]", d)) for i, d in enumerate(directories)]
        parts = [cls.load(d) for d in paths if (d / "study.pkl").exists()]
        return cls.combine(*parts) if parts else None

    def report(self) -> str:
        """The study as Markdown: the criterion, where uniform shear stops, and per (nu, e) the
        stresses, microstructure and bands against L/d and the band amplitude per period."""
        return _report(self)

    def plot_stresses(self, *, path=None):
        """Total T11, T22, -T21 and the two kinetic T11 against L/d (HL91 Figs. 11-12)."""
        from .plot.size import stresses_vs_size

        return stresses_vs_size(self.table, path=path)

    def plot_microstructure(self, *, path=None):
        """lambda/d and <F^2>max against L/d (HL91 Fig. 13)."""
        from .plot.size import microstructure_vs_size

        return microstructure_vs_size(self.table, path=path)

    def plot_bands(self, *, path=None):
        """Band amplitude over its random level, and in gamma d, against L/d."""
        from .plot.size import bands_vs_size

        return bands_vs_size(self.table, path=path)

    def plot_band_history(self, *, path=None):
        """Band amplitude and kinetic T11 (imposed) against the period, one line per L/d."""
        from .plot.size import band_history

        return band_history(self.history, path=path)

    def plot_snapshot(self, key=None, *, path=None):
        """The disks of a kept final state, coloured by u - u_imposed, beside the strip profile;
        ``key`` = (nu, e, L, seed), by default the largest cell kept."""
        from .plot.size import profile_snapshot

        if not self.snapshots:
            raise ValueError("this study kept no final state (size_study(snapshot=True))")
        if key is None:
            key = max(self.snapshots, key=lambda k: (k[2], -k[3]))
        snap = self.snapshots[key]
        nu, e, L, seed = key
        return profile_snapshot(snap["positions"], snap["velocities"], L,
                                gamma=self.settings.get("gamma", 1.0), path=path,
                                title=f"nu = {nu}, e = {e}, L/d = {L:g}, seed {seed}")

    def save(self, directory) -> list[Path]:
        """Write ``runs.csv``, ``table.csv``, ``history.csv``, ``onset.csv``, ``report.md``,
        ``study.pkl`` (the whole study, for :meth:`load`) and (with matplotlib) the figures
        into ``directory``; returns the paths written."""
        import pickle

        out = Path(path_option("directory", directory))
        out.mkdir(parents=True, exist_ok=True)
        with open(out / "study.pkl", "wb") as f:
            pickle.dump(self, f)
        written = [out / "study.pkl"]
        for name, df in (("runs", self.runs), ("table", self.table),
                         ("history", self.history), ("onset", self.onset)):
            p = out / f"{name}.csv"
            df.to_csv(p, index=False)
            written.append(p)
        figures = [("stresses.png", self.plot_stresses), ("microstructure.png",
                                                          self.plot_microstructure),
                   ("bands.png", self.plot_bands), ("band_history.png", self.plot_band_history)]
        for key in sorted(self.snapshots):
            nu, e, L, seed = key
            figures.append((f"snapshot_nu{nu:g}_e{e:g}_L{L:g}_seed{seed}.png",
                            lambda key=key, **kw: self.plot_snapshot(key, **kw)))
        drawn = []
        try:
            import matplotlib  # noqa: F401
        except ImportError:
            figures = []
        for name, draw in figures:
            draw(path=out / name)
            drawn.append(name)
            written.append(out / name)
        report = self.report()
        if drawn:
            report += "\n## Figures\n\n" + "\n".join(f"![{n}]({n})" for n in drawn) + "\n"
        p = out / "report.md"
        p.write_text(report)
        written.append(p)
        return written


_SIZE_STUDY_OWN = ("besides nu, e, L, seeds, seeds_large, large_from, client, max_workers, "
                   "spectrum, snapshot, progress, store, retries, checkpoint_every")


def size_study(nu: Any, e: Any, *, L: Any = LADDER, seeds: Any = 2, seeds_large: Any = None,
               large_from: float = 300.0, client: Any = None, max_workers: int | None = None,
               threads: int = 1, collisions_per_disk: int = 500, max_periods: int = 6,
               spectrum: bool = True, snapshot: bool = True, progress: bool | None = None,
               store: Any = None, retries: int = 2, checkpoint_every: float = 60.0,
               **simulate_kwargs: Any) -> SizeStudy:
    """Run a ladder of cell sizes and report stresses, microstructure and bands against L/d.

    Parameters
    ----------
    nu, e : float or list of float
        Area fractions and coefficients of restitution.
    L : float or list of float
        Cell sides in d (default ``LADDER``, 20.82 to 2000).
    seeds : int or list of int
        Seeds of each size (``n`` for 1..n).
    seeds_large, large_from : optional
        Seeds of the sizes ``L >= large_from`` (default 300 d), which cost the most; by default
        the same as ``seeds``.
    client, max_workers, progress
        As in :func:`granshear.sweep`: a Dask client or scheduler address, or local processes.
    store, retries, checkpoint_every
        As in :func:`granshear.sweep`: a directory that keeps every run the moment it finishes
        (a rerun of the same study skips the finished runs; running ones checkpoint there and
        resume), and how often a run whose worker died is started again.
    threads : int
        Threads per run (default 1). One big run on two threads: ``threads=2, max_workers=1``.
    collisions_per_disk, max_periods : int
        The run protocol (500 per period is the paper's).
    spectrum : bool
        Measure the concentration spectrum (lambda/d, <F^2>max); its grid grows as L^2.
    snapshot : bool
        Keep the final state of the largest cell (its first seed) for each (nu, e), for
        ``SizeStudy.plot_snapshot``.
    **simulate_kwargs
        Further arguments of :func:`granshear.simulate` (``tolerance``, ``gamma``, ...).

    Returns
    -------
    SizeStudy

    Examples
    --------
    >>> import granshear as gs
    >>> s = gs.size_study(nu=0.3, e=0.5, L=[10.41, 20.82], seeds=2, collisions_per_disk=30,
    ...                   max_periods=3, max_workers=2, progress=False)  # doctest: +SKIP
    >>> print(s.report())  # doctest: +SKIP
    """
    import pandas as pd

    if "measure" in simulate_kwargs:
        raise KeywordError("size_study() chooses its measurements: use spectrum=True/False")
    _check_keywords(simulate_kwargs, "size_study()", besides=_SIZE_STUDY_OWN)
    spectrum = bool_option("spectrum", spectrum)
    snapshot = bool_option("snapshot", snapshot)
    sizes = sorted(_values("L", L))
    small_seeds = _seeds(seeds)
    big_seeds = _seeds(seeds_large, "seeds_large") if seeds_large is not None else small_seeds
    large_from = real_option("large_from", large_from, -math.inf, why=" (a length in d)")
    groups = [(sizes_, s) for sizes_, s in (
        ([x for x in sizes if x < large_from], small_seeds),
        ([x for x in sizes if x >= large_from], big_seeds)) if sizes_]
    largest = max(sizes)
    measure = ("stress", "profile") + (("spectrum",) if spectrum else ())

    def keep(nu_: float, e_: float, L_: float, seed: int) -> bool:
        return snapshot and L_ == largest and seed == min(big_seeds if largest >= large_from
                                                          else small_seeds)

    frames = [sweep(nu=nu, e=e, L=ladder, seeds=s, client=client, max_workers=max_workers,
                    progress=progress, keep_state=keep, threads=threads, measure=measure,
                    store=store, retries=retries, checkpoint_every=checkpoint_every,
                    collisions_per_disk=collisions_per_disk, max_periods=max_periods,
                    **simulate_kwargs) for ladder, s in groups]
    runs = pd.concat(frames, ignore_index=True)
    runs = runs.sort_values(["nu_requested", "e", "L", "seed"], kind="stable",
                            ignore_index=True)
    snapshots = {}
    if "final_positions" in runs.columns:
        for _, r in runs.iterrows():
            if isinstance(r["final_positions"], np.ndarray) and r["error"] is None:
                key = (float(r["nu_requested"]), float(r["e"]), float(r["L"]), int(r["seed"]))
                snapshots[key] = {"positions": r["final_positions"],
                                  "velocities": r["final_velocities"]}
        runs = runs.drop(columns=list(STATE_COLUMNS))
    runs = _flag(runs)
    settings = dict(nu=_values("nu", nu), e=_values("e", e), L=sizes, seeds=small_seeds,
                    seeds_large=big_seeds, large_from=float(large_from),
                    collisions_per_disk=collisions_per_disk, max_periods=max_periods,
                    threads=threads, spectrum=spectrum,
                    gamma=float(simulate_kwargs.get("gamma", 1.0)),
                    **{k: v for k, v in simulate_kwargs.items() if k != "gamma"})
    return SizeStudy(runs=runs, table=_aggregate(runs), history=_history(runs),
                     onset=_onset(runs), snapshots=snapshots, criterion=_criterion(),
                     settings=settings)


def _col(df, name: str):
    import pandas as pd

    if name in df.columns:
        return df[name]
    return pd.Series(np.nan, index=df.index, dtype=float)


def _true(df, name: str) -> np.ndarray:
    """Column ``name`` as booleans: True only where it holds True (missing is False)."""
    return np.array([isinstance(v, (bool, np.bool_)) and bool(v) for v in _col(df, name)],
                    dtype=bool)


def _flag(runs):
    """``band`` (applied here from the row's columns, so that rows of any granshear version are
    judged alike), ``band_share`` and ``not_uniform``."""
    ok = runs["error"].isna().to_numpy()
    runs = runs.copy()
    if "band_ratio" in runs.columns:
        share = band_share(_col(runs, "profile_mean_flow_T11"),
                           _col(runs, "profile_kinetic_T11_imposed"), _col(runs, "band_nu"),
                           _col(runs, "nu"))
        runs["band_share"] = share
        runs["band"] = ok & (_col(runs, "band_ratio") > BAND_THRESHOLD) & (share >= BAND_SHARE)
    runs["not_uniform"] = ok & (~_true(runs, "steady") | _true(runs, "band"))
    return runs


def _aggregate(runs: Any) -> Any:
    import pandas as pd

    rows = []
    for (nu, e, L), g in runs.groupby(_GROUP, sort=True):
        ok = g[g["error"].isna()]
        row: dict[str, Any] = dict(nu_requested=nu, e=e, L=L, runs=len(ok),
                                   failed=len(g) - len(ok),
                                   not_steady=int((~_true(ok, "steady")).sum()),
                                   drifting=int(_true(ok, "drifting").sum()),
                                   band=int(_true(ok, "band").sum()),
                                   not_uniform=int(ok["not_uniform"].sum()))
        for q in AGGREGATED:
            v = pd.to_numeric(_col(ok, q), errors="coerce").to_numpy(dtype=float)
            v = v[np.isfinite(v)]
            row[f"{q}_mean"] = float(v.mean()) if len(v) else math.nan
            row[f"{q}_sem"] = float(v.std(ddof=1) / math.sqrt(len(v))) if len(v) > 1 else math.nan
        rows.append(row)
    return pd.DataFrame(rows)


def _history(runs):
    import pandas as pd

    pattern = re.compile(r"^period(\d+)_(.+)$")
    periods = sorted({int(m.group(1)) for c in runs.columns if (m := pattern.match(c))})
    rows = []
    for _, r in runs[runs["error"].isna()].iterrows():
        for p in periods:
            vals = {s: r.get(f"period{p}_{s}", math.nan) for s in _SERIES}
            if all(v is None or (isinstance(v, float) and math.isnan(v)) for v in vals.values()):
                continue
            rows.append(dict(nu_requested=r["nu_requested"], e=r["e"], L=r["L"],
                             seed=r["seed"], period=p, **vals))
    cols = _GROUP + ["seed", "period", *_SERIES]
    return pd.DataFrame(rows, columns=cols)


def _onset(runs):
    import pandas as pd

    rows = []
    for (nu, e), g in runs.groupby(["nu_requested", "e"], sort=True):
        ok = g[g["error"].isna()]
        onset = first_drift = first_band = math.nan
        # Onset: the smallest L from which on every larger L is not uniform too.
        sizes = [(float(L), s["not_uniform"].mean() >= ONSET_FRACTION)
                 for L, s in ok.groupby("L", sort=True)]
        for k, (L, _) in enumerate(sizes):
            if all(flag for _, flag in sizes[k:]):
                onset = L
                break
        for L, s in ok.groupby("L", sort=True):
            if math.isnan(first_drift) and _true(s, "drifting").any():
                first_drift = float(L)
            if math.isnan(first_band) and _true(s, "band").any():
                first_band = float(L)
        rows.append(dict(nu_requested=nu, e=e, L_onset=onset, L_first_drifting=first_drift,
                         L_first_band=first_band,
                         L_max=float(ok["L"].max()) if len(ok) else math.nan))
    return pd.DataFrame(rows, columns=["nu_requested", "e", "L_onset", "L_first_drifting",
                                       "L_first_band", "L_max"])


def _pm(row, q: str, fmt: str = ".4g", sign: float = 1.0) -> str:
    m, s = row.get(f"{q}_mean", math.nan), row.get(f"{q}_sem", math.nan)
    if m is None or not math.isfinite(m):
        return "–"
    text = format(sign * m, fmt)
    spread = s is not None and math.isfinite(s) and s > 0  # none for one seed, or all equal
    return f"{text} ± {format(s, '.2g')}" if spread else text


def _md_table(head: list[str], rows: list[list[str]]) -> str:
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    lines += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(lines)


def _size(L: Any) -> str:
    return "–" if L is None or not math.isfinite(L) else f"{L:g}"


def _report(study: SizeStudy) -> str:
    st, table, onset, hist = study.settings, study.table, study.onset, study.history

    def part(p: dict) -> str:
        seeds = f"{len(p['seeds'])} seed(s)"
        if p["seeds_large"] != p["seeds"] and any(x >= p["large_from"] for x in p["L"]):
            seeds += f" ({len(p['seeds_large'])} for L/d >= {p['large_from']:g})"
        return (f"nu = {', '.join(f'{x:g}' for x in p['nu'])}; e = "
                f"{', '.join(f'{x:g}' for x in p['e'])}; L/d = "
                f"{', '.join(f'{x:g}' for x in p['L'])}; {seeds}; periods of "
                f"{p['collisions_per_disk']} collisions per disk, at most {p['max_periods']} "
                f"periods, {p['threads']} thread(s) a run")

    parts = st.get("parts", [st])
    protocol = (part(parts[0]) + "." if len(parts) == 1 else
                "Runs in parts: " + "; ".join(f"({k + 1}) {part(p)}"
                                              for k, p in enumerate(parts)) + ".")
    out = [
        "# Size study: stresses, microstructure and shear bands against L/d",
        "",
        f"{protocol} Values of the measured (last) period, mean ± standard error over the "
        f"seeds. Stresses in rho d^2 gamma^2; the kinetic T11 *imposed* is measured against "
        f"the imposed profile gamma (y - L/2) (it takes in a band's mean-flow energy), "
        f"*measured* against the strip-averaged profile u(y).",
        "",
        "## Criterion",
        "",
        study.criterion,
        "",
        "## Where uniform shear stops being steady",
        "",
        _md_table(["nu", "e", "L/d onset", "first drifting L/d", "first band L/d",
                   "largest L/d run"],
                  [[f"{r.nu_requested:g}", f"{r.e:g}",
                    _size(r.L_onset) if math.isfinite(r.L_onset)
                    else f"none up to {_size(r.L_max)}", _size(r.L_first_drifting),
                    _size(r.L_first_band), _size(r.L_max)] for r in onset.itertuples()]),
    ]
    for (nu, e), g in table.groupby(["nu_requested", "e"], sort=True):
        out += ["", f"## nu = {nu:g}, e = {e:g}", "", "Stresses against L/d:", "",
                _md_table(
                    ["L/d", "J", "runs", "T11", "T22", "-T21", "kinetic T11 imposed",
                     "kinetic T11 measured", "mean-flow T11", "not uniform"],
                    [[f"{r['L']:g}", _pm(r, "n_disks", ".0f"), f"{int(r['runs'])}"
                      + (f" ({int(r['failed'])} failed)" if r["failed"] else ""),
                      _pm(r, "total_T11"), _pm(r, "total_T22"), _pm(r, "total_T21", sign=-1.0),
                      _pm(r, "kinetic_T11"), _pm(r, "profile_kinetic_T11"),
                      _pm(r, "profile_mean_flow_T11"), _count(r, "not_uniform")]
                     for _, r in g.iterrows()]),
                "", "Microstructure and bands against L/d (band amplitudes of the measured "
                "period: the largest A_k of u - u_imposed in gamma d and of nu; the ratio is the "
                "larger of the two over its random level; the runs not steady, the drifting "
                "among them, and those with a band, which together are the not uniform):", "",
                _md_table(
                    ["L/d", "lambda/d", "F2max", "band u", "band nu", "band ratio",
                     "not steady", "drifting", "band", "wall time (s)"],
                    [[f"{r['L']:g}", _pm(r, "spectrum_lambda_d"), _pm(r, "spectrum_F2max"),
                      _pm(r, "band_u"), _pm(r, "band_nu"), _pm(r, "band_ratio", ".3g"),
                      _count(r, "not_steady"), _count(r, "drifting"), _count(r, "band"),
                      _pm(r, "wall_time", ".3g")] for _, r in g.iterrows()])]
        h = hist[(hist["nu_requested"] == nu) & (hist["e"] == e)]
        if len(h):
            periods = sorted(h["period"].unique())
            mean = h.groupby(["L", "period"])[["band_ratio", "kinetic_T11_imposed"]].mean()
            out += ["", "Band ratio and kinetic T11 imposed per period (mean over seeds):", "",
                    _md_table(["L/d"] + [f"period {p}" for p in periods],
                              [[f"{L:g}"] + [_cell(mean, L, p) for p in periods]
                               for L in sorted(h["L"].unique())])]
    return "\n".join(out) + "\n"


def _count(row, name: str) -> str:
    return f"{int(row[name])}/{int(row['runs'])}"


def _cell(mean, L: float, p: int) -> str:
    try:
        r = mean.loc[(L, p)]
    except KeyError:
        return "–"
    return f"{r['band_ratio']:.3g} / {r['kinetic_T11_imposed']:.4g}"
