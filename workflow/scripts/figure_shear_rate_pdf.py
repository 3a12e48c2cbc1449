"""Rule `figure_shear_rate_pdf` (Fig. 3): strain-rate PDFs at the configured packing fractions."""

from _common import logged

from forcespace.plotstyle import save
from forcespace.rheology.dataset import read_pdf
from forcespace.rheology.pdf import resolve_phi
from forcespace.rheology.plot import figure_shear_rate_pdf

p = snakemake.params
with logged(snakemake):
    pdf = read_pdf(snakemake.input.pdf)
    phis, notes = resolve_phi(p.pdf_phi, pdf["phi"].values, p.pdf_phi_fallback)
    for note in notes:
        print(f"rheology.pdf_phi: {note}")
    for path in save(figure_shear_rate_pdf(pdf, phis, notes), list(snakemake.output)):
        print(f"figure_shear_rate_pdf: wrote {path}")
