"""``hydrobearing uq SPEC``: run a UQ study and print its statistics."""

from __future__ import annotations

import argparse

from .._checks import check_int
from ..errors import InvalidParameterError


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser(
        "uq",
        help="Monte Carlo and Sobol study of a bearing through a surrogate or the solver",
        description="Run the UQ study SPEC (TOML) and write its report folder.",
    )
    p.add_argument("spec", help="UQ spec TOML file")
    p.add_argument("--out", default="uq-report", help="report folder (default: uq-report)")
    p.add_argument("--model", help="surrogate model URI or path (overrides evaluator.model)")
    p.add_argument("--n-samples", type=int, help="override n_samples")
    p.add_argument(
        "--allow-outside",
        action="store_true",
        help="evaluate samples outside the surrogate's training box (flagged) instead of refusing",
    )
    p.add_argument("--tracking-uri", help="MLflow tracking store (default: MLFLOW_TRACKING_URI or sqlite:///mlflow.db)")
    p.add_argument("--no-tracking", action="store_true", help="do not log an MLflow run")
    p.add_argument(
        "--check-solver",
        type=int,
        metavar="N",
        help="also run the solver on the first N samples and compare mean and std of every output "
        "with the surrogate's (needs --test-metrics)",
    )
    p.add_argument(
        "--test-metrics",
        help="the surrogate's <kind>_test_metrics.csv from hydrobearing train: its RMSE is the tolerance",
    )
    p.set_defaults(func=_run)


def _run(args: argparse.Namespace) -> int:
    from .spec import load_spec, spec_from_dict
    from .study import run_uq

    spec = load_spec(args.spec)
    if args.model or args.n_samples is not None:
        data = dict(spec.source)
        if args.model:
            keep = {k: v for k, v in data.get("evaluator", {}).items() if k == "allow_outside"}
            data["evaluator"] = {**keep, "kind": "surrogate", "model": args.model}
        if args.n_samples is not None:
            data["n_samples"] = check_int("--n-samples", args.n_samples, 2)
        from pathlib import Path

        data["case"] = spec.case  # already resolved relative to the spec file
        spec = spec_from_dict(data, base_dir=Path(args.spec).parent)
    if args.check_solver is not None and not args.test_metrics:
        raise InvalidParameterError("--check-solver needs --test-metrics (the surrogate's test RMSE)")
    result = run_uq(
        spec,
        allow_outside=True if args.allow_outside else None,
        outdir=args.out,
        tracking=False if args.no_tracking else None,
        tracking_uri=args.tracking_uri,
    )
    s = result.summary()
    print(
        f"{s['name']}: {s['n_samples']} samples ({s['sampling']}) by {s['evaluator']} in "
        f"{s['evaluation_time_s']:.3g} s; valid {s['n_valid']}, failed {s['n_failed']}, "
        f"outside training box {s['n_outside_training_box']}"
    )
    print(f"{'output':<20}{'mean':>13}{'std':>12}{'CoV':>9}{'q05':>13}{'q50':>13}{'q95':>13}")
    for st in result.statistics:
        print(
            f"{st.name:<20}{st.mean:>13.5g}{st.std:>12.4g}{st.cov:>9.3g}{st.q05:>13.5g}{st.q50:>13.5g}{st.q95:>13.5g}"
        )
    for p in result.probabilities:
        print(f"P({p.description}) = {p.probability:.4g}  [{p.ci[0]:.4g}, {p.ci[1]:.4g}]  ({p.count}/{p.n})")
    if result.rotor is not None:  # [rotor] (uq/rotor.py)
        r = result.rotor
        print(
            f"rotor level ({r.evaluator}, {len(r.per_sample)} rotors; bearings {r.timings['bearings']:.3g} s, "
            f"ROSS {r.timings['ross']:.3g} s):"
        )
        for st in r.statistics:
            print(f"  {st.name:<20}{st.mean:>13.5g}{st.std:>12.4g}{st.q05:>13.5g}{st.q50:>13.5g}{st.q95:>13.5g}")
        for p in r.probabilities:
            print(f"  P({p.description}) = {p.probability:.4g}  [{p.ci[0]:.4g}, {p.ci[1]:.4g}]  ({p.count}/{p.n})")
    for note in result.notes:
        print(f"note: {note}")
    if args.check_solver is not None:
        from .evaluators import SurrogateEvaluator, make_evaluator
        from .study import compare_with_solver, tolerances_from_metrics

        surrogate = make_evaluator(spec, allow_outside=True if args.allow_outside else None)
        if not isinstance(surrogate, SurrogateEvaluator):
            raise InvalidParameterError("--check-solver compares a surrogate study with the solver")
        check_int("--check-solver", args.check_solver, 2)
        cmp = compare_with_solver(
            spec, surrogate, tolerances_from_metrics(args.test_metrics), n_samples=args.check_solver
        )
        cmp.table.to_csv(result.report_dir / "solver_check.csv", index=False)
        print(f"surrogate vs solver on {args.check_solver} samples (tolerance: test RMSE):")
        for row in cmp.table.itertuples():
            flag = "ok" if row.within else "EXCEEDED"
            print(
                f"  {row.output:<20} |dmean| {row.mean_diff:.3g}  |dstd| {row.std_diff:.3g}  "
                f"tol {row.tolerance:.3g}  {flag}"
            )
        print(f"  wall-time ratio solver / surrogate: {cmp.wall_time_ratio:.3g}")
    print(f"report: {result.report_dir}")
    if result.run_id:
        from ..tracking import resolve_tracking_uri

        uri = resolve_tracking_uri(args.tracking_uri or spec.tracking.uri)
        print(f"MLflow run {result.run_id}; browse it with: mlflow ui --backend-store-uri {uri} --host 127.0.0.1")
    return 0
