"""Figures (matplotlib, imported on first use): accuracy and tracking, H4 workspace, scans,
singularities."""
