"""Floor 1 (docs/architecture.md): the structures and vehicles: composite section, track beam,
connection, band and eigen numerics, viaduct (piers, bearings), cars and trains,
irregularity, speed profile, and the catalogue of channels and summary keys."""
