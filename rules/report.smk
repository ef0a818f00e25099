# The HTML report and reports/all, the manifest of every figure and table with the profile that made them.


rule build_report:
    input:
        figures=[f"{REPORTS}/figures/{t}_{k}.png" for t in STUDY.tasks for k in FIGURE_KINDS]
        + [f"{REPORTS}/figures/{n}.png" for n in ("performance_profile", "sample_efficiency")],
        tables=[f"{REPORTS}/tables/{name}.csv" for name in STUDY_TABLES],
        experts=[f"{EXPERTS}/{t}/expert.json" for t in STUDY.tasks],
    output:
        f"{REPORTS}/index.html",
    params:
        profile=PROFILE,
        tasks=STUDY.tasks,
        config=config,
        captions="rules/captions",
    log:
        f"logs/{PROFILE}/build_report.log",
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
        profile=PROFILE,
    log:
        f"logs/{PROFILE}/write_manifest.log",
    conda:
        "../environment.yaml"
    script:
        "../analysis/write_manifest.py"
