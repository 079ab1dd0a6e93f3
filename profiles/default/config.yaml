# Snakemake reads this workflow profile automatically (profiles/default). Keep going after a
# failed job, so one bad trial does not stop the others; the run still exits non-zero.
keep-going: true
