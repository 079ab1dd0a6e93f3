# OpenSim export (docs/opensim.md): the subject's .osim, and per trial the coordinates .mot,
# the ExternalLoads .xml + .mot, the sts invdyn torques as .sto and OpenSim's inverse-dynamics
# check (a JSON that says skipped when the opensim package is absent).
# OPENSIM, OPENSIM_KINDS, all_opensim and all_moco (targets of rule all) are in common.smk.


rule opensim_model:
    input:
        model=path(LAYOUT.model("{subject}")),
    output:
        path(LAYOUT.opensim_model("{subject}")),
    log:
        log_path("opensim/{subject}.log"),
    benchmark:
        benchmark_path("opensim_model/{subject}.tsv")
    conda:
        "../envs/sts.yaml"
    shell:
        "sts export-opensim --model {input.model:q} --osim-out {output:q} > {log:q} 2>&1"


rule opensim_trial:
    input:
        model=path(LAYOUT.model("{subject}")),
        osim=path(LAYOUT.opensim_model("{subject}")),
        sagittal=path(LAYOUT.sagittal("{subject}", "{trial}")),
        invdyn=path(LAYOUT.invdyn("{subject}", "{trial}")),
    output:
        [path(LAYOUT.opensim_trial("{subject}", "{trial}", k)) for k in OPENSIM_KINDS],
    log:
        log_path("opensim/{subject}/{trial}.log"),
    benchmark:
        benchmark_path("opensim_trial/{subject}/{trial}.tsv")
    conda:
        "../envs/sts.yaml"
    params:
        out=output_folder,
        check=flags(ExportSettings),
        lowpass=LOWPASS,
    shell:
        "sts export-opensim --model {input.model:q} --osim {input.osim:q} "
        "--sagittal {input.sagittal:q} --invdyn {input.invdyn:q} --out-dir {params.out:q} "
        "{params.check} {params.lowpass} > {log:q} 2>&1"


# MocoTrack as a peer method (docs/opensim.md): the window of the simulate run
# opensim.moco.window_from, the chair force as an external load, simulate's file contract
# (the JSON and the trajectory; without opensim a skipped JSON and a table with no rows),
# judged with the same --verdict-* limits as sts simulate.
rule moco:
    input:
        sagittal=path(LAYOUT.sagittal("{subject}", "{trial}")),
        events=path(LAYOUT.events("{subject}", "{trial}")),
        invdyn=path(LAYOUT.invdyn("{subject}", "{trial}")),
        model=path(LAYOUT.model("{subject}")),
        window=path(
            summary_path(
                LAYOUT.simulate("{subject}", "{trial}", OPENSIM["moco"]["window_from"])
            )
        ),
    output:
        summary=path(summary_path(LAYOUT.simulate("{subject}", "{trial}", "moco"))),
        table=path(LAYOUT.simulate("{subject}", "{trial}", "moco")),
    log:
        log_path("moco/{subject}/{trial}.log"),
    benchmark:
        benchmark_path("moco/{subject}/{trial}.tsv")
    conda:
        "../envs/sts.yaml"
    threads: 2
    resources:
        mem_mb=JOB_MEM_MB,
        runtime=JOB_RUNTIME_MIN,
    params:
        limits=JOB_LIMITS,
        settings=flags(MocoSettings),
        lowpass=LOWPASS,
        verdict=VERDICT,
    shell:
        "sts moco --sagittal {input.sagittal:q} --invdyn {input.invdyn:q} "
        "--model {input.model:q} --window-from {input.window:q} --out {output.summary:q} "
        "{params.settings} --threads {threads} {params.lowpass} {params.verdict} {params.limits} "
        "> {log:q} 2>&1"
