"""Floor 3 (docs/architecture.md): one train crossing: the scenario, its kinematics, the probes,
the door to the C stepper, the moving window, the quasi-static reference, the run and its
``Result``."""
