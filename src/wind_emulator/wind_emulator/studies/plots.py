"""Summary plots of a study's table (PNG, matplotlib's Agg backend): each of the study's `plots`
({x, y, by}: y against x, one line per value of `by`), or, when it gives none and computes a CCT,
cct_stable_s against its first numeric axis, one line per value of its first other axis.
Cases without a finite y (a run that failed) are left out of their line; a CCT plot marks with an
open triangle the cases whose bisection found no CCT up to its limit (cct_unstable_s NaN: the
value drawn is that limit, a lower bound).
"""
import math
import pathlib
import re

from grid_bus.schema import ConfigError


def default_plots(study, rows) -> list:
    """(x, y, by) of the plots a study gets when it names none (rows: the table's)."""
    if "cct" not in study.data.compute:
        return []
    axes = [a.column for a in study.axes]
    numeric = [c for c in axes if all(isinstance(r[c], (int, float)) for r in rows)]
    if not numeric:
        return []
    others = [c for c in axes if c != numeric[0]]
    return [(numeric[0], "cct_stable_s", others[0] if others else "")]


def study_plots(study, columns: list, rows: list, out: pathlib.Path) -> list:
    """Draw the study's plots into out (module docstring); their paths."""
    wanted = [(p.x, p.y, p.by) for p in study.data.plots] or default_plots(study, rows)
    for x, y, by in wanted:
        for c in (x, y) + ((by,) if by else ()):
            if c not in columns:
                raise ConfigError(f"{study.path}: study.plots: column {c!r} is not in the table ({', '.join(columns)})")
    if not wanted:
        return []
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    paths = []
    for x, y, by in wanted:
        fig, ax = plt.subplots(figsize=(7, 4.5))
        groups = {}
        for r in rows:
            groups.setdefault(r.get(by) if by else "", []).append(r)
        bounds = []
        for label, members in groups.items():
            pts = sorted((r[x], r[y]) for r in members
                         if isinstance(r.get(y), (int, float)) and math.isfinite(r[y]))
            if pts:
                ax.plot([p[0] for p in pts], [p[1] for p in pts], marker="o", label=f"{by} = {label}" if by else y)
            if y == "cct_stable_s":
                bounds += [(r[x], r[y]) for r in members if _unbounded(r)]
        if bounds:
            ax.scatter([b[0] for b in bounds], [b[1] for b in bounds], marker="^", s=90, facecolors="none",
                       edgecolors="k", zorder=3, label="no CCT up to the search limit (a lower bound)")
        ax.set_xlabel(x)
        ax.set_ylabel(y)
        ax.set_title(f"{study.data.name}: {y} against {x}")
        ax.grid(True, alpha=0.3)
        if by or bounds:
            ax.legend()
        path = out / f"{study.data.name}_{_slug(y)}_vs_{_slug(x)}.png"
        fig.tight_layout()
        fig.savefig(path, dpi=110)
        plt.close(fig)
        paths.append(path)
    return paths


def _unbounded(row) -> bool:
    u = row.get("cct_unstable_s")
    return isinstance(u, float) and math.isnan(u) and isinstance(row.get("cct_stable_s"), (int, float))


def _slug(name: str) -> str:
    return re.sub(r"[^A-Za-z0-9]+", "_", name).strip("_")
