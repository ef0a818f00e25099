# The example plugin (examples/qdp-aim, docs/plugins.md) in a tiny two-task study, run by CI: its method aim-hrl
# (AIM's query rule, found through the package's entry points) beside TD3, on the shipped experts, and a variant
# that gives AIM's own settings as plugin keys (a study-level `set` may not: TD3 uses no part `aim`). Nothing in
# qdp/ names the plugin.
name: plugin_ci
tasks: [pendulum, lunarlander]
methods: [td3, aim-hrl, aim-delta20]
seeds: [0]
budget: ci
eval_every: 0
eval_episodes: 2
checkpoint_every: 500
set: {td3.hidden: 64, td3.batch_size: 64, td3.learning_starts_episodes: 0.25, td3.compile: false,
      td3.hidden_dtype: float32}
variants:
  aim-delta20: {method: aim-hrl, set: {plugin.aim.delta: 0.2, plugin.aim.window: 200}}
