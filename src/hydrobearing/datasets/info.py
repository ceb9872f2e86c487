"""What a dataset holds: counts, the ranges of inputs and outputs, failures grouped by reason."""

from __future__ import annotations

from collections import Counter
from pathlib import Path
from typing import Any

import numpy as np

from . import load
from .evaluate import OUTPUT_COLUMNS, STATUS_OK

_EXAMPLE_CHARS = 160  # an example failure message is cut here: enough to read, one line wide


def failure_kind(reason: str) -> str:
    """The group a failure reason belongs to: its exception class (or ``not converged``)."""
    return reason.split(":", 1)[0].strip() or reason


def dataset_info(directory: str | Path) -> dict[str, Any]:
    """Counts, ranges and failures of a dataset directory.

    Returns
    -------
    dict
        ``name``, ``spec_hash``, ``n_samples`` (planned), ``done``, ``ok``, ``failed``, ``complete``;
        ``inputs`` and ``outputs``: {column: {"unit", "min", "max", "median"}} (inputs over every
        finished sample, outputs over the ok ones); ``failures``: [{"kind", "count", "example"}], most
        frequent first; ``runs``: the metadata's run records.
    """
    df = load(directory)
    meta = df.attrs["metadata"]
    units = meta.get("units", {})
    ok = df[df["status"] == STATUS_OK]

    def ranges(frame: Any, columns: list[str]) -> dict[str, dict[str, Any]]:
        table = {}
        for name in columns:
            values = frame[name].to_numpy(dtype=float, na_value=np.nan)
            values = values[np.isfinite(values)]
            stats = (values.min(), values.max(), np.median(values)) if values.size else (np.nan,) * 3
            table[name] = {
                "unit": units.get(name, ""),
                **dict(zip(("min", "max", "median"), map(float, stats), strict=True)),
            }
        return table

    reasons = df.loc[df["status"] != STATUS_OK, "reason"].fillna("").astype(str)
    kinds = Counter(failure_kind(r) for r in reasons)
    examples: dict[str, str] = {}
    for r in reasons:
        examples.setdefault(failure_kind(r), r)
    return {
        "name": meta.get("name"),
        "spec_hash": meta.get("spec_hash"),
        "n_samples": int(meta["n_samples"]),
        "done": len(df),
        "ok": len(ok),
        "failed": len(df) - len(ok),
        "complete": len(df) == int(meta["n_samples"]),
        "inputs": ranges(df, list(meta["inputs"])),
        "outputs": ranges(ok, list(OUTPUT_COLUMNS)),
        "failures": [{"kind": k, "count": n, "example": examples[k]} for k, n in kinds.most_common()],
        "runs": meta.get("runs", []),
    }


def format_info(info: dict[str, Any]) -> str:
    """:func:`dataset_info` as the text ``hydrobearing datasets info`` prints."""
    lines = [
        f"dataset {info['name']}  (spec sha256 {str(info['spec_hash'])[:12]})",
        f"samples: {info['done']}/{info['n_samples']} done "
        f"({'complete' if info['complete'] else 'incomplete'}), "
        f"{info['ok']} ok, {info['failed']} failed",
    ]
    runs = info["runs"]
    if runs:
        wall = sum(r.get("wall_time") or 0.0 for r in runs)
        computed = sum(r.get("computed") or 0 for r in runs)
        rate = f", {computed / wall:.2f} samples/s" if wall > 0 else ""
        lines.append(f"runs: {len(runs)}, {wall:.1f} s wall in all{rate}")
    for title, table in (("inputs (all samples)", info["inputs"]), ("outputs (ok samples)", info["outputs"])):
        lines.append("")
        lines.append(f"{title}:")
        lines.append(f"  {'column':<22}{'unit':<8}{'min':>13}{'median':>13}{'max':>13}")
        for name, row in table.items():
            lines.append(f"  {name:<22}{row['unit']:<8}{row['min']:>13.5g}{row['median']:>13.5g}{row['max']:>13.5g}")
    lines.append("")
    if info["failures"]:
        lines.append("failures by reason:")
        for f in info["failures"]:
            example = f["example"]
            if len(example) > _EXAMPLE_CHARS:
                example = example[: _EXAMPLE_CHARS - 1] + "…"
            lines.append(f"  {f['count']:>7}  {f['kind']}  (e.g. {example})")
    else:
        lines.append("failures: none")
    return "\n".join(lines)
