"""What the paper's tuning run writes (see ``tuning.paper.report`` for the files).

``write_outputs`` for the paper's FLC (the default, published and tuned peaks, the
GA-reduced rule base, ``tuned.fis`` / ``tuned.fll``), ``write_controller_outputs``
for ``--controller sliding_mode`` and ``fuzzy_type2``; both evaluate the
reference decisions beside the tuned one, with and without noise, and write
``best.json``, ``history.csv``, ``summary.md`` and the figures.
"""

from __future__ import annotations

import dataclasses
import time

import jax.numpy as jnp
import numpy as np

import fuzzyjax as fj
from dynamics import controllers as ctl
from fuzzyjax import plot as fplot

from .. import plots, rulebase
from . import objectives, report, rules
from .command import EVAL_SEED_OFFSET
from .controllers import spec


def run_name(run) -> str:
    """The run in a figure's title: its PSO, refinement, cost, seed and folder."""
    a = run.args
    cost = f"robust cost ({a.noise_seeds} seeds)" if a.noise_seeds else "plain cost"
    return (
        f"PSO {a.particles} x {a.iterations}, {a.refine_steps} refinement steps, "
        f"{cost}, seed {a.seed} ({run.out.name or run.out})"
    )


def _figures(run, rows, objective, controllers: dict) -> None:
    """``convergence.png`` and ``trajectories.png`` of ``run``; ``controllers``
    maps a label to controller parameters, drawn on ``objective``'s paths."""
    title = spec(run.args.controller).title
    fig = plots.convergence(
        rows,
        title=f"Tuning {title}: best cost per stage; {run_name(run)}",
        cost="best cost, mean RMS e_xy (m)",
    )
    plots.save(fig, run.out / "convergence.png")
    fig = plots.trajectories(
        np.asarray(objective.paths.samples.position),
        {k: objectives.trajectories(objective, p) for k, p in controllers.items()},
        run.paths,
        title=f"{title[0].upper()}{title[1:]}: {', '.join(controllers)}; "
        f"{run_name(run)}",
    )
    plots.save(fig, run.out / "trajectories.png")


def refinement(run, pso_cost, tuned_cost) -> dict:
    """What the refinement did, for ``best.json``: ``start_cost`` (the swarm's
    best), ``cost``, ``gain`` (relative) and ``gain_percent``, ``steps_taken``
    (fewer than ``--refine-steps`` when it stopped early) and ``start_grad_norm``
    (the gradient's global norm at the start; ``None`` where not finite or not known);
    nothing of the wall time, so that a resumed run writes the same file."""
    ok = np.isfinite(pso_cost) and pso_cost > 0
    gain = max(1 - tuned_cost / pso_cost, 0.0) if ok else 0.0
    return {
        "start_cost": float(pso_cost),
        "cost": float(tuned_cost),
        "gain": float(gain),
        "gain_percent": 100 * float(gain),
        "steps_taken": getattr(run, "refine_steps_taken", None),
        "start_grad_norm": getattr(run, "refine_grad_norm", None),
    }


def _refinement_line(r: dict, seconds) -> str:
    taken, norm = r["steps_taken"], r["start_grad_norm"]
    return (
        f"Refinement: {'?' if taken is None else taken} steps taken"
        + ("" if seconds is None else f" in {seconds:.1f} s")
        + ("" if norm is None else f"; gradient norm at its start {norm:.3g}")
        + "."
    )


