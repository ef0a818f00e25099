"""`qdp bench`: env steps/s with one update per step, this engine at E seeds vs Stable-Baselines3 TD3.

Each measurement runs in a fresh subprocess (its own peak memory, its own thread setting), after a
warm-up, and is repeated; the table reports medians. SB3 runs again after every few engine rows,
and each row's ratio is taken against the SB3 runs just before and after it, so a drift of the
machine's speed during the command does not bias the rows measured late. Each SB3 run's process also
measures the machine's float32 and bfloat16 matrix-product rates, and each row's roofline (the FLOPs of one
update of its method, from the layer sizes, at the rates of its precision) uses the rates measured just
before and after it. Every run, SB3's and the engine's, runs on the thread count the table prints.

Modules: `command` (the `qdp bench` command: the rows, their order, the ratios and the table), `workers` (one
measurement in a fresh process: this engine or SB3's TD3), `roofline` (FLOPs of one update, the matmul rate).
"""
