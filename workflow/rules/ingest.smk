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
        max_gap=config["ingest"]["max_gap_s"],
        cop_min=config["ingest"]["cop_min_force_N"],
        files=ingest_files,
    shell:
        "sts ingest {input.markers:q}{params.files} --out {params.out:q} --subject {wildcards.subject:q} "
        "--trial {wildcards.trial:q} --max-gap-s {params.max_gap} "
        "--cop-min-force-n {params.cop_min} > {log:q} 2>&1"
