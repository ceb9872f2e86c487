"""PyTorch multilayer perceptron regressor (scikit-learn estimator contract).

Inputs are scaled to [-1, 1] over the training box (chosen columns in log space), targets standardized;
AdamW with a learning-rate schedule (or full-batch L-BFGS), early stopping on the validation loss (the best
weights are kept),
fixed seeds and deterministic kernels, so the same data and seed give the same network. CPU by default
for prediction; training uses a GPU when one is present and ``device="auto"``.

Saved as ``nn.json`` (hyperparameters, scalers, checksum) plus ``nn_weights.pt`` (a plain state dict read
back with ``torch.load(..., weights_only=True)``): nothing is unpickled.
"""

from __future__ import annotations

import contextlib
import math
import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import torch
from torch import nn

from .._checks import check_choice, check_int, check_positive, check_range
from ..errors import ArtifactError, ConvergenceError, InvalidParameterError
from . import _io
from .scaling import InputScaler, OutputScaler
from .validation import check_fitted, check_xy

ACTIVATIONS = {"silu": nn.SiLU, "tanh": nn.Tanh, "gelu": nn.GELU, "relu": nn.ReLU}
SCHEDULES = ("plateau", "cosine", "constant")
DEVICES = ("auto", "cpu", "cuda")
OPTIMIZERS = ("adamw", "lbfgs")
# L-BFGS inner iterations per outer step ("epoch"): the validation loss is checked between outer steps.
_LBFGS_ITERATIONS = 20
FORMAT = "hydrobearing.nn/1"
WEIGHTS = "nn_weights.pt"
META = "nn.json"
# Rows per forward pass in predict: enough to amortize the call, few enough that the 128-wide hidden
# activations stay in cache (measured: 8192 rows 2-3x faster per row than 65536 for a 3 x 128 network).
_PREDICT_CHUNK = 8192


def _network(n_in: int, hidden: Sequence[int], n_out: int, activation: str) -> nn.Sequential:
    layers: list[nn.Module] = []
    width = n_in
    for h in hidden:
        layers += [nn.Linear(width, h), ACTIVATIONS[activation]()]
        width = h
    layers.append(nn.Linear(width, n_out))
    return nn.Sequential(*layers)


def _device(name: str) -> torch.device:
    if name == "auto":
        return torch.device("cuda" if torch.cuda.is_available() else "cpu")
    if name == "cuda" and not torch.cuda.is_available():
        raise InvalidParameterError("device 'cuda' was asked for but no CUDA device is available")
    return torch.device(name)


@contextlib.contextmanager
def _deterministic(seed: int, device: torch.device):
    # Seeds and deterministic kernels for this fit only: the caller's global torch state is restored.
    previous = torch.are_deterministic_algorithms_enabled()
    if device.type == "cuda":
        os.environ.setdefault("CUBLAS_WORKSPACE_CONFIG", ":4096:8")
    devices = [device.index or 0] if device.type == "cuda" else []
    with torch.random.fork_rng(devices=devices):
        torch.manual_seed(seed)
        torch.use_deterministic_algorithms(True)
        try:
            yield
        finally:
            torch.use_deterministic_algorithms(previous)


def _check_weights(name: str, weights: np.ndarray | None, shape: tuple[int, int]) -> np.ndarray:
    if weights is None:
        return np.ones(shape)
    weights = np.asarray(weights, dtype=float)
    if weights.shape != shape or not np.all(np.isfinite(weights)) or np.any(weights < 0):
        raise InvalidParameterError(f"{name} must be finite, >= 0 and of shape {shape}; got shape {weights.shape}")
    return weights


def _weighted_mse(prediction: torch.Tensor, target: torch.Tensor, weight: torch.Tensor) -> torch.Tensor:
    """Mean of the weighted squared errors of the standardized targets."""
    return torch.mean(weight * (prediction - target) ** 2)


