# The paper's figures, by number: `ours` is the file stem of our figure (results/figures/STEM.png;
# null where there is nothing to reproduce) and `shows` what the paper's caption shows, in a line.
# sweeps/paper_study.py --record reads this for figures.md, beside the comparisons of comparisons.yaml.
1:
  ours: fig01_flow_curve
  shows: eta_r against sigma/sigma0 for several phi; Wyart-Cates lines, sigma* = 0.78
2:
  ours: fig02_state_diagram
  shows: "the (sigma, phi) flow-state diagram: d gammadot / d sigma = 0, the jamming line"
3:
  ours: fig03_shear_rate_pdf
  shows: PDFs of the scaled shear rate at phi 0.77 and 0.80, sigma 0.5-100
4:
  ours: fig04_force_tiling
  shows: a snapshot of 2000 disks with force chains and its force tiling
5:
  ours: null
  shows: the DBSCAN method, a schematic (nothing to reproduce)
6:
  ours: fig06_clusters_real
  shows: N_c(s) of the grain centres at phi 0.76 and 0.80, several sigma
7:
  ours: fig07_clusters_force
  shows: "N*_c(s*) of the tiling vertices and its derivative: a hump at 0.80 in the DST range"
8:
  ours: fig08_coarse_graining
  shows: coarse-grained force-space snapshots and g*(h), the short-range peak cut at 1.1
9:
  ours: fig09_potential
  shows: V*(h) = -ln g*(h) with the LJ + Gaussian fit; the shoulder at h = 2 depends on phi
10:
  ours: fig10_md_state
  shows: "MD state diagrams of the 0.80 and 0.76 potentials: clustering sets in at different T"
11:
  ours: fig11_fourier
  shows: Fourier transforms of V*; the q^2 coefficient drops with sigma at 0.80
