"""Scene authoring tools: pose IK, rest postures (``nnvsic rest-pose``), feasibility (``check``).

These are tooling, not the generated controller: they use Pinocchio's numerics through
:class:`modelgen.reference.kinematics.ToolKinematics` and never CasADi.
"""
