# Experts are inputs, not work: shipped files are never rebuilt (no file inputs, so no mtime trigger).
# A missing expert is pretrained; retrain on purpose with --forcerun pretrain_expert.
EXPERT_FILES = ("expert.pt", "subexpert.pt", "expert.json")


def refuse_partial_experts(wildcards):
    """No input; refuses to plan a pretraining that would delete a task's existing expert files because another of
    them is missing (Snakemake removes a job's old outputs before it runs: a lost subexpert.pt would cost the expert,
    5.4 h of training on Walker2d). Only a task with none of the files, or all of them (--forcerun), is pretrained."""
    folder = Path(EXPERTS) / wildcards.task
    present = [name for name in EXPERT_FILES if (folder / name).exists()]
    missing = [name for name in EXPERT_FILES if name not in present]
    if present and missing:
        raise ValueError(
            f"{folder}: {', '.join(missing)} missing while {', '.join(present)} exist; pretraining would delete and "
            f"retrain them all. Restore the missing file (git checkout -- {' '.join(str(folder / m) for m in missing)}),"
            f" or remove {', '.join(present)} yourself to retrain the task's experts on purpose")
    return []


rule pretrain_expert:
    input:
        refuse_partial_experts,
    output:
        expert=f"{EXPERTS}/{{task}}/expert.pt",
        subexpert=f"{EXPERTS}/{{task}}/subexpert.pt",
        record=f"{EXPERTS}/{{task}}/expert.json",
    params:
        steps=lambda w: STUDY.pretrain_steps.get(w.task, 1_000_000),
        seeds=" ".join(map(str, STUDY.pretrain_seeds)),
        sets=lambda w: get_set_args(None),
        out=lambda w: f"{EXPERTS}/{w.task}",
        checkpoint_every=STUDY.checkpoint_every,
    log:
        f"logs/{PROFILE}/pretrain_{{task}}.log",
    threads: 1
    conda:
        "../environment.yaml"
    shell:
        "qdp pretrain --task {wildcards.task} --seeds {params.seeds} --total-steps {params.steps}"
        " --out {params.out} --checkpoint-every {params.checkpoint_every} --set threads={threads} {params.sets} > {log} 2>&1"
