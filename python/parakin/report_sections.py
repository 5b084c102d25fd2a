"""Report sections beyond the robot overview and Jacobian checks.

Later work registers sections here with :func:`parakin.report.section` (forward
kinematics, statics, singularities, accuracy, tracking ...).
"""

# --- area: fk ---

# --- area: statics ---

# --- area: forces ---

# --- area: importers ---

# --- area: singularity ---

# --- area: scan ---

# --- area: accuracy ---

# --- area: architecture ---
