"""Tables IV, V and VI laid out like the paper's, ours beside the paper's own numbers,
each with a short paragraph on what agrees and what does not (computed from the
numbers, never from expected values)."""

from __future__ import annotations

import csv
import math

import numpy as np

from . import published

PATHS = published.PATHS
# Our rows with noise beside the paper's: the optimised FLC under noise, and our
# interval type-2 FLC beside the paper's type-3 FLC [31].
PAPER_NOISE_ROW = {"flc_published": "flc_published_noise", "type2_flc": "type3_flc"}


def _f(x, digits=4) -> str:
    if x is None:
        return "-"
    x = float(x)
    if math.isinf(x):
        return "inf"
    if math.isnan(x):
        return "nan"
    return f"{x:.{digits}f}" if abs(x) < 1000 else f"{x:.0f}"


def _paper(table, key, path, i):
    row = table.get(key, {}).get(path)
    return None if row is None else row[i]


def _table(rows, labels, columns, published, extra=None) -> str:
    """Rows ``controller x path``: each of ``columns`` (a title, a metric name and
    the digits) beside the paper's ``published`` value, then an optional ``extra``
    column of ours alone."""
    head = ["Method", "Path"]
    for title, _, _ in columns:
        head += [title, "paper"]
    if extra:
        head.append(extra[0])
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for key, m in rows.items():
        for p, path in enumerate(PATHS):
            cells = [labels[key], path]
            for i, (_, name, digits) in enumerate(columns):
                cells += [
                    _f(m[name][p], digits),
                    _f(_paper(published, key, path, i), digits),
                ]
            if extra:
                cells.append(_f(m[extra[1]][p], extra[2]))
            lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def table_iv(rows: dict, labels: dict) -> str:
    """Controller efforts: ours (max |wR|, max |wL|, integral) and the paper's."""
    columns = (
        ("max wR (rad/s)", "max_right", 2),
        ("max wL (rad/s)", "max_left", 2),
        ("int |wR|+|wL| (rad)", "effort", 2),
    )
    return _table(rows, labels, columns, published.TABLE_IV)


def table_v(rows: dict, labels: dict) -> str:
    """Tracking: ours (RMS, max, std of e_xy, settling time) and the paper's."""
    columns = (
        ("RMS e_xy (m)", "rms", 4),
        ("max e_xy (m)", "max", 4),
        ("std e_xy (m)", "std", 4),
    )
    extra = ("settling (s)", "settling_time", 2)
    return _table(rows, labels, columns, published.TABLE_V, extra)


def table_vi(noise_rows: dict, labels: dict, seeds: int) -> str:
    """With noise: mean (and spread) over seeds of RMS, max, std; the paper's."""
    head = (
        f"| Method | Path | RMS e_xy (m), mean +- sd over {seeds} seeds | paper | "
        "max e_xy (m) | paper | std e_xy (m) | paper |"
    )
    lines = [head, "|" + "---|" * 8]
    for key, m in noise_rows.items():
        paper_key = PAPER_NOISE_ROW.get(key, key)
        for p, path in enumerate(PATHS):
            rms = np.asarray(m["rms"])[:, p]
            cells = [
                labels[key] + " (noise)",
                path,
                f"{_f(rms.mean())} +- {_f(rms.std())}",
            ]
            cells.append(_f(_paper(published.TABLE_VI, paper_key, path, 0)))
            for i, name in enumerate(("max", "std"), start=1):
                cells += [
                    _f(np.asarray(m[name])[:, p].mean()),
                    _f(_paper(published.TABLE_VI, paper_key, path, i)),
                ]
            lines.append("| " + " | ".join(cells) + " |")
    ours = {PAPER_NOISE_ROW.get(k, k) for k in noise_rows}
    for key, row in published.TABLE_VI.items():
        if key in ("type3_flc", "fuzzy_smc") and key not in ours:
            name = {"type3_flc": "Type-3 FLC [31]", "fuzzy_smc": "FLC-based SMC [36]"}
            for path in PATHS:
                r = row[path]
                lines.append(
                    f"| {name[key]} (paper only) | {path} | - | {_f(r[0])} | - | "
                    f"{_f(r[1])} | - | {_f(r[2])} |"
                )
    return "\n".join(lines)


def _mean_rms(m) -> float:
    return float(np.mean(m["rms"]))


