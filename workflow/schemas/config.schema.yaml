$schema: "https://json-schema.org/draft/2020-12/schema"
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
        trials: {type: integer, minimum: 1, maximum: 50, description: "Number of trials."}
        seed: {type: integer, minimum: 0, maximum: 4294967295, description: "Seed of the random generator (same seed, same bytes)."}
        out: {type: string, description: "Output folder relative to raw_dir."}
        layout:
          enum: [plug-in-gait, opensim]
          default: plug-in-gait
          description: >-
            Recording layout: Plug-in Gait c3d files, or a generic OpenSim lab (trc in m with
            medial/lateral markers, one ground_force<k> set per foot in a .mot, a static.trc).
        motion:
          enum: [designed, real]
          default: designed
          description: >-
            The rises' motion: designed by hand with the physics constraints (docs/synth.md,
            "Motion design"), or fitted to the real rises' phase durations, trunk flexion and
            link-angle curves (sts_pipeline/synth/real_rises.json) under the same constraints;
            a subject without a fitted rise keeps its designed one.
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
        chair_on_foot_plates:
          description: >-
            Whether the chair stands on (or the seat load otherwise reaches) the foot plates:
            then the bottom-up torques while seated are invalid and not reported (sts invdyn
            --chair-on-foot-plates). auto = detected: the plates carry >= 0.9 body weight
            (median while seated) or their COP lies >= 5 cm behind the heel (docs/model.md,
            "Which route is reported and why").
          oneOf:
            - {const: auto}
            - {type: boolean}
          default: auto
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
  ingest:
    type: object
    additionalProperties: false
    default: {}
    properties:
      max_gap_s: {type: number, minimum: 0, maximum: 1, default: 0.1, description: "Longest marker gap filled by cubic interpolation [s]."}
      cop_min_force_N: {type: number, minimum: 0, maximum: 1000, default: 20.0, description: "Vertical force below which the COP is undefined (NaN) [N]."}
  sagittal:
    type: object
    additionalProperties: false
    default: {}
    properties:
      seat_off_threshold_bw:
        type: number
        exclusiveMinimum: 0
        maximum: 0.5
        default: 0.02
        description: Chair vertical force, as a fraction of body weight, below which the buttocks have left the seat.
      kinematic_seat_off:
        type: string
        enum: [com_velocity, hip_velocity]
        default: com_velocity
        description: >-
          Seat-off rule without a chair plate: com_velocity (the peak forward velocity of the
          body's centre of mass) or hip_velocity (the hip's vertical velocity above 10 % of its
          peak; early on a soft seat). docs/sagittal.md.
      mass_check_pct:
        type: number
        exclusiveMinimum: 0
        maximum: 100
        default: 5.0
        description: >-
          Warn when the body mass the plates imply in quiet standing differs from mass_kg by
          more than this [%].
  kinematics:
    type: object
    additionalProperties: false
    default: {}
    properties:
      lowpass_hz:
        type: number
        minimum: 0
        maximum: 100
        default: 3.5
        description: >-
          Cut-off of the zero-lag 4th-order Butterworth applied to the link angles before the
          contact, invdyn and simulate stages differentiate them [Hz]; one value for all so that
          simulated and inverse-dynamics torques share one bandwidth. 0 uses the thesis's
          unsmoothed quintic splines (3.2.2), whose accelerations are dominated by marker noise.
  contact:
    type: object
    additionalProperties: false
    default: {}
    properties:
      eta_seated: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1, default: 0.5, description: "Displacement ratio assigned to quiet sitting (docs/contracts.md)."}
      starts: {type: integer, minimum: 1, maximum: 100, default: 8, description: "Deterministic starts of the Gaussian least-squares fit."}
  invdyn:
    type: object
    additionalProperties: false
    default: {}
    properties:
      chair_point:
        enum: [cop, model]
        default: cop
        description: >-
          Where the measured chair force acts in inverse dynamics: cop = at the chair plate's
          measured COP on the seat (a couple on the thigh besides the force at the model
          points; the nearest defined COP where the plate's COP is undefined), model = at the
          model's fixed thigh points P_x, P_y (thesis eq. 3.2). The modelled force always acts
          at P_x, P_y. docs/contact.md, "Where the measured chair force acts".
      route_gap_Nm:
        type: number
        exclusiveMinimum: 0
        maximum: 1000
        default: 10.0
        description: >-
          Flag RMS(bottom-up - top-down) per joint after seat-off over this [N m per side] or
          over route_gap_fraction x the joint's peak reported torque, whichever is smaller
          (sts invdyn --route-gap-nm; docs/model.md, "Which route is reported and why").
      route_gap_fraction:
        type: number
        exclusiveMinimum: 0
        maximum: 1
        default: 0.2
        description: >-
          The relative route-gap threshold: a fraction of the joint's peak |reported torque|
          after seat-off (sts invdyn --route-gap-fraction).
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
      t_end_s: {type: number, exclusiveMinimum: 0, maximum: 60, default: 7.0, description: "Simulated time, capped at the trial's length [s]."}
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
      phi1_des_rad:
        type: [number, "null"]
        minimum: -3.141592653589793
        maximum: 3.141592653589793
        default: null
        description: >-
          Posture target: the foot angle phi1 [rad] that the posture law (eq. 4.30) drives to,
          for every run; null (default) takes phi1 at the last sample of each run's simulated
          window, the standing foot angle (thesis 5.1); --phi1-des-rad.
      qp:
        type: object
        additionalProperties: false
        default: {}
        properties:
          enabled: {type: boolean, default: true, description: "Run the QP controller (approach one, inertia posture) and its what-if."}
          control_rate_hz: {type: number, minimum: 1, maximum: 10000, default: 1000, description: "Zero-order-hold control rate [Hz]."}
          backend: {enum: [clarabel, cvxpy], default: clarabel, description: "How the QP runs solve each control step (--qp-backend): clarabel = closed-form KKT when no bound is active, else Clarabel's own API with in-place data updates; cvxpy = the cvxpy definition of the same problem (same result, ~30x slower; docs/osc.md)."}
          what_if_knee_strength: {type: number, exclusiveMinimum: 0, maximum: 1, default: 0.15, description: "Knee strength of the what-if run as a fraction of Schultz et al.'s 160 N m per side (hip at 126 N m, ankle unbounded, so that only the knee is weakened)."}
          knee_limit_run: {type: boolean, default: true, description: "Also run the QP (approach one, inertia posture) with a lower knee-angle limit: the analytic controller has no joint limits and lets a nearly straight standing knee pass into hyperextension (docs/osc.md)."}
          knee_strength_sweep:
            type: array
            items: {type: number, exclusiveMinimum: 0, maximum: 1}
            default: [0.05, 0.1, 0.15, 0.2, 0.25, 0.3, 0.35, 0.4, 0.45, 0.5]
            description: >-
              Knee strengths (fractions of Schultz et al.'s 160 N m per side; hip at 126 N m,
              ankle free) of the what-if sweep, one QP run each per simulated trial (`sts
              whatif`, results/whatif/{subject}/{trial}_knee.parquet: head lag, peak knee
              torque, whether the model still stands); the report plots the curve. Empty: no
              sweep.
          knee_min_rad: {type: number, minimum: -6.283185307179586, maximum: 6.283185307179586, default: 0.0, description: "Lower limit of the knee angle phi3 - phi2 in the knee-limit run [rad] (0: straight, no hyperextension; negative allows some)."}
  baseline:
    type: object
    additionalProperties: false
    default: {}
    properties:
      enabled: {type: boolean, default: true, description: "Run the Bezier dynamic-optimisation baseline."}
      max_iterations: {type: integer, minimum: 1, maximum: 50, default: 6, description: "Degree-elevation iterations."}
      init: {enum: [thesis, measured], default: thesis, description: "Initial Bezier curves (fig. 6.2 or approximated to the measurement, fig. 6.8)."}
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
          mesh_interval_s: {type: number, minimum: 0.005, maximum: 1, default: 0.04, description: "Moco mesh interval [s] (Hermite-Simpson)."}
          tolerance: {type: number, minimum: 1.0e-8, maximum: 0.1, default: 1.0e-4, description: "Ipopt optimality and constraint tolerance (MocoTrack's own 1e-2 leaves torques off by up to ~100 N m; docs/opensim.md)."}
          tracking_weight: {type: number, minimum: 0, maximum: 1000000, default: 10.0, description: "Global states-tracking weight."}
          effort_weight: {type: number, minimum: 0, maximum: 1000000, default: 1.0e-3, description: "Control-effort weight."}
      check: {enum: [auto, "on", "off"], default: auto, description: "Run OpenSim's InverseDynamicsTool on each exported trial against sts invdyn: auto = when the opensim package is installed (else the check JSON says skipped, with the reason), on = fail without it, off = no check JSON."}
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
      all_rises: {type: boolean, default: false, description: "Every complete rise of each trial (sts template / validate-prediction --all-rises), not only the selected one: the real cohort's trials hold five rises each."}
      scaling: {enum: [auto, none, height, leg], default: auto, description: "What the head position is divided by; auto: the smallest leave-one-out head-path error."}
      degree: {type: integer, minimum: 2, maximum: 12, default: 5, description: "Bezier degree per phase."}
      chair_fit: {enum: [seat_off, start], default: seat_off, description: "How predictions fit the chair (sts template and sts validate-prediction --chair-fit): seat_off, the seated and the seat-off postures (thighs on the seat, the trunk leaning to keep the template's centre of mass over the feet); start, the seated posture only, blended into the template over the rise. docs/predict.md, Chair fit."}
      durations: {enum: [median, linear, subject_linear, theil_sen], default: median, description: "Phase-duration model of the template (sts template and sts validate-prediction --durations): median over subjects, least squares over rises or subjects in chair height / leg length, or Theil-Sen. docs/predict.md."}
      group_by: {enum: [subject, trial], default: subject, description: "What the validation holds out (trial: a cohort of one subject, its trials standing in for subjects)."}
      validate: {type: boolean, default: true, description: "Run the leave-one-subject-out validation (validation.csv)."}
      controller: {enum: [analytic, qp], default: analytic, description: "Controller of the predictions: analytic OSC (triple pendulum, fast) or the QP with the strengths as torque bounds and the balance constraint (approach one)."}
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
    properties:
      wall_s: {type: number, minimum: 0, maximum: 604800, default: 7200, description: "Wall-clock limit of one job [s]; 0: none."}
      memory_gb: {type: number, minimum: 0, maximum: 1024, default: 8, description: "Resident-memory limit of one job [GB]; 0: none."}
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
    properties:
      knee_min_rad: {type: number, minimum: -1.6, maximum: 1.6, default: -0.0872665, description: "Knee flexion (phi3 - phi2) below this is hyperextension beyond normal [rad] (default -5 deg)."}
      hip_min_rad: {type: number, minimum: -1.6, maximum: 1.6, default: -0.3490659, description: "Hip flexion (phi3 - phi4, thigh to the hip-head line) below this is extension beyond the normal range [rad] (default -20 deg)."}
      torque_max_Nm_per_kg: {type: number, exclusiveMinimum: 0, maximum: 50, default: 4.0, description: "Per-side joint torque bound per kg of body mass [N m/kg] (default 4: the strongest Schultz et al. joint, 183 N m knee extension, over the thesis subject's 48 kg is 3.8)."}
      cop_outside_max_fraction: {type: number, minimum: 0, maximum: 1, default: 0.1, description: "Largest fraction of the loaded samples on which the COP of the simulated ground reaction may lie off the foot beyond the fraction of the run's reference motion (the measured motion through the same model and chair-force law) [1]."}
      cop_min_load_bw: {type: number, minimum: 0, maximum: 1, default: 0.25, description: "A sample is loaded (its COP judged) when the feet carry this fraction of body weight [1]."}
      heel_behind_ankle_m: {type: number, minimum: 0, maximum: 0.3, default: 0.05, description: "The heel's distance behind the ankle: the back of the foot support [m]."}
      toes_ahead_m: {type: number, minimum: 0, maximum: 0.3, default: 0.05, description: "The toes' reach ahead of the toe joint: the front of the foot support [m]."}
      angle_margin_rad: {type: number, minimum: 0, maximum: 0.8, default: 0.0872665, description: "Possible: where the reference's own least knee or hip flexion is below its limit, the limit is that least flexion minus this margin [rad] (default 5 deg: the trial-to-trial error of sagittal joint angles, McGinley et al. 2009)."}
      torque_margin_fraction: {type: number, minimum: 0, maximum: 10, default: 0.1, description: "Possible: where the reference motion's own peak torque of a joint (inverse dynamics, same model and chair-force law) is beyond the bound per kg, the bound is that peak times 1 + this [1]."}
      joint_angle_rms_max_rad: {type: number, exclusiveMinimum: 0, maximum: 3.2, default: 0.0872665, description: "Reproduces: largest joint-angle RMS error (ankle, knee, hip) [rad] (default 5 deg: McGinley et al. 2009, errors above 5 deg are of concern)."}
      joint_angle_err_max_rad: {type: number, exclusiveMinimum: 0, maximum: 3.2, default: 0.1745329, description: "Reproduces: largest worst-instant joint-angle error [rad] (default 10 deg, docs/report.md)."}
      head_drift_max_m: {type: number, exclusiveMinimum: 0, maximum: 2, default: 0.15, description: "Reproduces: largest head position error [m] (the thesis accepts 9 cm of x deviation for approach two)."}
required: [subjects]
