name: opencap
description: >
  OpenCap's augmented marker set (the *_study markers of its marker augmenter, also
  accepted without the _study suffix): hip joint centres RHJC/LHJC, knee and ankle from
  the lateral/medial midpoints, toe joint from the toe and fifth-metatarsal markers, no
  head markers (C7 extended along the trunk).
segments:
  pelvis: [[r.ASIS_study, r.ASIS], [L.ASIS_study, L.ASIS], [r.PSIS_study, r.PSIS], [L.PSIS_study, L.PSIS]]
foot_markers: [r_calc_study, L_calc_study, r_toe_study, L_toe_study, r_5meta_study, L_5meta_study]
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
  L_knee: {midpoint: [[L_knee_study, L_knee], [L_mknee_study, L_mknee]]}
  R_knee: {midpoint: [[r_knee_study, r_knee], [r_mknee_study, r_mknee]]}
  L_ankle: {midpoint: [[L_ankle_study, L_ankle], [L_mankle_study, L_mankle]]}
  R_ankle: {midpoint: [[r_ankle_study, r_ankle], [r_mankle_study, r_mankle]]}
  L_toe: {midpoint: [[L_toe_study, L_toe], [L_5meta_study, L_5meta]]}
  R_toe: {midpoint: [[r_toe_study, r_toe], [r_5meta_study, r_5meta]]}
  L_heel: {marker: [L_calc_study, L_calc]}
  R_heel: {marker: [r_calc_study, r_calc]}
  head:
    any:
      - {trunk_extension: [[C7_study, C7]]}
      - {trunk_extension: [[L_shoulder_study, L_shoulder], [r_shoulder_study, r_shoulder]]}
