"""The policy network: an observation in, several candidate plans out, in NumPy.

A multilayer perceptron (ReLU hidden layers) maps the normalized observation
(:mod:`spacenav.rl.observation`) to ``hypotheses`` candidate plans for each head of
:data:`~spacenav.rl.dataset.HEADS` (1 and 2 impulses): per impulse the :data:`IMPULSE_FIELDS` of
:func:`spacenav.rl.dataset.impulse_targets` (epoch in orbits after the window's start, log10 of |dv|
over the dv scale, RTN direction). It is trained (:mod:`spacenav.rl.training`, PyTorch) with a
winner-takes-all loss: only the candidate nearest the target plan learns from it, so the candidates
spread over the plans a situation admits (a burn of either sign, half an orbit or one and a half
before the conjunction) instead of averaging them (Guzman-Rivera, Batra and Kohli, "Multiple choice
learning", NIPS 2012; Rupprecht et al., "Learning in an uncertain world: representing ambiguity
through multiple hypotheses", ICCV 2017). The candidates are then judged by the simulator.

Inference needs only NumPy (no PyTorch at run time): the weights, the input normalization and the
model card are one ``.npz`` file (:meth:`PolicyNetwork.save`, :meth:`PolicyNetwork.load`).
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from functools import cache
from pathlib import Path
from typing import Any

import numpy as np

from ..constants import SECONDS_PER_DAY
from ..engine import PlanBatch
from ..errors import SpaceNavError

#: per impulse of a plan, as the network gives it and learns it (spacenav.rl.dataset.impulse_targets):
#: epoch (orbits after the window's start), log10(|dv| / dv scale), RTN unit direction
IMPULSE_FIELDS = ("t_orbits", "log10_dv", "dir_r", "dir_t", "dir_n")
#: log10(|dv| / dv scale) of an absent impulse (a 2-impulse plan that needs one)
ABSENT_LOG10_DV = -4.0
#: impulses of the network's plans: heads for 1 and for 2 impulses
HEADS = (1, 2)
#: network outputs per candidate: the fields of every impulse of every head
OUTPUTS_PER_HYPOTHESIS = sum(HEADS) * len(IMPULSE_FIELDS)
#: an impulse of a 2-impulse candidate whose log10(|dv| / dv scale) is below this is left out
ABSENT_BELOW = ABSENT_LOG10_DV + 0.5
#: log10(|dv| / dv scale) of a candidate's impulse is clipped into this range
LOG10_DV_RANGE = (-5.0, 0.5)
#: the shipped model (trained by ``spacenav train``; its card: docs/learning.md)
SHIPPED_MODEL = Path(__file__).resolve().parents[1] / "data" / "models" / "policy.npz"


@dataclass
class PolicyNetwork:
    """A trained policy: ``weights[k]`` (in, out) and ``biases[k]`` (out,) of each layer, the input
    normalization ``mean``, ``std`` (OBSERVATION_SIZE,), ``hypotheses`` candidates per head, and
    ``card`` (how it was made and measured: data, seed, command, metrics)."""

    weights: list[np.ndarray]
    biases: list[np.ndarray]
    mean: np.ndarray
    std: np.ndarray
    hypotheses: int
    card: dict[str, Any] = field(default_factory=dict)

    def raw(self, observations: np.ndarray) -> np.ndarray:
        """Outputs (N, hypotheses, OUTPUTS_PER_HYPOTHESIS) of observations (N, F)."""
        x = (np.atleast_2d(np.asarray(observations, dtype=np.float32)) - self.mean) / self.std
        for k, (w, b) in enumerate(zip(self.weights, self.biases, strict=True)):
            x = x @ w + b
            if k < len(self.weights) - 1:
                x = np.maximum(x, 0.0)
        return x.reshape(x.shape[0], self.hypotheses, OUTPUTS_PER_HYPOTHESIS)

    def impulses(self, observations: np.ndarray, maneuvers: int) -> np.ndarray:
        """Candidate impulses (N, hypotheses, m, 5) of the head of m = min(maneuvers, 2) impulses,
        as IMPULSE_FIELDS (the direction normalized)."""
        m = min(int(maneuvers), max(HEADS))
        offset = sum(h for h in HEADS if h < m) * len(IMPULSE_FIELDS)
        out = self.raw(observations)[..., offset: offset + m * len(IMPULSE_FIELDS)]
        out = out.reshape(*out.shape[:2], m, len(IMPULSE_FIELDS)).astype(float)
        direction = out[..., 2:]
        out[..., 2:] = direction / np.maximum(np.linalg.norm(direction, axis=-1, keepdims=True), 1e-12)
        return out

    def candidate_vectors(self, observer, observation: np.ndarray, space) -> np.ndarray:
        """The candidate plans of one situation as decision vectors (C, space.dim) of ``space`` (an
        out-of-plane, auto-timed :class:`~spacenav.agents.space.ManeuverSpace`): every candidate
        of each head of at most ``space.maneuvers`` impulses (C = hypotheses x heads), unused
        impulses with zero dv at the window's end; ``space.decode`` puts them into the window and
        the hard limits. ``observer`` (:class:`~spacenav.rl.observation.Observer`) gives the
        period and the dv scale the network's units refer to."""
        rows = []
        m_all = space.maneuvers
        lo, hi = space.window
        orbits_per_window = max(hi - lo, 1e-12) * SECONDS_PER_DAY / observer.period_s
        for m in (h for h in HEADS if h <= m_all):
            for candidate in self.impulses(observation[None], m)[0]:  # (m, 5) each
                kept = [f for j, f in enumerate(candidate) if j == 0 or f[1] >= ABSENT_BELOW]
                kept.sort(key=lambda f: f[0])
                epochs = np.ones(m_all)
                dv = np.zeros((m_all, 3))
                for j, f in enumerate(kept):
                    epochs[j] = f[0] / orbits_per_window
                    dv[j] = 10.0 ** np.clip(f[1], *LOG10_DV_RANGE) * f[2:]  # in dv scales, as the network's
                rows.append(np.concatenate([epochs, dv.ravel()]))
        return np.array(rows).reshape(-1, space.dim)

    def candidates(self, observer, observation: np.ndarray, space) -> PlanBatch:
        """:meth:`candidate_vectors` as a feasible PlanBatch of ``space``."""
        return space.decode(self.candidate_vectors(observer, observation, space))

    # ------------------------------------------------------------------ files
    def to_arrays(self) -> dict[str, np.ndarray]:
        arrays = {"mean": self.mean, "std": self.std, "hypotheses": np.array(self.hypotheses),
                  "layers": np.array(len(self.weights)), "card": np.array(json.dumps(self.card, sort_keys=True))}
        for k, (w, b) in enumerate(zip(self.weights, self.biases, strict=True)):
            arrays[f"w{k}"], arrays[f"b{k}"] = w, b
        return arrays

    def save(self, path: str | Path) -> Path:
        """Write the network as one ``.npz`` file (float32 weights); returns its path."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        with open(path, "wb") as f:
            np.savez_compressed(f, **self.to_arrays())
        return path

    @classmethod
    def load(cls, path: str | Path) -> PolicyNetwork:
        """Read a network written by :meth:`save`; a SpaceNavError naming the file when it is not one."""
        path = Path(path)
        try:
            with np.load(path, allow_pickle=False) as f:
                layers = int(f["layers"])
                return cls([f[f"w{k}"].astype(np.float32) for k in range(layers)],
                           [f[f"b{k}"].astype(np.float32) for k in range(layers)],
                           f["mean"].astype(np.float32), f["std"].astype(np.float32), int(f["hypotheses"]),
                           json.loads(str(f["card"])))
        except FileNotFoundError:
            raise SpaceNavError("no such model file (train one with `spacenav train`)", field="model",
                                value=str(path)) from None
        except (OSError, KeyError, ValueError) as err:
            raise SpaceNavError(f"not a SpaceNav policy network ({err})", field="model", value=str(path)) from None

    def card_markdown(self) -> str:
        """The model card as Markdown: how the network was made (data, seed, command, settings) and
        what it measured (training and validation)."""
        card = self.card
        lines = ["# SpaceNav policy network: model card", "",
                 "The `nn` agent's network (`spacenav.rl.policy`): an observation of the situation in, "
                 f"{self.hypotheses} candidate plans per head (1 and 2 impulses) out. Made by:", "",
                 f"    {card.get('command', '?')}", ""]
        for key in ("model", "seed", "parameters"):
            if key in card:
                lines.append(f"- **{key}**: {card[key]}")
        for section in ("data", "settings", "training", "validation", "software"):
            if card.get(section):
                lines += ["", f"## {section}", "", "```json", json.dumps(card[section], indent=1, sort_keys=True),
                          "```"]
        return "\n".join(lines) + "\n"

    def write_card(self, path: str | Path) -> Path:
        """Write :meth:`card_markdown` to ``path``; returns it."""
        path = Path(path)
        path.write_text(self.card_markdown())
        return path

    @property
    def parameters(self) -> int:
        return int(sum(w.size + b.size for w, b in zip(self.weights, self.biases, strict=True)))


@cache
def shipped_network() -> PolicyNetwork:
    """The model shipped in the package (read once)."""
    return PolicyNetwork.load(SHIPPED_MODEL)


__all__ = ["ABSENT_LOG10_DV", "HEADS", "IMPULSE_FIELDS", "OUTPUTS_PER_HYPOTHESIS", "SHIPPED_MODEL", "PolicyNetwork",
           "shipped_network"]
