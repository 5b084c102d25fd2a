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

from .report import section as _acc_section


@_acc_section("any", 60, "Accuracy and tracking")
def _accuracy_and_tracking(robot, ctx):
    """Worst-case bound, Monte Carlo and a short tracking simulation (parakin.accuracy,
    parakin.control)."""
    from .report_accuracy import accuracy_section

    return accuracy_section(robot, ctx)


# --- area: architecture ---
