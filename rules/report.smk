# reports/all: the manifest of every figure and table, with the profile that made them.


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
