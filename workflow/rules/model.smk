rule model:
    input:
        averaged_sagittal,
    output:
        model=f"{RESULTS}/model/{{subject}}.json",
        figure=report(
            f"{RESULTS}/model/{{subject}}_segment_lengths.png",
            caption="../report/segment_lengths.rst",
            category="Measurement",
        ),
    log:
        "logs/model/{subject}.log",
    conda:
        "../envs/sts.yaml"
    params:
        options=model_params,
    shell:
        "sts model --sagittal {input} --out {output.model} --figure {output.figure} "
        "{params.options} > {log} 2>&1"
