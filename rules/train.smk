# One job per (task, method, seed group); the engine trains the group's seeds in one process.


def _train_rule(group, tasks):
    tag = seed_tag(group)

    rule:
        name:
            train_rule(group)
        wildcard_constraints:
            task="|".join(map(re.escape, tasks)),
        input:  # ancient: shipped runs are not retrained because a checkout touched an expert (--forcerun does)
            advisor=ancient(get_advisor_input),
            matched=ancient(get_matched_input),
        output:
            episodes=[f"{RESULTS}/{{task}}/{{method}}/seed{s}/{files.EPISODES}" for s in group],
            evals=[f"{RESULTS}/{{task}}/{{method}}/seed{s}/{files.EVALS}" for s in group],
        params:
            seeds=" ".join(map(str, group)),
            method=lambda w: get_base_method(w.method),
            out=lambda w: f"{RESULTS}/{w.task}/{w.method}",
            steps=lambda w: get_steps(w.task),
            expert=lambda w, input: f"--expert {input.advisor}" if input.advisor else "",
            sets=get_set_args,
            matched=lambda w, input: f"--set $(cat {input.matched})" if input.matched else "",
            eval_every=STUDY.eval_every,
            eval_episodes=STUDY.eval_episodes,
            checkpoint_every=STUDY.checkpoint_every,
        log:
            f"logs/{STUDY_NAME}/train_{{task}}_{{method}}_s{tag}.log",
        threads: 1
        conda:
            "../environment.yaml"
        shell:
            "qdp train --task {wildcards.task} --method {params.method} --seeds {params.seeds}"
            " --total-steps {params.steps} --out {params.out} {params.expert} --force"
            " --checkpoint-every {params.checkpoint_every}"
            " --set threads={threads} eval_every={params.eval_every} eval_episodes={params.eval_episodes}"
            " {params.sets} {params.matched} > {log} 2>&1"


for _group, _tasks in SEED_GROUPS.items():
    _train_rule(_group, _tasks)

