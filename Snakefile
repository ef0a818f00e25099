# QDP-HRL replication DAG: experts -> runs over seeds -> figures, tables and the report manifest.
# Rules live in rules/*.smk by stage; helpers in rules/common.smk; config in config/*.yaml.
from snakemake.utils import min_version, validate

min_version("9.0")


configfile: "config/config.yaml"


validate(config, "config/schema.yaml")


include: "rules/common.smk"
include: "rules/experts.smk"
include: "rules/train.smk"
include: "rules/matching.smk"
include: "rules/analysis.smk"
include: "rules/report.smk"


rule all:
    default_target: True
    input:
        "reports/all",
