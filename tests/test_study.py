"""Cross-task score matrices when tasks ran different seeds."""

import numpy as np
import pandas as pd

from qdp.study.tables import score_matrices


def test_score_matrices_keep_the_seeds_every_task_ran():
    rows = [{"task": "pendulum", "method": "td3", "seed": s, "final_score": 0.1 * s} for s in range(10)]
    rows += [{"task": "walker2d", "method": "td3", "seed": s, "final_score": 1.0 + s} for s in range(3)]
    matrix = score_matrices(pd.DataFrame(rows), ["walker2d", "pendulum"], ["td3"])["td3"]
    np.testing.assert_allclose(matrix, [[1.0, 0.0], [2.0, 0.1], [3.0, 0.2]])  # columns in the order asked
