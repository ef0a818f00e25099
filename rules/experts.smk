# Experts are inputs, not work: shipped files are never rebuilt (no file inputs, so no mtime trigger).
# A missing expert is pretrained; retrain on purpose with --forcerun pretrain_expert.


rule pretrain_expert:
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
