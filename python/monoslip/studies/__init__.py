"""Floor 4 (docs/architecture.md): many crossings: recipes (``ScenarioSpec``), sweeps, the
adaptive slip search, slip regions, the stiffness trade-off, the store of finished cases,
executors and the study figures."""
