name: opencap
description: >
  OpenCap's augmented marker set (the *_study markers of its marker augmenter, also
  accepted without the _study suffix): hip joint centres RHJC/LHJC, knee and ankle from
  the lateral/medial midpoints, toe joint from the toe and fifth-metatarsal markers, no
  head markers (C7 extended along the trunk). The lab's own export (no _study suffix) has
  the medial knee and ankle markers in the static trial only: there the knee and ankle
  midpoints are computed in the static pose and carried per segment (6-DOF segment
  tracking): the knee by the thigh cluster as the thigh's distal end and by the shank
  cluster as the shank's proximal end, the ankle (malleoli) by the shank cluster; the two
  knee copies separate by soft tissue (events joint_separation). The clusters hold only the markers
  that stay rigid with each other (inter-marker distance SD 0.2-1.4 mm in the sit-to-stand
  trials); the lateral knee and ankle markers move 1.2-9.7 mm against them and are left out
  (docs/real_data.md, "OpenCap lab: static-only medial markers").
segments:
  pelvis: [[r.ASIS_study, r.ASIS], [L.ASIS_study, L.ASIS], [r.PSIS_study, r.PSIS], [L.PSIS_study, L.PSIS]]
  R_thigh: [r_thigh1, r_thigh2, r_thigh3, r_thigh4, r_thigh5]
  L_thigh: [L_thigh1, L_thigh2, L_thigh3, L_thigh4, L_thigh5]
  R_shank: [r_sh1, r_sh2, r_sh3, r_sh4, r_shank_antsup]
  L_shank: [L_sh1, L_sh2, L_sh3, L_sh4, L_shank_antsup]
foot_markers: [r_calc_study, L_calc_study, r_toe_study, L_toe_study, r_5meta_study, L_5meta_study,
               r_calc, L_calc, r_toe, L_toe, r_5meta, L_5meta]
roles:
  L_hip:
    any:
      - {marker: [LHJC_study, L_HJC_study, L_HJC, LHJC]}
      - harrington:
          LASI: [L.ASIS_study, L.ASIS]
          RASI: [r.ASIS_study, r.ASIS]
          LPSI: [L.PSIS_study, L.PSIS]
          RPSI: [r.PSIS_study, r.PSIS]
    segment: pelvis
  R_hip:
    any:
      - {marker: [RHJC_study, R_HJC_study, R_HJC, RHJC]}
      - harrington:
          LASI: [L.ASIS_study, L.ASIS]
          RASI: [r.ASIS_study, r.ASIS]
          LPSI: [L.PSIS_study, L.PSIS]
          RPSI: [r.PSIS_study, r.PSIS]
    segment: pelvis
  L_knee:
    midpoint: [[L_knee_study, L_knee], [L_mknee_study, L_mknee]]
    segment: {thigh: L_thigh, shank: L_shank}
  R_knee:
    midpoint: [[r_knee_study, r_knee], [r_mknee_study, r_mknee]]
    segment: {thigh: R_thigh, shank: R_shank}
  L_ankle:
    midpoint: [[L_ankle_study, L_ankle], [L_mankle_study, L_mankle]]
    segment: L_shank
  R_ankle:
    midpoint: [[r_ankle_study, r_ankle], [r_mankle_study, r_mankle]]
    segment: R_shank
  L_toe: {midpoint: [[L_toe_study, L_toe], [L_5meta_study, L_5meta]]}
  R_toe: {midpoint: [[r_toe_study, r_toe], [r_5meta_study, r_5meta]]}
  L_heel: {marker: [L_calc_study, L_calc]}
  R_heel: {marker: [r_calc_study, r_calc]}
  head:
    any:
      - {trunk_extension: [[C7_study, C7]]}
      - {trunk_extension: [[L_shoulder_study, L_shoulder], [r_shoulder_study, r_shoulder]]}
  # arm joints (optional; the HAT's arm posture, docs/sagittal.md "Arm angles"): the
  # acromion marker, the elbow and wrist midpoints of the lateral/medial (radius/ulna) markers
  L_shoulder: {marker: [L_shoulder_study, L_Shoulder]}
  R_shoulder: {marker: [r_shoulder_study, R_Shoulder]}
  L_elbow:
    any:
      - {midpoint: [[L_lelbow_study, L_elbow_lat], [L_melbow_study, L_elbow_med]]}
      - {marker: [L_lelbow_study, L_elbow_lat]}
  R_elbow:
    any:
      - {midpoint: [[r_lelbow_study, R_elbow_lat], [r_melbow_study, R_elbow_med]]}
      - {marker: [r_lelbow_study, R_elbow_lat]}
  L_wrist: {midpoint: [[L_lwrist_study, L_wrist_radius], [L_mwrist_study, L_wrist_ulna]]}
  R_wrist: {midpoint: [[r_lwrist_study, R_wrist_radius], [r_mwrist_study, R_wrist_ulna]]}