class _EarlyStopping:
    """Both optimizers' bookkeeping: the loss history, the best validation loss and its weights, and the
    epochs since it improved (``done`` once they reach ``patience``)."""

    def __init__(self, patience: int) -> None:
        self.patience = patience
        self.best_loss, self.best_epoch, self.stale = math.inf, 0, 0
        self.best_state: dict[str, torch.Tensor] | None = None
        self.history: dict[str, list[float]] = {"train_loss": [], "validation_loss": [], "learning_rate": []}

    def record(self, network: nn.Module, epoch: int, train_loss: float, val_loss: float, lr: float) -> None:
        self.history["train_loss"].append(train_loss)
        self.history["validation_loss"].append(val_loss)
        self.history["learning_rate"].append(lr)
        if val_loss < self.best_loss:
            self.best_loss, self.best_epoch, self.stale = val_loss, epoch, 0
            self.best_state = {k: v.detach().clone() for k, v in network.state_dict().items()}
        else:
            self.stale += 1

    @property
    def done(self) -> bool:
        return self.stale >= self.patience

    def restore(self, network: nn.Module, diverged: str) -> None:
        """Load the best weights into ``network``; ConvergenceError(``diverged``) when none was finite."""
        if self.best_state is None:
            raise ConvergenceError(diverged)
        network.load_state_dict(self.best_state)


