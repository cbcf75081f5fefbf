"""Applications that compose the services: the in-process episode (lockstep, deterministic)."""
