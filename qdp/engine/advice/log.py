"""A person's answers, recorded: the advice log, its replay, and a policy cloned from it.

The human backend (qdp.engine.advice.person) writes `advice_log.csv` beside the seed's episodes.csv: one row per
prompt (a step where the rule asked), with the observation, the agent's proposed action, the person's
action, whether they answered, how, when and how fast. Floats are written exactly (float32 values as
shortest round-trip reprs), so `advice.advisor=replay` with the same config and seed re-creates the run bit
for bit, and checks as it goes that it is the same run (each prompt's step and observation).
`advice.advisor=clone` fits a small policy to the answered (observation, action) pairs: the person's
skill as a teacher for other seeds and reruns.
"""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
import torch

from qdp.engine.advice.advisors import Advisor
from qdp.engine.networks import Actor
from qdp.engine.rng import generator
from qdp.engine.runlog import CsvLog
from qdp.errors import ConfigError
from qdp.runfiles import ADVICE_LOG

SESSION_END = {"closed": "window_closed", "stopped": "run_stopped"}
"""The row a session ends with when no prompt is open (the reason -> its `how`): not a prompt (replay skips it)."""
HOW = ("answer", "accepted", "declined", "timeout", "closed", "stopped", "paced", "banner", "takeover",
       *SESSION_END.values())
"""A row's `how`. Pause: answered (the action held), accepted (the agent's proposal: not advice), declined, no
answer in time, the window closed, the run stopped (Ctrl-C / SIGTERM). Either pace: paced (the rule asked, the
pacing policy did not show it: qdp.engine.advice.pacing). Takeover: banner (the rule asked and the person was not
taking over at that step), takeover (the person's action executed: `is_intervention` 1, asked or not). The session's
end with no prompt open: window_closed, run_stopped (the step it stopped at; resuming goes on after it)."""


def log_columns(obs_dim: int, act_dim: int, intervention: bool = True) -> list[str]:
    """The header; logs written before take-over (2026-12-17) lack `is_intervention` (read as all 0)."""
    return (["step", "prompt_time", "latency_s", "answered", "how"] + (["is_intervention"] if intervention else [])
            + [f"obs_{i}" for i in range(obs_dim)] + [f"agent_{i}" for i in range(act_dim)]
            + [f"advice_{i}" for i in range(act_dim)])


def _exact(values) -> list[str]:
    return [repr(float(v)) for v in np.asarray(values, dtype=np.float32).ravel()]


class AdviceLog:
    """Appends prompts to `path`; its size is part of the advisor's checkpointed state (rolled back on resume)."""

    def __init__(self, path: Path, obs_dim: int, act_dim: int):
        self.columns = log_columns(obs_dim, act_dim)
        self.log = CsvLog(path, self.columns)
        self.path = self.log.path

    def write(self, step: int, obs, agent, advice, answered: bool, how: str, prompt_time: float,
              latency: float, intervention: bool = False) -> None:
        values = [str(step), f"{prompt_time:.3f}", f"{latency:.3f}", str(int(answered)), how, str(int(intervention))]
        values += _exact(obs) + _exact(agent) + _exact(advice)
        self.log.write(dict(zip(self.columns, values)))

    def state_dict(self) -> dict:
        self.log.sync()
        size = self.log.size()
        return {"size": size, "sha256": self.log.digest(size)}

    def load_state_dict(self, state: dict) -> None:
        """Back to the checkpoint's rows; rows it covers that changed since (a damaged or edited log) are refused."""
        if self.log.size() >= state["size"] and "sha256" in state and self.log.digest(state["size"]) != state["sha256"]:
            raise ConfigError(f"{self.path}: the prompts the checkpoint covers have changed since it was written "
                              "(damaged or edited); restore the file, or delete the run's work folder to start over")
        self.log.truncate_to(state["size"])


def read_advice_log(path: Path, obs_dim: int, act_dim: int) -> dict[str, np.ndarray]:
    """The prompts of an advice log: step (n,), obs (n, obs_dim), agent and advice (n, act_dim) float32, answered
    (n,) bool, latency_s (n,), how (n,). A missing, foreign or damaged file is a ConfigError naming it."""
    path = Path(path)
    if not path.is_file():
        raise ConfigError(f"advice log {path} does not exist (a human run writes seed<k>/{ADVICE_LOG})")
    try:
        with path.open(newline="", encoding="utf-8") as f:
            rows = list(csv.reader(f))
    except (UnicodeDecodeError, csv.Error) as err:
        raise ConfigError(f"advice log {path} is not a text CSV file ({type(err).__name__}): damaged?") from None
    expected = log_columns(obs_dim, act_dim)
    if rows and rows[0] == log_columns(obs_dim, act_dim, intervention=False):  # before take-over: no such column
        rows = [rows[0][:5] + ["is_intervention"] + rows[0][5:]] + [r[:5] + ["0"] + r[5:] for r in rows[1:]]
    if not rows or rows[0] != expected:
        got = rows[0][:6] if rows else "an empty file"
        raise ConfigError(f"advice log {path} is not an advice log of this task (obs/action sizes {obs_dim}/"
                          f"{act_dim}): its header starts {got}")
    body = rows[1:]
    if any(len(r) != len(expected) for r in body):
        raise ConfigError(f"advice log {path} has a row with the wrong number of fields (cut short?)")
    try:
        table = np.array([[float(v) for i, v in enumerate(r) if i != 4] for r in body], dtype=np.float64)
    except ValueError as err:
        raise ConfigError(f"advice log {path} has a damaged row: {err}") from None
    table = table.reshape(len(body), len(expected) - 1)
    o = 5  # step, prompt_time, latency_s, answered, is_intervention, then obs (how is left out above)
    return {"step": table[:, 0].astype(np.int64), "prompt_time": table[:, 1], "latency_s": table[:, 2],
            "answered": table[:, 3] > 0, "how": np.array([r[4] for r in body], dtype=object),
            "is_intervention": table[:, 4] > 0,
            "obs": table[:, o:o + obs_dim].astype(np.float32),
            "agent": table[:, o + obs_dim:o + obs_dim + act_dim].astype(np.float32),
            "advice": table[:, o + obs_dim + act_dim:].astype(np.float32)}


