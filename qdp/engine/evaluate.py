"""Deterministic evaluation of E policies (one per seed) on their own env copies, in lockstep; the return of a
uniformly random policy (score normalisation, the pretraining record)."""

from __future__ import annotations

import numpy as np
import torch

from qdp.engine.networks import Actor
from qdp.engine.rng import derive_seed
from qdp.runfiles import RECORD_EVAL_SEED
from qdp.tasks import TaskCard, make_env


class Evaluator:
    """Holds E evaluation envs; `run` plays episodes with the actor's mean action (no noise)."""

    def __init__(self, card: TaskCard, seeds: int, device: torch.device):
        self.card, self.device = card, device
        self.envs = [make_env(card) for _ in range(seeds)]

    def run(self, actor: Actor, reset_seeds: np.ndarray) -> dict[str, np.ndarray]:
        """reset_seeds (E, episodes) -> {"return", "return_raw", "length"} each (E, episodes).

        Group g of `actor` plays env g; a one-group actor (an expert) plays every env.
        """
        threads = torch.get_num_threads()
        torch.set_num_threads(1)  # results must not depend on the caller's thread count
        try:
            return self._run(actor, reset_seeds)
        finally:
            torch.set_num_threads(threads)

    def _run(self, actor: Actor, reset_seeds: np.ndarray) -> dict[str, np.ndarray]:
        seeds, episodes = reset_seeds.shape
        out = {k: np.zeros((seeds, episodes)) for k in ("return", "return_raw", "length")}
        for ep in range(episodes):
            obs = np.stack([env.reset(seed=int(reset_seeds[k, ep]))[0] for k, env in enumerate(self.envs)])
            alive = np.ones(seeds, dtype=bool)
            while alive.any():
                with torch.no_grad():
                    x = torch.as_tensor(obs, dtype=torch.float32, device=self.device)
                    x = x.unsqueeze(0) if actor.groups == 1 else x.unsqueeze(1)
                    act = actor(x).reshape(seeds, -1).cpu().numpy()
                for k in np.flatnonzero(alive):
                    o2, r, term, trunc, info = self.envs[k].step(act[k])
                    obs[k] = o2
                    out["return"][k, ep] += r
                    out["return_raw"][k, ep] += info["reward_raw"]
                    out["length"][k, ep] += 1
                    if term or trunc:
                        alive[k] = False
        return out

    def close(self) -> None:
        for env in self.envs:
            env.close()


def eval_rows(result: dict[str, np.ndarray], step: int, success_threshold: float, wall: float) -> list[dict]:
    """One evals.csv row per seed from `Evaluator.run`'s result."""
    rows = []
    for ret, raw in zip(result["return"], result["return_raw"]):
        rows.append({"step": step, "episodes": ret.size, "return_mean": float(ret.mean()),
                     "return_std": float(ret.std()), "return_raw_mean": float(raw.mean()),
                     "return_raw_std": float(raw.std()), "success_rate": float((raw > success_threshold).mean()),
                     "wall_time": round(wall, 3)})
    return rows


def eval_return_rows(result: dict[str, np.ndarray], step: int, success_threshold: float,
                     reset_seeds: np.ndarray) -> list[list[dict]]:
    """Per seed, one eval_returns.csv row per evaluation episode from `Evaluator.run`'s result."""
    return [[{"step": step, "episode": i + 1, "reset_seed": int(reset[i]), "return": float(ret[i]),
              "return_raw": float(raw[i]), "success": int(raw[i] > success_threshold)} for i in range(ret.size)]
            for ret, raw, reset in zip(result["return"], result["return_raw"], reset_seeds)]


def periodic_eval_seeds(seeds: tuple[int, ...], episodes: int) -> np.ndarray:
    """(E, episodes) reset seeds of a training run's periodic evaluations: the same set at every evaluation."""
    return np.array([[derive_seed(s, "eval") % 2**31 + i for i in range(episodes)] for s in seeds], dtype=np.int64)


def eval_reset_seeds(base: int, episodes: int, rows: int = 1) -> np.ndarray:
    """Reset seeds base, base + 1, ... for `episodes` episodes, repeated for `rows` policies."""
    return np.tile(np.arange(base, base + episodes, dtype=np.int64), (rows, 1))


def random_policy_return(card: TaskCard, episodes: int = 20, seed: int = RECORD_EVAL_SEED,
                         reward: str = "raw") -> tuple[float, float]:
    """Mean and std of the return of uniformly random actions (for score normalisation).

    reward: "raw" (the environment's return) or "shaped" (the training reward after the card's wrappers).
    """
    env = make_env(card)
    rng = np.random.default_rng(seed)
    returns = []
    for i in range(episodes):
        env.reset(seed=seed + i)
        total, done = 0.0, False
        while not done:
            _, r, term, trunc, info = env.step(rng.uniform(-1, 1, env.action_space.shape).astype(np.float32))
            total += info["reward_raw"] if reward == "raw" else r
            done = term or trunc
        returns.append(total)
    env.close()
    return float(np.mean(returns)), float(np.std(returns))
