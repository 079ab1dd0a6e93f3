rule ingest:
    input:
        raw_file,
    output:
        markers=f"{RESULTS}/ingest/{{subject}}/{{trial}}/markers.parquet",
        forces=f"{RESULTS}/ingest/{{subject}}/{{trial}}/forces.parquet",
        meta=f"{RESULTS}/ingest/{{subject}}/{{trial}}/meta.json",
    log:
        "logs/ingest/{subject}/{trial}.log",
    conda:
        "../envs/sts.yaml"
    params:
        out=output_folder,
        max_gap=config["ingest"]["max_gap_s"],
        cop_min=config["ingest"]["cop_min_force_N"],
    shell:
        "sts ingest {input} --out {params.out} --subject {wildcards.subject} "
        "--trial {wildcards.trial} --max-gap-s {params.max_gap} "
        "--cop-min-force-n {params.cop_min} > {log} 2>&1"
