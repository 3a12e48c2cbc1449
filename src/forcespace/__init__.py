"""forcespace: force-space analysis of shear-thickening suspensions."""

__version__ = "0.1.0"
