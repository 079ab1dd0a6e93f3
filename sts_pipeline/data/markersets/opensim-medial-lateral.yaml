name: opensim-medial-lateral
description: >
  A generic OpenSim-style lab set: knee and ankle medial/lateral markers, heel, first and
  fifth metatarsal heads, a sacral marker and two pelvis markers in the dynamic trials;
  ASIS markers only in the static trial (the hip joint centre is computed there by the
  Harrington regression and carried by the pelvis cluster); no head marker (C7 or the
  acromion midpoint extended along the trunk).
segments:
  pelvis: [V_Sacral, R_Pelvis, L_Pelvis, [R_ASIS, RASI], [L_ASIS, LASI]]
foot_markers: [R_Heel, L_Heel, R_MTP1, L_MTP1, R_MTP5, L_MTP5]
roles:
  L_hip:
    harrington: {LASI: [L_ASIS, LASI], RASI: [R_ASIS, RASI], SACR: V_Sacral}
    segment: pelvis
  R_hip:
    harrington: {LASI: [L_ASIS, LASI], RASI: [R_ASIS, RASI], SACR: V_Sacral}
    segment: pelvis
  L_knee: {midpoint: [L_Knee_Lat, L_Knee_Med]}
  R_knee: {midpoint: [R_Knee_Lat, R_Knee_Med]}
  L_ankle: {midpoint: [L_Ankle_Lat, L_Ankle_Med]}
  R_ankle: {midpoint: [R_Ankle_Lat, R_Ankle_Med]}
  L_toe: {midpoint: [L_MTP1, L_MTP5]}
  R_toe: {midpoint: [R_MTP1, R_MTP5]}
  L_heel: {marker: L_Heel}
  R_heel: {marker: R_Heel}
  head:
    any:
      - {centroid: [L_Head_Front, R_Head_Front, L_Head_Back, R_Head_Back]}
      - {trunk_extension: C7}
      - {trunk_extension: [[L_Acromion, L_Acromium], [R_Acromion, R_Acromium]]}   # both spellings in real labs
