$schema: "https://json-schema.org/draft/2020-12/schema"
description: one row of the trial manifest (config/trials.tsv)
type: object
required: [trial, kinematics, morphology, fluid_source, dumps, fluid_density, viscosity, cfd_length_unit, cfd_time_unit, cfd_mass_unit]
properties:
  trial: {type: string, pattern: "^[A-Za-z0-9_-]+$"}
  kinematics: {type: string, minLength: 1}
  morphology: {type: string, minLength: 1}
  fluid_source: {enum: [ibamr, precomputed, rft, ebt]}
  dumps: {type: [string, "null"]}
  fluid_forces: {type: [string, "null"]}
  fluid_density: {type: number, exclusiveMinimum: 0}
  viscosity: {type: number, exclusiveMinimum: 0}
  cfd_length_unit: {type: number, exclusiveMinimum: 0}
  cfd_time_unit: {type: number, exclusiveMinimum: 0}
  cfd_mass_unit: {type: number, exclusiveMinimum: 0}
  nondimensional: {type: [boolean, "null"]}
  control_volume: {type: [boolean, "null"]}
  cfd_body_volume: {type: [number, "null"], exclusiveMinimum: 0}
