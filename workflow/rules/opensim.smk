# OpenSim export (docs/opensim.md): the subject's .osim, and per trial the coordinates .mot,
# the ExternalLoads .xml + .mot, the sts invdyn torques as .sto and OpenSim's inverse-dynamics
# check (a JSON that says skipped when the opensim package is absent).
from sts_pipeline.io.layout import OPENSIM_TRIAL_FILES

OPENSIM = config["opensim"]
OPENSIM_KINDS = [
    k for k in OPENSIM_TRIAL_FILES if k != "check" or OPENSIM["check"] != "off"
]


def all_opensim(wildcards=None):
    if not OPENSIM["enabled"]:
        return []
    files = []
    for subject in config["subjects"]:
        files.append(path(LAYOUT.opensim_model(subject)))
        for trial in config["subjects"][subject]["trials"]:
            files += [
                path(LAYOUT.opensim_trial(subject, trial, k)) for k in OPENSIM_KINDS
            ]
    return files


rule opensim_model:
    input:
        model=path(LAYOUT.model("{subject}")),
    output:
        path(LAYOUT.opensim_model("{subject}")),
    log:
        "logs/opensim/{subject}.log",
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
        "logs/opensim/{subject}/{trial}.log",
    conda:
        "../envs/sts.yaml"
    params:
        out=output_folder,
        check=OPENSIM["check"],
        lowpass=config["kinematics"]["lowpass_hz"],
    shell:
        "sts export-opensim --model {input.model:q} --osim {input.osim:q} "
        "--sagittal {input.sagittal:q} --invdyn {input.invdyn:q} --out-dir {params.out:q} "
        "--check {params.check} --lowpass-hz {params.lowpass} > {log:q} 2>&1"
