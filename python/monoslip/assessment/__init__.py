"""Floor 2 (docs/architecture.md): what a response means: comfort and impact indices, stud
and girder fatigue, design limits."""
