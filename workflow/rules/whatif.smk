# Knee-strength what-if sweep (thesis 5.1): one `sts whatif` per simulated trial runs the QP
# (approach one, inertia posture, the config's gains) once per strength of
# simulate.qp.knee_strength_sweep and writes one row per strength (docs/osc.md). An empty
# list (or simulate.qp.enabled false) runs no sweep.
rule whatif:
    input:
        sagittal=path(LAYOUT.sagittal("{subject}", "{trial}")),
        events=path(LAYOUT.events("{subject}", "{trial}")),
        model=path(LAYOUT.model("{subject}")),
        contact=contact_input,
        numba=ancient(NUMBA_CACHE),  # the kernels compiled once (compile.smk)
    output:
        table=path(WHATIF_TABLE),
        summary=path(summary_path(WHATIF_TABLE)),
    log:
        log_path("whatif/{subject}/{trial}.log"),
    benchmark:
        benchmark_path("whatif/{subject}/{trial}.tsv")
    conda:
        "../envs/sts.yaml"
    threads: 1
    resources:
        mem_mb=JOB_MEM_MB,
        runtime=JOB_RUNTIME_MIN,
    params:
        limits=JOB_LIMITS,
        contact=contact_arg,
        gains=flags(OscSettings, *GAINS, "phi1_des_rad", approach="one"),
        strengths=flags(WhatIfSettings, "knee_strengths"),
        qp=flags(QpSettings),
        run=flags(SimulationSettings, IntegratorSettings),
        lowpass=LOWPASS,
    shell:
        "sts whatif --sagittal {input.sagittal:q} --events {input.events:q} "
        "--model {input.model:q} {params.contact} --approach one --posture inertia "
        "{params.gains} {params.strengths} {params.qp} {params.run} "
        "{params.lowpass} --out {output.table:q} {params.limits} > {log:q} 2>&1"
