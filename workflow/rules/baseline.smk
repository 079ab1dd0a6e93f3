rule baseline:
    input:
        sagittal=path(LAYOUT.sagittal("{subject}", "{trial}")),
        events=path(LAYOUT.events("{subject}", "{trial}")),
        model=path(LAYOUT.model("{subject}")),
        invdyn=path(LAYOUT.invdyn("{subject}", "{trial}")),
        contact=contact_input,
    output:
        table=path(LAYOUT.baseline("{subject}", "{trial}")),
        summary=path(summary_path(LAYOUT.baseline("{subject}", "{trial}"))),
    log:
        log_path("baseline/{subject}/{trial}.log"),
    benchmark:
        benchmark_path("baseline/{subject}/{trial}.tsv")
    conda:
        "../envs/sts.yaml"
    threads: 1
    resources:
        mem_mb=JOB_MEM_MB,
        runtime=JOB_RUNTIME_MIN,
    params:
        limits=JOB_LIMITS,
        contact=contact_arg,
        settings=flags(BaselineSettings),
        lowpass=LOWPASS,
        verdict=VERDICT,
    shell:
        # the events JSON is read beside --sagittal (io.layout.events_path): an input, no option
        "sts baseline --sagittal {input.sagittal:q} --model {input.model:q} {params.contact} "
        "--invdyn {input.invdyn:q} {params.settings} {params.lowpass} {params.verdict} --out {output.table:q} {params.limits} > {log:q} 2>&1"
