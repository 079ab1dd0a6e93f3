rule contact:
    input:
        model=f"{RESULTS}/model/{{subject}}.json",
        sagittal=averaged_sagittal,
    output:
        gaussian=f"{RESULTS}/contact/{{subject}}/gaussian.json",
        kelvin_voigt=f"{RESULTS}/contact/{{subject}}/kelvin_voigt.json",
        mean=f"{RESULTS}/contact/{{subject}}/mean_forces.parquet",
        figures=report(
            directory(f"{RESULTS}/contact/{{subject}}/figures"),
            patterns=["{name}.png"],
            caption="../report/contact.rst",
            category="Chair contact",
        ),
    log:
        "logs/contact/{subject}.log",
    conda:
        "../envs/sts.yaml"
    params:
        out=output_folder,
        starts=config["contact"]["starts"],
        lowpass=config["kinematics"]["lowpass_hz"],
    shell:
        "sts contact --model {input.model} --sagittal {input.sagittal} "
        "--out-dir {params.out} --figures-dir {output.figures} "
        "--starts {params.starts} --lowpass-hz {params.lowpass} > {log} 2>&1"
