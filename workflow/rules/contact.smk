# The contact fit reads each averaged trial's events JSON (seat-off alignment) beside its
# sagittal table: both are inputs.
rule contact:
    input:
        model=path(LAYOUT.model("{subject}")),
        sagittal=averaged_sagittal,
        events=averaged_events,
    output:
        gaussian=path(LAYOUT.contact("{subject}", "gaussian")),
        kelvin_voigt=path(LAYOUT.contact("{subject}", "kelvin_voigt")),
        mean=path(LAYOUT.contact_mean("{subject}")),
        figures=report(
            directory(path(LAYOUT.contact_dir("{subject}") / "figures")),
            patterns=["{name}.png"],
            caption="../report/contact.rst",
            category="Chair contact",
        ),
    log:
        log_path("contact/{subject}.log"),
    benchmark:
        benchmark_path("contact/{subject}.tsv")
    conda:
        "../envs/sts.yaml"
    threads: 1
    resources:
        mem_mb=JOB_MEM_MB,
        runtime=JOB_RUNTIME_MIN,
    params:
        limits=JOB_LIMITS,
        out=output_folder,
        starts=flags(ContactSettings, "starts"),
        lowpass=LOWPASS,
    shell:
        "sts contact --model {input.model:q} --sagittal {input.sagittal:q} "
        "--out-dir {params.out:q} --figures-dir {output.figures:q} "
        "{params.starts} {params.lowpass} {params.limits} > {log:q} 2>&1"
