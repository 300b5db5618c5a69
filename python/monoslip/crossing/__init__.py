"""crossing."""