def _write_summary(
    run, title, note, pso_cost, tuned_cost, columns_plain, columns_noisy, extra
):
    """``summary.md``: the run's setup, the cost tables and ``extra`` lines."""
    a = run.args
    cost = (
        f"robust cost over {a.noise_seeds} noise seeds ({a.robust_reduce})"
        if a.noise_seeds
        else "plain cost"
    )
    lines = [
        title,
        "",
        f"Paths: {', '.join(run.paths)} ({a.duration:g} s each). PSO: {a.particles} "
        f"particles x {a.iterations} iterations ({a.topology} best), {cost}; "
        f"refinement: {a.refine_steps} {a.optimizer} steps; seed {a.seed}; {a.dtype}.",
        "",
        note,
        "",
        f"PSO best {pso_cost:.5f} m; after refinement {tuned_cost:.5f} m "
        f"(gain {100 * (pso_cost - tuned_cost) / pso_cost:.2f} %).",
        _refinement_line(
            refinement(run, pso_cost, tuned_cost), run.timings.get("refine")
        ),
        "",
        report.cost_table(run.paths, columns_plain, "Without noise"),
        "",
    ]
    if columns_noisy:
        lines += [
            report.cost_table(
                run.paths,
                columns_noisy,
                f"With noise (U(-0.01, 0.01) m, mean over {a.eval_noise_seeds} seeds)",
            ),
            "",
        ]
    lines += [
        *extra,
        "Wall time (s): "
        + ", ".join(f"{k} {v:.1f}" for k, v in run.timings.items())
        + ".",
        "",
    ]
    (run.out / "summary.md").write_text("\n".join(lines), encoding="utf-8")


def plain_and_noisy(run, build, vectors):
    """Per-path costs of ``vectors`` without noise and, with the run's evaluation
    noise seeds, with it: ``(plain objective, plain costs, noisy costs or None)``.
    ``build(paths, **options)`` builds an objective (``paper_objective`` or a
    ``ControllerSpec.objective``). With noise both come from one compiled program:
    the plain costs are the noisy objective's with the noise scaled to 0 (each
    measurement plus an exact zero: the plain numbers, averaged over equal seeds)."""
    a = run.args

    def make(noise_seeds, seed):
        return build(
            run.paths,
            duration=a.duration,
            noise_seeds=noise_seeds,
            seed=seed,
            dtype=a.dtype,
        )

    plain_obj = make(0, a.seed)
    if not a.eval_noise_seeds:
        plain = objectives.batch_path_costs(plain_obj, vectors)
        return plain_obj, np.asarray(plain), None
    noisy_obj = make(a.eval_noise_seeds, a.seed + EVAL_SEED_OFFSET)
    silent = dataclasses.replace(noisy_obj.noise, scale=0.0 * noisy_obj.noise.scale)
    zero = dataclasses.replace(noisy_obj, noise=silent, _jitted={})
    plain = np.asarray(objectives.batch_path_costs(zero, vectors))
    return plain_obj, plain, np.asarray(objectives.batch_path_costs(noisy_obj, vectors))


def evaluated(run, space, x_tuned):
    """What the report evaluates beside ``x_tuned``: ``(objective builder, labels,
    vectors, controllers)``. The paper FLC: its default, published and tuned peaks
    (trajectories: published and tuned); another controller: its reference decisions
    and the tuned one (trajectories: each)."""
    dtype = x_tuned.dtype
    if run.args.controller == "fuzzy":
        labels = ("default", "published", "tuned")
        reference = (objectives.DEFAULT_VECTOR, objectives.PUBLISHED_VECTOR)
        vectors = jnp.stack([*(jnp.asarray(v, dtype) for v in reference), x_tuned])
        _, published = ctl.paper_fuzzy(dtype=run.args.dtype)
        drawn = {"published": published, "tuned": space.decode(x_tuned)}
        return objectives.paper_objective, labels, vectors, drawn
    labels = (*space.points, "tuned")
    vectors = jnp.stack(
        [jnp.asarray(v, dtype) for v in space.points.values()] + [x_tuned]
    )
    drawn = {k: space.decode(v) for k, v in zip(labels, vectors, strict=True)}
    return spec(run.args.controller).objective, labels, vectors, drawn


def warm(run, space) -> None:
    """Compile the report's programs (its cost tables and trajectories) by running
    them once, the space's first reference point in place of the tuned one:
    ``tuning.paper.run`` does it in a background thread while the tuning runs."""
    stand_in = jnp.asarray(next(iter(space.points.values())), space.lower.dtype)
    build, _, vectors, drawn = evaluated(run, space, stand_in)
    objective, _, _ = plain_and_noisy(run, build, vectors)
    for params in drawn.values():
        objectives.trajectories(objective, params)