class NeuralNetRegressor:
    """Multilayer perceptron for multi-output regression.

    Parameters
    ----------
    hidden_layers : sequence of int
        Width of each hidden layer.
    activation : {"silu", "tanh", "gelu", "relu"}
        Hidden-layer activation (smooth ones suit smooth bearing responses).
    learning_rate : float
        Initial AdamW learning rate.
    weight_decay : float
        AdamW decoupled weight decay.
    batch_size : int
        Mini-batch size.
    max_epochs : int
        Upper bound on training epochs.
    patience : int
        Stop after this many epochs without a lower validation loss; the best weights are restored.
    lr_schedule : {"plateau", "cosine", "constant"}
        ``plateau`` halves the rate after ``patience // 4`` epochs without progress; ``cosine`` anneals
        it to 1 % over ``max_epochs``.
    log_features : sequence of int
        Input columns scaled in log space (must be > 0).
    validation_fraction : float
        Share of the training rows held out for early stopping when ``fit`` gets no validation set.
    seed : int
        Seeds weight initialization, shuffling and the validation hold-out.
    device : {"auto", "cpu", "cuda"}
        Training device; ``auto`` takes CUDA when available. Predictions run where the network is.
    optimizer : {"adamw", "lbfgs"}
        ``adamw``: mini-batches, ``learning_rate`` and ``lr_schedule``. ``lbfgs``: full-batch L-BFGS with a
        strong-Wolfe line search, ``max_epochs`` outer steps of 20 iterations each, early-stopped on the
        validation loss after each step (``weight_decay`` becomes an L2 penalty; batch size and schedule unused).
        For a few thousand rows of a smooth function it reaches a much lower error per CPU second.
    cpu_threads : int
        Torch threads while training on the CPU (restored afterwards). 1 by default: measured on a loaded
        2-core machine, one thread trained a 3 × 96 network 7 times faster than two (72 ms against 530 ms
        per step), the threads of a tiny network spinning rather than working.
    """

    def __init__(
        self,
        hidden_layers: Sequence[int] = (64, 64, 64),
        activation: str = "silu",
        learning_rate: float = 3e-3,
        weight_decay: float = 1e-6,
        batch_size: int = 128,
        max_epochs: int = 2000,
        patience: int = 200,
        lr_schedule: str = "plateau",
        log_features: Sequence[int] = (),
        validation_fraction: float = 0.15,
        seed: int = 0,
        device: str = "auto",
        optimizer: str = "adamw",
        cpu_threads: int = 1,
    ) -> None:
        self.hidden_layers = hidden_layers
        self.activation = activation
        self.learning_rate = learning_rate
        self.weight_decay = weight_decay
        self.batch_size = batch_size
        self.max_epochs = max_epochs
        self.patience = patience
        self.lr_schedule = lr_schedule
        self.log_features = log_features
        self.validation_fraction = validation_fraction
        self.seed = seed
        self.device = device
        self.optimizer = optimizer
        self.cpu_threads = cpu_threads

    def get_params(self) -> dict[str, Any]:
        """Hyperparameters as given to the constructor (JSON-ready)."""
        return {
            "hidden_layers": [int(h) for h in self.hidden_layers],
            "activation": self.activation,
            "learning_rate": float(self.learning_rate),
            "weight_decay": float(self.weight_decay),
            "batch_size": int(self.batch_size),
            "max_epochs": int(self.max_epochs),
            "patience": int(self.patience),
            "lr_schedule": self.lr_schedule,
            "log_features": [int(i) for i in self.log_features],
            "validation_fraction": float(self.validation_fraction),
            "seed": int(self.seed),
            "device": self.device,
            "optimizer": self.optimizer,
            "cpu_threads": int(self.cpu_threads),
        }

    def _validate_params(self) -> None:
        if len(self.hidden_layers) == 0:
            raise InvalidParameterError("hidden_layers must name at least one layer; got []")
        for h in self.hidden_layers:
            check_int("hidden_layers width", h, 1)
        check_choice("activation", self.activation, ACTIVATIONS)
        check_positive("learning_rate", self.learning_rate)
        check_range("weight_decay", self.weight_decay, 0.0, math.inf)
        check_int("batch_size", self.batch_size, 1)
        check_int("max_epochs", self.max_epochs, 1)
        check_int("patience", self.patience, 1)
        check_choice("lr_schedule", self.lr_schedule, SCHEDULES)
        check_range("validation_fraction", self.validation_fraction, 0.0, 1.0, closed="neither")
        check_int("seed", self.seed, 0)
        check_choice("device", self.device, DEVICES)
        check_choice("optimizer", self.optimizer, OPTIMIZERS)
        check_int("cpu_threads", self.cpu_threads, 1)

    def fit(
        self,
        X: np.ndarray,
        y: np.ndarray,
        X_val: np.ndarray | None = None,
        y_val: np.ndarray | None = None,
        sample_weight: np.ndarray | None = None,
        sample_weight_val: np.ndarray | None = None,
        progress: Any = None,
    ) -> NeuralNetRegressor:
        """Train on ``X`` (n, n_inputs), ``y`` (n, n_outputs), early-stopping on the validation set.

        Without ``X_val``/``y_val``, ``validation_fraction`` of the rows are held out (seeded).
        ``sample_weight`` (n, n_outputs), optional, weighs each squared error of the standardized targets
        in the loss (and ``sample_weight_val`` in the validation loss); default 1. ``progress``, optional, a
        :class:`~hydrobearing.surrogates.progress.TrainingProgress` told about every epoch (display only).
        """
        self._validate_params()
        X, y = check_xy(X, y)
        W = _check_weights("sample_weight", sample_weight, y.shape)
        for i in self.log_features:
            check_int("log_features index", i, 0, X.shape[1] - 1)
        if X_val is None or y_val is None:
            rng = np.random.default_rng(self.seed)
            order = rng.permutation(len(X))
            n_val = max(1, round(self.validation_fraction * len(X)))
            if len(X) - n_val < 2:
                raise InvalidParameterError(f"need at least 3 training rows for a validation hold-out; got {len(X)}")
            X_val, y_val, W_val = X[order[:n_val]], y[order[:n_val]], W[order[:n_val]]
            X, y, W = X[order[n_val:]], y[order[n_val:]], W[order[n_val:]]
        else:
            X_val, y_val = check_xy(X_val, y_val)
            if X_val.shape[1] != X.shape[1] or y_val.shape[1] != y.shape[1]:
                raise InvalidParameterError("validation arrays must have the training arrays' columns")
            W_val = _check_weights("sample_weight_val", sample_weight_val, y_val.shape)

        log = np.zeros(X.shape[1], dtype=bool)
        log[list(self.log_features)] = True
        input_scaler = InputScaler.fit(X, log)
        output_scaler = OutputScaler.fit(y)
        device = _device(self.device)

        def tensor(a: np.ndarray) -> torch.Tensor:
            return torch.as_tensor(np.asarray(a, dtype=np.float32), device=device)

        U, Z = tensor(input_scaler.transform(X)), tensor(output_scaler.transform(y))
        U_val, Z_val = tensor(input_scaler.transform(X_val)), tensor(output_scaler.transform(y_val))
        W_t, W_val_t = tensor(W), tensor(W_val)

        threads = torch.get_num_threads()
        if device.type == "cpu":
            torch.set_num_threads(int(self.cpu_threads))
        try:
            with _deterministic(int(self.seed), device):
                network = _network(X.shape[1], self.hidden_layers, y.shape[1], self.activation).to(device)
                if self.optimizer == "lbfgs":
                    best_loss, best_epoch, epoch, history = self._fit_lbfgs(
                        network, U, Z, W_t, U_val, Z_val, W_val_t, progress
                    )
                else:
                    best_loss, best_epoch, epoch, history = self._fit_adamw(
                        network, U, Z, W_t, U_val, Z_val, W_val_t, progress
                    )
        finally:
            torch.set_num_threads(threads)

        network = network.to("cpu").eval()
        # Refitting forgets the previous fit: every learned attribute is assigned here.
        self.network_ = network
        self.input_scaler_ = input_scaler
        self.output_scaler_ = output_scaler
        self.n_features_in_ = X.shape[1]
        self.n_outputs_ = y.shape[1]
        self.best_epoch_ = best_epoch
        self.n_epochs_ = epoch
        self.best_validation_loss_ = best_loss
        self.history_ = history
        self.training_device_ = str(device)
        return self

    def _fit_lbfgs(self, network, U, Z, W_t, U_val, Z_val, W_val_t, progress=None):
        """Full-batch L-BFGS, early-stopped on the validation loss between outer steps; best weights kept."""
        optimizer = torch.optim.LBFGS(
            network.parameters(),
            lr=1.0,
            max_iter=_LBFGS_ITERATIONS,
            history_size=50,
            line_search_fn="strong_wolfe",
        )
        decay = float(self.weight_decay)
        loss_fn = _weighted_mse

        def closure():
            optimizer.zero_grad(set_to_none=True)
            loss = loss_fn(network(U), Z, W_t)
            if decay > 0:
                loss = loss + decay * sum(torch.sum(p**2) for p in network.parameters())
            loss.backward()
            return loss

        stop = _EarlyStopping(self.patience)
        epoch = 0
        for epoch in range(1, self.max_epochs + 1):
            network.train()
            train_loss = float(optimizer.step(closure).detach())
            network.eval()
            with torch.no_grad():
                val_loss = float(loss_fn(network(U_val), Z_val, W_val_t))
            stop.record(network, epoch, train_loss, val_loss, 1.0)
            if progress is not None:
                progress.epoch(
                    "nn", epoch, self.max_epochs, train_loss, val_loss, stop.best_epoch, stop.stale, self.patience
                )
            if stop.done:
                break
        stop.restore(network, "network training diverged: the validation loss was never finite")
        return stop.best_loss, stop.best_epoch, epoch, stop.history

    def _fit_adamw(self, network, U, Z, W_t, U_val, Z_val, W_val_t, progress=None):
        """Mini-batch AdamW with the learning-rate schedule, early-stopped; best weights kept."""
        device = U.device
        loss_fn = _weighted_mse
        optimizer = torch.optim.AdamW(network.parameters(), lr=self.learning_rate, weight_decay=self.weight_decay)
        if self.lr_schedule == "plateau":
            scheduler = torch.optim.lr_scheduler.ReduceLROnPlateau(
                optimizer, factor=0.5, patience=max(1, self.patience // 4)
            )
        elif self.lr_schedule == "cosine":
            scheduler = torch.optim.lr_scheduler.CosineAnnealingLR(
                optimizer, T_max=self.max_epochs, eta_min=0.01 * self.learning_rate
            )
        else:
            scheduler = None
        generator = torch.Generator(device="cpu").manual_seed(int(self.seed))
        stop = _EarlyStopping(self.patience)
        n = len(U)
        epoch = 0
        for epoch in range(1, self.max_epochs + 1):
            network.train()
            order = torch.randperm(n, generator=generator).to(device)
            total = 0.0
            for start in range(0, n, self.batch_size):
                idx = order[start : start + self.batch_size]
                optimizer.zero_grad(set_to_none=True)
                loss = loss_fn(network(U[idx]), Z[idx], W_t[idx])
                loss.backward()
                optimizer.step()
                total += float(loss.detach()) * len(idx)
            network.eval()
            with torch.no_grad():
                val_loss = float(loss_fn(network(U_val), Z_val, W_val_t))
            stop.record(network, epoch, total / n, val_loss, optimizer.param_groups[0]["lr"])
            if isinstance(scheduler, torch.optim.lr_scheduler.ReduceLROnPlateau):
                scheduler.step(val_loss)
            elif scheduler is not None:
                scheduler.step()
            if progress is not None:
                progress.epoch(
                    "nn", epoch, self.max_epochs, total / n, val_loss, stop.best_epoch, stop.stale, self.patience
                )
            if stop.done:
                break
        stop.restore(network, "network training diverged: the validation loss was never finite; lower learning_rate")
        return stop.best_loss, stop.best_epoch, epoch, stop.history

    def predict(self, X: np.ndarray) -> np.ndarray:
        """Predict targets, shape (n, n_outputs), for inputs ``X`` of shape (n, n_inputs)."""
        check_fitted(self, "network_")
        X = np.asarray(X, dtype=float)
        if X.ndim != 2 or X.shape[1] != self.n_features_in_:
            raise InvalidParameterError(f"X must have shape (n, {self.n_features_in_}); got {X.shape}")
        U = self.input_scaler_.transform(X).astype(np.float32)
        out = np.empty((len(U), self.n_outputs_), dtype=np.float64)
        # Undo the standardization chunk by chunk while the chunk is in cache (float32, like the network).
        scale = self.output_scaler_.scale.astype(np.float32)
        mean = self.output_scaler_.mean.astype(np.float32)
        with torch.inference_mode():
            for start in range(0, len(U), _PREDICT_CHUNK):
                z = self.network_(torch.from_numpy(U[start : start + _PREDICT_CHUNK])).numpy()
                out[start : start + _PREDICT_CHUNK] = z * scale + mean
        return out

    # ------------------------------------------------------------------ artifacts
    def save(self, directory: str | os.PathLike) -> None:
        """Write ``nn.json`` and ``nn_weights.pt`` into ``directory``."""
        check_fitted(self, "network_")
        directory = Path(directory)
        directory.mkdir(parents=True, exist_ok=True)
        weights = directory / WEIGHTS
        torch.save({k: v.detach().cpu() for k, v in self.network_.state_dict().items()}, weights)
        _io.write_json(
            directory / META,
            {
                "format": FORMAT,
                "params": self.get_params(),
                "n_features_in": int(self.n_features_in_),
                "n_outputs": int(self.n_outputs_),
                "input_scaler": self.input_scaler_.to_dict(),
                "output_scaler": self.output_scaler_.to_dict(),
                "best_epoch": int(self.best_epoch_),
                "n_epochs": int(self.n_epochs_),
                "best_validation_loss": float(self.best_validation_loss_),
                "training_device": self.training_device_,
                "weights_sha256": _io.sha256(weights),
            },
        )

    @classmethod
    def load(cls, directory: str | os.PathLike) -> NeuralNetRegressor:
        """Read a network written by :meth:`save`; raises ArtifactError if anything is off."""
        directory = Path(directory)
        meta = _io.read_json(directory / META, FORMAT)
        weights = directory / WEIGHTS
        _io.check_checksum(weights, meta.get("weights_sha256"), "network weights")
        try:
            model = cls(**meta["params"])
            n_in, n_out = int(meta["n_features_in"]), int(meta["n_outputs"])
            model._validate_params()
        except (KeyError, TypeError, ValueError) as exc:
            raise ArtifactError(f"{directory / META} is malformed: {exc}") from None
        try:
            state = torch.load(weights, map_location="cpu", weights_only=True)
        except Exception as exc:  # torch raises several types for a bad file; all mean the same here
            raise ArtifactError(f"cannot read network weights {weights}: {exc}") from None
        network = _network(n_in, model.hidden_layers, n_out, model.activation)
        try:
            network.load_state_dict(state, strict=True)
        except (RuntimeError, TypeError, AttributeError) as exc:
            raise ArtifactError(f"network weights {weights} do not match the architecture in {META}: {exc}") from None
        model.network_ = network.eval()
        model.input_scaler_ = InputScaler.from_dict(meta["input_scaler"], n_in)
        model.output_scaler_ = OutputScaler.from_dict(meta["output_scaler"], n_out)
        model.n_features_in_, model.n_outputs_ = n_in, n_out
        model.best_epoch_ = int(meta.get("best_epoch", 0))
        model.n_epochs_ = int(meta.get("n_epochs", 0))
        model.best_validation_loss_ = float(meta.get("best_validation_loss", math.nan))
        model.history_ = {}
        model.training_device_ = meta.get("training_device", "cpu")
        return model
