# Prediction (issue 20, docs/predict.md): the cohort's rise template, predicted people in
# scenarios, and the leave-one-subject-out validation. Rises and options from config
# predict: (helpers in common.smk); the stages read the results layout (io/layout.py).


rule template:
    input:
        rise_files,
    output:
        path(LAYOUT.template()),
    log:
        log_path("predict/template.log"),
    benchmark:
        benchmark_path("template.tsv")
    conda:
        "../envs/sts.yaml"
    params:
        results=results_root,
        rises=rise_options,
        scaling=PREDICT.get("scaling", "auto"),
        degree=PREDICT.get("degree", 5),
        durations=PREDICT.get("durations", "median"),
        chair_fit=PREDICT.get("chair_fit", "seat_off"),
        head_path=PREDICT.get("head_path", "template"),
        group_by=PREDICT.get("group_by", "subject"),
        lowpass=config["kinematics"]["lowpass_hz"],
    shell:
        "sts template --results-dir {params.results:q} {params.rises} "
        "--scaling {params.scaling} --degree {params.degree} --durations {params.durations} "
        "--chair-fit {params.chair_fit} --head-path {params.head_path} "
        "--group-by {params.group_by} "
        "--lowpass-hz {params.lowpass} --out {output:q} > {log:q} 2>&1"


PREDICTION_TABLE = LAYOUT.prediction("{person}", "{scenario}")


rule predict:
    input:
        template=path(LAYOUT.template()),
        numba=ancient(NUMBA_CACHE),  # the kernels compiled once (compile.smk)
        chair_law=PREDICT.get("chair_law_from", []),
    output:
        table=path(PREDICTION_TABLE),
        summary=path(summary_path(PREDICTION_TABLE)),
    log:
        log_path("predict/{person}/{scenario}.log"),
    benchmark:
        benchmark_path("predict/{person}/{scenario}.tsv")
    wildcard_constraints:
        person=NAME,
        scenario=NAME,
    conda:
        "../envs/sts.yaml"
    params:
        options=predict_options,
        lowpass=config["kinematics"]["lowpass_hz"],
        verdict=VERDICT,
    shell:
        "sts predict --template {input.template:q} {params.options} "
        "--lowpass-hz {params.lowpass} {params.verdict} --out {output.table:q} "
        "> {log:q} 2>&1"


rule validate_prediction:
    input:
        validation_files,
        numba=ancient(NUMBA_CACHE),  # the kernels compiled once (compile.smk)
    output:
        table=path(LAYOUT.validation()),
        rises=path(LAYOUT.validation_rises()),
        conditions=path(LAYOUT.validation_conditions()),
        summary=path(LAYOUT.validation().with_suffix(".json")),
        motions=path(LAYOUT.validation_motions()),
    log:
        log_path("predict/validation.log"),
    benchmark:
        benchmark_path("validate_prediction.tsv")
    conda:
        "../envs/sts.yaml"
    params:
        results=results_root,
        rises=rise_options,
        scaling=PREDICT.get("scaling", "auto"),
        degree=PREDICT.get("degree", 5),
        durations=PREDICT.get("durations", "median"),
        chair_fit=PREDICT.get("chair_fit", "seat_off"),
        head_path=PREDICT.get("head_path", "template"),
        group_by=PREDICT.get("group_by", "subject"),
        lowpass=config["kinematics"]["lowpass_hz"],
    shell:
        "sts validate-prediction --results-dir {params.results:q} {params.rises} "
        "--scaling {params.scaling} --degree {params.degree} --durations {params.durations} "
        "--chair-fit {params.chair_fit} --head-path {params.head_path} "
        "--group-by {params.group_by} "
        "--lowpass-hz {params.lowpass} --out {output.table:q} > {log:q} 2>&1"
