rule baseline:
    input:
        sagittal=f"{RESULTS}/sagittal/{{subject}}/{{trial}}.parquet",
        events=f"{RESULTS}/sagittal/{{subject}}/{{trial}}.events.json",
        model=f"{RESULTS}/model/{{subject}}.json",
        invdyn=f"{RESULTS}/invdyn/{{subject}}/{{trial}}.parquet",
        contact=contact_input,
    output:
        table=f"{RESULTS}/baseline/{{subject}}/{{trial}}.parquet",
        summary=f"{RESULTS}/baseline/{{subject}}/{{trial}}.json",
    log:
        "logs/baseline/{subject}/{trial}.log",
    conda:
        "../envs/sts.yaml"
    params:
        contact=contact_arg,
        iterations=config["baseline"]["max_iterations"],
        init=config["baseline"]["init"],
    shell:
        "sts baseline --sagittal {input.sagittal} --model {input.model} {params.contact} "
        "--invdyn {input.invdyn} --max-iterations {params.iterations} --init {params.init} "
        "--out {output.table} > {log} 2>&1"
