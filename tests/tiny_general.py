"""A tiny general dataset and a general surrogate trained on it through ``hydrobearing train``'s path.

Shared by the tests of the general surrogate's forms (two stages, the Galerkin correction): 40 samples of
``datasets/general.toml`` on a 32 x 8 grid, two members of one 8-wide layer, three L-BFGS steps.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any


def train_tiny(
    tmp: Path,
    ensemble: Mapping[str, Any],
    log: Callable[[str], None] | None = None,
    adaptive: Mapping[str, Any] | None = None,
):
    """Generate the tiny dataset under ``tmp`` and train ``[ensemble]`` (``members`` and ``seed`` default to
    2 and 0), with ``[adaptive]`` rounds if given, on it; return the fitted model."""
    from hydrobearing import datasets
    from hydrobearing.fileio.toml import read_toml
    from hydrobearing.surrogates.config import config_from_dict
    from hydrobearing.surrogates.train_general import train_general

    data = read_toml(Path(__file__).resolve().parents[1] / "datasets" / "general.toml", "dataset spec")
    data["base"]["grid"] = {"n_theta": 32, "n_z": 8}
    data["design"].update(samples=40, seed=5)
    datasets.generate(datasets.load_spec(data), tmp / "data", workers=1, progress=False)
    config = config_from_dict(
        {
            "name": "tiny",
            "surrogates": ["ensemble"],
            "output_dir": str(tmp / "models"),
            "data": {"dataset": str(tmp / "data")},
            "split": {"validation": 0.25, "test": 0.25, "seed": 0},
            "ensemble": {"members": 2, "seed": 0, **ensemble},
            "nn": {"hidden_layers": [8], "max_epochs": 3, "patience": 2, "optimizer": "lbfgs", "device": "cpu"},
            **({"adaptive": dict(adaptive)} if adaptive else {}),
        }
    )
    result = train_general(config, datasets.load(tmp / "data"), tmp / "models", log=log or (lambda message: None))
    return result["model"]