def write_outputs(run, space, x_tuned, tuned_cost, pso_cost, rows, ga_res):
    """Evaluate the default, published and tuned controllers; write every output."""
    a = run.args
    start = time.perf_counter()
    build, names, vectors, drawn = evaluated(run, space, x_tuned)
    plain_obj, plain, noisy = plain_and_noisy(run, build, vectors)
    columns_plain = dict(zip(names, plain, strict=True))
    columns_noisy = {} if noisy is None else dict(zip(names, noisy, strict=True))
    tuned_params = drawn["tuned"]
    record = {
        "vector": [float(v) for v in np.asarray(x_tuned, dtype=np.float64)],
        "names": dict(
            zip(
                objectives.VECTOR_NAMES,
                (float(v) for v in np.asarray(x_tuned, np.float64)),
                strict=True,
            )
        ),
        "cost": float(tuned_cost),
        "pso_cost": float(pso_cost),
        "refinement": refinement(run, pso_cost, tuned_cost),
        "objective": "robust" if a.noise_seeds else "plain",
        "path_costs": dict(zip(run.paths, map(float, plain[2]), strict=True)),
        "noisy_path_costs": (
            dict(zip(run.paths, map(float, columns_noisy["tuned"]), strict=True))
            if columns_noisy
            else None
        ),
        "params": report.to_json_tree(tuned_params),
        "config": run.config,
    }
    system = fj.presets.paper_system()
    out = run.out
    fj.io.save_fis(system, tuned_params.fuzzy, out / "tuned.fis")
    fj.io.save_fll(system, tuned_params.fuzzy, out / "tuned.fll")
    fj.io.save_c(system, tuned_params.fuzzy, out, name="tuned")
    ga_lines = []
    if ga_res is not None:
        fitness, cands, seed, chromosome = ga_res
        reduced, reduced_params = cands.reduced_system(
            chromosome, tuned_params.fuzzy, name="tuned_reduced"
        )
        chroms = jnp.stack([jnp.asarray(seed), jnp.asarray(chromosome)])
        ga_plain = np.asarray(objectives.batch_path_costs(fitness.objective, chroms))
        columns_plain["tuned + GA"] = ga_plain[1]
        if a.eval_noise_seeds:
            noisy_fit, _ = rules.rule_objective(
                tuned_params,
                run.paths,
                duration=a.duration,
                noise_seeds=a.eval_noise_seeds,
                seed=a.seed + EVAL_SEED_OFFSET,
                penalty=a.ga_penalty,
                dtype=a.dtype,
            )
            ga_noisy = np.asarray(objectives.path_costs(noisy_fit.objective, chroms[1]))
            columns_noisy["tuned + GA"] = ga_noisy
        fj.io.save_fis(reduced, reduced_params, out / "reduced.fis")
        fj.io.save_fll(reduced, reduced_params, out / "reduced.fll")
        before = int(cands.num_active(jnp.asarray(seed)))
        after = len(reduced.rules)
        found = rulebase.holes(reduced, reduced_params)
        record["ga"] = {
            "rules_before": before,
            "rules_after": after,
            "penalty": a.ga_penalty,
            "cost_before": float(ga_plain[0].mean()),
            "cost_after": float(ga_plain[1].mean()),
            "rules": [str(r) for r in reduced.rules],
            "chromosome": [int(b) for b in np.asarray(chromosome)],
            "holes": rulebase.holes_record(found),
        }
        ga_lines = [
            "## GA rule-base reduction (Section 3.2)",
            "",
            f"Rules: {before} before, {after} after (penalty {a.ga_penalty:g} m per "
            f"rule). Mean cost: {ga_plain[0].mean():.5f} m with the full rule base, "
            f"{ga_plain[1].mean():.5f} m with the reduced one.",
            "",
            "```",
            rulebase.format_rules(reduced),
            "```",
            "",
            f"{rulebase.format_holes(found)}.",
            "",
        ]
    report.write_json(out / "best.json", record)
    report.write_history(out / "history.csv", rows)
    # Figures.
    title = spec("fuzzy").title
    what = f"{title[0].upper()}{title[1:]}, {run_name(run)}"
    _figures(run, rows, plain_obj, drawn)
    _, published = fj.presets.paper_controller(dtype=a.dtype)
    for name, params, label in (
        ("memberships_before.png", published, "published parameters"),
        ("memberships_after.png", tuned_params.fuzzy, "tuned parameters"),
    ):
        fig = fplot.plot_memberships(system, params, title=f"{what}: {label}")
        plots.save(fig, out / name)
    run.timings["report"] = time.perf_counter() - start
    beats = {
        label: bool(np.all(cols["tuned"] < cols["published"]))
        for label, cols in (
            ("without noise", columns_plain),
            ("with noise", columns_noisy),
        )
        if cols
    }
    _write_summary(
        run,
        "# Tuning summary",
        "Costs are eq. (3.1c), the RMS position error e_xy (m). Default: evenly "
        "spaced peaks; published: the paper's PSO optimum; tuned: this run.",
        pso_cost,
        tuned_cost,
        columns_plain,
        columns_noisy,
        [
            "Tuned beats published on every path: "
            + ", ".join(f"{k}: {'yes' if v else 'no'}" for k, v in beats.items())
            + ".",
            "",
            "Tuned vector (a0, a1, a2, a3, a4, b1, b2, b3, b4): "
            + ", ".join(f"{v:.4g}" for v in record["vector"]),
            "",
            *ga_lines,
        ],
    )
    record["summary"] = {"plain": columns_plain, "noisy": columns_noisy}
    return record


