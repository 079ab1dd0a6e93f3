$schema: "https://json-schema.org/draft/2020-12/schema"
description: >
  A marker-set map: which of a lab's markers play which role (docs/real_data.md,
  "Marker-set maps").
type: object
additionalProperties: false
required: [name, roles]
properties:
  name: {type: string, description: the map's name (shown in messages)}
  description: {type: string}
  segments:
    description: tracking-marker clusters (>= 3 markers) that carry static-pose points
    type: object
    additionalProperties:
      type: array
      minItems: 3
      items: {$ref: "#/$defs/names"}
  foot_markers:
    description: markers that touch the floor (floor height when there is no foot plate)
    type: array
    items: {type: string}
  roles:
    type: object
    additionalProperties: false
    required: [L_hip, R_hip, L_knee, R_knee, L_ankle, R_ankle, L_toe, R_toe, head]
    patternProperties:
      "^([LR]_(hip|knee|ankle|toe|heel|shoulder|elbow|wrist)|head)$": {$ref: "#/$defs/role"}
$defs:
  names:
    description: a marker name, or a list of alternatives (the first present is used)
    oneOf:
      - {type: string}
      - {type: array, minItems: 1, items: {type: string}}
  role:
    allOf:
      - {$ref: "#/$defs/source"}
    properties:
      segment:
        description: >
          the cluster carrying the point from the static pose (a name under segments), or,
          per link of the model that ends at the point, the cluster carrying that link's copy
          ({thigh: L_thigh, shank: L_shank} for a knee; docs/real_data.md "Writing a map")
        oneOf:
          - {type: string}
          - type: object
            minProperties: 1
            propertyNames: {enum: [foot, shank, thigh, trunk]}
            additionalProperties: {type: string}
      prefer_static: {type: boolean, default: false}
  source:
    type: object
    minProperties: 1
    properties:
      marker: {$ref: "#/$defs/names"}
      hedo: {$ref: "#/$defs/names"}
      midpoint: {type: array, minItems: 2, maxItems: 2, items: {$ref: "#/$defs/names"}}
      centroid: {type: array, minItems: 2, items: {$ref: "#/$defs/names"}}
      trunk_extension:
        description: a marker, or a list of markers (each a name or alternatives) averaged
        anyOf:
          - {type: string}
          - {type: array, minItems: 1, items: {$ref: "#/$defs/names"}}
      harrington:
        type: object
        additionalProperties: false
        required: [LASI, RASI]
        properties:
          LASI: {$ref: "#/$defs/names"}
          RASI: {$ref: "#/$defs/names"}
          LPSI: {$ref: "#/$defs/names"}
          RPSI: {$ref: "#/$defs/names"}
          SACR: {$ref: "#/$defs/names"}
        oneOf:
          - {required: [LPSI, RPSI]}
          - {required: [SACR]}
      medial_shift:
        type: object
        additionalProperties: false
        required: [marker]
        properties:
          marker: {$ref: "#/$defs/names"}
          joint: {enum: [knee, ankle]}
      any:
        type: array
        minItems: 1
        items: {$ref: "#/$defs/source"}
      segment: true
      prefer_static: true
    additionalProperties: false
