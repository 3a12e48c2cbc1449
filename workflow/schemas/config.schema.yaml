$schema: "https://json-schema.org/draft/2020-12/schema"
description: >-
  Configuration of the forcespace workflow. Units: lengths in a (small radius), stresses in
  sigma0 = F0/(6 pi a^2), strain dimensionless, heights in h* = h / (F0 sigma/sigma0).
type: object
additionalProperties: false
properties:
  workdir:
    description: >-
      Working directory of the run, where results/ (and Snakemake's .snakemake/) are written: "."
      is where snakemake starts, any other path is relative to the workflow's folder (the
      Snakefile's). A test or sweep config names its own, so that it never writes into the default
      run's results/ (sweeps/smoke.yaml: .test/smoke). Snakemake's --directory overrides it.
    type: string
    minLength: 1
    default: "."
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
      segment_strain:
        description: >-
          Strain length of one simulation job: a run is made in segments of this strain (the last
          one ends at strain), each continuing from the previous one's kept end state, so that
          raising strain adds segments to the finished runs instead of rerunning them, and the
          joined segments equal one run to the total strain value for value (docs/design.md
          "Strain segments"). Changing it reruns every simulation; a tuned contact_stiffness aims at
          the whole production unless overlap_production_strain is set, so there raising strain
          reruns the runs too.
        type: number
        exclusiveMinimum: 0
        default: 2.0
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
      start:
        description: >-
          Initial state of each run; random (a random configuration from the seed) or step_up (the
          state of the next lower flowing stress of the grid at the same phi and seed after its
          first segment, strain segment_strain: the highest lower stress whose segment 0 did not
          jam, random when none did; a Snakemake dependency on those segments, so the stresses of a
          phi start in order, and a raised strain moves no start; sim.nc records the end state as
          initial_file and the command as --initial).
        type: string
        enum: [random, step_up]
        default: random
      max_wall_minutes:
        description: "Wall-time safety net of one run (not a cost setting: set the cost through strain, n_particles and the grid). A run that reaches it stops cleanly, says so loudly in its log and is flagged truncated (never jammed: jammed means the shear rate collapsed); downstream stages use the strain it has. A run control, not a rerun trigger: changing it reruns no simulation (delete a truncated run to rerun it with a larger budget)."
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
      checkpoint_minutes:
        description: Wall time between checkpoints of a run (the rule resumes from its checkpoint after a kill). A run control, not a rerun trigger; changing it reruns no simulation.
        type: number
        exclusiveMinimum: 0
        default: 3
      method:
        description: >-
          Time stepping: ab2 (second-order Adams-Bashforth positions with backward-Euler
          tangential contact springs), implicit (the same with Euler positions), heun (explicit
          predictor-corrector) or euler (explicit, LF_DEM's scheme).
        type: string
        enum: [ab2, implicit, heun, euler]
        default: ab2
      disp_max:
        description: Largest displacement (a) per step of a particle relative to the flow, of a sliding contact and of the flow over a gap.
        type: number
        exclusiveMinimum: 0
        maximum: 0.1
        default: 0.02
      tau_fraction:
        description: >-
          The explicit normal springs' step bound at every state point, dt <= tau_fraction tau_n
          (tau_n the stiffest contact's relaxation time); null is the method's own (0.5 for ab2,
          1 otherwise). Unset, it is no rerun trigger: the runs made before the key existed stay.
        type: [number, "null"]
        exclusiveMinimum: 0
        maximum: 2
        default: null
      near_jamming:
        description: >-
          The state points run at a step bound of their own, the step near jamming (its long-run
          bias against the default is benchmarks/step_bias.py's; docs/jam_protocol.md "The step
          near jamming"). A listed state's segments take near_jamming.tau_fraction instead of
          simulate.tau_fraction; the others are unchanged.
        type: object
        additionalProperties: false
        default: {}
        properties:
          tau_fraction:
            description: The step bound dt <= tau_fraction tau_n of the listed states (null is simulate.tau_fraction).
            type: [number, "null"]
            exclusiveMinimum: 0
            maximum: 2
            default: null
          states:
            description: The (phi, sigma) state points near jamming; one off the grid runs no job (a layer may run part of the grid).
            type: array
            items:
              type: object
              additionalProperties: false
              required: [phi, sigma]
              properties:
                phi: {description: Packing fraction of the state point., type: number}
                sigma: {description: Stress sigma/sigma0 of the state point., type: number}
            default: []
      solver:
        description: Sparse solver backend (auto = CHOLMOD when scikit-sparse imports, else SuperLU).
        type: string
        enum: [auto, cholmod, superlu]
        default: auto
      lubrication_model:
        description: Lubrication modes, tangential (squeeze + shear/pump, LF_DEM's) or normal (squeeze only).
        type: string
        enum: [tangential, normal]
        default: tangential
      repulsion_scaled:
        description: Repulsion amplitude F0 a_i a_j/(a_i+a_j) as LF_DEM (true) or the paper's unscaled F0 (false).
        type: boolean
        default: true
      jam_viscosity:
        description: A run stops flagged jammed when its mean eta_r over the last jam window (2000 steps) exceeds this.
        type: number
        exclusiveMinimum: 1
        default: 100000
      contact_stiffness:
        description: >-
          Normal spring constant of the contacts; scaled with the imposed stress, kn = kn_per_sigma
          sigma/sigma0 (overlaps independent of the stress), fixed, kn = kn at every stress (LF_DEM
          offers both; docs/contact_model.md compares them at phi = 0.80), or tuned (the paper's
          rule): from kn_per_sigma sigma/sigma0, kn adapts during the transient so that the
          production's largest overlap approaches overlap_target, and is frozen for the production
          strain (docs/contact_model.md "The tuned rule"; sim.nc and flowcurve.nc record the kn and
          the production's largest and mean overlap), or lfdem (LF_DEM's own rule, for comparison:
          kn adapts for the whole run so that an exponential average of the largest overlap
          approaches overlap_target; docs/jam_protocol.md).
        type: string
        enum: [scaled, fixed, tuned, lfdem]
        default: scaled
      kn_per_sigma:
        description: Normal spring constant per unit imposed stress (F0/a), used when contact_stiffness is scaled, and the value the tuned rule starts from.
        type: number
        exclusiveMinimum: 0
        default: 200.0
      overlap_target:
        description: >-
          The production's largest overlap (a) the tuned rule aims at (the paper keeps overlaps
          below 0.03 a); with the tuned rule it must lie below max_overlap, checked before any output
          is written.
        type: number
        exclusiveMinimum: 0
        default: 0.03
      overlap_production_strain:
        description: >-
          The production strain the tuned rule's target refers to: kn is tuned so that the largest
          overlap over this much strain stays below overlap_target (the extreme of more blocks lies
          higher). null is the run's own production, strain - transient_strain; a number makes the
          tuned kn independent of strain, so that raising strain extends the tuned runs instead of
          rerunning them (docs/design.md "Strain segments").
        type: [number, "null"]
        exclusiveMinimum: 0
        default: null
      overlap_tolerance:
        description: >-
          A run whose production largest overlap exceeds (1 + overlap_tolerance) overlap_target is
          flagged (sim.nc overlap_above_target, flowcurve.nc status bit 16), whatever its stiffness
          rule; it stays flowing.
        type: number
        minimum: 0
        default: 0.2
      kn:
        description: Normal spring constant (F0/a) at every stress, used when contact_stiffness is fixed.
        type: number
        exclusiveMinimum: 0
        default: 10000.0
      kt_ratio:
        description: Tangential spring constant kt = kt_ratio kn (the paper uses 0.5).
        type: number
        minimum: 0
        default: 0.5
      mu:
        description: Coulomb friction coefficient of the contacts (the paper uses 1).
        type: number
        minimum: 0
        default: 1.0
      max_overlap:
        description: >-
          A run fails when any overlap exceeds this (a). With soft contacts it is a limit of the
          model, not a numerical blow-up (the paper keeps overlaps below 0.03 a); sim.nc records the
          largest and the mean overlap of every sample.
        type: number
        exclusiveMinimum: 0
        default: 0.1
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
        description: Weights of the samples in the flow-curve averages; time (each sample weighted by the time it stands for, 1/shear rate when samples are equally spaced in strain; true time averages) or sample (equal weights, a strain average when samples are equally spaced in strain).
        enum: [time, sample]
        default: time
      block_tau_factor:
        description: Block length of the block-averaged errors and of the block bootstrap, in units of the integrated autocorrelation time tau_int of the series.
        type: number
        minimum: 2
        maximum: 100
        default: 5.0
      min_blocks:
        description: A run with fewer blocks after the transient is flagged (too few samples) and left out of the mean-field fit. With n blocks the error itself is uncertain by 1/sqrt(2 (n - 1)) (50 % at 3 blocks).
        type: integer
        minimum: 2
        maximum: 1000
        default: 3
      thickening_sigma_min:
        description: Lower end of the one declared stress window of beta (eta_r ~ sigma^beta), on our own axis sigma/sigma0, the same for every level and seed; a stress of the grid. A level is fitted only when it has a flowing point at both ends and every point between flows (else its beta is flagged, not refitted on another window); every point of the window enters the fit, its error Birge-scaled.
        type: number
        exclusiveMinimum: 0
        default: 0.5
      thickening_sigma_max:
        description: Upper end of beta's stress window, sigma/sigma0 on our own axis (a stress of the grid; the default grid's top). A window of two grid stresses gives a beta without chi2, flagged.
        type: number
        exclusiveMinimum: 0
        default: 10.0
      dst_sigmas:
        description: A flowing state point is DST (Fig. 2, flow_state) when its own local slope d ln eta_r / d ln sigma + dst_sigmas * its error >= 1; a level's dst_verdict uses beta the same way.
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
      pdf_weighting:
        description: Weights of the samples in the strain-rate PDFs and their moments; sample (the recorded samples, as one histograms a simulator's output rows, written every fixed strain interval) or time (each sample weighted by the time it stands for).
        enum: [sample, time]
        default: sample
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
  tiling:
    description: Force tilings with body forces on the periodic weighted Delaunay network (paper Sec. III, Fig. 4).
    type: object
    additionalProperties: false
    default: {}
    properties:
      max_unplaced_force_fraction:
        description: The tile stage fails when more than this fraction of a snapshot's pair force (sum of |f|) lies on interacting pairs that are not edges of the weighted Delaunay network (their force joins the body force and is reported as unplaced_force_fraction either way); 1 only reports.
        type: number
        minimum: 0
        maximum: 1
        default: 0.05
      figure_phi:
        description: Area fraction of the state shown in Fig. 4 (nearest grid value if not on the simulate grid, said in the figure).
        type: number
        exclusiveMinimum: 0
        exclusiveMaximum: 0.9
        default: 0.78
      figure_sigma:
        description: Imposed stress sigma/sigma0 of the state shown in Fig. 4 (nearest grid value, in log sigma, if not on the grid).
        type: number
        exclusiveMinimum: 0
        default: 2
      figure_snapshot:
        description: Index of the snapshot shown in Fig. 4 (negative counts from the last).
        type: integer
        default: -1
      mem_mb:
        description: Memory requested per tile job (scheduler resource).
        type: integer
        minimum: 100
        default: 2000
      runtime_minutes:
        description: Run time requested per tile job (scheduler resource).
        type: integer
        minimum: 1
        default: 20
  clusters:
    description: Cluster counts N_c(s) in real space (particle centres, s in a) and force space (height vertices, s* in h*) from one periodic minimum spanning tree per snapshot, exactly DBSCAN with min_samples = 1 (paper Sec. IV, Figs. 6, 7).
    type: object
    additionalProperties: false
    default: {}
    properties:
      s_real:
        description: Grid of probing radii s in real space (centre-to-centre distance in a, the small radius; contact distances 2, 2.4, 2.8).
        type: object
        additionalProperties: false
        default: {min: 0.0, max: 4.0, count: 401}
        properties:
          min: {description: Smallest s (a)., type: number, minimum: 0, default: 0.0}
          max: {description: Largest s (a)., type: number, exclusiveMinimum: 0, default: 4.0}
          count: {description: Number of grid points., type: integer, minimum: 2, maximum: 100000, default: 401}
      s_force:
        description: Grid of probing radii s* in force space (h* = F0 sigma_xy/sigma0).
        type: object
        additionalProperties: false
        default: {min: 0.0, max: 3.0, count: 601}
        properties:
          min: {description: Smallest s* (h*)., type: number, minimum: 0, default: 0.0}
          max: {description: Largest s* (h*)., type: number, exclusiveMinimum: 0, default: 3.0}
          count: {description: Number of grid points., type: integer, minimum: 2, maximum: 100000, default: 601}
      smoothing_real:
        description: dN_c/ds in real space is the derivative of N_c convolved with a Gaussian of this standard deviation (a).
        type: number
        exclusiveMinimum: 0
        default: 0.03
      smoothing_force:
        description: dN_c/ds* in force space is the derivative of N_c convolved with a Gaussian of this standard deviation (h*).
        type: number
        exclusiveMinimum: 0
        default: 0.05
      figure_phi:
        description: The two area fractions of Figs. 6 and 7 (the paper's 0.76 and 0.80; nearest grid values if not on the grid), each shown at every stress of the grid.
        type: array
        minItems: 1
        maxItems: 4
        items: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 0.9}
        default: [0.76, 0.8]
      mem_mb:
        description: Memory requested per clusters job (scheduler resource).
        type: integer
        minimum: 100
        default: 2000
      runtime_minutes:
        description: Run time requested per clusters job (scheduler resource).
        type: integer
        minimum: 1
        default: 20
  md:
    description: >-
      Force-space MD with LAMMPS (paper Sec. V, Fig. 10). Lengths in h* (LAMMPS lengths), energies in
      the units of V*; temperatures in units of the well depth eps_well = -min V of each fitted
      potential; times in tau = s sqrt(m / eps_well) (mass 1).
    type: object
    additionalProperties: false
    default: {}
    properties:
      potentials:
        description: The fitted potentials to simulate, by state point (each must be on the simulate grid); Fig. 10 has one row per entry (the paper uses phi 0.80 and 0.76).
        type: array
        minItems: 1
        items:
          type: object
          additionalProperties: false
          required: [phi, sigma]
          properties:
            phi: {description: Packing fraction of the potential's state point., type: number}
            sigma: {description: Stress sigma/sigma0 of the potential's state point., type: number}
        default: [{phi: 0.8, sigma: 2}, {phi: 0.76, sigma: 2}]
      box:
        description: Periodic box Lx, Ly (h*); the paper uses 100 x 100.
        type: array
        minItems: 2
        maxItems: 2
        items: {type: number, exclusiveMinimum: 0}
        default: [100.0, 100.0]
      n_particles:
        description: Particle numbers N of the sweep (density N / (Lx Ly)); the paper uses 1000 to 8000.
        type: array
        minItems: 1
        items: {type: integer, minimum: 2}
        default: [1000, 2000, 4000]
      temperatures:
        description: Target temperatures T* of the sweep, in units of the well depth (0 < T* <= t_start).
        type: array
        minItems: 1
        items: {type: number, exclusiveMinimum: 0}
        default: [0.25, 0.4, 0.6, 1.0]
      t_start:
        description: Temperature of the Maxwell-Boltzmann start (units of the well depth; the paper uses 2).
        type: number
        exclusiveMinimum: 0
        default: 2.0
      anneal_rate:
        description: Linear cooling rate from t_start to T* with fix nvt (well depth per tau).
        type: number
        exclusiveMinimum: 0
        default: 0.01
      production_steps:
        description: Steps of the production run at T* (a multiple of dump_interval).
        type: integer
        minimum: 1
        default: 10000
      timestep:
        description: Time step (tau); set from the NVE energy-conservation test (tests/test_md_lammps.py).
        type: number
        exclusiveMinimum: 0
        maximum: 0.02
        default: 0.005
      tdamp:
        description: Nose-Hoover damping time of fix nvt (tau).
        type: number
        exclusiveMinimum: 0
        default: 0.5
      dump_interval:
        description: Steps between dumped production frames (the classifier averages over them).
        type: integer
        minimum: 1
        default: 1000
      thermo_interval:
        description: Steps between thermo samples in the log (time series of the run's netCDF file).
        type: integer
        minimum: 1
        default: 200
      seeds:
        description: >-
          Seed replicas: every (potential, density, T) run, and every anneal_check rerun, is run once
          per seed s, with random positions from seed s and velocities from seed s + 1
          (results/md/{key}/seed{s}/, one state.nc per seed). Claim (g) takes its error between the
          replicas, so it needs two or more; Fig. 10 draws the first seed and marks the points whose
          label differs between seeds. Seeds must differ by 2 or more (the velocities of s and the
          positions of s + 1 would share LAMMPS's random stream). An empty list runs no MD and no
          Fig. 10, and claim (g) lacks its input: for a study's further simulation seeds, whose MD
          the first seed's run holds (sweeps/paper_study.py).
        type: array
        minItems: 0
        uniqueItems: true
        items: {type: integer, minimum: 1}
        default: [1]
      cutoff:
        description: >-
          Radius (h*) where the tabulated potential is cut and shifted to zero energy, or auto: the
          potential's range, the smallest radius beyond the well past which |V| stays below
          cutoff_tail times the well depth (the LJ tail and any bump; rounded up to 1e-3 h*). The
          cutoff, its rule and the table's interpolation error are recorded in in.lmp, every run and
          state.nc (md_cutoff, md_cutoff_rule, md_table_energy_error).
        type: [number, string]
        anyOf:
          - {type: number, exclusiveMinimum: 0}
          - {type: string, enum: [auto]}
        default: 4.0
      cutoff_tail:
        description: >-
          The auto cutoff's bound on |V| beyond it, in units of the well depth. In mean field T_cl
          scales with the integrated attraction (-V 2 pi r dr beyond V's zero), so the fraction the
          cutoff drops is the fraction T_cl moves by: 0.001 cuts the default run's potentials (phi
          0.76, 0.80, sigma 2) at 3.29 h* = 4 s and drops 0.6-0.8 % of it, 4.0 h* 0.3-0.4 %; 0.01
          (2.2 h*) dropped 2.8-3.2 % and lowered T_cl by 0.02 against 4.0 at phi 0.76
          (benchmarks/README.md "md_cost.py").
        type: number
        exclusiveMinimum: 0
        exclusiveMaximum: 1
        default: 0.001
      fit_statuses:
        description: >-
          Fit statuses of potential.nc that are simulated; a potential with another status is refused
          by name before anything is written. The default takes every fit with finite values (claim
          (g) reads the status recorded in state.nc and does not use an at_bound one); [ok] refuses
          the rest.
        type: array
        minItems: 1
        items: {type: string, enum: [ok, at_bound, unresolved]}
        default: [ok, at_bound, unresolved]
      table_points:
        description: Points of the pair table and of LAMMPS's internal table (pair_style table linear N).
        type: integer
        minimum: 100
        default: 4000
      table_r_min:
        description: Inner radius of the table in units of the fitted s (pairs never come this close at T* <= 2).
        type: number
        exclusiveMinimum: 0
        exclusiveMaximum: 1
        default: 0.6
      table_spacing:
        description: Grid of the table file, linear in r or in r^2 (LAMMPS keyword R or RSQ).
        type: string
        enum: [r, rsq]
        default: r
      skin:
        description: Neighbour-list skin (h*).
        type: number
        exclusiveMinimum: 0
        default: 0.3
      classifier:
        description: Cluster-state labels from the production frames (docs/physics.md "Force-space MD").
        type: object
        additionalProperties: false
        default: {}
        properties:
          cutoff:
            description: Single-linkage cutoff, first_minimum (of the run's g(r)), bump_centre (fitted h0) or a number (h*).
            type: [string, number]
            anyOf:
              - {type: string, enum: [first_minimum, bump_centre]}
              - {type: number, exclusiveMinimum: 0}
            default: first_minimum
          size_ratio_threshold:
            description: >-
              Clustered needs the weight-average cluster size at the cutoff over that of uniform random
              points at the same N, box and cutoff (the null model) above this; 2 lies above what the
              homogeneous fluids of the default run reach (1.1-1.45 at T* = 1).
            type: number
            exclusiveMinimum: 1
            default: 2.0
          s_q_threshold:
            description: >-
              Clustered needs a low-q pre-peak of S(q) above this: 2 is S(q -> 0) of randomly placed
              dimers (independent clusters give S(0) = their weight-average size), above what the
              homogeneous fluids of the default run reach (1.04-1.24 at T* = 1). T_cl of claim (g) is
              where the pre-peak falls through it on heating.
            type: number
            exclusiveMinimum: 1
            default: 2.0
          n_sigmas:
            description: >-
              A statistic closer to its threshold than this many block errors decides nothing; a run
              decided by neither statistic is labelled marginal.
            type: number
            exclusiveMinimum: 0
            default: 2.0
          null_frames:
            description: Frames of uniform random points per run for the null model's weight-average cluster size and its error.
            type: integer
            minimum: 2
            default: 20
          null_seed:
            description: Seed of the null model's uniform random points (the same for every run).
            type: integer
            minimum: 0
            default: 1
          q_max:
            description: Largest q of the low-q S(q) range (1/h*), below the contact peak near 2 pi / r_well.
            type: number
            exclusiveMinimum: 0
            default: 3.0
          q_bin:
            description: Width of the S(q) shells (1/h*); wide enough to hold tens of lattice vectors at low q.
            type: number
            exclusiveMinimum: 0
            default: 0.25
          spanning_threshold:
            description: Percolated needs a box-spanning (wrapping) cluster in more than this fraction of frames.
            type: number
            minimum: 0
            maximum: 1
            default: 0.5
          n_blocks:
            description: Blocks of consecutive frames for the standard errors of the frame averages.
            type: integer
            minimum: 2
            default: 5
      snapshots:
        description: Runs (n_particles, temperature on the md grid) whose final frames Fig. 10 shows beside each state diagram.
        type: array
        items:
          type: object
          additionalProperties: false
          required: [n_particles, temperature]
          properties:
            n_particles: {description: N of the run., type: integer}
            temperature: {description: T* of the run., type: number}
        default: [{n_particles: 2000, temperature: 0.25}, {n_particles: 2000, temperature: 1.0}]
      anneal_check:
        description: Runs (n_particles, temperature on the md grid) repeated with the anneal rate times anneal_check_factor; state.nc records whether their labels change (label_slow_anneal, attribute anneal_check).
        type: array
        items:
          type: object
          additionalProperties: false
          required: [n_particles, temperature]
          properties:
            n_particles: {description: N of the run., type: integer}
            temperature: {description: T* of the run., type: number}
        default: [{n_particles: 2000, temperature: 0.25}, {n_particles: 2000, temperature: 0.6}]
      anneal_check_factor:
        description: Factor on the anneal rate of the anneal_check reruns (0.5 = twice as slow).
        type: number
        exclusiveMinimum: 0
        maximum: 1
        default: 0.5
      t_placement:
        description: >-
          Where the temperatures are run. grid - every temperature of md.temperatures at every
          density, each run annealed from t_start on its own (rules md, md_slow_anneal). bisect - per
          (potential, density, seed) one job (rule md_bisect, docs/design.md "MD by bisection"): one
          anneal with restarts on a ladder of temperatures, productions at md.bisect.coarse, then a
          bisection of the bracket where the S(q) pre-peak falls through the classifier's threshold,
          each production as long as its label needs (md.bisect); md.anneal_check's n_particles get
          the bracket's two ends rerun on an anneal anneal_check_factor as fast.
        type: string
        enum: [grid, bisect]
        default: grid
      bisect:
        description: The bisection of md.t_placement bisect (forcespace.md.adaptive).
        type: object
        additionalProperties: false
        default: {}
        properties:
          coarse:
            description: Coarse temperatures run at every density (units of the well depth; each on the ladder t_start - k ladder_step); T_cl is bracketed between two of them.
            type: array
            minItems: 2
            items: {type: number, exclusiveMinimum: 0}
            default: [0.2, 0.4, 0.8, 1.5]
          ladder_step:
            description: Temperature step between the anneal's restarts (well depth); a whole number of steps at anneal_rate and timestep.
            type: number
            exclusiveMinimum: 0
            default: 0.025
          resolution:
            description: The bisection halves the bracket of T_cl until it is at most this wide (well depth); T_cl is the linear interpolation inside it.
            type: number
            exclusiveMinimum: 0
            default: 0.05
          block_steps:
            description: Steps of each production chunk, between two settle tests (a multiple of dump_interval).
            type: integer
            minimum: 1
            default: 12500
          min_steps:
            description: Production steps before the first settle test (a multiple of dump_interval; the test needs 2 n_blocks frames).
            type: integer
            minimum: 1
            default: 25000
          max_steps:
            description: The production's cap (a multiple of dump_interval); a run not settled by then says so (settled 0) and is never labelled.
            type: integer
            minimum: 1
            default: 100000
          settle_n_sigmas:
            description: >-
              Settle test of each label statistic (S(q) pre-peak shell, weight-average size over the
              null's): the means of the production's two halves (block errors, md.classifier.n_blocks)
              agree within this many combined errors, or both lie beyond the statistic's threshold by
              this many errors with the later half the farther.
            type: number
            exclusiveMinimum: 0
            default: 2.0
      threads:
        description: OpenMP threads of each LAMMPS process of md_bisect (the wheel's lmp has the OPENMP package; -sf omp -pk omp N); more than 1 only where a job has the cores to itself.
        type: integer
        minimum: 1
        default: 1
      mem_mb:
        description: Memory requested per MD run (scheduler resource).
        type: integer
        minimum: 100
        default: 1000
      runtime_minutes:
        description: Run time requested per MD run (scheduler resource).
        type: integer
        minimum: 1
        default: 30
  coarse:
    description: Coarse-graining of height vertices by random sequential selection at a minimum periodic distance l_bin (paper Sec. V, Fig. 8).
    type: object
    additionalProperties: false
    default: {}
    properties:
      l_bin:
        description: Minimum distances between kept vertices (h* = F0 sigma_xy/sigma0); each is its own output, the first is the primary one (results/coarse, results/potential), others go to .../lbin{l}/. The default keeps the paper's 1.1 first and adds 0.2, where the l_bin rule (claims.l_bin) falls on the quick run.
        type: array
        minItems: 1
        items: {type: number, exclusiveMinimum: 0, maximum: 100}
        default: [1.1, 0.2]
      seed:
        description: Seed of the random visiting order (snapshot k uses the stream (seed, k)).
        type: integer
        minimum: 0
        default: 1
      mem_mb:
        description: Memory requested per coarse-graining job (scheduler resource).
        type: integer
        minimum: 100
        default: 1000
      runtime_minutes:
        description: Run time requested per coarse-graining job (scheduler resource).
        type: integer
        minimum: 1
        default: 10
  potential:
    description: g*(h) of coarse-grained vertices, V* = -ln g*, its LJ well + Gaussian bump fit, and the 2D Fourier transform of the fit (paper Sec. V, Figs. 8, 9, 11). Lengths in h*, wave numbers in 1/h*.
    type: object
    additionalProperties: false
    default: {}
    properties:
      dh:
        description: Bin width of g*(h) (h*); h_max must be a multiple of it.
        type: number
        exclusiveMinimum: 0
        maximum: 10
        default: 0.05
      h_max:
        description: Largest h of g*(h) (h*). Beyond half the cell's shortest width (attribute h_single_image_max) pairs are counted over all periodic images.
        type: number
        exclusiveMinimum: 0
        maximum: 1000
        default: 5.0
      bootstrap_samples:
        description: Bootstrap resamplings of the snapshots for the errors of g* (a single snapshot falls back to Poisson counting errors).
        type: integer
        minimum: 2
        maximum: 100000
        default: 200
      bootstrap_seed:
        description: Seed of the bootstrap.
        type: integer
        minimum: 0
        default: 1
      null_seed:
        description: Seed of the null model of V* (per snapshot, the data's kept count of uniform points in the same cell placed by random sequential addition at the same l_bin; potential.nc g_null, V_null, V_excess).
        type: integer
        minimum: 0
        default: 1
      null_realizations:
        description: Realizations of the null model per snapshot, pooled into g_null with the snapshot (the bootstrap resamples snapshots); its noise in V* - V*_null falls as 1/sqrt of this.
        type: integer
        minimum: 1
        default: 20
      fit:
        description: Weighted fit of V = 4 eps [(s/h)^12 - (s/h)^6] + A exp(-(h - h0)^2 / (2 w^2)) to V*(h).
        type: object
        additionalProperties: false
        default: {}
        properties:
          h_min:
            description: Lower end of the fit range (h*); null means l_bin (g* = 0 below it).
            type: [number, "null"]
            minimum: 0
            default: null
          h_max:
            description: Upper end of the fit range (h*), also the default cut of the Fourier transform.
            type: number
            exclusiveMinimum: 0
            default: 4.0
          initial:
            description: Initial guesses; null means from the data (eps from the well depth, s from its position, h0 = 2 s, w = 0.3 s).
            type: object
            additionalProperties: false
            default: {eps: null, s: null, A: 0.5, h0: null, w: null}
            properties:
              eps: {description: Well depth eps (units of V*, dimensionless)., type: [number, "null"], default: null}
              s: {description: LJ length s (h*)., type: [number, "null"], exclusiveMinimum: 0, default: null}
              A: {description: Bump amplitude A (units of V*)., type: [number, "null"], default: 0.5}
              h0: {description: Bump centre h0 (h*)., type: [number, "null"], exclusiveMinimum: 0, default: null}
              w: {description: Bump width w (h*)., type: [number, "null"], exclusiveMinimum: 0, default: null}
          lower:
            description: Lower bounds of the parameters (bounds that are active at the optimum are listed in the attribute fit_active_bounds).
            type: object
            additionalProperties: false
            default: {eps: 0.001, s: null, A: -20.0, h0: null, w: null}
            properties:
              eps: {description: Lower bound of eps., type: number, default: 0.001}
              s: {description: "Lower bound of s (h*); null means 0.75 l_bin: g* = 0 below l_bin, so the data do not see the LJ wall, and the bound keeps it below l_bin but on its scale.", type: [number, "null"], exclusiveMinimum: 0, default: null}
              A: {description: Lower bound of A (negative allows a second well)., type: number, default: -20.0}
              h0: {description: "Lower bound of h0 (h*); null means (0.5/1.1) l_bin, 0.5 h* at the paper's l_bin 1.1: the coarse-grained structure scales with l_bin, so a bump at 1.8 l_bin stays inside the bounds at every l_bin.", type: [number, "null"], default: null}
              w: {description: "Lower bound of w (h*); null means (0.05/1.1) l_bin, as for h0.", type: [number, "null"], exclusiveMinimum: 0, default: null}
          upper:
            description: Upper bounds of the parameters.
            type: object
            additionalProperties: false
            default: {eps: 50.0, s: 5.0, A: 20.0, h0: 8.0, w: 3.0}
            properties:
              eps: {description: Upper bound of eps., type: number, exclusiveMinimum: 0, default: 50.0}
              s: {description: Upper bound of s (h*)., type: number, exclusiveMinimum: 0, default: 5.0}
              A: {description: Upper bound of A., type: number, default: 20.0}
              h0: {description: Upper bound of h0 (h*)., type: number, exclusiveMinimum: 0, default: 8.0}
              w: {description: Upper bound of w (h*)., type: number, exclusiveMinimum: 0, default: 3.0}
          max_evaluations:
            description: Budget of the optimiser; a fit that does not converge within it fails with an error naming the state point.
            type: integer
            minimum: 1
            default: 2000
          bump_delta_chi2_min:
            description: "The Gaussian bump is kept only where it is significant: its Delta chi^2 over the well-only fit (divided by the full fit's reduced chi^2 when that is above 1) must reach this; otherwise the well-only fit (A = 0, fit_model lj) is the result, in potential.nc, the figures and the LAMMPS input. 11.34 is chi^2 with 3 degrees of freedom at p = 0.01 (h0 and w free make the null distribution wider: a conservative choice)."
            type: number
            minimum: 0
            default: 11.34
          h0_starts:
            description: Extra starts of the fit with the bump centre h0 spread evenly over the fit range (the bump makes the fit non-convex); the lowest chi^2 is kept. 0 uses the initial guess only.
            type: integer
            minimum: 0
            maximum: 100
            default: 4
          on_failure:
            description: "A fit that fails (no convergence, too few points of V*): error stops the rule with a message naming the state point; note writes potential.nc with g* and V* and NaN fit values, the reason in attribute fit_status (a warning in the log), so one bad state point does not stop the figures."
            enum: [error, note]
            default: note
      q_max:
        description: Largest wave number of the transform (1/h*).
        type: number
        exclusiveMinimum: 0
        maximum: 1000
        default: 10.0
      n_q:
        description: Number of q values, uniformly from 0 to q_max.
        type: integer
        minimum: 8
        maximum: 100000
        default: 401
      fourier_cut:
        description: Cut h_c of the transformed potential (h*; shifted to V(h_c) = 0 as LAMMPS pair_modify shift); null means fit.h_max.
        type: [number, "null"]
        exclusiveMinimum: 0
        default: null
      lowq_q_max:
        description: Upper q of the low-q quartic fit c0 + c2 q^2 + c4 q^4 (1/h*).
        type: number
        exclusiveMinimum: 0
        default: 0.5
      lowq_stability_q_max:
        description: Other upper q of the low-q fit, stored as lowq_stability to show how the coefficients depend on the range.
        type: array
        items: {type: number, exclusiveMinimum: 0}
        default: [0.3, 0.4, 0.5, 0.6, 0.8]
      figures:
        description: Choices of Figs. 8, 9 and 11.
        type: object
        additionalProperties: false
        default: {}
        properties:
          fig08_phi:
            description: The two area fractions Fig. 8 compares, CST first (on the grid); null means claims.phi_cst and claims.phi_dst.
            type: [array, "null"]
            items: {type: number}
            minItems: 2
            maxItems: 2
            default: null
          fig08_sigma:
            description: Stress sigma/sigma0 of Fig. 8 (on the grid, where both runs flow; a jammed run is an error); null means the highest stress at which both flow.
            type: [number, "null"]
            default: null
          fig08_snapshot:
            description: Index of the Fig. 8 snapshot (negative counts from the end); the default, each run's last, is one the study store keeps of a run made in segments on several machines.
            type: integer
            default: -1
          fig09_h_max:
            description: Largest h of the V* points in Fig. 9 (h*); null means each fit's h_max.
            type: [number, "null"]
            default: null
          fig11_q_max:
            description: Largest q of the transforms in Fig. 11, top (1/h*).
            type: number
            exclusiveMinimum: 0
            default: 6.0
          fig11_q_low_max:
            description: Largest q of the shifted transforms in Fig. 11, bottom right (1/h*).
            type: number
            exclusiveMinimum: 0
            default: 1.0
      mem_mb:
        description: Memory requested per potential job (scheduler resource).
        type: integer
        minimum: 100
        default: 2000
      runtime_minutes:
        description: Run time requested per potential job (scheduler resource).
        type: integer
        minimum: 1
        default: 20
  claims:
    description: The paper's claims (a)-(g) tested on the workflow's files, each with a statistic, its statistical error, a test against a threshold fixed here before the study runs, and a verdict (docs/claims.md; statistics version 3).
    type: object
    additionalProperties: false
    default: {}
    properties:
      tier:
        description: Label of the statistics tier (quick for the default grid), printed above the claims table with the statistics version, so that quick-tier verdicts are read as such; a statistic changed after a study ran makes a new tier.
        type: string
        default: quick
      n_sigmas:
        description: Half-width of a statistic's interval in standard errors; a part is decided only when the whole interval lies on one side of its threshold, else it is not resolved (error too large).
        type: number
        exclusiveMinimum: 0
        default: 2.0
      phi_cst:
        description: Packing fraction of the CST side of claims (c)-(g) (the paper's 0.76); a grid without it gives not-resolved rows naming it.
        type: number
        exclusiveMinimum: 0
        exclusiveMaximum: 0.9
        default: 0.76
      phi_dst:
        description: Packing fraction of the DST side of claims (b)-(g) (the paper's 0.80).
        type: number
        exclusiveMinimum: 0
        exclusiveMaximum: 0.9
        default: 0.8
      phi_pdf_cst:
        description: CST packing fraction of the strain-rate PDFs of claim (b) (the paper's 0.77).
        type: number
        exclusiveMinimum: 0
        exclusiveMaximum: 0.9
        default: 0.77
      paper_phi_c:
        description: The paper's DST onset between flowing states, identified by beta = 1 (Sec. II); claim (a3) tests phi(beta = 1) against it.
        type: number
        exclusiveMinimum: 0
        exclusiveMaximum: 0.9
        default: 0.785
      phi_tolerance:
        description: Claim (a) agreement in packing fraction; largest abs(phi(beta = 1) - paper_phi_c) (a3) and abs(phi(beta = 1) - phi_C) (a2) accepted (one spacing of the paper's phi grid).
        type: number
        exclusiveMinimum: 0
        default: 0.01
      beta_slope_min:
        description: Claim (a1) thickening steepens with phi; the slope d beta / d phi of the weighted line through beta(phi) must exceed this (1/phi; 1 is beta rising by 0.01 per 0.01 of phi).
        type: number
        exclusiveMinimum: 0
        default: 1.0
      dst_sigma_min:
        description: Lowest stress sigma/sigma0 of the DST range at phi_dst for claims (b), (c2), (d1) and (e1), on our own stress axis (the paper's non-Gaussian regime starts at its sigma = 2; its axis is not converted, docs/physics.md "The paper's stress axis").
        type: number
        exclusiveMinimum: 0
        default: 2.0
      pdf_min_difference:
        description: Claim (b) much more pronounced at phi_dst; the paired difference d(phi_dst, sigma) - d(phi_pdf_cst, sigma) of d = sqrt(S^2 + K^2/4) (S skewness, K excess kurtosis; 0 for a Gaussian, 3.61 for an exponential) must exceed this at every common stress of the DST range.
        type: number
        exclusiveMinimum: 0
        default: 0.5
      real_space_max_dilation:
        description: Claim (c1) virtually identical; the integral over s of abs(N_c/N(phi_cst) - N_c/N(phi_dst)) (the W1 distance of the MST length distributions, a) minus its noise floor (the same distance between the halves of one run), in units of the distance a uniform dilation from phi_cst to phi_dst would make, (1 - sqrt(phi_cst/phi_dst)) <L> (dimensionless; 1 is the density change's trivial geometric shift of every length), must lie below this at every common stress.
        type: number
        exclusiveMinimum: 0
        default: 1.0
      force_space_min_excess:
        description: Claim (c2) the force-space curves differ; the same distance as (c1) between the N_c(s*)/n curves minus its noise floor must exceed this (h*) at every common stress of the DST range.
        type: number
        exclusiveMinimum: 0
        default: 0.02
      bootstrap_samples:
        description: Replicates of the block bootstrap over snapshots of claims (c) and (d).
        type: integer
        minimum: 2
        maximum: 100000
        default: 200
      bootstrap_block:
        description: Consecutive snapshots per block of that bootstrap (1 is the plain bootstrap over snapshots; longer blocks keep the correlation of neighbouring snapshots).
        type: integer
        minimum: 1
        maximum: 1000
        default: 2
      bootstrap_seed:
        description: Seed of the bootstraps of the claims.
        type: integer
        minimum: 0
        default: 1
      hump_s_min:
        description: Lower end of the s* window (h*) in which claim (d) looks for the dip and hump of -d ln N_c/ds*.
        type: number
        minimum: 0
        default: 0.05
      hump_s_max:
        description: Upper end of the s* window (h*) of the hump search (within clusters.s_force; the window also ends where the mean N_c reaches 2).
        type: number
        exclusiveMinimum: 0
        default: 2.5
      hump_tail_fraction:
        description: Claim (d) the hump search ends where the mean N_c(s*) falls to this fraction of the vertices (or to 2 clusters); below it the last few merges of each snapshot make the rate of the mean curve noisy.
        type: number
        minimum: 0
        exclusiveMaximum: 1
        default: 0.01
      hump_min_depth:
        description: Claim (d1) a plateau and its hump are present when -d ln N_c/ds* dips, before rising to the hump, by more than this fraction of the lower of its two sides (0.5 means the decay rate halves in the plateau).
        type: number
        exclusiveMinimum: 0
        exclusiveMaximum: 1
        default: 0.5
      hump_min_contrast:
        description: Claim (d) a dip depth of -d ln N_c/ds* beyond what structureless points make by noise (about 0.05 for 12 snapshots of 1000 vertices); (d3) the plateau is deeper at phi_dst than at phi_cst (the paper allows a small plateau at phi_cst), the paired difference depth(phi_dst, sigma) - depth(phi_cst, sigma) (dimensionless, in units of the lower side of the dip) must exceed this at every common stress of the DST range; (d2) places a hump only after a dip deeper than this by n_sigmas errors.
        type: number
        exclusiveMinimum: 0
        exclusiveMaximum: 1
        default: 0.1
      hump_min_shift:
        description: Claim (d2) the hump goes on decreasing in s* for larger stresses; the slope d s_h / d ln sigma at phi_dst must lie below minus this (h* per e-fold of stress).
        type: number
        exclusiveMinimum: 0
        default: 0.05
      shoulder_x_min:
        description: Lower end of the window of the V* shoulder of claim (e) in units of the potential's l_bin (h*/l_bin), so the window follows the coarse-graining scale; 1.55 is the paper's 1.7 h* at its l_bin 1.1 (the shoulder near h* = 2 = 1.8 l_bin).
        type: number
        exclusiveMinimum: 0
        default: 1.55
      shoulder_x_max:
        description: Upper end of the window of the V* shoulder (h*/l_bin); 2.1 is 2.3 h* at l_bin 1.1.
        type: number
        exclusiveMinimum: 0
        default: 2.1
      shoulder_min_excess:
        description: Claim (e) a shoulder is present when V* - V*_null (its null model, potential.nc V_excess) averaged over the window exceeds this (units of V*), in the paired difference phi_cst - phi_dst (e1) and at phi_cst (e2).
        type: number
        exclusiveMinimum: 0
        default: 0.1
      l_bin:
        description: The l_bin (h*) of the potentials that claims (e) and (f) decide on. "rule" - the written rule of forcespace.potential.lbin, the median bottom s_dip of the plateau of force-space N_c(s*) over the states with a plateau, resolved to the entry of coarse.l_bin nearest to it in log (not resolved, naming the l_bin to add, when none is within a factor 1.5); a number - that l_bin, one of coarse.l_bin (1.1 the paper's). The potentials at every coarse.l_bin form the l_bin table of claims.md and claims.nc.
        type: [string, number]
        pattern: "^rule$"
        exclusiveMinimum: 0
        default: rule
      c2_relative_change:
        description: Claim (f) the relative change of c2 that counts (10 %); lower at phi_dst (f1) when (c2(phi_dst) - c2(phi_cst)) / abs(c2(phi_cst)) lies below minus this, falling (f2) when (d c2 / d ln sigma) / abs(mean c2) at phi_dst lies below minus this, flat (f3) when abs of that at phi_cst lies below it. c2 is that of the LJ + Gaussian fit, its error the fit's and the spread over model choices in quadrature.
        type: number
        exclusiveMinimum: 0
        default: 0.1
      md_min_shift:
        description: Claim (g) the clustering temperatures T_cl of the two potentials differ when abs(T_cl(phi_dst) - T_cl(phi_cst)), averaged over the common densities, exceeds this (MD temperature units), with errors between seed replicas.
        type: number
        exclusiveMinimum: 0
        default: 0.05
      min_snapshots:
        description: A state point's force-space statistics (claims c-f) need at least this many snapshots; with n snapshots an error over snapshots is itself uncertain by 1/sqrt(2 (n - 1)), 35 % at 5. Fewer gives a not-resolved row (error too large).
        type: integer
        minimum: 2
        default: 5
