"""Floor 0 (docs/architecture.md): the table of recipe parameters, input validation, BLAS
thread control, a recipe's identity, scenarios as plain data, progress bars and the figure
style; imports nothing of the package but the C core."""
