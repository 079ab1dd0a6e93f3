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
        lowpass=config["kinematics"]["lowpass_hz"],
    shell:
        # the events JSON is read beside --sagittal (io.layout.events_path): an input, no option
        "sts baseline --sagittal {input.sagittal:q} --model {input.model:q} {params.contact} "
        "--invdyn {input.invdyn:q} --max-iterations {params.iterations} --init {params.init} "
        "--lowpass-hz {params.lowpass} --out {output.table:q} > {log:q} 2>&1"
