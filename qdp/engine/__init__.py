"""The learning engine: networks, the TD3 update, buffers, the query rules and advisors, the training loop,
checkpoints and run folders. It writes a run's logs; it reads nothing the study side makes, except the
budget-matched advice setting a study may pass in with `--set`."""