class ReplayDiverged(ConfigError):
    """The replayed run is not the recorded one: the rule asked at another step, or saw another observation."""


class ReplayAdvisor(Advisor):
    """Answers as the recorded person did, prompt by prompt and take-over step by take-over step (one seed), and
    writes the rows it replays to this run's own advice log (`folder`; None: none), so this run's cost table shows
    what the recorded person did. Reads `ask` on the host each step."""

    takes_over = True  # a recorded take-over step is advice where the gate did not ask (within `may`)

    def __init__(self, path: Path, obs_dim: int, act_dim: int, device: torch.device, folder: Path | None = None):
        self.path, self.device = Path(path), device
        record = read_advice_log(path, obs_dim, act_dim)
        prompts = ~np.isin(record["how"].astype(str), list(SESSION_END.values()))  # a session's end is no prompt
        self.record = {k: v[prompts] for k, v in record.items()}
        self.copy = None if folder is None else AdviceLog(Path(folder) / ADVICE_LOG, obs_dim, act_dim)
        if self.copy is not None and self.copy.path.resolve() == self.path.resolve():
            raise ConfigError(f"replay of {self.path}: this run would write its own advice log over the one it "
                              "replays; give the replay another --out")
        self.cursor = 0

    def __call__(self, obs, agent, ask, step, may=None):
        steps, asked = self.record["step"], bool(ask[0])
        i = self.cursor
        next_step = int(steps[i]) if i < len(steps) else None
        takeover = next_step == step and bool(self.record["is_intervention"][i])
        if next_step is not None and (next_step < step or (next_step == step and not asked and not takeover)):
            raise ReplayDiverged(f"replay of {self.path}: the recorded run was asked at step {next_step}, this run "
                                 "was not (another config, seed or code version than the recording's)")
        if takeover and not asked and not (may is not None and bool(may[0])):
            raise ReplayDiverged(f"replay of {self.path}: the recorded person took over at step {step}, where this "
                                 "run's return gate or advice cap does not let anyone")
        if not asked and not takeover:
            return agent, torch.zeros(1, dtype=torch.bool, device=self.device)
        if next_step != step:
            raise ReplayDiverged(f"replay of {self.path}: this run asks at step {step}, the recorded run did not "
                                 f"(its next prompt is at step {next_step})")
        if not np.array_equal(obs[0].cpu().numpy(), self.record["obs"][i]):
            raise ReplayDiverged(f"replay of {self.path}: at step {step} the observation differs from the recorded "
                                 "one (another config, seed, environment version or code version)")
        self.cursor += 1
        if self.copy is not None:  # the same text: floats exact, times with the recording's 3 decimals
            r = self.record
            self.copy.write(step, r["obs"][i], r["agent"][i], r["advice"][i], bool(r["answered"][i]), r["how"][i],
                            float(r["prompt_time"][i]), float(r["latency_s"][i]), bool(r["is_intervention"][i]))
        advice = torch.from_numpy(self.record["advice"][i:i + 1]).to(self.device)
        return advice, torch.tensor([bool(self.record["answered"][i])], device=self.device)

    def start(self) -> None:
        if self.copy is not None:
            self.copy.log.reset()

    def state_dict(self) -> dict:
        return {"cursor": self.cursor} | ({} if self.copy is None else {"log": self.copy.state_dict()})

    def load_state_dict(self, state: dict) -> None:
        self.cursor = int(state["cursor"])
        if self.copy is not None and "log" in state:
            self.copy.load_state_dict(state["log"])


def fit_clone(path: Path, obs_dim: int, act_dim: int, hidden: int = 64, epochs: int = 500, lr: float = 3e-3,
              seed: int = 0) -> tuple[Actor, dict]:
    """Behaviour cloning: a tanh MLP fitted by full-batch Adam on the MSE to the answered prompts of an advice
    log. Deterministic (its own generator). Returns the one-group actor and {pairs, loss_first, loss_last}."""
    record = read_advice_log(path, obs_dim, act_dim)
    answered = record["answered"]
    if answered.sum() < 2:
        raise ConfigError(f"advice log {path} has {int(answered.sum())} answered prompt(s); a clone needs at least 2")
    obs = torch.from_numpy(record["obs"][answered]).unsqueeze(0)
    target = torch.from_numpy(record["advice"][answered]).unsqueeze(0)
    actor = Actor(obs_dim, act_dim, hidden, [generator(seed, "clone")])
    optimiser = torch.optim.Adam(actor.parameters(), lr=lr)
    losses = []
    for _ in range(epochs):
        loss = ((actor(obs) - target) ** 2).mean()
        optimiser.zero_grad()
        loss.backward()
        optimiser.step()
        losses.append(float(loss.detach()))
    actor.requires_grad_(False)
    return actor, {"pairs": int(answered.sum()), "loss_first": losses[0], "loss_last": losses[-1]}
