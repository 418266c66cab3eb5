"""Figures: matplotlib for plots and stick figures; rendering lives beside it."""
