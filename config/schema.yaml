$schema: "https://json-schema.org/draft/2020-12/schema"
description: What the study runs. Threads and cluster resources live in profiles/, not here.
type: object
additionalProperties: false
properties:
  name:
    type: string
    description: Name of this study; results go to results/<name>/, reports/<name>/ and logs/<name>/.
    default: default
  profile:
    type: string
    description: The old name of `name` (before 2026-12-17; "profile" now means Snakemake's profiles/ only). Accepted with a notice.
  tasks:
    type: array
    items: {type: string}
    description: Task card ids (envs/<task>.yaml).
    default: [pendulum, lunarlander, bipedal_hardcore, walker2d]
  methods:
    type: array
    items: {type: string}
    description: Methods to run on every task - a registered method (`qdp keys` lists them) or a name from `variants`.
    default: [td3, phrl, qdp-hrl, qdp-subhrl]
  seeds:
    type: array
    items: {type: integer, minimum: 0}
    minItems: 1
    uniqueItems: true
    description: Seeds of every (task, method).
    default: [0, 1, 2]
  task_seeds:
    type: object
    additionalProperties:
      type: array
      items: {type: integer, minimum: 0}
      minItems: 1
      uniqueItems: true
    description: Per-task override of `seeds` (task id -> seeds).
    default: {}
  seed_group:
    type: integer
    minimum: 1
    description: Seeds trained together in one job (the engine is batched over seeds).
    default: 3
  task_seed_group:
    type: object
    additionalProperties: {type: integer, minimum: 1}
    description: Per-task override of `seed_group` (task id -> seeds per job).
    default: {}
  budget:
    type: string
    description: Which entry of each task card's `budgets` gives the env steps per seed.
    default: default
  steps:
    type: object
    additionalProperties: {type: integer, minimum: 1}
    description: Per-task override of env steps per seed (task id -> steps).
    default: {}
  eval_every:
    type: integer
    minimum: 0
    description: Env steps between deterministic evaluations (0 - only at the end).
    default: 5000
  eval_episodes:
    type: integer
    minimum: 1
    description: Episodes per deterministic evaluation.
    default: 10
  checkpoint_every:
    type: integer
    minimum: 1
    description: Env steps between checkpoints of a training or pretraining job (it resumes from the last one).
    default: 10000
  experts_dir:
    type: string
    description: Folder with <task>/expert.pt, subexpert.pt, expert.json. The shipped experts are in experts/.
    default: experts
  pretrain_steps:
    type: object
    additionalProperties: {type: integer, minimum: 1}
    description: Env steps of expert pretraining per task, used only when an expert is missing or forced.
    default: {}
  pretrain_seeds:
    type: array
    items: {type: integer, minimum: 0}
    minItems: 1
    uniqueItems: true
    description: Seeds trained in lockstep when pretraining an expert (the first to reach a target gives it).
    default: [0, 1, 2]
  set:
    type: object
    description: Extra `--set key=value` overrides passed to every training run (see `qdp keys`).
    default: {}
  task_set:
    type: object
    additionalProperties: {type: object}
    description: Per-task `--set` overrides (task id -> {key - value}), applied after `set` and before a variant's own.
    default: {}
  variants:
    type: object
    additionalProperties:
      type: object
      additionalProperties: false
      required: [method]
      properties:
        method: {type: string, description: 'A registered method (the built-in ones or a plugin''s; qdp keys lists them).'}
        set: {type: object}
        task_set:
          type: object
          additionalProperties: {type: object}
          description: Per-task overrides of this variant (task id -> {key - value}), applied after its `set` (e.g. an advice cap that suits each task).
        match_advice:
          type: string
          description: A study method whose finished runs of the task fix this variant's advice.bernoulli_p and advice.advice_cap (the same mean advice total; rule match_advice).
    description: Named method variants for ablations - name -> {method, set, task_set, match_advice}; the set overrides go to qdp train.
    default: {}
  title:
    type: string
    description: The question the report answers, its heading ('<title> Study <name>'); a study of its own claims, such as the query-rule zoo, asks its own.
    default: Does QDP-HRL replicate?
  extensions:
    type: string
    description: What the claims file's rows marked `extension` (beyond the paper) test, in the words of the report's summary.
    default: random asking with QDP-HRL's advice total
  claims:
    type: string
    description: The claims file the report judges (the paper's; the query-rule zoo's is zoo_claims.yaml beside it).
    default: analysis/reference/paper_claims.yaml
  follow_ups:
    type: object
    additionalProperties:
      type: array
      minItems: 1
      items: {type: string, pattern: "^[A-Za-z0-9_.-]+/[A-Za-z0-9_.-]+$"}
    description: Later studies that re-test a claim of this one on fresh seeds - claim id -> [<study>/<claim id>, ...]; the report shows each one's verdict beside this study's own (read from reports/<study>/tables/claims.csv, which must be built) and keeps its own verdicts.
    default: {}
  preregistration:
    type: object
    additionalProperties: false
    anyOf: [{maxProperties: 0}, {required: [confirms, fixed, commit, hypothesis, test, seeds]}]
    properties:
      confirms: {type: string, pattern: "^[A-Za-z0-9_.-]+/[A-Za-z0-9_.-]+$"}
      fixed: {type: string}
      commit: {type: string}
      hypothesis: {type: string}
      test: {type: string}
      seeds: {type: string}
    description: A confirmation study's pre-registration, said first in its report - the claim it re-tests (<study>/<claim id>, linked), when and at which commit it was fixed (before any of its runs), the hypothesis, the test and the seed count with why; {} for a study that confirms nothing.
    default: {}
  smoothing_window:
    type: integer
    minimum: 1
    description: Episodes in the moving average of the reward curves.
    default: 10
  random_episodes:
    type: integer
    minimum: 1
    description: Episodes of the uniformly random policy measured per task (score normalisation).
    default: 20
  bootstrap_reps:
    type: integer
    minimum: 100
    description: Bootstrap resamples for every interval in the report.
    default: 2000
  bootstrap_seed:
    type: integer
    description: Random state of the bootstrap.
    default: 0
required: [tasks, methods, seeds]
