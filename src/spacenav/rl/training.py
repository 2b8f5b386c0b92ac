"""Training the policy network on the default agent's plans (PyTorch, CPU).

:func:`train_network` fits a :class:`~spacenav.rl.policy.PolicyNetwork` to a
:class:`~spacenav.rl.dataset.Dataset`: a multilayer perceptron from the normalized observation to
``hypotheses`` candidate plans per head, trained with Adam on a relaxed winner-takes-all loss (per
situation and head, (1 - ``RELAXATION``) times the loss of the candidate nearest the target plus
``RELAXATION`` times their mean, so that no candidate is left untrained), keeping the weights of
the epoch with the lowest validation loss. The loss of a candidate is the sum over its impulses of
Huber losses of the epoch error in units of ``EPOCH_UNIT_ORBITS``, of the log10 dv error in units of
``LOG10_DV_UNIT``, and of one minus the cosine between the directions in units of
``DIRECTION_UNIT``; an absent target impulse asks only for a log10 dv at most ``ABSENT_LOG10_DV``.

PyTorch is needed only here (``pip install 'spacenav[train]'``); it runs on one thread with
deterministic algorithms, so the same data and seed give the same weights.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..errors import SpaceNavError
from .dataset import Dataset
from .policy import ABSENT_LOG10_DV, HEADS, IMPULSE_FIELDS, OUTPUTS_PER_HYPOTHESIS, PolicyNetwork

#: the loss's units: an epoch error of 0.02 orbit, a factor 10^0.05 (12 %) in |dv|, and 1 - cos = 0.02
#: (11 degrees) each count as one
EPOCH_UNIT_ORBITS = 0.02
LOG10_DV_UNIT = 0.05
DIRECTION_UNIT = 0.02
#: the share of the mean over candidates in the relaxed winner-takes-all loss
RELAXATION = 0.05


@dataclass(frozen=True)
class TrainingSettings:
    """hidden : widths of the hidden layers; hypotheses : candidates per head; epochs, batch,
    learning_rate, weight_decay : Adam's; validation : the share of situations held out to choose
    the epoch; seed : seeds the split, the initial weights and the batches."""

    hidden: tuple[int, ...] = (256, 256)
    hypotheses: int = 8
    epochs: int = 300
    batch: int = 64
    learning_rate: float = 1e-3
    weight_decay: float = 1e-4
    validation: float = 0.1
    seed: int = 0


@dataclass
class TrainingHistory:
    """Per epoch: the training and validation losses (mean per situation)."""

    train_loss: list[float] = field(default_factory=list)
    validation_loss: list[float] = field(default_factory=list)
    best_epoch: int = -1
    train_names: list[str] = field(default_factory=list)
    validation_names: list[str] = field(default_factory=list)

    def plot(self, path, title: str = "policy network: learning curve") -> None:
        """The learning curve as a PNG (matplotlib, no display)."""
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots(figsize=(6.4, 4.0), dpi=110)
        epochs = np.arange(1, len(self.train_loss) + 1)
        ax.semilogy(epochs, self.train_loss, label="training")
        ax.semilogy(epochs, self.validation_loss, label="validation")
        if self.best_epoch >= 0:
            ax.axvline(self.best_epoch + 1, color="grey", lw=0.8, ls="--", label=f"kept: epoch {self.best_epoch + 1}")
        ax.set_xlabel("epoch")
        ax.set_ylabel("loss per situation")
        ax.set_title(title)
        ax.legend()
        ax.grid(alpha=0.3)
        fig.tight_layout()
        fig.savefig(path)
        plt.close(fig)


def _torch():
    try:
        import torch
    except ImportError:
        raise SpaceNavError("training needs PyTorch: pip install 'spacenav[train]' (the CPU build is enough)",
                            field="train", has_value=False) from None
    return torch


def _huber(torch, x):
    return torch.nn.functional.huber_loss(x, torch.zeros_like(x), reduction="none", delta=1.0)


def head_loss(torch, pred, target, present):
    """Loss (B, H) of candidates pred (B, H, m, 5) against targets (B, m, 5), present (B, m)."""
    t = target[:, None]
    direction = pred[..., 2:] / pred[..., 2:].norm(dim=-1, keepdim=True).clamp_min(1e-6)
    cos = (direction * t[..., 2:]).sum(-1)
    here = (_huber(torch, (pred[..., 0] - t[..., 0]) / EPOCH_UNIT_ORBITS)
            + _huber(torch, (pred[..., 1] - t[..., 1]) / LOG10_DV_UNIT) + (1.0 - cos) / DIRECTION_UNIT)
    absent = _huber(torch, torch.relu(pred[..., 1] - ABSENT_LOG10_DV) / LOG10_DV_UNIT)
    mask = present[:, None].to(pred.dtype)
    return (mask * here + (1.0 - mask) * absent).sum(-1)


def _model(torch, inputs: int, settings: TrainingSettings):
    layers, width = [], inputs
    for h in settings.hidden:
        layers += [torch.nn.Linear(width, h), torch.nn.ReLU()]
        width = h
    layers.append(torch.nn.Linear(width, settings.hypotheses * OUTPUTS_PER_HYPOTHESIS))
    return torch.nn.Sequential(*layers)


def _losses(torch, model, x, targets, present, hypotheses: int):
    out = model(x).reshape(x.shape[0], hypotheses, OUTPUTS_PER_HYPOTHESIS)
    total, offset = 0.0, 0
    for m in HEADS:
        size = m * len(IMPULSE_FIELDS)
        pred = out[..., offset: offset + size].reshape(x.shape[0], hypotheses, m, len(IMPULSE_FIELDS))
        loss = head_loss(torch, pred, targets[m], present[m])
        total = total + (1.0 - RELAXATION) * loss.min(dim=1).values + RELAXATION * loss.mean(dim=1)
        offset += size
    return total  # (B,)


def train_network(dataset: Dataset, settings: TrainingSettings = TrainingSettings(),
                  progress: Callable[[int, int, float, float], None] | None = None
                  ) -> tuple[PolicyNetwork, TrainingHistory]:
    """Fit the policy network to ``dataset`` (see the module's docstring). ``progress(epoch,
    epochs, training loss, validation loss)`` after each epoch. Returns the network (the weights of
    the best validation epoch, float32) and the history."""
    torch = _torch()
    torch.manual_seed(settings.seed)
    torch.use_deterministic_algorithms(True)
    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        return _train(torch, dataset, settings, progress)
    finally:
        torch.set_num_threads(threads)


def _train(torch, dataset: Dataset, settings: TrainingSettings, progress):
    n = len(dataset)
    if n < 2:
        raise SpaceNavError("training needs at least 2 situations", field="situations", value=n)
    rng = np.random.default_rng(settings.seed)
    order = rng.permutation(n)
    n_val = max(1, round(settings.validation * n))
    val, train = order[:n_val], order[n_val:]
    obs = dataset.observations.astype(np.float32)
    mean = obs[train].mean(axis=0)
    std = obs[train].std(axis=0)
    std = np.where(std > 1e-6, std, 1.0).astype(np.float32)

    def tensors(rows):
        x = torch.from_numpy((obs[rows] - mean) / std)
        t = {m: torch.from_numpy(dataset.targets[m][rows].astype(np.float32)) for m in HEADS}
        p = {m: torch.from_numpy(dataset.present[m][rows]) for m in HEADS}
        return x, t, p

    x_tr, t_tr, p_tr = tensors(train)
    x_va, t_va, p_va = tensors(val)
    model = _model(torch, obs.shape[1], settings)
    optimizer = torch.optim.AdamW(model.parameters(), lr=settings.learning_rate, weight_decay=settings.weight_decay)
    schedule = torch.optim.lr_scheduler.CosineAnnealingLR(optimizer, settings.epochs)
    history = TrainingHistory(train_names=[str(s) for s in dataset.names[train]],
                              validation_names=[str(s) for s in dataset.names[val]])
    best_state, best_loss = None, np.inf
    batch_rng = np.random.default_rng([settings.seed, 1])
    for epoch in range(settings.epochs):
        model.train()
        total = 0.0
        shuffled = batch_rng.permutation(len(train))
        for start in range(0, len(train), settings.batch):
            rows = torch.from_numpy(shuffled[start: start + settings.batch])
            loss = _losses(torch, model, x_tr[rows], {m: t_tr[m][rows] for m in HEADS},
                           {m: p_tr[m][rows] for m in HEADS}, settings.hypotheses)
            optimizer.zero_grad()
            loss.mean().backward()
            optimizer.step()
            total += float(loss.detach().sum())
        schedule.step()
        model.eval()
        with torch.no_grad():
            val_loss = float(_losses(torch, model, x_va, t_va, p_va, settings.hypotheses).mean())
        history.train_loss.append(total / len(train))
        history.validation_loss.append(val_loss)
        if val_loss < best_loss:
            best_loss, history.best_epoch = val_loss, epoch
            best_state = {k: v.detach().clone() for k, v in model.state_dict().items()}
        if progress is not None:
            progress(epoch + 1, settings.epochs, history.train_loss[-1], val_loss)
    model.load_state_dict(best_state)
    linear = [layer for layer in model if isinstance(layer, torch.nn.Linear)]
    network = PolicyNetwork([layer.weight.detach().numpy().T.astype(np.float32).copy() for layer in linear],
                            [layer.bias.detach().numpy().astype(np.float32).copy() for layer in linear],
                            mean.astype(np.float32), std, settings.hypotheses)
    return network, history





# ---------------------------------------------------------------------- the whole procedure


@dataclass
class TrainedPolicy:
    """What :func:`train_policy` returns: the network (its card filled in), the training history,
    the data set, and the validation measure (per validation situation: the nn agent's reward and
    ``auto``'s, for 1 and 2 impulses)."""

    network: PolicyNetwork
    history: TrainingHistory
    dataset: Dataset
    validation: dict[str, Any]


def dataset_chunks(seed: int, count: int, work_dir, *, chunk: int = 250, workers: int = 1,
                   progress: Callable[[int, int], None] | None = None) -> Dataset:
    """Stage 1: the records of ``count`` situations (:func:`~spacenav.rl.dataset.build_dataset`),
    made in chunks of ``chunk`` kept in ``work_dir`` (``data-<seed>-<first>-<count>.npz``): an
    interrupted run takes up where it stopped, and a later run with more situations reuses them."""
    from pathlib import Path

    from .dataset import build_dataset, concatenate

    work = Path(work_dir)
    work.mkdir(parents=True, exist_ok=True)
    parts, done = [], 0
    for first in range(0, count, chunk):
        size = min(chunk, count - first)
        path = work / f"data-{seed}-{first}-{size}.npz"
        if path.is_file():
            part = Dataset.load(path)
        else:
            def step(k, n, done=done):
                if progress is not None:
                    progress(done + k, count)
            part = build_dataset(seed, size, first=first, workers=workers, progress=step)
            part.save(path)
        parts.append(part)
        done += size
        if progress is not None:
            progress(done, count)
    return concatenate(parts)


def validation_measure(network: PolicyNetwork, dataset: Dataset, names: list[str]) -> dict[str, Any]:
    """Stage 3: the nn agent (``network``) on the validation situations (re-drawn from their names),
    against ``auto``'s rewards in the data set: per M in HEADS the share within 1 % and 10 % of
    auto's reward and the median gap ((reward - auto's) / |auto's|)."""
    from ..agents import optimize
    from ..engine import Environment
    from .agent import use_network
    from .situations import draw_situation

    index = {str(name): k for k, name in enumerate(dataset.names)}
    previous = use_network(network)
    out: dict[str, Any] = {"situations": len(names)}
    try:
        gaps: dict[int, list[float]] = {m: [] for m in HEADS}
        for name in names:
            kind, seed, k = name.rsplit("-", 2)
            env = Environment(draw_situation(kind, np.random.default_rng([int(seed), int(k)]), name=name))
            for m in HEADS:
                reward = optimize(env, "nn", seed=0, maneuvers=m).reward
                reference = float(dataset.rewards[m][index[name]])
                gaps[m].append((reward - reference) / abs(reference) if reference else 0.0)
        for m in HEADS:
            g = np.array(gaps[m])
            out[f"M{m}"] = {"within_1pct_of_auto": float(np.mean(g >= -0.01)),
                            "within_10pct_of_auto": float(np.mean(g >= -0.10)),
                            "median_gap_to_auto": float(np.median(g)) if g.size else None}
    finally:
        use_network(previous)
    return out


def train_policy(seed: int = 1, situations: int = 2000, *, settings: TrainingSettings | None = None,
                 workers: int = 1, work_dir=".spacenav-train", validate: bool = True,
                 command: str = "", data_progress: Callable[[int, int], None] | None = None,
                 fit_progress: Callable[[int, int, float, float], None] | None = None) -> TrainedPolicy:
    """The whole of ``spacenav train``, in named stages: the data set (:func:`dataset_chunks`:
    ``situations`` generated ones, the paper's and CDM-like in turn, planned by ``auto`` on
    ``workers`` processes), the fit (:func:`train_network`, seeded by ``seed`` unless ``settings``
    says otherwise), the validation measure (:func:`validation_measure`), and the card."""
    import hashlib
    import platform

    settings = settings or TrainingSettings(seed=seed)
    dataset = dataset_chunks(seed, situations, work_dir, workers=workers, progress=data_progress)
    network, history = train_network(dataset, settings, fit_progress)
    validation = validation_measure(network, dataset, history.validation_names) if validate else {}
    digest = hashlib.sha256(dataset.observations.tobytes()
                            + b"".join(dataset.targets[m].tobytes() for m in HEADS)).hexdigest()
    network.card = {
        "model": "multilayer perceptron, ReLU, winner-takes-all candidates (spacenav.rl.policy)",
        "command": command or f"spacenav train --seed {seed} --situations {situations}",
        "seed": seed,
        "data": {"situations": len(dataset), "kinds": "paper's generator and CDM-like in turn "
                 "(spacenav.rl.situations.training_situations)", "seed": seed,
                 "targets": "auto's 1- and 2-impulse plans (seed = the data seed)",
                 "auto_evaluations_median": float(np.median(dataset.evaluations)), "sha256": digest},
        "settings": {"hidden": list(settings.hidden), "hypotheses": settings.hypotheses, "epochs": settings.epochs,
                     "batch": settings.batch, "learning_rate": settings.learning_rate,
                     "weight_decay": settings.weight_decay, "validation": settings.validation},
        "parameters": network.parameters,
        "training": {"best_epoch": history.best_epoch + 1, "train_loss": history.train_loss[history.best_epoch],
                     "validation_loss": history.validation_loss[history.best_epoch]},
        "validation": validation,
        "software": {"python": platform.python_version(), "torch": _torch().__version__,
                     "numpy": np.__version__},
    }
    return TrainedPolicy(network, history, dataset, validation)
__all__ = ["TrainedPolicy", "TrainingHistory", "TrainingSettings", "dataset_chunks", "head_loss", "train_network",
           "train_policy", "validation_measure"]
