$schema: "https://json-schema.org/draft/2020-12/schema"
description: fishbeam workflow configuration
type: object
additionalProperties: false
required: [trials, checks, frames, inverse, fluid, reduced_order, validation, bundled]
properties:
  trials: {type: string, description: path of the trial manifest}
  checks:
    type: object
    description: consistency checks between a trial's files
    additionalProperties: false
    required: [arc_length_tolerance, morphology_extent_tolerance]
    properties:
      arc_length_tolerance: {type: number, exclusiveMinimum: 0, description: "relative tolerance of the centreline's length against its s coordinate"}
      morphology_extent_tolerance: {type: number, exclusiveMinimum: 0, description: "relative tolerance of the morphology's s range against the body's length"}
  frames:
    type: object
    additionalProperties: false
    required: [head_fraction, plane, derivative_scheme, smoothing]
    properties:
      head_fraction: {type: number, exclusiveMinimum: 0, maximum: 1}
      plane: {enum: [global, per_frame]}
      derivative_scheme: {enum: [central, spline, backward]}
      smoothing: {type: number, minimum: 0}
  inverse:
    type: object
    additionalProperties: false
    required: [n_control, spline_degree, fixed_ends, solver]
    properties:
      n_control: {type: integer, minimum: 4}
      spline_degree: {type: integer, enum: [1, 3, 5]}
      fixed_ends: {type: boolean}
      solver: {enum: [linear, lm]}
  fluid:
    type: object
    additionalProperties: false
    required: [offset, offset_unit, n_segments, rings_per_segment, points_per_ring, pressure_variable, velocity_variable, chunks, control_volume]
    properties:
      offset: {type: number, minimum: 0}
      offset_unit: {enum: [cells, m]}
      control_volume:
        type: object
        additionalProperties: false
        required: [enabled, points_per_cell]
        properties:
          enabled: {type: boolean}
          points_per_cell: {type: number, exclusiveMinimum: 0}
      n_segments: {type: integer, minimum: 2}
      rings_per_segment: {type: integer, minimum: 1}
      points_per_ring: {type: integer, minimum: 6}
      pressure_variable: {type: string}
      velocity_variable: {type: string}
      chunks: {type: integer, minimum: 1}
  reduced_order:
    type: object
    additionalProperties: false
    required: [resistive_model, wavelength, normal_drag, tangential_drag]
    properties:
      resistive_model: {enum: [gray_hancock, drag, none]}
      wavelength: {type: number, exclusiveMinimum: 0}
      normal_drag: {type: number, minimum: 0}
      tangential_drag: {type: number, minimum: 0}
  validation:
    type: object
    additionalProperties: false
    required: [cantilever, swimmer, offset_study, ibamr_eel3d]
    properties:
      offset_study:
        type: object
        additionalProperties: false
        required: [cells_across, offsets_in_cells, grid_cells_across]
        properties:
          cells_across: {type: number, minimum: 2}
          offsets_in_cells: {type: array, items: {type: number, minimum: 0}, minItems: 2}
          grid_cells_across: {type: array, items: {type: number, minimum: 2}, minItems: 2}
      ibamr_eel3d:
        type: object
        additionalProperties: false
        required: [offsets, window, bars]
        properties:
          offsets: {type: array, items: {type: number, exclusiveMinimum: 0}, minItems: 1}
          window: {type: array, items: {type: number}, minItems: 2, maxItems: 2}
          bars: {type: object, additionalProperties: {type: number, exclusiveMinimum: 0}}
      cantilever:
        type: object
        additionalProperties: false
        required: [n, refinement, time_step]
        properties:
          n: {type: integer, minimum: 3}
          refinement: {type: array, items: {type: integer, minimum: 3}, minItems: 3}
          time_step: {type: number, exclusiveMinimum: 0}
      swimmer:
        type: object
        additionalProperties: false
        properties:
          length: {type: number, exclusiveMinimum: 0}
          n_nodes: {type: integer, minimum: 12}
          max_width: {type: number, exclusiveMinimum: 0}
          max_height: {type: number, exclusiveMinimum: 0}
          density: {type: number, exclusiveMinimum: 0}
          youngs_modulus: {type: number, exclusiveMinimum: 0}
          frequency: {type: number, exclusiveMinimum: 0}
          force_x: {type: number}
          force_y: {type: number}
          muscle_amplitude: {type: number}
          spinup_cycles: {type: integer, minimum: 0}
          spinup_steps_per_cycle: {type: integer, minimum: 4}
          steps_per_cycle: {type: integer, minimum: 20}
          derivative_scheme: {enum: [central, spline, backward]}
  bundled:
    type: object
    additionalProperties: false
    required: [larva]
    properties:
      larva:
        type: object
        additionalProperties: false
        properties:
          samples_per_cycle: {type: integer, minimum: 20}
          cycles: {type: number, exclusiveMinimum: 0.5}
          dumps_per_cycle: {type: integer, minimum: 4}
          cells_across: {type: number, minimum: 2}
