$schema: "https://json-schema.org/draft/2020-12/schema"
# The structure of a config that is not a stage option: subjects, trials, paths, the run lists
# and switches the workflow plans from, the prediction's people and scenarios. The options
# (kinematics.lowpass_hz, contact.*, invdyn.*, verdict.*, ...) are added from their settings
# fields before the config is validated (sts_pipeline/config_schema.py, config_schema):
# type, choices, bounds, default and description each written once, in the field.
description: >-
  Configuration of the sts-pipeline workflow. Paths are relative to the working
  directory. Units are SI and carried in the key names.
type: object
additionalProperties: false
properties:
  raw_dir:
    type: string
    description: Folder that holds the recordings; trial files are relative to it.
    default: raw
  results_dir:
    type: string
    description: Folder that receives every output (never committed).
    default: results
  synth:
    type: array
    description: >-
      Synthetic cohorts that `sts synth` generates into raw_dir when their files are
      absent (the demo cohort). Empty for real recordings.
    default: []
    items:
      type: object
      additionalProperties: false
      required: [subject, cohort, trials, seed, out]
      properties:
        subject: {type: string, description: "Subject name in `subjects` that these files belong to."}
        cohort: {type: string, enum: [thesis, ci, f153, m178, f170, m193, o168], description: "Which built-in subject to generate (docs/synth.md, \"Cohort\")."}
        out: {type: string, description: "Output folder relative to raw_dir."}
        sit_back: {type: boolean, default: false, description: "Each trial also sits back down (its time reversal appended)."}
        variants:
          type: object
          description: >-
            Per-trial variants (trial name -> sit_back: rise, stand, sit back down; two_rises:
            rise, sit back down, rise again). Ignored with sit_back.
          additionalProperties: {enum: [sit_back, two_rises]}
  subjects:
    type: object
    description: One entry per subject, keyed by subject name.
    minProperties: 1
    additionalProperties:
      type: object
      additionalProperties: false
      required: [height_m, mass_kg, foot_length_m, trials]
      properties:
        height_m: {type: number, exclusiveMinimum: 0.5, maximum: 2.5, description: "Body height [m]."}
        mass_kg: {type: number, exclusiveMinimum: 5, maximum: 300, description: "Body mass [kg]."}
        foot_length_m:
          type: number
          exclusiveMinimum: 0.03
          maximum: 0.4
          description: Measured toe-joint-to-ankle distance l1 [m] (thesis 3.2.1; Vicon has no toe joint).
        chair_height_m:
          type: number
          minimum: 0.2
          maximum: 1.0
          default: 0.45
          description: Seat height above the floor [m].
        head_offset_m:
          type: number
          minimum: 0
          maximum: 0.4
          default: 0.1536
          description: >-
            Shift of the Plug-in Gait head origin HEDO toward the hip along the hip-HEDO line,
            into the middle of the head [m] (thesis 3.2.2).
        chair_plate:
          description: 1-based force-plate index under the chair, a list of plates (summed), or "none".
          oneOf:
            - {type: integer, minimum: 1}
            - {type: array, minItems: 1, uniqueItems: true, items: {type: integer, minimum: 1}}
            - {const: none}
          default: none
        feet_plate:
          description: >-
            1-based force-plate index under both feet, a list of plates (one per foot: summed,
            COP combined), or "none".
          oneOf:
            - {type: integer, minimum: 1}
            - {type: array, minItems: 1, uniqueItems: true, items: {type: integer, minimum: 1}}
            - {const: none}
          default: none
        marker_set:
          type: string
          description: >-
            Marker-set map naming which markers play which role: a shipped map (plug-in-gait,
            opencap, opensim-medial-lateral) or a YAML file (docs/real_data.md). Default: the
            built-in name matching.
        static:
          description: >-
            Static (calibration) trial of the subject, relative to raw_dir: a .c3d/.trc, or a
            mapping with `markers` (.trc) and `forces` (its .mot/.sto: the body mass from its
            plates, docs/sagittal.md); a trial may name its own.
          oneOf:
            - {type: string, pattern: "\\.(c3d|trc|C3D|TRC)$"}
            - type: object
              additionalProperties: false
              required: [markers]
              properties:
                markers: {type: string, pattern: "\\.(c3d|trc|C3D|TRC)$"}
                forces: {type: string, pattern: "\\.(mot|sto|MOT|STO)$"}
        forward_axis:
          type: string
          enum: [auto, "+x", "-x", "+y", "-y", "+z", "-z"]
          default: auto
          description: Direction the subject faces in the lab frame; auto detects it from the markers.
        seat_off_event:
          description: >-
            The lab's own event (a c3d EVENT label, e.g. "Seat off") that sets each rise's
            seat-off instead of the detected one; null (default) keeps the detection and shows
            the lab's events beside it in the report.
          type: [string, "null"]
          minLength: 1
          default: null
        rise:
          description: Which detected rise of each trial the later stages use ("first_complete" or a 0-based index).
          oneOf: [{const: first_complete}, {type: integer, minimum: 0}]
          default: first_complete
        b_x_m:
          type: number
          minimum: -1
          maximum: 1
          default: 0.3156
          description: Distance of the F_bx application point from the hip along the thigh [m]; used only without a chair plate.
        b_y_m:
          type: number
          minimum: -1
          maximum: 1
          default: 0.0403
          description: Distance of the F_by application point from the hip along the thigh [m]; used only without a chair plate.
        body:
          enum: [identified, de_leva, thesis_table_3_1, winter_gh]
          default: identified
          description: >-
            Body of the model stage (sts model --body; docs/model.md, "Bodies" and "The
            identified body"): identified (default) is de_leva with the HAT's mass, its centre of
            mass along and across the hip-head line, its inertia and the body mass identified
            from the foot plates by linear least squares, where the feet are on plates and the
            recordings move enough (else de_leva, and the model JSON says why); de_leva
            is de Leva (1996) by sex, scaled to the measured lengths, the HAT composed from trunk,
            head and arms; thesis_table_3_1 reproduces thesis Table 3.1 (the thesis subject's
            body, so its comparison rows stay as they are); winter_gh is Winter's
            trochanter/glenohumeral HAT row. Every body is checked; the two Winter bodies' failures
            are warnings (Table 3.1's HAT inertia exceeds the whole body's).
        sex:
          enum: [female, male, unspecified]
          default: unspecified
          description: >-
            Which de Leva (1996) columns the de_leva body uses (sts model --sex); unspecified
            takes the mean of the female and male columns.
        arms:
          enum: [crossed, hanging]
          default: crossed
          description: >-
            Arm posture of the de_leva HAT (sts model --arms): crossed on the chest (the thesis's
            simulated trial and the usual sit-to-stand protocol) or hanging along the trunk.
        trials:
          type: object
          minProperties: 1
          description: >-
            Trial name -> recording file (.c3d or .trc) relative to raw_dir, or a mapping with
            `markers` (.c3d/.trc), optional `forces` (.mot/.sto, with a .trc) and optional
            `static` (this trial's static trial).
          additionalProperties:
            oneOf:
              - {type: string, pattern: "\\.(c3d|trc|C3D|TRC)$"}
              - type: object
                additionalProperties: false
                required: [markers]
                properties:
                  markers: {type: string, pattern: "\\.(c3d|trc|C3D|TRC)$"}
                  forces: {type: string, pattern: "\\.(mot|sto|MOT|STO)$"}
                  condition: {type: string, pattern: "^[A-Za-z0-9_]+$", description: "How the rises of this trial were asked for (normal, asymmetric, fast, weak_legs ...): recorded in the rise template's sources and the validation's rows (sts template --condition; default normal)."}
                  static:
                    oneOf:
                      - {type: string, pattern: "\\.(c3d|trc|C3D|TRC)$"}
                      - type: object
                        additionalProperties: false
                        required: [markers]
                        properties:
                          markers: {type: string, pattern: "\\.(c3d|trc|C3D|TRC)$"}
                          forces: {type: string, pattern: "\\.(mot|sto|MOT|STO)$"}
        average_trials:
          type: array
          items: {type: string}
          description: Trials that enter the segment-length and chair-force averages (default all).
        simulate_trials:
          type: array
          items: {type: string}
          description: Trials that are simulated and optimised (default all; an empty list, none).
  invdyn:
    type: object
    additionalProperties: false
    default: {}
    properties:
      true_body:
        type: boolean
        default: true
        description: >-
          For synthetic subjects (a synth entry with a true_model.json), also run the inverse
          dynamics with the TRUE body (results/invdyn_true_body/) and show it against the true
          torques in the report's cohort view (docs/synth.md, "True-body inverse dynamics");
          off for a smaller run.
  simulate:
    type: object
    additionalProperties: false
    default: {}
    properties:
      approaches:
        type: array
        items: {enum: [one, two]}
        default: [one, two]
        description: Task approaches (one x, y, phi4, eq. 5.2; two y, phi4, eq. 5.3).
      postures:
        type: array
        items: {enum: [none, inertia, moore_penrose, general]}
        default: [none, inertia, moore_penrose, general]
        description: Posture pseudo-inverses (eq. 4.31-4.33).
      controllers:
        type: array
        items: {enum: [analytic, qp]}
        default: [analytic]
        description: Controllers run for every approach and posture.
      triple_pendulum:
        type: boolean
        default: true
        description: Also run the fixed-foot (triple pendulum) variant (thesis 5.1, appendix F).
      gains:
        type: object
        additionalProperties: false
        default: {}
        description: >-
          Controller gains per task approach (docs/osc.md), passed to every `sts simulate` run
          of that approach as explicit options. The defaults are the thesis's: Table 5.1 for
          approach one, Table 5.2 for approach two, Table 5.1's task gains for the triple
          pendulum (appendix F: "identical gain matrices"; no posture control). A config
          without this block runs exactly the thesis gains.
        properties:
          one:
            type: object
            additionalProperties: false
            default: {}
            properties:
              k_task_1_s2: {type: array, items: {type: number, minimum: 0, maximum: 10000}, minItems: 3, maxItems: 3, default: [50.0, 50.0, 50.0], description: "Task position gains, the diagonal of K_t (x, y, phi4) in the task law eq. 4.19 [1/s^2] (thesis Table 5.1); --k."}
              xi_task_1_s: {type: array, items: {type: number, minimum: 0, maximum: 10000}, minItems: 3, maxItems: 3, default: [20.0, 20.0, 20.0], description: "Task velocity gains, the diagonal of Xi_t (x, y, phi4) in eq. 4.19 [1/s] (Table 5.1); --xi."}
              k_posture_1_s2: {type: number, minimum: 0, maximum: 10000, default: 100.0, description: "Posture position gain k_posture of the posture law eq. 4.30 on the foot angle phi1 [1/s^2] (Table 5.1); --k-posture."}
              xi_posture_1_s: {type: number, minimum: 0, maximum: 10000, default: 70.0, description: "Posture velocity gain xi_posture of eq. 4.30 [1/s] (Table 5.1); --xi-posture."}
              general_inverse: {type: array, items: {type: number, minimum: -100, maximum: 100}, minItems: 4, maxItems: 4, default: [1.0, -0.1, 0.1, 0.0], description: "The tuned general posture pseudo-inverse J_p^+ of eq. 4.33, used by the posture 'general' runs only; first entry 1 so that J_p J_p^+ = 1 (thesis 5.1); --general-inverse."}
          two:
            type: object
            additionalProperties: false
            default: {}
            properties:
              k_task_1_s2: {type: array, items: {type: number, minimum: 0, maximum: 10000}, minItems: 2, maxItems: 2, default: [30.0, 50.0], description: "Task position gains, the diagonal of K_t (y, phi4) in the task law eq. 4.19 [1/s^2] (thesis Table 5.2); --k."}
              xi_task_1_s: {type: array, items: {type: number, minimum: 0, maximum: 10000}, minItems: 2, maxItems: 2, default: [15.0, 20.0], description: "Task velocity gains, the diagonal of Xi_t (y, phi4) in eq. 4.19 [1/s] (Table 5.2); --xi."}
              k_posture_1_s2: {type: number, minimum: 0, maximum: 10000, default: 150.0, description: "Posture position gain k_posture of the posture law eq. 4.30 on the foot angle phi1 [1/s^2] (Table 5.2); --k-posture."}
              xi_posture_1_s: {type: number, minimum: 0, maximum: 10000, default: 140.0, description: "Posture velocity gain xi_posture of eq. 4.30 [1/s] (Table 5.2); --xi-posture."}
              general_inverse: {type: array, items: {type: number, minimum: -100, maximum: 100}, minItems: 4, maxItems: 4, default: [1.0, -0.3, 0.1, 0.0], description: "The tuned general posture pseudo-inverse J_p^+ of eq. 4.33, used by the posture 'general' runs only; first entry 1 so that J_p J_p^+ = 1 (thesis 5.2); --general-inverse."}
          triple:
            type: object
            additionalProperties: false
            default: {}
            properties:
              k_task_1_s2: {type: array, items: {type: number, minimum: 0, maximum: 10000}, minItems: 3, maxItems: 3, default: [50.0, 50.0, 50.0], description: "Task position gains, the diagonal of K_t (x, y, phi4) in the task law eq. 4.19 [1/s^2] (thesis Table 5.1); --k."}
              xi_task_1_s: {type: array, items: {type: number, minimum: 0, maximum: 10000}, minItems: 3, maxItems: 3, default: [20.0, 20.0, 20.0], description: "Task velocity gains, the diagonal of Xi_t (x, y, phi4) in eq. 4.19 [1/s] (Table 5.1); --xi."}
      qp:
        type: object
        additionalProperties: false
        default: {}
        properties:
          enabled: {type: boolean, default: true, description: "Run the QP controller (approach one, inertia posture) and its what-if."}
          what_if_knee_strength: {type: number, exclusiveMinimum: 0, maximum: 1, default: 0.15, description: "Knee strength of the what-if run as a fraction of Schultz et al.'s 160 N m per side (hip at 126 N m, ankle unbounded, so that only the knee is weakened)."}
          knee_limit_run: {type: boolean, default: true, description: "Also run the QP (approach one, inertia posture) with a lower knee-angle limit: the analytic controller has no joint limits and lets a nearly straight standing knee pass into hyperextension (docs/osc.md)."}
          knee_min_rad: {type: number, minimum: -6.283185307179586, maximum: 6.283185307179586, default: 0.0, description: "Lower limit of the knee angle phi3 - phi2 in the knee-limit run [rad] (0: straight, no hyperextension; negative allows some)."}
  baseline:
    type: object
    additionalProperties: false
    default: {}
    properties:
      enabled: {type: boolean, default: true, description: "Run the Bezier dynamic-optimisation baseline."}
  opensim:
    type: object
    additionalProperties: false
    default: {}
    properties:
      enabled: {type: boolean, default: true, description: "Export every subject (.osim) and trial (.mot, ExternalLoads .xml + .mot, inverse-dynamics .sto) under results/opensim/ (docs/opensim.md); needs no opensim package."}
      moco:
        type: object
        additionalProperties: false
        default: {}
        properties:
          enabled: {type: boolean, default: true, description: "Run OpenSim MocoTrack on each simulated trial as a peer method (results/simulate/S/T/moco.json + .parquet, method family moco); without the opensim package the JSON says skipped."}
          window_from: {type: string, default: one_inertia_analytic, description: "The simulate run (file stem) whose window Moco solves, so that both methods solve the same measured rise; it must be one of the configured runs."}
  predict:
    type: object
    additionalProperties: false
    default: {}
    description: >-
      Prediction of rises nobody measured (issue 20, docs/predict.md): the cohort's template
      (sts template), predicted people in scenarios (sts predict) and the leave-one-subject-out
      validation (sts validate-prediction), all under results/predict/.
    properties:
      enabled: {type: boolean, default: false, description: "Build the template and run the predictions and the validation (off unless a config turns it on)."}
      trials: {enum: [average, simulate, all], default: average, description: "The rises of the template: each subject's average_trials, simulate_trials or all trials."}
      chair_law_from: {type: string, pattern: "\\.json$", description: "Another run's rise template whose chair law (per N of body weight) the predictions use (sts predict --chair-law-from), for a template of rises without a chair plate (config/real_cohort.yaml); relative to the project root; run that config first."}
      real_validation: {type: string, pattern: "validation\\.json$", description: "A real cohort's validation.json (e.g. results/real_cohort/predict/validation.json from a run of config/real_cohort.yaml, relative to the project root): the report shows its held-out real subjects first in the prediction section (sts report --real-validation). The file is another run's output: run that config first."}
      validate: {type: boolean, default: true, description: "Run the leave-one-subject-out validation (validation.csv)."}
      people:
        type: object
        default: {}
        description: Predicted people by name (height, mass, chair; optional lengths and strengths).
        additionalProperties:
          type: object
          additionalProperties: false
          required: [height_m, mass_kg, chair_height_m]
          properties:
            height_m: {type: number, exclusiveMinimum: 0.5, maximum: 2.5, description: "Body height [m]."}
            mass_kg: {type: number, exclusiveMinimum: 5, maximum: 300, description: "Body mass [kg]."}
            chair_height_m: {type: number, minimum: 0.2, maximum: 1.0, description: "Seat height [m]."}
            lengths_m: {type: array, items: {type: number, exclusiveMinimum: 0, maximum: 1.5}, minItems: 4, maxItems: 4, description: "Measured link lengths foot, shank, thigh, HAT [m] (default: the template's ratios x height)."}
            strength_nm: {type: array, items: {type: number, exclusiveMinimum: 0, maximum: 1000}, minItems: 3, maxItems: 3, description: "Joint strengths per side hip, knee, ankle [N m] (default Schultz et al. 126, 160, 44)."}
      scenarios:
        type: object
        additionalProperties: false
        default: {}
        description: One prediction per grid point and person, beside the base case.
        properties:
          chair_height_m: {type: array, items: {type: number, minimum: 0.2, maximum: 1.0}, default: [], description: "Seat heights [m]."}
          strength_scale: {type: array, items: {type: array, items: {type: number, minimum: 0, maximum: 10}, minItems: 3, maxItems: 3}, default: [], description: "Strength scalings [hip, knee, ankle]."}
          added_mass_kg: {type: array, items: {type: number, minimum: 0, maximum: 200}, default: [], description: "Mass added on the trunk [kg]."}
  limits:
    type: object
    additionalProperties: false
    default: {}
    description: >-
      Per-job limits of the long stages (contact, simulate, whatif, baseline, moco), passed
      as --max-wall-s / --max-memory-gb and declared as the rules' Snakemake resources
      (runtime, mem_mb); a job beyond a limit stops with one line, exit 2 (docs/cli_errors.md,
      "Job limits").
  verdict:
    type: object
    additionalProperties: false
    default: {}
    description: >-
      Limits of the two verdicts every simulate, baseline, predict and moco run carries:
      possible (joint limits, torque per kg, COP; each relative to the reference motion
      where that motion itself passes it) and reproduces the rise (joint-angle RMS and
      worst error, head path error, stood up), with reasons; a run is plausible (green)
      only when both hold. Defaults and sources in docs/report.md, "Verdicts". Passed to
      the stages as --verdict-* options.
required: [subjects]
