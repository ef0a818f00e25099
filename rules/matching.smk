# Budget-matched variants (phrl-matched): their advice setting derived from the finished runs they match.
if MATCHED:

    rule match_advice:
        """A budget-matched variant's p and cap from the finished runs of the method it matches (qdp.study.matching)."""
        wildcard_constraints:
            method="|".join(map(re.escape, MATCHED)),
        input:
            logs=ancient(lambda w: get_run_logs(w.task, [STUDY.variants[w.method]["match_advice"]])),
        output:
            record=f"{RESULTS}/{{task}}/{{method}}/matched_advice.json",
            sets=f"{RESULTS}/{{task}}/{{method}}/matched_advice.sets",
        params:
            matched=lambda w: STUDY.variants[w.method]["match_advice"],
            seeds=lambda w: list(STUDY.seeds_of(w.task)),
            return_gate=lambda w: get_return_gate(w.task, STUDY.variants[w.method]["match_advice"]),
        log:
            f"logs/{STUDY_NAME}/match_advice_{{task}}_{{method}}.log",
        conda:
            "../environment.yaml"
        script:
            "../analysis/match_advice.py"
