# The real cohort (issue 31): the three adults' sit-to-stand recordings in ../shared/data (see
# its README), every complete rise of every trial, for the rise template and its
# leave-one-subject-out validation (docs/predict.md, "Real cohort"). No chair plate in any of
# them: no contact stage, the chair force is zero in inverse dynamics, the template has no
# chair law. Nothing is simulated but the predictions. From a worktree pass
# --config raw_dir=/work/shared/data (raw_dir is relative to the project root).
# Values marked "assumed" are not in the files. The chairs are not in the files either: each
# chair height is estimated from the subject's seated hip joint centre (its height above the
# toe joint at the rise starts, from a first run of sts sagittal) minus 0.09 m, the same
# hip-above-seat for everyone (with 0.45 m for all, expert1's and s4's hips would sit 5 mm
# above their seats and sts1's 140 mm).
raw_dir: ../shared/data
results_dir: results/real_cohort

subjects:
  opencap_sts1:
    height_m: 1.94          # estimated: standing C7 1.69 m / 0.871 (s4's C7 / height below; config/real.yaml assumes 1.75)
    mass_kg: 70.0           # assumed
    foot_length_m: 0.17     # assumed
    chair_height_m: 0.50    # estimated: seated hip joint centre 0.59 m above the toe joint - 0.09 m
    head_offset_m: 0.0      # no head markers: C7 extended along the trunk
    chair_plate: none
    feet_plate: none
    sex: unspecified
    simulate_trials: []
    trials:
      STS1: {markers: opencap-sts1/STS1_markers.trc, condition: normal}

  opencap_expert1:
    height_m: 1.63          # estimated: not stated; C7 1.419 m in the static trial / 0.871 (s4's C7 / height)
    mass_kg: 59.0           # the expert-scaled model's total (../shared/data README; an assumption)
    foot_length_m: 0.13     # assumed; sts model warns where the sagittal table disagrees
    chair_height_m: 0.365   # estimated: seated hip joint centre 0.455 m above the toe joint - 0.09 m
    head_offset_m: 0.0
    marker_set: opencap     # knee/ankle midpoints from the static trial's medial markers
    static: {markers: opencap-expert1/static1.trc}
    chair_plate: none
    feet_plate: none
    sex: unspecified
    simulate_trials: []
    trials:
      STS1: {markers: opencap-expert1/STS1.trc, condition: normal}
      STSAsym1: {markers: opencap-expert1/STSAsym1.trc, condition: asymmetric}
      STSFast1: {markers: opencap-expert1/STSFast1.trc, condition: fast}
      STSweakLegs1: {markers: opencap-expert1/STSweakLegs1.trc, condition: weak_legs}

  opencap_s4:
    height_m: 1.68          # estimated: about 1.68 m from C7 (../shared/data README: C7 1.463 m, 0.871 of it)
    mass_kg: 60.0           # the static trial's plates (588-591 N)
    foot_length_m: 0.131    # measured, as config/real.yaml
    chair_height_m: 0.37    # estimated: seated hip joint centre 0.46 m above the toe joint - 0.09 m
    head_offset_m: 0.0
    marker_set: opencap
    static: {markers: opencap-s4/static1.trc, forces: opencap-s4/static1_grf.mot}
    chair_plate: none
    feet_plate: [1, 2]      # plate 1 right foot, plate 2 left; plate 3 empty
    sex: unspecified
    simulate_trials: []
    trials:
      STSAsym1: {markers: opencap-s4/STSAsym1.trc, forces: opencap-s4/STSAsym1_grf.mot, condition: asymmetric}

simulate:   # nothing is simulated (simulate_trials: [] everywhere); the defaults stay valid
  qp:
    enabled: false

baseline:
  enabled: false

kinematics:
  lowpass_hz: 3.5

predict:
  enabled: true
  # the template has no chair law (no chair plate): its predictions simulate no chair force.
  # After a run of config/cohort.yaml, borrow that cohort's law for the predicted people:
  # chair_law_from: results/cohort/predict/template.json
  trials: all
  all_rises: true
  # leg, not auto: auto's leave-one-out head-path errors are a tie (none 0.237, height 0.246,
  # leg 0.245 m with one seat-off definition; 0.251 / 0.248 / 0.248 m before) and flipped to
  # none, which puts a 1.94 m person's head on the path of 1.63-1.68 m people (median joint
  # RMS 27.9 against 18.7 deg; docs/predict.md, "What the error is made of")
  scaling: leg
  group_by: subject
  validate: true
  people:
    real_person:
      height_m: 1.70
      mass_kg: 65.0
      chair_height_m: 0.45