def write_controller_outputs(run, space, x_tuned, tuned_cost, pso_cost, rows, ga_res):
    """The outputs of a ``--controller sliding_mode`` or ``fuzzy_type2`` run: its
    reference decisions (``space``'s points) and the tuned one evaluated with and
    without noise (``ga_res`` is ``None``: the GA is the paper FLC's)."""
    del ga_res
    a = run.args
    s = spec(a.controller)
    start = time.perf_counter()
    build, labels, vectors, drawn = evaluated(run, space, x_tuned)
    plain_obj, plain, noisy = plain_and_noisy(run, build, vectors)
    columns_plain = dict(zip(labels, plain, strict=True))
    columns_noisy = {} if noisy is None else dict(zip(labels, noisy, strict=True))
    tuned_params = drawn["tuned"]
    vector = [float(v) for v in np.asarray(x_tuned, dtype=np.float64)]
    record = {
        "controller": a.controller,
        "vector": vector,
        "names": dict(zip(space.names, vector, strict=True)),
        "units": s.units,
        "cost": float(tuned_cost),
        "pso_cost": float(pso_cost),
        "refinement": refinement(run, pso_cost, tuned_cost),
        "objective": "robust" if a.noise_seeds else "plain",
        "path_costs": dict(
            zip(run.paths, map(float, columns_plain["tuned"]), strict=True)
        ),
        "noisy_path_costs": (
            dict(zip(run.paths, map(float, columns_noisy["tuned"]), strict=True))
            if columns_noisy
            else None
        ),
        "params": report.to_json_tree(tuned_params),
        "config": run.config,
    }
    out = run.out
    report.write_json(out / "best.json", record)
    report.write_history(out / "history.csv", rows)
    _figures(run, rows, plain_obj, drawn)
    run.timings["report"] = time.perf_counter() - start
    _write_summary(
        run,
        f"# Tuning summary: {s.title} (--controller {a.controller})",
        "Costs are eq. (3.1c), the RMS position error e_xy (m). Reference "
        "decisions (see tuning.paper.controllers): "
        f"{', '.join(space.points)}; the swarm starts with them as its first "
        "particles.",
        pso_cost,
        tuned_cost,
        columns_plain,
        columns_noisy,
        [
            f"Tuned decision ({s.units}): "
            + ", ".join(f"{n} {v:.4g}" for n, v in record["names"].items()),
            "",
            "No .fis / .fll export: those formats hold neither a sliding-mode law "
            "nor interval type-2 sets.",
            "",
        ],
    )
    record["summary"] = {"plain": columns_plain, "noisy": columns_noisy}
    return record
