# The HTML report and reports/all, the manifest of every figure and table with the profile that made them.


rule build_report:
    input:
        figures=get_report_figures(),
        tables=get_report_tables(),
        experts=expand(rules.pretrain_expert.output.record, task=STUDY.tasks),
        randoms=expand(rules.measure_random_policy.output[0], task=STUDY.tasks),
        follow_ups=STUDY.follow_up_tables(),  # later studies' own reports (built by their own config)
    output:
        f"{REPORTS}/index.html",
    params:
        profile=STUDY_NAME,
        tasks=STUDY.tasks,
        config=config,
        follow_ups=STUDY.follow_ups,
        captions="rules/captions",
        cells={t: {m: get_run_logs(t, [m], name=files.RECORD) for m in STUDY.methods} for t in STUDY.tasks},
    log:
        f"logs/{STUDY_NAME}/build_report.log",
    conda:
        "../environment.yaml"
    script:
        "../analysis/build_report.py"


rule write_manifest:
    input:
        get_all_outputs(),
    output:
        "reports/all",
    params:
        profile=STUDY_NAME,
    log:
        f"logs/{STUDY_NAME}/write_manifest.log",
    conda:
        "../environment.yaml"
    script:
        "../analysis/write_manifest.py"
