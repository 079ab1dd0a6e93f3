# The whole synthetic cohort (docs/synth.md, "Cohort"): six adults 1.53-1.93 m, 46-108 kg,
# women and men, chairs 0.42-0.50 m, one slow older riser (o168); sit-backs and second rises
# (variants), marker gaps and a dropped-out marker (m178: RBAK), f170 on one plate per foot
# beside the chair plate; m193 is recorded in the OpenSim-style layout (trc + mot per foot + static
# trc, no chair plate). The demo (config/config.yaml) runs thesis, m178 and o168 of it.
# motion: real: the rises fitted to the real rises (sts_pipeline/synth/real_rises.json;
# docs/synth.md, "Motion design"), set for the three subjects that have a fitted rise (f153,
# f170, m193). thesis, m178 and o168 keep their designed rises, which the demo shares
# (raw/demo/..., the same files for both configs).
#   snakemake --cores 2 --configfile config/cohort.yaml
raw_dir: raw
results_dir: results/cohort

synth:
  - subject: thesis
    cohort: thesis
    trials: 5
    seed: 20240
    out: demo/thesis
  - subject: m178
    cohort: m178
    trials: 3
    seed: 20241
    out: demo/m178
    variants: {trial03: sit_back}
  - subject: o168
    cohort: o168
    trials: 3
    seed: 20242
    out: demo/o168
    variants: {trial03: two_rises}
  - subject: f153
    cohort: f153
    trials: 4
    seed: 20243
    motion: real
    out: demo/f153
    variants: {trial02: sit_back, trial04: two_rises}
  - subject: f170
    cohort: f170
    trials: 3
    seed: 20244
    motion: real
    out: demo/f170
  - subject: m193
    cohort: m193
    trials: 3
    seed: 20245
    motion: real
    out: demo/m193
    layout: opensim

subjects:
  thesis:
    height_m: 1.59
    mass_kg: 48.0
    foot_length_m: 0.17
    chair_height_m: 0.45
    head_offset_m: 0.1536
    chair_plate: 1
    feet_plate: 2
    body: thesis_table_3_1   # thesis Table 3.1: the thesis comparison rows stay as they are
    sex: female
    trials:
      trial01: demo/thesis/trial01.c3d
      trial02: demo/thesis/trial02.c3d
      trial03: demo/thesis/trial03.c3d
      trial04: demo/thesis/trial04.c3d
      trial05: demo/thesis/trial05.c3d
    average_trials: [trial01, trial02, trial03, trial04, trial05]
    simulate_trials: [trial05]
  m178:
    height_m: 1.78
    mass_kg: 77.0
    foot_length_m: 0.19
    chair_height_m: 0.46
    head_offset_m: 0.172
    chair_plate: 1
    feet_plate: 2
    sex: male   # synth/cohort.py
    trials:
      trial01: demo/m178/trial01.c3d
      trial02: demo/m178/trial02.c3d
      trial03: demo/m178/trial03.c3d
    average_trials: [trial01, trial02, trial03]
    simulate_trials: [trial01]
  o168:
    height_m: 1.68
    mass_kg: 81.0
    foot_length_m: 0.18
    chair_height_m: 0.44
    head_offset_m: 0.1623
    chair_plate: 1
    feet_plate: 2
    sex: male   # synth/cohort.py
    trials:
      trial01: demo/o168/trial01.c3d
      trial02: demo/o168/trial02.c3d
      trial03: demo/o168/trial03.c3d
    average_trials: [trial01, trial02, trial03]
    simulate_trials: [trial01]
  f153:
    height_m: 1.53
    mass_kg: 46.0
    foot_length_m: 0.164
    chair_height_m: 0.42
    head_offset_m: 0.1478
    chair_plate: 1
    feet_plate: 2
    sex: female   # synth/cohort.py
    trials:
      trial01: demo/f153/trial01.c3d
      trial02: demo/f153/trial02.c3d
      trial03: demo/f153/trial03.c3d
      trial04: demo/f153/trial04.c3d
    average_trials: [trial01, trial02, trial03, trial04]
    simulate_trials: [trial01]
  f170:
    height_m: 1.7
    mass_kg: 68.0
    foot_length_m: 0.182
    chair_height_m: 0.47
    head_offset_m: 0.1642
    chair_plate: 1
    feet_plate: [2, 3]   # one plate per foot
    sex: female   # synth/cohort.py
    trials:
      trial01: demo/f170/trial01.c3d
      trial02: demo/f170/trial02.c3d
      trial03: demo/f170/trial03.c3d
    average_trials: [trial01, trial02, trial03]
    simulate_trials: [trial01]
  m193:
    height_m: 1.93
    mass_kg: 108.0
    foot_length_m: 0.206
    chair_height_m: 0.5
    head_offset_m: 0.1864
    marker_set: opensim-medial-lateral
    static: demo/m193/static.trc
    chair_plate: none
    feet_plate: [1, 2]
    sex: male   # synth/cohort.py
    trials:
      trial01: {markers: demo/m193/trial01.trc, forces: demo/m193/trial01.mot}
      trial02: {markers: demo/m193/trial02.trc, forces: demo/m193/trial02.mot}
      trial03: {markers: demo/m193/trial03.trc, forces: demo/m193/trial03.mot}
    average_trials: [trial01, trial02, trial03]
    simulate_trials: [trial01]

simulate:
  approaches: [one, two]
  postures: [none, inertia, moore_penrose, general]
  controllers: [analytic]
  triple_pendulum: true
  # Controller gains and the posture target default to the thesis (Tables 5.1, 5.2); to
  # change them (docs/osc.md, "Gains in the config"), e.g.
  #   gains:
  #     one: {k_task_1_s2: [50.0, 50.0, 50.0], xi_task_1_s: [20.0, 20.0, 20.0],
  #           k_posture_1_s2: 100.0, xi_posture_1_s: 70.0}
  #   phi1_des_rad: null   # null: the foot angle at the end of each simulated window
  qp:
    enabled: true
    what_if_knee_strength: 0.15   # of 160 N m per side = 24 N m; the demo rise needs ~35 N m
    knee_limit_run: true   # QP with the knee kept out of hyperextension (docs/osc.md)
    knee_min_rad: 0.0

baseline:
  enabled: true

kinematics:
  lowpass_hz: 3.5   # zero-lag Butterworth on the link angles before differentiation (0: thesis, none)

invdyn:
  chair_point: cop   # the measured chair force at its measured COP (model: thesis eq. 3.2's fixed thigh points)
  true_body: true    # synthetic subjects: also inverse dynamics with the true body (report: cohort vs truth)

opensim:
  enabled: true   # results/opensim/: .osim, .mot, ExternalLoads, .sto (docs/opensim.md)
  check: auto     # OpenSim's inverse dynamics against sts invdyn where opensim is installed
  moco:
    enabled: true   # MocoTrack of each simulated trial, same model and window as the OSC run
    window_from: one_inertia_analytic
    mesh_interval_s: 0.04
    tolerance: 1.0e-4

# Prediction (docs/predict.md): the template of the whole cohort's averaged trials, one
# predicted person in chair-height, strength and added-mass scenarios, and the
# leave-one-subject-out validation over all six adults (results/cohort/predict/validation.csv).
predict:
  enabled: true
  trials: average
  group_by: subject
  people:
    demo_person: {height_m: 1.70, mass_kg: 65.0, chair_height_m: 0.45}
  scenarios:
    chair_height_m: [0.40, 0.45, 0.50]
    strength_scale: [[1.0, 0.5, 1.0]]
    added_mass_kg: [10.0]
