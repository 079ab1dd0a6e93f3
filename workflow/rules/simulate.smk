# --record-failure: a run that diverges is a result of that method on that trial (JSON
# success false, "diverged at t = ... s", partial trajectory), not a workflow failure, so the
# report still runs. The simulated window (whole trial or the selected rise) comes from the
# events JSON beside the sagittal table (docs/osc.md). The controller gains and the posture
# target come from config simulate.gains / simulate.phi1_des_rad (thesis Tables 5.1, 5.2).
# The QP runs (qp, qpweak, qplimit) use config simulate.qp.backend (default: the fast one).
SIMULATE_TABLE = LAYOUT.simulate(
    "{subject}", "{trial}", run_stem("{approach}", "{posture}", "{controller}")
)


rule simulate:
    input:
        sagittal=path(LAYOUT.sagittal("{subject}", "{trial}")),
        events=path(LAYOUT.events("{subject}", "{trial}")),
        model=path(LAYOUT.model("{subject}")),
        invdyn=path(LAYOUT.invdyn("{subject}", "{trial}")),
        contact=contact_input,
        numba=ancient(NUMBA_CACHE),  # the kernels compiled once (compile.smk)
    output:
        table=path(SIMULATE_TABLE),
        summary=path(summary_path(SIMULATE_TABLE)),
    log:
        log_path("simulate/{subject}/{trial}/{approach}_{posture}_{controller}.log"),
    benchmark:
        benchmark_path(
            "simulate/{subject}/{trial}/{approach}_{posture}_{controller}.tsv"
        )
    conda:
        "../envs/sts.yaml"
    threads: 1
    resources:
        mem_mb=JOB_MEM_MB,
        runtime=JOB_RUNTIME_MIN,
    params:
        limits=JOB_LIMITS,
        contact=contact_arg,
        controller=controller_options,
        backend=qp_backend_option,
        gains=controller_gains,
        run=flags(SimulationSettings, IntegratorSettings),
        lowpass=LOWPASS,
        verdict=VERDICT,
    shell:
        "sts simulate --sagittal {input.sagittal:q} --events {input.events:q} "
        "--model {input.model:q} {params.contact} "
        "--invdyn {input.invdyn:q} --approach {wildcards.approach} "
        "--posture {wildcards.posture} {params.controller} {params.backend} {params.gains} "
        "{params.run} --out {output.table:q} {params.lowpass} "
        "{params.verdict} --record-failure {params.limits} > {log:q} 2>&1"
