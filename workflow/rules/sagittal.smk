rule sagittal:
    input:
        markers=path(LAYOUT.ingest_dir("{subject}", "{trial}") / "markers.parquet"),
        forces=path(LAYOUT.ingest_dir("{subject}", "{trial}") / "forces.parquet"),
        meta=path(LAYOUT.meta("{subject}", "{trial}")),
        static=path(LAYOUT.ingest_dir("{subject}", "{trial}") / "static.parquet"),
    output:
        table=path(LAYOUT.sagittal("{subject}", "{trial}")),
        events=path(LAYOUT.events("{subject}", "{trial}")),
    log:
        log_path("sagittal/{subject}/{trial}.log"),
    benchmark:
        benchmark_path("sagittal/{subject}/{trial}.tsv")
    conda:
        "../envs/sts.yaml"
    params:
        ingest=input_folder,
        options=sagittal_params,
    shell:
        "sts sagittal --ingest-dir {params.ingest:q} --out {output.table:q} "
        "--events-out {output.events:q} {params.options} > {log:q} 2>&1"
