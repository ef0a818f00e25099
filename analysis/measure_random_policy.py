"""Snakemake script: the uniformly random policy's raw return on a task (score normalisation)."""

import sys
from pathlib import Path

from qdp.engine.evaluate import RECORD_EVAL_SEED, random_policy_return
from qdp.files import write_json
from qdp.tasks import get_card

sys.stderr = open(snakemake.log[0], "w")  # noqa: F821
sm = snakemake  # noqa: F821
mean, std = random_policy_return(get_card(sm.wildcards.task), sm.params.episodes)
write_json(Path(sm.output[0]), {"task": sm.wildcards.task, "episodes": sm.params.episodes, "mean": mean, "std": std,
                                "first_reset_seed": RECORD_EVAL_SEED, "policy": "uniform in [-1, 1]"})
