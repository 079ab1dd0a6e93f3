# The model stage reads each averaged trial's events JSON (quiet-sitting window, rise) as
# well as its sagittal table: both are inputs, so a changed events file reruns it.
rule model:
    input:
        sagittal=averaged_sagittal,
        events=averaged_events,
    output:
        model=path(LAYOUT.model("{subject}")),
        figure=report(
            path(LAYOUT.model_figure("{subject}")),
            caption="../report/segment_lengths.rst",
            category="Measurement",
        ),
    log:
        log_path("model/{subject}.log"),
    benchmark:
        benchmark_path("model/{subject}.tsv")
    conda:
        "../envs/sts.yaml"
    params:
        options=model_params,
    shell:
        "sts model --sagittal {input.sagittal:q} --out {output.model:q} "
        "--figure {output.figure:q} {params.options} > {log:q} 2>&1"
