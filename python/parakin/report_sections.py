"""Report sections beyond the robot overview and Jacobian checks.

Later work registers sections here with :func:`parakin.report.section` (forward
kinematics, statics, singularities, accuracy, tracking ...).
"""
