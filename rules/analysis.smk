# Figures and tables per task; changing a plot's style re-runs only these rules.


rule plot_rewards:
    input:
        logs=lambda w: get_run_logs(w.task),
        experts=f"{EXPERTS}/{{task}}/expert.json",
    output:
        episodes=f"{REPORTS}/figures/{{task}}_reward.png",
        steps=f"{REPORTS}/figures/{{task}}_reward_steps.png",
    params:
        methods=config["methods"],
        seeds=SEEDS,
        window=config.get("smoothing_window", 10),
    log:
        f"logs/{PROFILE}/plot_rewards_{{task}}.log",
    conda:
        "../environment.yaml"
    script:
        "../analysis/plot_rewards.py"


rule plot_success:
    input:
        logs=lambda w: get_run_logs(w.task),
    output:
        f"{REPORTS}/figures/{{task}}_success.png",
    params:
        methods=config["methods"],
        seeds=SEEDS,
    log:
        f"logs/{PROFILE}/plot_success_{{task}}.log",
    conda:
        "../environment.yaml"
    script:
        "../analysis/plot_success.py"


rule plot_suggestions:
    input:
        logs=lambda w: get_run_logs(w.task),
    output:
        f"{REPORTS}/figures/{{task}}_suggestions.png",
    params:
        methods=config["methods"],
        seeds=SEEDS,
    log:
        f"logs/{PROFILE}/plot_suggestions_{{task}}.log",
    conda:
        "../environment.yaml"
    script:
        "../analysis/plot_suggestions.py"


rule summarize_runs:
    input:
        logs=[log for t in config["tasks"] for log in get_run_logs(t)],
    output:
        f"{REPORTS}/tables/summary.csv",
    params:
        tasks=config["tasks"],
        methods=config["methods"],
        seeds=SEEDS,
        window=config.get("smoothing_window", 10),
    log:
        f"logs/{PROFILE}/summarize_runs.log",
    conda:
        "../environment.yaml"
    script:
        "../analysis/summarize_runs.py"
