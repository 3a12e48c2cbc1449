"""The force-space potential (paper Sec. V, Figs. 8, 9, 11).

- `coarse`: coarse-graining of height vertices at the length l_bin (coarse.nc);
- `correlation`: the pair correlation g*(h) of the coarse-grained vertices;
- `model`: the LJ + Gaussian model of V*(h) (`MODEL`), its derivative and Jacobian;
- `fit`: V*(h) = -ln g*(h) and its fit, with fit status (potential.nc);
- `fourier`: the Fourier transform of V* and the low-q coefficient c2;
- `pipeline`: g* -> V* -> fit -> Fourier for one state point;
- `cli`: the commands `coarse-grain` and `potential`; `plot`: Figs. 8, 9, 11.
"""
