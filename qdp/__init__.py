"""QDP-HRL replication harness: a TD3 engine batched over seeds, advice gates, advisors and task cards."""

__version__ = "0.1.0"
