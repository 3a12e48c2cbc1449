$schema: "https://json-schema.org/draft/2020-12/schema"
description: >-
  Configuration of the forcespace workflow. Units: lengths in a (small radius), stresses in
  sigma0 = F0/(6 pi a^2), strain dimensionless, heights in h* = h / (F0 sigma/sigma0).
type: object
additionalProperties: false
properties:
  simulate:
    description: Stress-controlled 2D suspension simulations, one per (phi, sigma) pair.
    type: object
    additionalProperties: false
    default: {}
    properties:
      phi:
        description: Area fractions of the grid (bidisperse, radii a and 1.4a, equal area fractions).
        type: array
        minItems: 1
        items: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 0.9}
        default: [0.76, 0.78, 0.8]
      sigma:
        description: Imposed shear stresses sigma/sigma0 of the grid.
        type: array
        minItems: 1
        items: {type: number, exclusiveMinimum: 0}
        default: [0.5, 2, 10]
      n_particles:
        description: Number of particles N (the paper uses 2000).
        type: integer
        minimum: 4
        default: 500
      strain:
        description: Total strain of each run, transient included.
        type: number
        exclusiveMinimum: 0
        default: 4.0
      transient_strain:
        description: Strain before the first snapshot is stored (time series start at 0).
        type: number
        minimum: 0
        default: 1.0
      sample_interval:
        description: Strain between time-series samples.
        type: number
        exclusiveMinimum: 0
        default: 0.01
      snapshot_interval:
        description: Strain between stored snapshots (positions and forces).
        type: number
        exclusiveMinimum: 0
        default: 0.25
      seed:
        description: Seed of the random initial configuration.
        type: integer
        minimum: 0
        default: 1
      max_wall_minutes:
        description: Wall-time budget of one run; a run that reaches it stops cleanly (flagged jammed if its shear rate collapsed).
        type: number
        exclusiveMinimum: 0
        default: 20
      mem_mb:
        description: Memory requested per simulation job (scheduler resource).
        type: integer
        minimum: 100
        default: 2000
      runtime_minutes:
        description: Run time requested per simulation job (scheduler resource).
        type: integer
        minimum: 1
        default: 60
  rheology:
    description: Time averages and flow curves.
    type: object
    additionalProperties: false
    default: {}
    properties:
      transient_strain:
        description: Strain discarded at the start of each run before averaging.
        type: number
        minimum: 0
        default: 1.0
