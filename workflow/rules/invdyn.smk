rule invdyn:
    input:
        sagittal=f"{RESULTS}/sagittal/{{subject}}/{{trial}}.parquet",
        model=f"{RESULTS}/model/{{subject}}.json",
        contact=contact_input,
    output:
        table=f"{RESULTS}/invdyn/{{subject}}/{{trial}}.parquet",
        summary=f"{RESULTS}/invdyn/{{subject}}/{{trial}}.json",
    log:
        "logs/invdyn/{subject}/{trial}.log",
    conda:
        "../envs/sts.yaml"
    params:
        contact=contact_arg,
        lowpass=config["kinematics"]["lowpass_hz"],
    shell:
        "sts invdyn --sagittal {input.sagittal} --model {input.model} {params.contact} "
        "--out {output.table} --lowpass-hz {params.lowpass} > {log} 2>&1"
