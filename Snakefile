# QDP-HRL replication DAG: experts -> runs over seeds -> figures, tables and the report manifest.
# Rules live in rules/*.smk by stage; helpers in rules/common.smk; config in config/*.yaml.
import re

from snakemake.exceptions import WorkflowError
from snakemake.utils import min_version, validate

min_version("9.0")


configfile: "config/config.yaml"


try:
    validate(config, "config/schema.yaml")
except WorkflowError as err:  # jsonschema's message ends in a dump of the whole config: say the one line alone
    found, where = re.search(r"ValidationError: (.*)", str(err)), re.search(r"On instance((?:\[[^]]*\])+)", str(err))
    key = ".".join(re.findall(r"\['?([^]']*)'?\]", where[1])) + ": " if where else ""
    raise ValueError(f"study config: {key}{found[1] if found else str(err).splitlines()[0]} (config/schema.yaml)") \
        from None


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
