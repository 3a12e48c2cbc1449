"""Rheology: time averages with errors, flow curves, the mean-field model and strain-rate PDFs."""
