rule ingest:
    input:
        unpack(raw_inputs),
    output:
        markers=path(LAYOUT.ingest_dir("{subject}", "{trial}") / "markers.parquet"),
        forces=path(LAYOUT.ingest_dir("{subject}", "{trial}") / "forces.parquet"),
        meta=path(LAYOUT.meta("{subject}", "{trial}")),
        static=path(LAYOUT.ingest_dir("{subject}", "{trial}") / "static.parquet"),
    log:
        log_path("ingest/{subject}/{trial}.log"),
    benchmark:
        benchmark_path("ingest/{subject}/{trial}.tsv")
    conda:
        "../envs/sts.yaml"
    params:
        out=output_folder,
        settings=flags(IngestSettings),
        files=ingest_files,
    shell:
        "sts ingest {input.markers:q}{params.files} --out {params.out:q} --subject {wildcards.subject:q} "
        "--trial {wildcards.trial:q} {params.settings} > {log:q} 2>&1"
