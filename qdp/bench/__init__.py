"""`qdp bench`: env steps/s with one update per step, this engine at E seeds vs Stable-Baselines3 TD3.

Each measurement runs in a fresh subprocess (its own peak memory, its own thread setting), after a
warm-up, and is repeated; the table reports medians. SB3 runs again after every few engine rows,
and each row's ratio is taken against the SB3 runs just before and after it, so a drift of the
machine's speed during the command does not bias the rows measured late. It also measures this
machine's float32 matrix-product rate and turns the FLOPs of one update (from the layer sizes) into a
roofline.

Modules: `command` (the `qdp bench` command: the rows, their order, the ratios and the table), `workers` (one
measurement in a fresh process: this engine or SB3's TD3), `roofline` (FLOPs of one update, the matmul rate).
"""