def paragraph_v(rows: dict, labels: dict) -> str:
    """What agrees and what does not in Table V."""
    ranked = sorted(rows, key=lambda k: _mean_rms(rows[k]))
    best = ranked[0]
    flc = [k for k in rows if k.startswith("flc")]
    best_flc = min(flc, key=lambda k: _mean_rms(rows[k])) if flc else None
    parts = [
        "Ranked by the mean RMS error over the four paths: "
        + ", ".join(f"{labels[k]} {_mean_rms(rows[k]):.4f} m" for k in ranked)
        + "."
    ]
    if best_flc and best != best_flc:
        beaten = [labels[k] for k in ranked[: ranked.index(best_flc)]]
        parts.append(
            "Unlike the paper, the FLC is not the most accurate controller here: "
            f"{', '.join(beaten)} {'tracks' if len(beaten) == 1 else 'track'} better "
            f"than the best FLC ({labels[best_flc]})."
        )
    impossible = sorted(
        {k for k, row in published.TABLE_V.items() for r in row.values() if r[0] > r[1]}
    )
    if impossible:
        parts.append(
            "The paper's rows for "
            + ", ".join(labels.get(k, k) for k in impossible)
            + " cannot be reproduced as printed: their RMS errors exceed their maximum "
            "errors, which no single trace allows. A CLIK with feedback on the whole "
            "pose converges to the path, as ours does."
        )
    if "flc_published" in rows and "flc_default" in rows:
        pub, dflt = rows["flc_published"], rows["flc_default"]
        worse = [p for i, p in enumerate(PATHS) if pub["rms"][i] > dflt["rms"][i]]
        if worse:
            parts.append(
                "The published PSO optimum is worse than the evenly spaced default on "
                f"{', '.join(worse)}"
                + (
                    ": on the triangle it loops at the corners, which the paper's "
                    "table does not show"
                    if "triangular" in worse
                    else ""
                )
                + "."
            )
    if "flc_tuned" in rows and "flc_published" in rows:
        t, pub = rows["flc_tuned"], rows["flc_published"]
        better = sum(t["rms"][i] < pub["rms"][i] for i in range(4))
        parts.append(
            f"Our tuned FLC beats the published parameters on {better} of the 4 paths "
            f"(mean RMS {_mean_rms(t):.4f} m against {_mean_rms(pub):.4f} m)."
        )
    parts.append(
        "The paper's absolute FLC errors (0.015-0.017 m) are a little below ours "
        "because the moving target lags by about one set's width (b2 mm) at 0.1 m/s "
        "under the mm reading of e_d; see the e_d unit table below."
    )
    return " ".join(parts)


def paragraph_iv(rows: dict, labels: dict) -> str:
    parts = []
    if "jacobian_transpose" in rows:
        jt = rows["jacobian_transpose"]
        parts.append(
            "The Jacobian transpose saturates as in the paper (max |w| "
            f"{max(jt['max_right'].max(), jt['max_left'].max()):.1f} rad/s against the "
            "4 pi = 12.6 rad/s limit; the paper's 42-48 rad/s are unsaturated "
            "commands)."
        )
    flc = [k for k in rows if k.startswith("flc")]
    if flc:
        peak = max(float(np.max(rows[k]["max_right"])) for k in flc)
        parts.append(
            f"The FLCs' wheel speeds peak at {peak:.1f} rad/s (during the initial "
            "transient; the paper's 3-9 rad/s)."
        )
    if "flc_published" in rows:
        ours = rows["flc_published"]["effort"]
        theirs = [published.TABLE_IV["flc_published"][p][2] for p in PATHS]
        radius = 0.035
        parts.append(
            "For a controller that follows its path, the effort (the integral of "
            "|wR| + |wL|) is about twice the path length over the wheel radius: ours "
            + ", ".join(
                f"{p} {e:.0f} rad ({e * radius / 2:.1f} m)"
                for p, e in zip(PATHS, ours, strict=True)
            )
            + "; the paper's "
            + ", ".join(
                f"{p} {e:.0f} rad ({e * radius / 2:.1f} m)"
                for p, e in zip(PATHS, theirs, strict=True)
            )
            + ". The paper's efforts thus imply paths of other lengths than the "
            "pinned ones (3 m at 0.1 m/s for 30 s), so they agree only where the "
            "lengths do."
        )
    return " ".join(parts)


def paragraph_vi(plain: dict, noisy: dict, labels: dict) -> str:
    parts = []
    for key in noisy:
        if key in plain:
            before = _mean_rms(plain[key])
            after = float(np.mean(noisy[key]["rms"]))
            parts.append(
                f"{labels[key]}: mean RMS {before:.4f} m without noise, {after:.4f} m "
                f"with it ({100 * (after - before) / before:+.0f} %)."
            )
    clean = published.TABLE_VI["flc_published"]
    rises = [
        100 * (published.TABLE_VI["flc_published_noise"][p][0] / clean[p][0] - 1)
        for p in PATHS
    ]
    parts.append(
        "The paper reports a rise of "
        + ", ".join(f"{r:+.0f} %" for r in rises)
        + " (straight, circular, triangular, lissajous) for its optimised FLC."
    )
    if "flc_published" in noisy and "flc_published" in plain:
        i = PATHS.index("triangular")
        before = plain["flc_published"]["rms"][i]
        after = float(np.mean(noisy["flc_published"]["rms"][:, i]))
        if after < before:
            parts.append(
                "Noise can lower the published FLC's error: on the triangle it "
                f"breaks some of the corner loops ({before:.4f} m without noise, "
                f"{after:.4f} m on average with it)."
            )
    return " ".join(parts)


def write_csv(path, rows: dict, labels: dict, noise: bool = False) -> None:
    with open(path, "w", newline="", encoding="utf-8") as f:
        w = csv.writer(f)
        fields = (
            "rms",
            "max",
            "std",
            "max_right",
            "max_left",
            "effort",
            "settling_time",
        )
        w.writerow(["controller", "path", *fields] + (["seeds"] if noise else []))
        for key, m in rows.items():
            for p, path in enumerate(PATHS):
                if noise:
                    values = [float(np.mean(np.asarray(m[f])[:, p])) for f in fields]
                    extra = [int(np.asarray(m["rms"]).shape[0])]
                else:
                    values, extra = [float(m[f][p]) for f in fields], []
                w.writerow([labels[key], path, *values, *extra])
