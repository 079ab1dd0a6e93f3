# invdyn reads the events JSON beside the sagittal table (seat-off, quiet standing): an input.
# Its settings: config invdyn.chair_point, subjects.<s>.chair_on_foot_plates (YAML true/false
# or auto) and the route-gap thresholds (InvdynSettings declares the keys).
INVDYN = flags(InvdynSettings)


rule invdyn:
    input:
        sagittal=path(LAYOUT.sagittal("{subject}", "{trial}")),
        events=path(LAYOUT.events("{subject}", "{trial}")),
        model=path(LAYOUT.model("{subject}")),
        contact=contact_input,
    output:
        table=path(LAYOUT.invdyn("{subject}", "{trial}")),
        summary=path(summary_path(LAYOUT.invdyn("{subject}", "{trial}"))),
    log:
        log_path("invdyn/{subject}/{trial}.log"),
    benchmark:
        benchmark_path("invdyn/{subject}/{trial}.tsv")
    conda:
        "../envs/sts.yaml"
    params:
        contact=contact_arg,
        lowpass=LOWPASS,
        settings=INVDYN,
    shell:
        "sts invdyn --sagittal {input.sagittal:q} --model {input.model:q} {params.contact} "
        "--out {output.table:q} {params.lowpass} {params.settings} > {log:q} 2>&1"


# The same inverse dynamics with a synthetic subject's TRUE body (its true_model.json): the
# report's cohort view compares it with the true torques (docs/synth.md).
rule invdyn_true_body:
    input:
        sagittal=path(LAYOUT.sagittal("{subject}", "{trial}")),
        events=path(LAYOUT.events("{subject}", "{trial}")),
        model=true_model_file,
    output:
        table=path(LAYOUT.invdyn_true_body("{subject}", "{trial}")),
        summary=path(summary_path(LAYOUT.invdyn_true_body("{subject}", "{trial}"))),
    log:
        log_path("invdyn_true_body/{subject}/{trial}.log"),
    benchmark:
        benchmark_path("invdyn_true_body/{subject}/{trial}.tsv")
    conda:
        "../envs/sts.yaml"
    params:
        lowpass=LOWPASS,
        settings=INVDYN,
    shell:
        "sts invdyn --sagittal {input.sagittal:q} --model {input.model:q} "
        "--out {output.table:q} {params.lowpass} {params.settings} > {log:q} 2>&1"
