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
    description: Time averages and flow curves, mean-field fit and flow-state diagram, strain-rate distributions (paper Figs. 1-3).
    type: object
    additionalProperties: false
    default: {}
    properties:
      transient_strain:
        description: Strain discarded at the start of each run before averaging.
        type: number
        minimum: 0
        default: 1.0
      weighting:
        description: Weights of the samples in every average and PDF; time (each sample weighted by its time interval, true time averages) or sample (equal weights, a strain average when samples are equally spaced in strain).
        enum: [time, sample]
        default: time
      block_tau_factor:
        description: Block length of the block-averaged errors and of the block bootstrap, in units of the integrated autocorrelation time tau_int of the series.
        type: number
        minimum: 2
        maximum: 100
        default: 5.0
      min_blocks:
        description: A run with fewer blocks after the transient is flagged (too few samples) and left out of the mean-field fit.
        type: integer
        minimum: 2
        maximum: 1000
        default: 5
      thickening_sigma_min:
        description: Lowest stress sigma/sigma0 of the thickening branch on which beta of eta_r ~ sigma^beta is fitted (the paper's thickening window starts at 0.3).
        type: number
        exclusiveMinimum: 0
        default: 0.3
      thickening_sigma_max:
        description: Highest stress sigma/sigma0 of the thickening branch (the paper's window ends at 10).
        type: number
        exclusiveMinimum: 0
        default: 10.0
      thickening_mode:
        description: Branch selection within the stress window; rising (from the lowest eta_r to the highest eta_r after it, skipping shear thinning and a plateau) or range (every flowing point in the window).
        enum: [rising, range]
        default: rising
      dst_sigmas:
        description: DST verdict of a packing fraction when beta + dst_sigmas * beta_err >= 1 (beta >= 1 within errors).
        type: number
        minimum: 0
        maximum: 10
        default: 2.0
      fit_error_scaling:
        description: Parameter errors of the mean-field fit; birge (scaled by sqrt(chi2_reduced) when above 1) or absolute (the eta_r errors taken as exact standard errors).
        enum: [birge, absolute]
        default: birge
      fit_on_failure:
        description: When the mean-field fit is impossible (fewer flowing points than parameters, all jammed, degenerate); note (write meanfield.nc with NaN parameters and the reason) or error (the rule fails with the reason).
        enum: [note, error]
        default: note
      paper_sigma_star:
        description: The paper's onset stress sigma*/sigma0 of the frictional fraction f = exp(-sigma*/sigma), shown beside the fit.
        type: number
        exclusiveMinimum: 0
        default: 0.78
      paper_alpha_0:
        description: The paper's frictionless viscosity prefactor alpha^0.
        type: number
        exclusiveMinimum: 0
        default: 0.102
      paper_alpha_mu:
        description: The paper's frictional viscosity prefactor alpha^mu.
        type: number
        exclusiveMinimum: 0
        default: 0.173
      pdf_phi:
        description: Packing fractions of the strain-rate PDF figure (the paper uses 0.77 and 0.80); each must be on the simulate.phi grid unless pdf_phi_fallback is nearest.
        type: array
        minItems: 1
        items: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 0.9}
        default: [0.77, 0.8]
      pdf_phi_fallback:
        description: A pdf_phi value not on the grid; nearest (use the closest simulated phi, stated in the log and the figure) or error (the figure rule fails naming the value and the grid).
        enum: [nearest, error]
        default: nearest
      pdf_bins:
        description: Number of equal bins of the strain-rate PDFs over [-pdf_range, pdf_range].
        type: integer
        minimum: 2
        maximum: 1000
        default: 40
      pdf_range:
        description: Half-width of the PDF bins in units of the standard deviation of the shear rate.
        type: number
        exclusiveMinimum: 0
        maximum: 100
        default: 5.0
      pdf_min_samples:
        description: A run with fewer samples after the transient gets no PDF (flagged).
        type: integer
        minimum: 3
        default: 20
      bootstrap_samples:
        description: Block-bootstrap replicates for the errors of skewness and excess kurtosis.
        type: integer
        minimum: 10
        maximum: 100000
        default: 1000
      bootstrap_seed:
        description: Seed of the block bootstrap (state point j in (phi, sigma) order uses seed + j).
        type: integer
        minimum: 0
        default: 1
