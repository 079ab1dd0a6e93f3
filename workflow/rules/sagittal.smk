rule sagittal:
    input:
        markers=f"{RESULTS}/ingest/{{subject}}/{{trial}}/markers.parquet",
        forces=f"{RESULTS}/ingest/{{subject}}/{{trial}}/forces.parquet",
        meta=f"{RESULTS}/ingest/{{subject}}/{{trial}}/meta.json",
    output:
        table=f"{RESULTS}/sagittal/{{subject}}/{{trial}}.parquet",
        events=f"{RESULTS}/sagittal/{{subject}}/{{trial}}.events.json",
    log:
        "logs/sagittal/{subject}/{trial}.log",
    conda:
        "../envs/sts.yaml"
    params:
        ingest=input_folder,
        options=sagittal_params,
    shell:
        "sts sagittal --ingest-dir {params.ingest} --out {output.table} "
        "--events-out {output.events} {params.options} > {log} 2>&1"
