# Experts are inputs, not work: shipped files are never rebuilt (no file inputs, so no mtime trigger).
# A missing expert is pretrained; retrain on purpose with --forcerun pretrain_expert. A task with some of its
# expert files but not all is refused (common.smk: refuse_partial_experts), so no expert is deleted as collateral.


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
        f"logs/{STUDY_NAME}/pretrain_{{task}}.log",
    threads: 1
    conda:
        "../environment.yaml"
    shell:
        "qdp pretrain --task {wildcards.task} --seeds {params.seeds} --total-steps {params.steps}"
        " --out {params.out} --checkpoint-every {params.checkpoint_every} --set threads={threads} {params.sets} > {log} 2>&1"
