# The numba kernels, compiled once into numba's cache before the jobs that run them: every
# simulate, what-if and prediction job waits for this one and then only loads the kernels
# (on an empty cache each compiled them itself, tens of seconds per job; docs/results.md).
# Its inputs are none, so it runs beside synth, ingest and sagittal, off the critical path.
# Dependents take it as ancient(): rewriting it never makes their results out of date.
NUMBA_CACHE = path(LAYOUT.numba_cache())


rule numba_cache:
    output:
        NUMBA_CACHE,
    log:
        log_path("numba_cache.log"),
    benchmark:
        benchmark_path("numba_cache.tsv")
    conda:
        "../envs/sts.yaml"
    shell:
        "sts compile --out {output:q} > {log:q} 2>&1"
