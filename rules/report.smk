# reports/all: the manifest of every figure and table, with the profile that made them.


rule write_manifest:
    input:
        get_all_outputs(),
    output:
        "reports/all",
    params:
        profile=PROFILE,
    script:
        "../analysis/write_manifest.py"
