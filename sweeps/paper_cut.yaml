# A cut of sweeps/paper.yaml's grid, about 3 CPU-hours a seed (strain 3, sigma/sigma0 0.5-20, a
# small MD) against about 21 for the whole protocol (14 of simulation, 7 of MD):
#   python sweeps/paper_study.py --root ROOT --seeds 1 --layer sweeps/paper_cut.yaml
# Each cut, against sweeps/paper.yaml (costs: CPU s at N = 2000 measured in the finite-size study,
# docs/finite_size.md, and the step-error runs, benchmarks/README.md "Step error"; flowing runs
# about max(13, 0.07 eta_r) CPU s per strain unloaded; the 40-run grid about 1,900 CPU s per strain
# plus about 2,400 for the jammed runs):
#  - strain 3 (transient 1 + 2 of production) instead of 11: about 8,100 CPU s a seed instead of
#    about 23,000; every block error grows about sqrt(10 / 2) = 2.2x (the paper study's unresolved
#    page gives the strain each claim part needs);
#  - the MD at the densities 0.1 and 0.2 (N 1000, 2000; the paper's 0.1-0.8, sweeps/paper.yaml
#    0.1-0.4), two seed replicas (claim (g)'s error between them, uncertain by 71 %, docs/claims.md)
#    instead of three, anneal rate 0.005 instead of 0.002 (the anneal check reruns two points at
#    half of it) and 5e4 production steps instead of 1e5: about 1,600 CPU s instead of about 25,000.
#  - sigma/sigma0 0.5-20 instead of 0.5-100: at N = 2000 the runs near jamming flow slowly instead
#    of jamming at once ((0.79, 20) flows at eta_r 5016; (0.79, 50) ran at 0.07 strain per minute),
#    about 2 CPU-hours more a seed at strain 3 (docs/reproduction/paper/README.md).
simulate:
  strain: 3.0
  sigma: [0.5, 1, 2, 5, 10, 20]
md:
  seeds: [1, 3]
  n_particles: [1000, 2000]
  anneal_rate: 0.005
  production_steps: 50000
