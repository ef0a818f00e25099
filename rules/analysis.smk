# Figures and tables per task; changing a plot's style re-runs only these rules.


rule plot_rewards:
    input:
        logs=lambda w: get_run_logs(w.task),
        experts=rules.pretrain_expert.output.record,
    output:
        episodes=report(
            f"{REPORTS}/figures/{{task}}_reward.png", caption="captions/reward.rst", category="Per task"
        ),
        steps=report(
            f"{REPORTS}/figures/{{task}}_reward_steps.png", caption="captions/reward.rst", category="Per task"
        ),
    params:
        methods=STUDY.methods,
        plan=PLAN,
        seeds=lambda w: list(STUDY.seeds_of(w.task)),
        window=STUDY.smoothing_window,
    log:
        f"logs/{STUDY_NAME}/plot_rewards_{{task}}.log",
    conda:
        "../environment.yaml"
    script:
        "../analysis/plot_rewards.py"


rule plot_success:
    input:
        logs=lambda w: get_run_logs(w.task),
    output:
        report(f"{REPORTS}/figures/{{task}}_success.png", caption="captions/success.rst", category="Per task"),
    params:
        methods=STUDY.methods,
        plan=PLAN,
        seeds=lambda w: list(STUDY.seeds_of(w.task)),
    log:
        f"logs/{STUDY_NAME}/plot_success_{{task}}.log",
    conda:
        "../environment.yaml"
    script:
        "../analysis/plot_success.py"


rule plot_suggestions:
    input:
        logs=lambda w: get_run_logs(w.task),
    output:
        report(
            f"{REPORTS}/figures/{{task}}_suggestions.png", caption="captions/suggestions.rst", category="Per task"
        ),
    params:
        methods=STUDY.methods,
        plan=PLAN,
        seeds=lambda w: list(STUDY.seeds_of(w.task)),
    log:
        f"logs/{STUDY_NAME}/plot_suggestions_{{task}}.log",
    conda:
        "../environment.yaml"
    script:
        "../analysis/plot_suggestions.py"


rule summarize_runs:
    input:
        logs=[log for t in STUDY.tasks for log in get_run_logs(t)],
    output:
        f"{REPORTS}/tables/summary.csv",
    params:
        tasks=STUDY.tasks,
        methods=STUDY.methods,
        seeds={t: list(STUDY.seeds_of(t)) for t in STUDY.tasks},
        window=STUDY.smoothing_window,
    log:
        f"logs/{STUDY_NAME}/summarize_runs.log",
    conda:
        "../environment.yaml"
    script:
        "../analysis/summarize_runs.py"


rule plot_return_vs_advice:
    input:
        logs=lambda w: get_run_logs(w.task),
    output:
        report(
            f"{REPORTS}/figures/{{task}}_return_vs_advice.png",
            caption="captions/return_vs_advice.rst",
            category="Per task",
        ),
    params:
        methods=STUDY.methods,
        plan=PLAN,
        seeds=lambda w: list(STUDY.seeds_of(w.task)),
        window=STUDY.smoothing_window,
    log:
        f"logs/{STUDY_NAME}/plot_return_vs_advice_{{task}}.log",
    conda:
        "../environment.yaml"
    script:
        "../analysis/plot_return_vs_advice.py"


rule measure_random_policy:
    output:
        f"{RESULTS}/baselines/{{task}}_random.json",
    params:
        episodes=STUDY.random_episodes,
    log:
        f"logs/{STUDY_NAME}/measure_random_policy_{{task}}.log",
    conda:
        "../environment.yaml"
    script:
        "../analysis/measure_random_policy.py"


rule compute_statistics:
    input:
        episodes=[log for t in STUDY.tasks for log in get_run_logs(t)],
        evals=[log for t in STUDY.tasks for log in get_run_logs(t, name=files.EVALS)],
        experts=expand(rules.pretrain_expert.output.record, task=STUDY.tasks),
        randoms=expand(rules.measure_random_policy.output[0], task=STUDY.tasks),
        claims=STUDY.claims,
    output:
        per_seed=f"{REPORTS}/tables/per_seed.csv",
        aggregates=f"{REPORTS}/tables/aggregates.csv",
        improvement=f"{REPORTS}/tables/probability_of_improvement.csv",
        human_cost=f"{REPORTS}/tables/human_cost.csv",
        claims=f"{REPORTS}/tables/claims.csv",
        efficiency=f"{REPORTS}/tables/sample_efficiency.csv",
        profile=report(
            f"{REPORTS}/figures/performance_profile.png",
            caption="captions/performance_profile.rst",
            category="Across tasks",
        ),
        efficiency_plot=report(
            f"{REPORTS}/figures/sample_efficiency.png",
            caption="captions/sample_efficiency.rst",
            category="Across tasks",
        ),
        final_scores=[f"{REPORTS}/figures/{t}_final_score.png" for t in STUDY.tasks],
        frontiers=[f"{REPORTS}/figures/{t}_frontier.png" for t in STUDY.tasks],
    params:
        gates=FAMILIES,
        plan=PLAN,
        tasks=STUDY.tasks,
        methods=STUDY.methods,
        seeds={t: list(STUDY.seeds_of(t)) for t in STUDY.tasks},
        totals={t: get_steps(t) for t in STUDY.tasks},
        window=STUDY.smoothing_window,
        reps=STUDY.bootstrap_reps,
        random_state=STUDY.bootstrap_seed,
    log:
        f"logs/{STUDY_NAME}/compute_statistics.log",
    conda:
        "../environment.yaml"
    script:
        "../analysis/compute_statistics.py"
